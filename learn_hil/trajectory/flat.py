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

GRAVITY_MPS2 = 9.81


def flat_outputs(acc_mps2: np.ndarray, jerk_mps3: np.ndarray, yaw_rad: np.ndarray,
                 yaw_rate_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (body to world) and body rates from flat outputs.

    acc_mps2, jerk_mps3: (..., 3); yaw_rad, yaw_rate_radps: (...,).
    Returns R (..., 3, 3) with columns x_b, y_b, z_b, and omega_body (..., 3) in rad/s.
    """
    acc = np.asarray(acc_mps2, dtype=float)
    jerk = np.asarray(jerk_mps3, dtype=float)
    yaw = np.asarray(yaw_rad, dtype=float)
    yaw_rate = np.asarray(yaw_rate_radps, dtype=float)
    thrust = acc.copy()
    thrust[..., 2] += GRAVITY_MPS2
    thrust_norm = np.linalg.norm(thrust, axis=-1)
    thrust_norm = np.maximum(thrust_norm, 1e-6)  # free fall: attitude undefined, keep finite
    z_b = thrust / thrust_norm[..., None]
    cos_yaw, sin_yaw = np.cos(yaw), np.sin(yaw)
    zeros = np.zeros_like(cos_yaw)
    x_c = np.stack([cos_yaw, sin_yaw, zeros], axis=-1)
    y_c = np.stack([-sin_yaw, cos_yaw, zeros], axis=-1)
    y_b = np.cross(z_b, x_c)
    y_b /= np.maximum(np.linalg.norm(y_b, axis=-1), 1e-9)[..., None]
    x_b = np.cross(y_b, z_b)
    rot = np.stack([x_b, y_b, z_b], axis=-1)
    omega_x = -np.sum(jerk * y_b, axis=-1) / thrust_norm
    omega_y = np.sum(jerk * x_b, axis=-1) / thrust_norm
    denom = np.sum(x_b * x_c, axis=-1)
    denom = np.where(np.abs(denom) < 1e-9, 1e-9, denom)
    omega_z = (omega_x * np.sum(z_b * x_c, axis=-1) + yaw_rate * np.sum(y_b * y_c, axis=-1)) / denom
    omega = np.stack([omega_x, omega_y, omega_z], axis=-1)
    return rot, omega


def goal_from_derivatives(derivs: np.ndarray) -> np.ndarray:
    """The 13-value goal (layout.GOAL_DIM) from derivatives 0..3 of (x, y, z, yaw).

    derivs: (..., 4, 4) indexed [derivative, axis]. Returns (..., 13): p, v, a, omega_body, yaw.
    """
    _, omega = flat_outputs(derivs[..., 2, :3], derivs[..., 3, :3], derivs[..., 0, 3], derivs[..., 1, 3])
    return np.concatenate([derivs[..., 0, :3], derivs[..., 1, :3], derivs[..., 2, :3], omega,
                           derivs[..., 0, 3:4]], axis=-1)
