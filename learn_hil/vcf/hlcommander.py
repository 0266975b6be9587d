"""High-level commander of one virtual drone (port 8 channel 0), after the firmware's planner.

Commands are parsed on the protocol thread and applied by `apply` on the world thread at the
start of a control step, with that step's time, so plans begin exactly on a control tick.
Like the firmware's planner, go_to and start_trajectory are allowed in any state (from idle they
start at the estimated position: a go_to can take off); takeoff only from idle; land not from
idle or while landing; stop turns the motors off. Every command gets the firmware's 4-byte reply `[req0, req1, req2, errno]`; errors are also
logged on the server side because cflib drops these replies.
"""

from __future__ import annotations

import logging
import math
import struct
from dataclasses import dataclass

import numpy as np

from learn_hil.errors import TrajectoryError
from learn_hil.trajectory import (
    POLY4D_PIECE_BYTES,
    TRAJECTORY_MEMORY_BYTES,
    PiecewisePolynomial,
    TrajectoryBatch,
    held_derivatives,
    planner_go_to,
    planner_spiral,
    relative_trajectory,
    reversed_trajectory,
    unpack_compressed,
    unpack_poly4d,
)
from learn_hil.vcf.crtp import EBUSY, EINVAL, ENOENT, ENOEXEC

log = logging.getLogger(__name__)

SET_GROUP_MASK, TAKEOFF, LAND, STOP, GO_TO, START_TRAJECTORY, DEFINE_TRAJECTORY = 0, 1, 2, 3, 4, 5, 6
TAKEOFF_2, LAND_2, TAKEOFF_WITH_VELOCITY, LAND_WITH_VELOCITY, SPIRAL, GO_TO_2, START_TRAJECTORY_2 = (
    7, 8, 9, 10, 11, 12, 13)
N_TRAJECTORY_IDS = 31
IDLE, FLYING, LANDING = "idle", "flying", "landing"


@dataclass
class TrajectoryDescriptor:
    location: int
    kind: int  # 0 poly4d, 1 compressed
    offset: int
    n_pieces: int


def decode_trajectory(memory: bytes, desc: TrajectoryDescriptor) -> PiecewisePolynomial:
    """The trajectory a descriptor points at in trajectory memory: poly4d or compressed.

    Raises ValueError when it lies outside the memory, TrajectoryError when its data is invalid."""
    if desc.kind == 0:
        if desc.n_pieces < 1 or desc.offset + desc.n_pieces * POLY4D_PIECE_BYTES > TRAJECTORY_MEMORY_BYTES:
            raise ValueError(f"{desc.n_pieces} poly4d pieces at offset {desc.offset} exceed the memory")
        return unpack_poly4d(bytes(memory[desc.offset:]), desc.n_pieces)
    if desc.kind == 1:
        return unpack_compressed(bytes(memory[desc.offset:]), desc.n_pieces)
    raise ValueError(f"unknown trajectory type {desc.kind}")


