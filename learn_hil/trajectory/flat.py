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
    # Written out per component: np.cross and stacked norms cost more than the arithmetic here,
    # and this runs at every simulator control step for every drone.
    tx, ty, tz = acc[..., 0], acc[..., 1], acc[..., 2] + GRAVITY_MPS2
    thrust_norm = np.maximum(np.sqrt(tx * tx + ty * ty + tz * tz), 1e-6)  # free fall: keep finite
    zx, zy, zz = tx / thrust_norm, ty / thrust_norm, tz / thrust_norm
    cos_yaw, sin_yaw = np.cos(yaw), np.sin(yaw)
    # y_b = z_b x x_c / |.| with x_c = (cos, sin, 0)
    yx, yy, yz = -zz * sin_yaw, zz * cos_yaw, zx * sin_yaw - zy * cos_yaw
    y_norm = np.maximum(np.sqrt(yx * yx + yy * yy + yz * yz), 1e-9)
    yx, yy, yz = yx / y_norm, yy / y_norm, yz / y_norm
    # x_b = y_b x z_b
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    rot = np.empty(acc.shape[:-1] + (3, 3))
    rot[..., 0, 0], rot[..., 1, 0], rot[..., 2, 0] = xx, xy, xz
    rot[..., 0, 1], rot[..., 1, 1], rot[..., 2, 1] = yx, yy, yz
    rot[..., 0, 2], rot[..., 1, 2], rot[..., 2, 2] = zx, zy, zz
    jx, jy, jz = jerk[..., 0], jerk[..., 1], jerk[..., 2]
    omega = np.empty(acc.shape[:-1] + (3,))
    omega_x = -(jx * yx + jy * yy + jz * yz) / thrust_norm
    omega[..., 0] = omega_x
    omega[..., 1] = (jx * xx + jy * xy + jz * xz) / thrust_norm
    denom = xx * cos_yaw + xy * sin_yaw  # x_b . x_c
    denom = np.where(np.abs(denom) < 1e-9, 1e-9, denom)
    omega[..., 2] = (omega_x * (zx * cos_yaw + zy * sin_yaw) + yaw_rate * (-yx * sin_yaw + yy * cos_yaw)) / denom
    return rot, omega


def goal_from_derivatives(derivs: np.ndarray) -> np.ndarray:
    """The 13-value goal (layout.GOAL_DIM) from derivatives 0..3 of (x, y, z, yaw).

    derivs: (..., 4, 4) indexed [derivative, axis]. Returns (..., 13): p, v, a, omega_body, yaw.
    """
    _, omega = flat_outputs(derivs[..., 2, :3], derivs[..., 3, :3], derivs[..., 0, 3], derivs[..., 1, 3])
    goal = np.empty(derivs.shape[:-2] + (13,))
    goal[..., 0:9] = derivs[..., 0:3, 0:3].reshape(derivs.shape[:-2] + (9,))
    goal[..., 9:12] = omega
    goal[..., 12] = derivs[..., 0, 3]
    return goal
