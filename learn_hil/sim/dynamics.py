"""Rigid-body quadrotor dynamics, vectorised over a flat batch of M drones.

State (float64, flat batch M = n_worlds * n_drones):
    pos (M, 3) world m; vel (M, 3) world m/s; rot (M, 3, 3) body -> world; omega (M, 3) body rad/s;
    motor_sqrt (M, 4) lagged sqrt of the normalised rotor thrust (m1..m4);
    thrust_noise (M, 4) OU multiplicative noise; thrust_n (M, 4) actual rotor thrusts (N).

One step of `integrate` (semi-implicit Euler, dt ~ 0.005 s):
    motor:   s += (sqrt(u) - s) * dt / tau          (first-order lag on sqrt(thrust))
    noise:   n = a n + sqrt(1 - a^2) sigma xi,  a = exp(-dt / tau_noise)  (exact OU)
    thrust:  f = f_max s^2 (1 + n)
    wrench:  (T, tau) = MIXER f
    transl.: v += dt (R e3 T / m - g e3 - c v / m);  p += dt v
    Euler:   omega += dt J^-1 (tau - omega x J omega), each component clipped to +-35 rad/s
    SO(3):   R <- R exp([omega dt]x) (Rodrigues), plus one Newton-Schulz re-orthonormalisation
             R <- R (3 I - R^T R) / 2 every `reortho_every` steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil.sim.params import CF21, QuadParams, mixer_matrix

# Generators of so(3): skew(phi) = (phi @ _SKEW).reshape(3, 3).
_SKEW = np.zeros((3, 9))
_SKEW[0, 5], _SKEW[0, 7] = -1.0, 1.0  # x: [2,1] = +x, [1,2] = -x
_SKEW[1, 2], _SKEW[1, 6] = 1.0, -1.0  # y: [0,2] = +y, [2,0] = -y
_SKEW[2, 1], _SKEW[2, 3] = -1.0, 1.0  # z: [1,0] = +z, [0,1] = -z
_EYE9 = np.eye(3).reshape(9)


def skew(phi: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrices."""
    return (phi @ _SKEW).reshape(phi.shape[:-1] + (3, 3))


def rodrigues(phi: np.ndarray) -> np.ndarray:
    """Exponential map, (M, 3) rotation vectors -> (M, 3, 3) rotation matrices.

    exp([phi]x) = cos(t) I + sin(t)/t [phi]x + (1 - cos t)/t^2 phi phi^T, t = |phi|;
    small angles (every physics step) use the Taylor series, large ones np.sinc.
    """
    m = phi.shape[0]
    th2 = np.einsum("ij,ij->i", phi, phi)
    if th2.max(initial=0.0) < 0.1225:  # |phi| < 0.35 rad (35 rad/s x 0.005 s x sqrt 3 is 0.30)
        # Taylor series in t^2, truncation error < 1e-16 at t = 0.35
        a = 1.0 + th2 * (-1 / 6 + th2 * (1 / 120 + th2 * (-1 / 5040 + th2 * (1 / 362880 - th2 / 39916800))))
        b = 0.5 + th2 * (-1 / 24 + th2 * (1 / 720 + th2 * (-1 / 40320 + th2 * (1 / 3628800 - th2 / 479001600))))
        cos_t = 1.0 - th2 * b
    else:
        th = np.sqrt(th2)
        a = np.sinc(th / np.pi)  # sin(t)/t
        b = 0.5 * np.sinc(th / (2.0 * np.pi)) ** 2  # (1 - cos t)/t^2
        cos_t = np.cos(th)
    out = (phi * a[:, None]) @ _SKEW + cos_t[:, None] * _EYE9
    out = out.reshape(m, 3, 3)
    out += (phi * b[:, None])[:, :, None] * phi[:, None, :]
    return out


def reorthonormalize(rot: np.ndarray) -> np.ndarray:
    """One Newton-Schulz step towards the nearest rotation: R (3 I - R^T R) / 2, (M, 3, 3)."""
    rtr = np.swapaxes(rot, -1, -2) @ rot
    return rot @ (1.5 * np.eye(3) - 0.5 * rtr)


@dataclass
class RigidBodyState:
    """Flat-batch state of M quadrotors (see module docstring for shapes and units)."""

    pos: np.ndarray
    vel: np.ndarray
    rot: np.ndarray
    omega: np.ndarray
    motor_sqrt: np.ndarray
    thrust_noise: np.ndarray
    thrust_n: np.ndarray
    steps: int = 0

    @classmethod
    def hovering(cls, pos: np.ndarray, yaw_rad: np.ndarray, params: QuadParams = CF21) -> RigidBodyState:
        """M drones at `pos` (M, 3), level at `yaw_rad` (M,), at rest, motors at hover thrust."""
        m = pos.shape[0]
        c, s = np.cos(yaw_rad), np.sin(yaw_rad)
        rot = np.zeros((m, 3, 3))
        rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1.0
        u_hover = params.weight_n / (4.0 * params.max_rotor_thrust_n)
        return cls(
            pos=np.array(pos, dtype=float), vel=np.zeros((m, 3)), rot=rot, omega=np.zeros((m, 3)),
            motor_sqrt=np.full((m, 4), np.sqrt(u_hover)), thrust_noise=np.zeros((m, 4)),
            thrust_n=np.full((m, 4), u_hover * params.max_rotor_thrust_n),
        )