class HighLevelCommander:
    def __init__(self, drone_name: str):
        self.name = drone_name
        self.group_mask = 0
        self.state = IDLE
        self.trajectory: PiecewisePolynomial | None = None  # what is flown, from t_begin_s on
        self.t_begin_s = 0.0
        self.trajectories: dict[int, TrajectoryDescriptor] = {}
        self.trajectory_running = False
        self.errors: list[str] = []
        self.hold = np.zeros((4, 4))  # setpoint derivatives while no trajectory is flown

    # --- evaluation (world thread) ---------------------------------------------------------
    def active(self) -> bool:
        return self.state != IDLE

    def finished(self, t_s: float) -> bool:
        return self.trajectory is None or t_s - self.t_begin_s >= self.trajectory.total_duration_s

    def setpoint(self, t_s: float) -> np.ndarray:
        """(4, 4) derivatives 0..3 of x, y, z, yaw at t (held with zero derivatives past the end)."""
        traj = self.trajectory
        if traj is None:
            return self.hold
        local = t_s - self.t_begin_s
        return held_derivatives(traj.derivatives(local, 3), local, traj.total_duration_s)

    def update(self, t_s: float) -> None:
        """End of plan bookkeeping: a finished landing stops the motors (as the firmware)."""
        if self.state == LANDING and self.finished(t_s):
            self._stop(t_s)

    def _stop(self, t_s: float) -> None:
        if self.trajectory is not None:
            self.hold = self.setpoint(t_s).copy()
            self.hold[1:] = 0.0
        self.state, self.trajectory, self.trajectory_running = IDLE, None, False

    def _start(self, traj: PiecewisePolynomial, t_s: float, state: str) -> None:
        self.trajectory, self.t_begin_s, self.state = traj, t_s, state

    # --- commands (bytes in, errno out) ------------------------------------------------------
    def apply(self, data: bytes, t_s: float, estimate_pos: np.ndarray, estimate_yaw: float,
              memory: bytes) -> int:
        """Run one command at time t; returns the errno for the reply (0 = success)."""
        try:
            err = self._apply(data, t_s, estimate_pos, estimate_yaw, memory)
        except (struct.error, ValueError, IndexError, TrajectoryError) as exc:
            err = EINVAL if isinstance(exc, struct.error | TrajectoryError) else ENOEXEC
            msg = f"{self.name}: HL command {data[:1].hex()} rejected: {exc}"
            log.warning(msg)
            self.errors.append(msg)
            return err
        if err:
            msg = f"{self.name}: HL command {data[0] if data else -1} failed with errno {err} (state {self.state})"
            log.warning(msg)
            self.errors.append(msg)
        return err

    def _in_group(self, mask: int) -> bool:
        return mask == 0 or (mask & self.group_mask) != 0

    def _current(self, t_s: float, estimate_pos: np.ndarray, estimate_yaw: float) -> np.ndarray:
        """(4, 4) start derivatives for a new plan: the setpoint when flying, the estimate when idle."""
        if self.state == IDLE:
            s = np.zeros((4, 4))
            s[0, :3], s[0, 3] = estimate_pos, estimate_yaw
            return s
        return self.setpoint(t_s).copy()

    def _apply(self, data: bytes, t_s: float, pos: np.ndarray, yaw: float, memory: bytes) -> int:
        if not data:
            return EINVAL
        cmd = data[0]
        if cmd == SET_GROUP_MASK:
            (self.group_mask,) = struct.unpack_from("<B", data, 1)
            return 0
        if cmd == STOP:
            (gm,) = struct.unpack_from("<B", data, 1)
            if self._in_group(gm):
                self._stop(t_s)
            return 0
        if cmd == DEFINE_TRAJECTORY:
            tid, loc, kind, offset, n = struct.unpack_from("<BBBIB", data, 1)
            if tid >= N_TRAJECTORY_IDS or loc != 1:
                return ENOEXEC
            self.trajectories[tid] = TrajectoryDescriptor(loc, kind, offset, n)
            return 0
        if cmd in (TAKEOFF_2, LAND_2):
            gm, height, yaw_cmd, use_current, duration = struct.unpack_from("<Bff?f", data, 1)
            if not self._in_group(gm):
                return 0
            if not (math.isfinite(height) and math.isfinite(duration) and duration > 0):
                return EINVAL
            if cmd == TAKEOFF_2:
                if self.state != IDLE:
                    return EBUSY
                start = self._current(t_s, pos, yaw)
                target = np.array([start[0, 0], start[0, 1], height])
                self._start(planner_go_to(start, target, yaw if use_current else yaw_cmd, duration), t_s, FLYING)
                return 0
            if self.state in (IDLE, LANDING):
                return EBUSY
            start = self._current(t_s, pos, yaw)
            target = np.array([start[0, 0], start[0, 1], height])
            self._start(planner_go_to(start, target, start[0, 3] if use_current else yaw_cmd, duration),
                        t_s, LANDING)
            self.trajectory_running = False
            return 0
        if cmd in (GO_TO, GO_TO_2):
            if cmd == GO_TO:
                gm, relative, x, y, z, yaw_cmd, duration = struct.unpack_from("<BBfffff", data, 1)
                linear = 0
            else:
                gm, relative, linear, x, y, z, yaw_cmd, duration = struct.unpack_from("<BBBfffff", data, 1)
            if not self._in_group(gm):
                return 0
            if not all(math.isfinite(v) for v in (x, y, z, yaw_cmd, duration)) or duration <= 0:
                return EINVAL
            start = self._current(t_s, pos, yaw)
            target, target_yaw = np.array([x, y, z]), yaw_cmd
            if relative:
                target, target_yaw = target + start[0, :3], yaw_cmd + start[0, 3]
            self._start(planner_go_to(start, target, target_yaw, duration, linear=bool(linear)), t_s, FLYING)
            self.trajectory_running = False
            return 0
        if cmd in (START_TRAJECTORY, START_TRAJECTORY_2):
            if cmd == START_TRAJECTORY:
                gm, rel_pos, rev, tid, scale = struct.unpack_from("<BBBBf", data, 1)
                rel_yaw = 0
            else:
                gm, rel_pos, rel_yaw, rev, tid, scale = struct.unpack_from("<BBBBBf", data, 1)
            if not self._in_group(gm):
                return 0
            desc = self.trajectories.get(tid)
            if desc is None:
                return ENOENT
            if not math.isfinite(scale) or scale <= 0:
                return EINVAL
            traj = decode_trajectory(memory, desc)
            if not np.all(np.isfinite(traj.coeffs)):
                return EINVAL
            traj = traj.time_scaled(scale)
            if rev:
                traj = reversed_trajectory(traj)
            start = self._current(t_s, pos, yaw)
            first = traj.evaluate(0.0)
            dyaw = float(start[0, 3] - first[3]) if rel_yaw else 0.0
            dpos = start[0, :3] - first[:3] if rel_pos else np.zeros(3)
            if rel_pos or rel_yaw:
                traj = relative_trajectory(traj, dpos, dyaw, first[:3])
            self._start(traj, t_s, FLYING)
            self.trajectory_running = True
            return 0
        if cmd == SPIRAL:
            gm, sideways, clockwise, phi, r0, rf, dz, duration = struct.unpack_from("<BBBfffff", data, 1)
            if not self._in_group(gm):
                return 0
            if self.state == IDLE:
                return EBUSY
            if not all(math.isfinite(v) for v in (phi, r0, rf, dz, duration)) or duration <= 0:
                return EINVAL
            spiral = planner_spiral(self._current(t_s, pos, yaw), sideways=bool(sideways),
                                    clockwise=bool(clockwise), phi_rad=phi, r0_m=r0, rf_m=rf, dz_m=dz,
                                    duration_s=duration)
            self._start(spiral, t_s, FLYING)
            self.trajectory_running = False
            return 0
        return ENOEXEC


class SetpointBatch:
    """The setpoints of many commanders in one `TrajectoryBatch` evaluation per control step.

    The batch is restacked only when the set of trajectories flown changes (a command), so a
    step costs one vectorised evaluation however many drones fly.
    """

    def __init__(self) -> None:
        self._trajs: list[PiecewisePolynomial] = []
        self._batch: TrajectoryBatch | None = None

    def derivatives(self, commanders: list[HighLevelCommander], t_s: float) -> np.ndarray:
        """(n, 4, 4) setpoint derivatives 0..3 of commanders that all fly a trajectory."""
        trajs = [c.trajectory for c in commanders]
        if (self._batch is None or len(trajs) != len(self._trajs)
                or any(a is not b for a, b in zip(trajs, self._trajs, strict=True))):
            self._trajs = trajs
            self._batch = TrajectoryBatch.stack(trajs)
        local = t_s - np.array([c.t_begin_s for c in commanders])
        return held_derivatives(self._batch.derivatives(local), local, self._batch.total_s)
