"""Geometric attitude control (Lee et al. 2010 / Mellinger & Kumar 2011) and the mixer path.

A desired world acceleration (without gravity) and a desired yaw become a collective thrust and
body torques, which the mixer of `learn_hil.sim.params` turns into four normalised rotor thrusts
in [0, 1] (motor order m1 front-right, m2 back-right, m3 back-left, m4 front-left).

Everything is vectorised over arbitrary leading dimensions, typically (W, N) = (worlds, drones).

Math (R body->world, e3 = (0, 0, 1), J = diag inertia):
    F_des = m (a_des + g e3)                   desired force, world frame
    z_b,des = F_des / |F_des|;  x_c = (cos yaw, sin yaw, 0)
    y_b,des = z_b,des x x_c / |.|;  x_b,des = y_b,des x z_b,des;  R_des = [x_b y_b z_b]
    f = F_des . (R e3)                         collective thrust (projection, Mellinger)
    e_R = 1/2 vee(R_des^T R - R^T R_des);  e_w = w - R^T R_des w_des
    tau = -K_R e_R - K_w e_w + w x J w
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from learn_hil.sim.params import CF21, QuadParams, mixer_matrix


@dataclass(frozen=True)
class AttitudeGains:
    """Attitude loop as a second-order system per axis: K_R = J w_n^2, K_w = 2 zeta w_n J.

    Bandwidths are bounded by the motor lag (tau 0.0375 s on sqrt thrust) and the 100 Hz control
    rate; yaw is slower because the rotors' drag torque gives little yaw authority.
    """

    roll_pitch_natural_radps: float = 25.0
    roll_pitch_damping: float = 0.8
    yaw_natural_radps: float = 6.0
    yaw_damping: float = 1.0
    max_tilt_rad: float = math.radians(40.0)  # desired accelerations are limited to this tilt
    min_vertical_acc_mps2: float = -0.7 * 9.81  # never ask for (near) free fall


def _gain_vectors(params: QuadParams, gains: AttitudeGains) -> tuple[np.ndarray, np.ndarray]:
    inertia = np.asarray(params.inertia_kgm2)
    wn = np.array([gains.roll_pitch_natural_radps] * 2 + [gains.yaw_natural_radps])
    zeta = np.array([gains.roll_pitch_damping] * 2 + [gains.yaw_damping])
    return inertia * wn**2, inertia * 2.0 * zeta * wn


def limit_acceleration(acc_mps2: np.ndarray, gains: AttitudeGains, g: float) -> np.ndarray:
    """(..., 3) -> (..., 3): clamp the vertical part and the tilt the thrust vector needs."""
    acc = np.array(acc_mps2, dtype=float, copy=True)
    acc[..., 2] = np.maximum(acc[..., 2], gains.min_vertical_acc_mps2)
    horizontal = np.linalg.norm(acc[..., :2], axis=-1)
    max_horizontal = math.tan(gains.max_tilt_rad) * (acc[..., 2] + g)
    scale = np.where(horizontal > max_horizontal, max_horizontal / np.maximum(horizontal, 1e-12), 1.0)
    acc[..., :2] *= scale[..., None]
    return acc


def desired_rotation(force_world: np.ndarray, yaw_rad: np.ndarray) -> np.ndarray:
    """(..., 3) desired force and (...) yaw -> (..., 3, 3) desired rotation, body->world."""
    z_b = force_world / np.maximum(np.linalg.norm(force_world, axis=-1, keepdims=True), 1e-9)
    yaw = np.asarray(yaw_rad, dtype=float)
    x_c = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=-1)
    y_b = np.cross(z_b, x_c)
    norm_y = np.linalg.norm(y_b, axis=-1, keepdims=True)
    # thrust axis horizontal and along the heading: any y_b orthogonal to z_b will do
    fallback = np.cross(z_b, np.broadcast_to([0.0, 0.0, 1.0], z_b.shape))
    y_b = np.where(norm_y > 1e-6, y_b, fallback)
    y_b /= np.maximum(np.linalg.norm(y_b, axis=-1, keepdims=True), 1e-12)
    x_b = np.cross(y_b, z_b)
    return np.stack([x_b, y_b, z_b], axis=-1)


def _vee_skew_part(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 3): vee(m - m^T) / 2 for m = R_des^T R."""
    return 0.5 * np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]],
        axis=-1,
    )