class Dynamics:
    """Integrator with the constants of one `QuadParams` pre-computed."""

    def __init__(self, params: QuadParams = CF21, dt_s: float = 0.005, *, reortho_every: int = 8):
        self.params = params
        self.dt_s = float(dt_s)
        self.reortho_every = int(reortho_every)
        self.mixer_t = mixer_matrix(params).T.copy()  # f (M,4) @ mixer_t -> wrench (M,4)
        self.inertia = np.array(params.inertia_kgm2)
        self.inv_inertia = 1.0 / self.inertia
        self.motor_gain = self.dt_s / params.motor_tau_s
        self.noise_a = float(np.exp(-self.dt_s / params.thrust_noise_tau_s))
        self.noise_b = float(np.sqrt(1.0 - self.noise_a**2) * params.thrust_noise_ratio)
        self.f_max = params.max_rotor_thrust_n
        self.drag_per_mass = params.drag_coeff_kgps / params.mass_kg
        self.inv_mass = 1.0 / params.mass_kg
        self.gravity_dt = params.gravity_mps2 * self.dt_s
        self.rate_clip = params.max_body_rate_radps

    def integrate(self, st: RigidBodyState, sqrt_cmd: np.ndarray, rng: np.random.Generator | None) -> None:
        """Advance `st` in place by one dt with normalised commands given as sqrt(u), (M, 4).

        `rng` None switches the thrust noise off.
        """
        dt = self.dt_s
        st.motor_sqrt += (sqrt_cmd - st.motor_sqrt) * self.motor_gain
        f = st.motor_sqrt * st.motor_sqrt
        if rng is not None:
            st.thrust_noise *= self.noise_a
            st.thrust_noise += self.noise_b * rng.standard_normal(st.thrust_noise.shape)
            f *= 1.0 + st.thrust_noise
        f *= self.f_max
        st.thrust_n = f
        wrench = f @ self.mixer_t  # (M, 4): T, tau_x, tau_y, tau_z
        # translation (thrust along body z = third column of R)
        acc_dt = st.rot[:, :, 2] * (wrench[:, 0] * (self.inv_mass * dt))[:, None]
        acc_dt -= st.vel * (self.drag_per_mass * dt)
        acc_dt[:, 2] -= self.gravity_dt
        st.vel += acc_dt
        st.pos += st.vel * dt
        # rotation: Euler's equation, then the exponential map
        w = st.omega
        jw = w * self.inertia
        gyro = np.empty_like(w)
        gyro[:, 0] = w[:, 1] * jw[:, 2] - w[:, 2] * jw[:, 1]
        gyro[:, 1] = w[:, 2] * jw[:, 0] - w[:, 0] * jw[:, 2]
        gyro[:, 2] = w[:, 0] * jw[:, 1] - w[:, 1] * jw[:, 0]
        w += (wrench[:, 1:] - gyro) * (self.inv_inertia * dt)
        np.clip(w, -self.rate_clip, self.rate_clip, out=w)
        st.rot = st.rot @ rodrigues(w * dt)
        st.steps += 1
        if self.reortho_every and st.steps % self.reortho_every == 0:
            st.rot = reorthonormalize(st.rot)


def rotation_to_quat_xyzw(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions x, y, z, w with w >= 0."""
    r = rot
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    q = np.empty(r.shape[:-2] + (4,))
    q[..., 3] = 0.5 * np.sqrt(np.maximum(1.0 + m00 + m11 + m22, 0.0))
    q[..., 0] = 0.5 * np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 0.0))
    q[..., 1] = 0.5 * np.sqrt(np.maximum(1.0 - m00 + m11 - m22, 0.0))
    q[..., 2] = 0.5 * np.sqrt(np.maximum(1.0 - m00 - m11 + m22, 0.0))
    # signs from the off-diagonal terms (w >= 0)
    q[..., 0] = np.copysign(q[..., 0], r[..., 2, 1] - r[..., 1, 2])
    q[..., 1] = np.copysign(q[..., 1], r[..., 0, 2] - r[..., 2, 0])
    q[..., 2] = np.copysign(q[..., 2], r[..., 1, 0] - r[..., 0, 1])
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_xyzw_to_rotation(q: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions x, y, z, w -> (..., 3, 3) rotation matrices."""
    x, y, z, w = (q[..., i] for i in range(4))
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - z * w)
    out[..., 0, 2] = 2 * (x * z + y * w)
    out[..., 1, 0] = 2 * (x * y + z * w)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - x * w)
    out[..., 2, 0] = 2 * (x * z - y * w)
    out[..., 2, 1] = 2 * (y * z + x * w)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def yaw_of(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (...,) yaw of the body x axis projected on the world xy plane (rad)."""
    return np.arctan2(rot[..., 1, 0], rot[..., 0, 0])
