"""Differential flatness of a quadrotor: attitude and body rates from a flat-output trajectory.

Given acceleration a, jerk j, yaw psi and yaw rate psi' (world ENU, z up), the thrust direction is
z_b = (a + g e_z) / |a + g e_z|; with x_c = (cos psi, sin psi, 0), y_b = z_b x x_c / |.| and
x_b = y_b x z_b (Mellinger & Kumar 2011). Body rates (body frame) follow from differentiating:
  omega_x = -(j . y_b) / |a + g e_z|,  omega_y = (j . x_b) / |a + g e_z|,
  omega_z = (omega_x (z_b . x_c) + psi' (y_b . y_c)) / (x_b . x_c)
(the last from d/dt (y_b . x_c) = 0, exact for this yaw convention).
"""

from __future__ import annotations

import numpy as np

from learn_hil.native import kernels, ptr

GRAVITY_MPS2 = 9.81


def flat_outputs(acc_mps2: np.ndarray, jerk_mps3: np.ndarray, yaw_rad: np.ndarray,
                 yaw_rate_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (body to world) and body rates from flat outputs (`native/trajectory.c: flatOutputs`).

    acc_mps2, jerk_mps3: (..., 3); yaw_rad, yaw_rate_radps: (...,).
    Returns R (..., 3, 3) with columns x_b, y_b, z_b, and omega_body (..., 3) in rad/s.
    |a + g e_z| is floored at 1e-6 (free fall stays finite), |z_b x x_c| at 1e-9, x_b . x_c at 1e-9.
    """
    acc, jerk, yaw, yaw_rate = np.broadcast_arrays(
        np.asarray(acc_mps2, dtype=float), np.asarray(jerk_mps3, dtype=float),
        np.asarray(yaw_rad, dtype=float)[..., None], np.asarray(yaw_rate_radps, dtype=float)[..., None])
    lead = acc.shape[:-1]
    acc = np.ascontiguousarray(acc.reshape(-1, 3))
    jerk = np.ascontiguousarray(jerk.reshape(-1, 3))
    yaw = np.ascontiguousarray(yaw[..., 0].reshape(-1))
    yaw_rate = np.ascontiguousarray(yaw_rate[..., 0].reshape(-1))
    rot = np.empty((len(acc), 3, 3))
    omega = np.empty((len(acc), 3))
    kernels().flatOutputs(len(acc), ptr(acc), ptr(jerk), ptr(yaw), ptr(yaw_rate), GRAVITY_MPS2, ptr(rot), ptr(omega))
    return rot.reshape(lead + (3, 3)), omega.reshape(lead + (3,))


def goal_from_derivatives(derivs: np.ndarray) -> np.ndarray:
    """The 13-value goal (layout.GOAL_DIM) from derivatives 0..3 of (x, y, z, yaw).

    derivs: (..., 4, 4) indexed [derivative, axis]. Returns (..., 13): p, v, a, omega_body, yaw
    (`native/trajectory.c: flatGoal`, the body rates of `flat_outputs`).
    """
    d = np.asarray(derivs, dtype=float)
    lead = d.shape[:-2]
    flat = np.ascontiguousarray(d.reshape(-1, 16))
    goal = np.empty((len(flat), 13))
    kernels().flatGoal(len(flat), ptr(flat), GRAVITY_MPS2, ptr(goal))
    return goal.reshape(lead + (13,))
