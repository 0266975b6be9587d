"""Where a flight's data goes: `learn_hil.telemetry.FlightRecorder` (MCAP + .rrd)."""

from __future__ import annotations

import time
from pathlib import Path

from learn_hil.telemetry import FlightRecorder
from learn_hil.telemetry.recorder import default_log_path


def open_recorder(out_dir: str | Path, mission, *, trajectories, backend: str, policy_hash: str | None,
                  viewer: str = "none") -> FlightRecorder:
    """Open the flight's recording at `<out_dir>/<utc>_<mission>.mcap`."""
    path = default_log_path(mission.name, out_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = FlightRecorder(path, mission, trajectories=trajectories, backend=backend, policy_hash=policy_hash,
                         rrd=bool(mission.telemetry.rerun), viewer=viewer)
    if not hasattr(rec, "path"):
        rec.path = path
    return rec


class Clock:
    """Flight time: seconds since the flight loop started (monotonic)."""

    def __init__(self):
        self.t0 = time.monotonic()

    def __call__(self) -> float:
        return time.monotonic() - self.t0
