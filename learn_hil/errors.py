"""The project's error hierarchy.

Every error a user can cause (a bad mission file, a missing checkpoint, a drone that does not
answer) is a `LearnHilError`. The CLI prints it as one line and exits with code 2; anything else
is a bug and keeps its traceback.
"""

from __future__ import annotations


class LearnHilError(Exception):
    """Root of every error this project raises on purpose."""

    exit_code = 2


class MissionError(LearnHilError):
    """A mission file is malformed or physically impossible.

    The message is `file:line: key.path: problem` so editors can jump to it.
    """

    def __init__(self, problem: str, *, file: str | None = None, line: int | None = None,
                 key: str | None = None):
        self.problem = problem
        self.file = file
        self.line = line
        self.key = key
        where = ""
        if file is not None:
            where = f"{file}:{line}: " if line is not None else f"{file}: "
        keypart = f"{key}: " if key else ""
        super().__init__(f"{where}{keypart}{problem}")


class TrajectoryError(LearnHilError):
    """A trajectory cannot be planned, or does not fit the drone's trajectory memory."""


class PolicyError(LearnHilError):
    """A policy checkpoint is missing, malformed or does not match what a drone flies."""


class FirmwareError(LearnHilError):
    """The C core could not be built, loaded or executed."""


class SimulationError(LearnHilError):
    """A simulation was asked for something it cannot do."""


class FleetError(LearnHilError):
    """Flying failed: a drone did not connect, answer, or pass its pre-flight checks."""


class LinkTimeout(FleetError):
    """A wait on a drone's reply ran past its timeout (cflib's sync calls have none over UDP)."""


class TelemetryError(LearnHilError):
    """A recording cannot be written, read or converted."""