def geometric_wrench(
    acc_des_mps2: np.ndarray,
    yaw_des_rad: np.ndarray,
    rot: np.ndarray,
    omega_radps: np.ndarray,
    omega_des_radps: np.ndarray | None = None,
    *,
    vel_mps: np.ndarray | None = None,
    params: QuadParams = CF21,
    gains: AttitudeGains | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Collective thrust (..., ) in N and body torques (..., 3) in N m.

    acc_des_mps2 (..., 3) world, without gravity; yaw_des_rad (...); rot (..., 3, 3) body->world;
    omega_radps (..., 3) body; omega_des_radps (..., 3) body feed-forward (e.g. the goal's);
    vel_mps (..., 3) world, when given the model's linear drag c v is compensated.
    """
    gains = gains or AttitudeGains()
    g = params.gravity_mps2
    acc = limit_acceleration(acc_des_mps2, gains, g)
    acc[..., 2] += g
    force = params.mass_kg * acc
    if vel_mps is not None:
        force = force + params.drag_coeff_kgps * np.asarray(vel_mps, dtype=float)
    rot_des = desired_rotation(force, yaw_des_rad)
    collective = np.einsum("...i,...i->...", force, rot[..., :, 2])
    collective = np.maximum(collective, 0.0)

    rdes_t_r = np.einsum("...ji,...jk->...ik", rot_des, rot)
    e_rot = _vee_skew_part(rdes_t_r)
    omega = np.asarray(omega_radps, dtype=float)
    if omega_des_radps is None:
        e_omega = omega
    else:
        # omega_des expressed in the body frame: R^T R_des w_des (w_des is in the desired body frame)
        r_t_rdes = np.swapaxes(rdes_t_r, -1, -2)
        e_omega = omega - np.einsum("...ij,...j->...i", r_t_rdes, omega_des_radps)
    k_rot, k_omega = _gain_vectors(params, gains)
    inertia = np.asarray(params.inertia_kgm2)
    gyro = np.cross(omega, inertia * omega)
    torque = -k_rot * e_rot - k_omega * e_omega + gyro
    return collective, torque


def wrench_to_normalized(
    collective_n: np.ndarray, torque_nm: np.ndarray, *, params: QuadParams = CF21
) -> np.ndarray:
    """(...) collective N and (..., 3) torques N m -> (..., 4) normalised rotor thrusts in [0, 1].

    Saturation keeps attitude first: the collective is moved (within [0, 4 f_max]) so that the
    torque part fits, then each rotor is clipped.
    """
    f_max = params.max_rotor_thrust_n
    inv = np.linalg.inv(mixer_matrix(params))
    torque_part = np.asarray(torque_nm) @ inv[:, 1:].T  # (..., 4) per-rotor thrust from torques
    base = np.clip(collective_n, 0.0, 4.0 * f_max)[..., None] / 4.0
    rotor = base + torque_part
    # shift all rotors together so none exceeds [0, f_max] when the torque spread allows it
    over = np.max(rotor, axis=-1) - f_max
    under = -np.min(rotor, axis=-1)
    centred = 0.5 * (f_max - np.max(rotor, axis=-1) - np.min(rotor, axis=-1))
    shift = np.where(over > 0.0, -np.minimum(over, -under), np.minimum(under, -over))
    shift = np.where((over <= 0.0) & (under <= 0.0), 0.0, shift)
    # spread wider than the range: centre it, both ends get clipped
    shift = np.where((over > 0.0) & (under > 0.0), centred, shift)
    rotor = rotor + shift[..., None]
    return np.clip(rotor / f_max, 0.0, 1.0)


def acceleration_to_thrusts(
    acc_des_mps2: np.ndarray,
    yaw_des_rad: np.ndarray,
    rot: np.ndarray,
    omega_radps: np.ndarray,
    omega_des_radps: np.ndarray | None = None,
    *,
    vel_mps: np.ndarray | None = None,
    params: QuadParams = CF21,
    gains: AttitudeGains | None = None,
) -> np.ndarray:
    """Desired world acceleration (..., 3) + yaw (...) -> (..., 4) normalised rotor thrusts."""
    collective, torque = geometric_wrench(
        acc_des_mps2, yaw_des_rad, rot, omega_radps, omega_des_radps, vel_mps=vel_mps, params=params, gains=gains
    )
    return wrench_to_normalized(collective, torque, params=params)
