"""Geometric attitude control (Lee et al. 2010 / Mellinger & Kumar 2011) and the mixer path.

A desired world acceleration (without gravity) and a desired yaw become a collective thrust and
body torques, which the mixer of `learn_hil.sim.params` turns into four normalised rotor thrusts
in [0, 1] (motor order m1 front-right, m2 back-right, m3 back-left, m4 front-left).

Everything takes arbitrary leading dimensions, typically (W, N) = (worlds, drones), and runs per drone in C
(`learn_hil/native/attitude.c`), numpy's operations in the same order, so the thrusts are bit for bit what the
vectorised numpy code gave (tests/test_control_kernels.py holds it; the torque-to-rotor product is the fused
multiply-add chain numpy's matmul got from BLAS).

Math (R body->world, e3 = (0, 0, 1), J = diag inertia):
    F_des = m (a_des + g e3)                   desired force, world frame
    z_b,des = F_des / |F_des|;  x_c = (cos yaw, sin yaw, 0)
    y_b,des = z_b,des x x_c / |.|;  x_b,des = y_b,des x z_b,des;  R_des = [x_b y_b z_b]
    f = F_des . (R e3)                         collective thrust (projection, Mellinger)
    e_R = 1/2 vee(R_des^T R - R^T R_des);  e_w = w - R^T R_des w_des
    tau = -K_R e_R - K_w e_w + w x J w
"""

from __future__ import annotations

import functools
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


@functools.lru_cache(maxsize=64)
def _packed(params: QuadParams, gains: AttitudeGains) -> np.ndarray:
    """The loop's constants for the kernels of learn_hil/native/attitude.c (P_*), in their order."""
    k_rot, k_omega = _gain_vectors(params, gains)
    mix = np.linalg.inv(mixer_matrix(params))[:, 1:].T  # (3, 4): rotor thrusts per unit torque
    return np.concatenate([
        [gains.min_vertical_acc_mps2, math.tan(gains.max_tilt_rad), params.gravity_mps2, params.mass_kg,
         params.drag_coeff_kgps], k_rot, k_omega, np.asarray(params.inertia_kgm2, dtype=float),
        [params.max_rotor_thrust_n], mix.reshape(-1)]).astype(float)


def _flat(a, lead: tuple[int, ...], tail: tuple[int, ...]) -> np.ndarray:
    """`a` broadcast to lead + tail as a C-contiguous float64 (n, *tail) array (itself, reshaped, where it is one)."""
    from learn_hil.native import broadcast_contiguous

    return broadcast_contiguous(a, lead + tail).reshape((-1,) + tail)


def limit_acceleration(acc_mps2: np.ndarray, gains: AttitudeGains, g: float) -> np.ndarray:
    """(..., 3) -> (..., 3): clamp the vertical part and the tilt the thrust vector needs (the kernel `attLimit`)."""
    from learn_hil.native import kernels, ptr

    acc = np.array(acc_mps2, dtype=float, copy=True, order="C")
    kernels().attLimit(acc.size // 3, ptr(acc), float(gains.min_vertical_acc_mps2), math.tan(gains.max_tilt_rad),
                       float(g))
    return acc


def desired_rotation(force_world: np.ndarray, yaw_rad: np.ndarray) -> np.ndarray:
    """(..., 3) desired force and (...) yaw -> (..., 3, 3) desired rotation, body->world (`attDesiredRotation`)."""
    from learn_hil.native import kernels, ptr

    lead = np.broadcast_shapes(np.shape(force_world)[:-1], np.shape(yaw_rad))
    force, yaw = _flat(force_world, lead, (3,)), _flat(yaw_rad, lead, ())
    rot = np.empty(lead + (3, 3))
    kernels().attDesiredRotation(len(force), ptr(force), ptr(yaw), ptr(rot))
    return rot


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
    """Collective thrust (..., ) in N and body torques (..., 3) in N m (the kernel `attWrench`).

    acc_des_mps2 (..., 3) world, without gravity; yaw_des_rad (...); rot (..., 3, 3) body->world;
    omega_radps (..., 3) body; omega_des_radps (..., 3) body feed-forward (e.g. the goal's);
    vel_mps (..., 3) world, when given the model's linear drag c v is compensated.
    """
    return _wrench(acc_des_mps2, yaw_des_rad, rot, omega_radps, omega_des_radps, vel_mps, params, gains)[:2]


def _wrench(acc_des, yaw_des, rot, omega, omega_des, vel, params: QuadParams, gains: AttitudeGains | None,
            thrusts: bool = False):
    """(collective, torque, thrusts or None) of `attWrench` / `attThrusts` over the broadcast leading shape."""
    from learn_hil.native import kernels, ptr

    shapes = [np.shape(acc_des)[:-1], np.shape(yaw_des), np.shape(rot)[:-2], np.shape(omega)[:-1]]
    shapes += [np.shape(a)[:-1] for a in (omega_des, vel) if a is not None]
    lead = np.broadcast_shapes(*shapes)
    acc, yaw = _flat(acc_des, lead, (3,)), _flat(yaw_des, lead, ())
    rot_f, omega_f = _flat(rot, lead, (3, 3)), _flat(omega, lead, (3,))
    omega_des_f = None if omega_des is None else _flat(omega_des, lead, (3,))
    vel_f = None if vel is None else _flat(vel, lead, (3,))
    p = _packed(params, gains or AttitudeGains())
    collective, torque = np.empty(lead), np.empty(lead + (3,))
    out = np.empty(lead + (4,)) if thrusts else None
    call = kernels().attThrusts if thrusts else kernels().attWrench
    call(len(acc), ptr(acc), ptr(yaw), ptr(rot_f), ptr(omega_f), ptr(omega_des_f), ptr(vel_f), ptr(p),
         ptr(collective), ptr(torque), ptr(out))
    return collective, torque, out


def wrench_to_normalized(
    collective_n: np.ndarray, torque_nm: np.ndarray, *, params: QuadParams = CF21
) -> np.ndarray:
    """(...) collective N and (..., 3) torques N m -> (..., 4) normalised rotor thrusts in [0, 1] (`attMix`).

    Saturation keeps attitude first: the collective is moved (within [0, 4 f_max]) so that the
    torque part fits, then each rotor is clipped.
    """
    from learn_hil.native import kernels, ptr

    lead = np.broadcast_shapes(np.shape(collective_n), np.shape(torque_nm)[:-1])
    collective, torque = _flat(collective_n, lead, ()), _flat(torque_nm, lead, (3,))
    out = np.empty(lead + (4,))
    kernels().attMix(len(collective), ptr(collective), ptr(torque), ptr(_packed(params, AttitudeGains())), ptr(out))
    return out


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
    """Desired world acceleration (..., 3) + yaw (...) -> (..., 4) normalised rotor thrusts (`attThrusts`:
    `geometric_wrench` then `wrench_to_normalized` in one call)."""
    return _wrench(acc_des_mps2, yaw_des_rad, rot, omega_radps, omega_des_radps, vel_mps, params, gains, True)[2]
