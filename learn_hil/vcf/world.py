"""The kinematic stand-in world: drones follow their goal exactly; motors off means on the floor.

Used when the real simulator is unavailable (and as a cheap world for protocol tests). Same
interface as `SimWorld` in `simworld.py`: `estimate()`, `step(thrust, motors_on, goals)`,
`tof_mm`, `tof_new`, `pos`.
"""

from __future__ import annotations

import math

import numpy as np

from learn_hil.onboard import layout


class KinematicWorld:
    name = "kinematic"

    def __init__(self, starts_m: np.ndarray, yaws_rad: np.ndarray, dt_s: float = 0.01):
        n = len(starts_m)
        self.n = n
        self.dt_s = dt_s
        self.t_s = 0.0
        self.pos = np.array(starts_m, dtype=float).reshape(n, 3)
        self.vel = np.zeros((n, 3))
        self.yaw = np.array(yaws_rad, dtype=float).reshape(n)
        self.omega = np.zeros((n, 3))
        self.tof_mm = np.full((n, layout.TOF_DIM), int(layout.TOF_MAX_RANGE_M * 1000), dtype=np.int16)
        self.tof_new = np.zeros(n, dtype=bool)
        self.collided = np.zeros(n, dtype=bool)
        self._tof_period = max(1, round(1.0 / (layout.TOF_RATE_HZ * dt_s)))
        self._step = 0

    def estimate(self) -> np.ndarray:
        """(N, 13): p, v, quaternion xyzw, omega body."""
        est = np.zeros((self.n, 13))
        est[:, :3], est[:, 3:6] = self.pos, self.vel
        est[:, 8], est[:, 9] = np.sin(self.yaw / 2), np.cos(self.yaw / 2)
        est[:, 10:13] = self.omega
        return est

    def step(self, thrust: np.ndarray, motors_on: np.ndarray, goals: np.ndarray) -> None:
        """thrust (N, 4) is ignored: flying drones sit on their goal, others fall to the floor."""
        new = np.where(motors_on[:, None], goals[:, :3], self.pos)
        fall = ~motors_on & (self.pos[:, 2] > 0)
        new[fall, 2] = np.maximum(0.0, self.pos[fall, 2] - 2.0 * self.dt_s)
        self.vel = (new - self.pos) / self.dt_s
        self.pos = new
        self.yaw = np.where(motors_on, goals[:, 12], self.yaw)
        self.omega = np.where(motors_on[:, None], goals[:, 9:12], 0.0)
        self._step += 1
        self.t_s = self._step * self.dt_s
        self.tof_new[:] = self._step % self._tof_period == 0


def yaw_of(quat_xyzw: np.ndarray) -> float:
    x, y, z, w = (float(v) for v in quat_xyzw)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
