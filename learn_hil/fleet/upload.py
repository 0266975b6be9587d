"""Trajectory upload: pack, write the drone's trajectory memory, read it back, define it.

A trajectory that starts before its upload finished, or from corrupted memory, jumps the
setpoint (a known pain of today's tools). So the upload is blocking with a deadline, the bytes
are read back and compared, and only then is the trajectory defined on the drone.
"""

from __future__ import annotations

from dataclasses import dataclass

from learn_hil.errors import FleetError, TrajectoryError
from learn_hil.fleet.connect import DroneLink

TRAJECTORY_ID = 1
TRAJECTORY_MEMORY_BYTES = 4096
TYPE_POLY4D, TYPE_COMPRESSED = 0, 1


@dataclass(frozen=True)
class PackedTrajectory:
    data: bytes
    n_pieces: int
    type_code: int  # 0 poly4d, 1 compressed (HighLevelCommander.TRAJECTORY_TYPE_*)
    duration_s: float


def pack_trajectory(traj, fmt: str = "poly4d", *, drone_name: str = "") -> PackedTrajectory:
    """Pack one `PiecewisePolynomial` in the mission's format; raises when it does not fit."""
    from learn_hil.trajectory import pack_compressed, pack_poly4d

    if fmt == "poly4d":
        data, code = pack_poly4d(traj), TYPE_POLY4D
    elif fmt == "compressed":
        data, code = pack_compressed(traj), TYPE_COMPRESSED
    else:
        raise TrajectoryError(f"trajectory.format: {fmt!r} is unknown; expected 'poly4d' or 'compressed'")
    if len(data) > TRAJECTORY_MEMORY_BYTES:
        raise TrajectoryError(f"{drone_name}: the packed trajectory is {len(data)} B; the drone's trajectory "
                              f"memory holds {TRAJECTORY_MEMORY_BYTES} B (fewer waypoints, or format: compressed)")
    return PackedTrajectory(bytes(data), len(traj.durations_s), code, float(traj.total_duration_s))


class UploadVerifyError(FleetError):
    """The trajectory memory read back differs from what was written."""


def upload_trajectory(link: DroneLink, packed: PackedTrajectory, *, timeout_s: float,
                      trajectory_id: int = TRAJECTORY_ID, after_write=None) -> None:
    """Write, read back and compare, then `define_trajectory` (raises on any mismatch).

    `after_write(link)` runs between the write and the read-back (tests corrupt memory there).
    """
    mem = link.trajectory_memory()
    if mem.size and len(packed.data) > mem.size:
        raise TrajectoryError(f"{link.name}: the trajectory is {len(packed.data)} B; the drone's memory holds {mem.size} B")
    link.write_memory(mem, 0, packed.data, timeout_s)
    if after_write is not None:
        after_write(link)
    back = link.read_memory(mem, 0, len(packed.data), timeout_s)
    if back != packed.data:
        first = next((i for i, (a, b) in enumerate(zip(back, packed.data, strict=False)) if a != b),
                     min(len(back), len(packed.data)))
        raise UploadVerifyError(f"{link.name} ({link.uri}): trajectory read-back differs from what was written "
                                f"(first difference at byte {first} of {len(packed.data)})")
    link.cf.high_level_commander.define_trajectory(trajectory_id, 0, packed.n_pieces, type=packed.type_code)
