"""Plain tracking of the min-snap reference: PD on position and velocity plus the reference
acceleration as feed-forward, then the geometric attitude loop (no safety filter).

Gains from the reference (learn-reference-facts.md, SBC): kp 4.5 1/s^2, kd 3.5 1/s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from learn_hil.control.attitude import AttitudeGains, acceleration_to_thrusts
from learn_hil.sim.params import CF21, QuadParams

KP_POS_PER_S2 = 4.5  # reference value
KD_VEL_PER_S = 3.5  # reference value


def tracking_acceleration(
    pos_m: np.ndarray,
    vel_mps: np.ndarray,
    goal: np.ndarray,
    *,
    kp_per_s2: float = KP_POS_PER_S2,
    kd_per_s: float = KD_VEL_PER_S,
    max_error_m: float | None = None,
) -> np.ndarray:
    """Desired world acceleration (..., 3) without gravity.

    pos_m, vel_mps (..., 3) world; goal (..., 13) per `layout.GOAL_DIM` (p, v, a, omega, yaw);
    max_error_m: the position error is scaled down to this norm when longer (None: not capped).
    """
    goal = np.asarray(goal, dtype=float)
    error = goal[..., 0:3] - pos_m
    if max_error_m is not None:
        norm = np.linalg.norm(error, axis=-1, keepdims=True)
        error = error * np.minimum(1.0, max_error_m / np.maximum(norm, 1e-12))
    return goal[..., 6:9] + kp_per_s2 * error + kd_per_s * (goal[..., 3:6] - vel_mps)


def goal_to_thrusts(
    acc_des_mps2: np.ndarray,
    goal: np.ndarray,
    rot: np.ndarray,
    omega_radps: np.ndarray,
    *,
    vel_mps: np.ndarray | None = None,
    params: QuadParams = CF21,
    gains: AttitudeGains | None = None,
) -> np.ndarray:
    """Desired acceleration (..., 3) + the goal's yaw and body-rate feed-forward -> (..., 4).

    vel_mps (..., 3): the drone's velocity, for the drag feed-forward (None: none)."""
    goal = np.asarray(goal, dtype=float)
    return acceleration_to_thrusts(
        acc_des_mps2, goal[..., 12], rot, omega_radps, goal[..., 9:12], vel_mps=vel_mps, params=params, gains=gains
    )


def sim_params(sim: Any) -> QuadParams:
    """The simulator's quadrotor constants when it exposes them, else the Crazyflie 2.1."""
    params = getattr(sim, "params", None)
    return params if isinstance(params, QuadParams) else CF21


class TrackingController:
    """Privileged-state tracking of `sim.goal`; implements the sim's Controller protocol."""

    name = "tracking"

    def __init__(
        self,
        *,
        kp_per_s2: float = KP_POS_PER_S2,
        kd_per_s: float = KD_VEL_PER_S,
        gains: AttitudeGains | None = None,
    ) -> None:
        self.kp_per_s2 = kp_per_s2
        self.kd_per_s = kd_per_s
        self.gains = gains or AttitudeGains()
        self.params = CF21

    def reset(self, sim: Any) -> None:
        self.params = sim_params(sim)

    def act(self, sim: Any) -> np.ndarray:
        """(W, N, 4) normalised rotor thrusts from the simulator's true state."""
        acc = tracking_acceleration(sim.pos, sim.vel, sim.goal, kp_per_s2=self.kp_per_s2, kd_per_s=self.kd_per_s)
        return goal_to_thrusts(acc, sim.goal, sim.rot, sim.omega, vel_mps=sim.vel, params=self.params, gains=self.gains)
