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

from learn_hil.vcf.memory import TRAJECTORY_MEMORY_BYTES
from learn_hil.vcf.poly import Plan, go_to_plan, hermite7, reversed_plan, shifted, time_scaled

log = logging.getLogger(__name__)

SET_GROUP_MASK, TAKEOFF, LAND, STOP, GO_TO, START_TRAJECTORY, DEFINE_TRAJECTORY = 0, 1, 2, 3, 4, 5, 6
TAKEOFF_2, LAND_2, TAKEOFF_WITH_VELOCITY, LAND_WITH_VELOCITY, SPIRAL, GO_TO_2, START_TRAJECTORY_2 = (
    7, 8, 9, 10, 11, 12, 13)
ENOENT, ENOEXEC, EBUSY, EINVAL = 2, 8, 16, 22
N_TRAJECTORY_IDS = 31
POLY4D_PIECE_BYTES = 132
IDLE, FLYING, LANDING = "idle", "flying", "landing"


@dataclass
class TrajectoryDescriptor:
    location: int
    kind: int  # 0 poly4d, 1 compressed
    offset: int
    n_pieces: int


def decode_trajectory(memory: bytes, desc: TrajectoryDescriptor) -> Plan:
    """Plan from trajectory memory: poly4d (32 coefficients, then the duration) or compressed."""
    if desc.kind == 0:
        end = desc.offset + desc.n_pieces * POLY4D_PIECE_BYTES
        if desc.n_pieces < 1 or end > TRAJECTORY_MEMORY_BYTES:
            raise ValueError(f"{desc.n_pieces} poly4d pieces at offset {desc.offset} exceed the memory")
        raw = np.frombuffer(memory[desc.offset:end], dtype="<f4").astype(float)
        raw = raw.reshape(desc.n_pieces, 33)
        return Plan(raw[:, :32].reshape(-1, 4, 8).copy(), raw[:, 32].copy())
    if desc.kind == 1:
        from learn_hil.trajectory import unpack_compressed  # foundation's decoder

        traj = unpack_compressed(bytes(memory[desc.offset:]), desc.n_pieces)
        return Plan(np.asarray(traj.coeffs, dtype=float), np.asarray(traj.durations_s, dtype=float))
    raise ValueError(f"unknown trajectory type {desc.kind}")


class HighLevelCommander:
    def __init__(self, drone_name: str):
        self.name = drone_name
        self.group_mask = 0
        self.state = IDLE
        self.plan: Plan | None = None
        self.t_begin_s = 0.0
        self.trajectories: dict[int, TrajectoryDescriptor] = {}
        self.trajectory_running = False
        self.errors: list[str] = []
        self.hold = np.zeros((5, 4))  # setpoint derivatives while no plan is running

    # --- evaluation (world thread) ---------------------------------------------------------
    def active(self) -> bool:
        return self.state != IDLE

    def finished(self, t_s: float) -> bool:
        return self.plan is None or t_s - self.t_begin_s >= self.plan.total_s

    def setpoint(self, t_s: float) -> np.ndarray:
        """(5, 4) derivatives 0..4 of x, y, z, yaw at t."""
        if self.plan is None:
            return self.hold
        return self.plan.derivatives(t_s - self.t_begin_s, 5)

    def update(self, t_s: float) -> None:
        """End of plan bookkeeping: a finished landing stops the motors (as the firmware)."""
        if self.state == LANDING and self.finished(t_s):
            self._stop(t_s)

    def _stop(self, t_s: float) -> None:
        if self.plan is not None:
            self.hold = self.plan.derivatives(t_s - self.t_begin_s, 5)
            self.hold[1:] = 0.0
        self.state, self.plan, self.trajectory_running = IDLE, None, False

    def _start(self, plan: Plan, t_s: float, state: str) -> None:
        self.plan, self.t_begin_s, self.state = plan, t_s, state

    # --- commands (bytes in, errno out) ------------------------------------------------------
    def apply(self, data: bytes, t_s: float, estimate_pos: np.ndarray, estimate_yaw: float,
              memory: bytes) -> int:
        """Run one command at time t; returns the errno for the reply (0 = success)."""
        try:
            err = self._apply(data, t_s, estimate_pos, estimate_yaw, memory)
        except (struct.error, ValueError, IndexError) as exc:
            err = EINVAL if isinstance(exc, struct.error) else ENOEXEC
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
        return self.setpoint(t_s)[:4].copy()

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
                self._start(go_to_plan(start, target, yaw if use_current else yaw_cmd, duration), t_s, FLYING)
                return 0
            if self.state in (IDLE, LANDING):
                return EBUSY
            start = self._current(t_s, pos, yaw)
            target = np.array([start[0, 0], start[0, 1], height])
            self._start(go_to_plan(start, target, start[0, 3] if use_current else yaw_cmd, duration),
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
            self._start(go_to_plan(start, target, target_yaw, duration, linear=bool(linear)), t_s, FLYING)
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
            plan = decode_trajectory(memory, desc)
            if not np.all(np.isfinite(plan.coeffs)) or np.any(plan.durations_s <= 0):
                return EINVAL
            plan = time_scaled(plan, scale)
            if rev:
                plan = reversed_plan(plan)
            start = self._current(t_s, pos, yaw)
            first = plan.derivatives(0.0, 1)[0]
            dyaw = float(start[0, 3] - first[3]) if rel_yaw else 0.0
            dpos = start[0, :3] - first[:3] if rel_pos else np.zeros(3)
            if rel_pos or rel_yaw:
                plan = shifted(plan, dpos, dyaw, first[:3])
            self._start(plan, t_s, FLYING)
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
            self._start(self._spiral(self._current(t_s, pos, yaw), bool(sideways), bool(clockwise),
                                     phi, r0, rf, dz, duration), t_s, FLYING)
            self.trajectory_running = False
            return 0
        return ENOEXEC

    @staticmethod
    def _spiral(start: np.ndarray, sideways: bool, clockwise: bool, phi: float, r0: float, rf: float,
                dz: float, duration: float) -> Plan:
        """Spiral about a centre r0 to the drone's left (right when clockwise), as pieces of
        7th-order Hermite segments through exact samples (position, velocity, acceleration)."""
        yaw0 = start[0, 3]
        sgn = -1.0 if clockwise else 1.0
        left = np.array([-math.sin(yaw0), math.cos(yaw0)]) * sgn
        centre = start[0, :2] + left * r0
        a0 = math.atan2(-left[1], -left[0])
        n = max(1, math.ceil(abs(phi) / (math.pi / 4)))
        dt = duration / n

        def sample(t: float) -> np.ndarray:
            # position/derivatives via finite evaluation of the closed form
            def p(tt: float) -> np.ndarray:
                s = tt / duration
                ang = a0 + sgn * phi * s
                r = r0 + (rf - r0) * s
                yaw = yaw0 + sgn * phi * s if sideways else yaw0
                return np.array([centre[0] + r * math.cos(ang), centre[1] + r * math.sin(ang),
                                 start[0, 2] + dz * s, yaw])
            h = 1e-3
            return np.stack([p(t), (p(t + h) - p(t - h)) / (2 * h),
                             (p(t + h) - 2 * p(t) + p(t - h)) / h**2, np.zeros(4)])

        pieces = [hermite7(dt, sample(i * dt), sample((i + 1) * dt)) for i in range(n)]
        return Plan(np.stack(pieces), np.full(n, dt))
