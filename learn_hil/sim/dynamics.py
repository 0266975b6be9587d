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
    SO(3):   R <- R exp([omega dt]x) (as the unit quaternion of omega dt / 2), plus one
             Newton-Schulz re-orthonormalisation R <- R (3 I - R^T R) / 2 every `reortho_every` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from learn_hil.native import PointerCache, contiguous, kernels, ptr
from learn_hil.native.libm import arctan2
from learn_hil.sim.params import CF21, QuadParams, mixer_matrix

_FLOAT64_X6 = (np.float64,) * 6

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
    _pointers: PointerCache = field(default_factory=PointerCache, repr=False, compare=False)

    KERNEL_FIELDS = ("pos", "vel", "rot", "omega", "motor_sqrt", "thrust_n")

    def pointers(self) -> tuple[int, ...]:
        """Data addresses of pos, vel, rot, omega, motor_sqrt, thrust_n for the compiled kernels
        (which update them in place). An array replaced from outside is noticed here; one that is
        not C-contiguous writeable float64 is copied into that form before its address is taken."""
        arrays = tuple(getattr(self, name) for name in self.KERNEL_FIELDS)
        try:
            return self._pointers.of(arrays, _FLOAT64_X6)
        except ValueError:
            for name in self.KERNEL_FIELDS:
                arr = getattr(self, name)
                if not (arr.dtype == np.float64 and arr.flags.c_contiguous and arr.flags.writeable):
                    setattr(self, name, np.array(arr, dtype=np.float64))
            return self._pointers.of(tuple(getattr(self, name) for name in self.KERNEL_FIELDS), _FLOAT64_X6)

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
    """Integrator with the constants of one `QuadParams` pre-computed.

    `advance` integrates several physics steps with one held command in one compiled pass
    (`native/dynamics.c: simAdvance`); `integrate` is one step of it with the thrust noise drawn from `rng`.
    """

    def __init__(self, params: QuadParams = CF21, dt_s: float = 0.005, *, reortho_every: int = 8):
        self.params = params
        self.dt_s = float(dt_s)
        self.reortho_every = int(reortho_every)
        self.mixer_t = mixer_matrix(params).T.copy()  # f (M,4) @ mixer_t -> wrench (M,4)
        self.inertia = np.array(params.inertia_kgm2)
        self.inv_inertia = 1.0 / self.inertia
        self.motor_gain = self.dt_s / params.motor_tau_s
        self.noise_a = math.exp(-self.dt_s / params.thrust_noise_tau_s)
        self.noise_b = float(np.sqrt(1.0 - self.noise_a**2) * params.thrust_noise_ratio)
        self.f_max = params.max_rotor_thrust_n
        self.drag_per_mass = params.drag_coeff_kgps / params.mass_kg
        self.inv_mass = 1.0 / params.mass_kg
        self.gravity_dt = params.gravity_mps2 * self.dt_s
        self.rate_clip = params.max_body_rate_radps
        dt = self.dt_s
        # normalised squared motor state (M, 4) @ _mix_dt -> (dv along body z, d omega from torque)
        scale = np.concatenate([[self.f_max * self.inv_mass * dt], self.f_max * self.inv_inertia * dt])
        self._mix_dt = self.mixer_t * scale[None, :]
        # gyroscopic term dt J^-1 (omega x J omega) = (omega omega^T)_flat @ _gyro_dt (J diagonal)
        jx, jy, jz = self.inertia
        self._gyro_dt = np.zeros((9, 3))
        self._gyro_dt[5, 0] = (jz - jy) / jx * dt  # w_y w_z
        self._gyro_dt[6, 1] = (jx - jz) / jy * dt  # w_z w_x
        self._gyro_dt[1, 2] = (jy - jx) / jz * dt  # w_x w_y
        self._cache: dict[int, tuple[np.ndarray, int]] = {}

    def _consts(self, n_steps: int) -> tuple[np.ndarray, int]:
        """The constants of `native/dynamics.c: simAdvance` for `n_steps` sub-steps (layout documented
        there) and their address."""
        c = self._cache.get(n_steps)
        if c is None:
            k = np.arange(1, n_steps + 1)
            d = 1.0 - self.drag_per_mass * self.dt_s  # velocity decay per step
            # v_K = d^K v_0 + sum_k d^(K-k) a_k;  p_K = p_0 + dt sum_k v_k (semi-implicit Euler)
            # d^0 .. d^K as Python floats' powers: libm's pow (numpy's AVX-512 build rounds otherwise)
            pw = [d ** j for j in range(n_steps + 1)]
            cv = np.array([pw[n_steps - kk] for kk in k])  # weight of sub-step k's acceleration in v_K
            cp = np.array([self.dt_s * sum(pw[: n_steps - kk + 1]) for kk in k])
            c = np.concatenate([
                [1.0 - self.motor_gain, self.f_max], self._mix_dt.reshape(16),
                [self._gyro_dt[5, 0], self._gyro_dt[6, 1], self._gyro_dt[1, 2], self.rate_clip, 0.5 * self.dt_s,
                 self.dt_s * float(np.sum(pw[1:])), pw[n_steps], -self.gravity_dt * float(np.sum(cp)),
                 -self.gravity_dt * float(np.sum(cv)), float(self.reortho_every)], cp, cv])
            c = (c, ptr(c))
            self._cache[n_steps] = c
        return c

    def advance(self, st: RigidBodyState, sqrt_cmd: np.ndarray, n_steps: int = 1,
                noise_factor: np.ndarray | None = None) -> None:
        """Advance `st` in place by `n_steps` dt with commands sqrt(u) (M, 4) held throughout.

        noise_factor (n_steps, M, 4): the multiplicative thrust factor 1 + n of each sub-step
        (the OU noise, see `OUThrustNoise`), or None for no noise. The equations of the module
        docstring, sub-step by sub-step, in one compiled pass (`native/dynamics.c: simAdvance`; the
        translation uses the closed form of the recursion); `st.thrust_n` ends as the last
        sub-step's rotor thrusts.
        """
        m = sqrt_cmd.shape[0]
        pos, vel, rot, omega, motor_sqrt, thrust_n = st.pointers()
        sq = contiguous(sqrt_cmd)
        factor = None if noise_factor is None else contiguous(noise_factor)
        if factor is not None and factor.shape != (n_steps, m, 4):
            raise ValueError(f"noise_factor must have shape {(n_steps, m, 4)}, got {factor.shape}")
        kernels().simAdvance(m, n_steps, self._consts(n_steps)[1], pos, vel, rot, omega, motor_sqrt, ptr(sq), ptr(factor),
                             thrust_n, st.steps)
        st.steps += n_steps

    def integrate(self, st: RigidBodyState, sqrt_cmd: np.ndarray, rng: np.random.Generator | None) -> None:
        """Advance `st` in place by one dt with normalised commands given as sqrt(u), (M, 4).

        `rng` None switches the thrust noise off.
        """
        factor = None
        if rng is not None:
            st.thrust_noise *= self.noise_a
            st.thrust_noise += self.noise_b * rng.standard_normal(st.thrust_noise.shape)
            factor = (1.0 + st.thrust_noise)[None]
        self.advance(st, sqrt_cmd, 1, factor)


class OUThrustNoise:
    """Multiplicative OU rotor-thrust noise drawn in blocks of many physics steps at once.

    n_k = a n_(k-1) + b xi_k (exact OU, `Dynamics.noise_a`/`noise_b`); `take(K)` returns the
    factors 1 + n of the next K physics steps, (K, M, 4), and leaves `st.thrust_noise` at the
    last of them. The process does not depend on the state, so a block of `block_steps` steps
    is drawn and filtered ahead; it restarts from `st.thrust_noise` at each block.
    """

    def __init__(self, dynamics: Dynamics, rng: np.random.Generator, block_steps: int = 128):
        self.dyn = dynamics
        self.rng = rng
        self.block_steps = int(block_steps)
        self._factor = np.empty((0, 0, 4))
        self._noise = self._factor
        self._next = 0
        self._last: np.ndarray | None = None

    def take(self, st: RigidBodyState, n_steps: int) -> np.ndarray:
        """(n_steps, M, 4) factors 1 + n of the next physics steps; st.thrust_noise <- the last n."""
        if (self._next + n_steps > len(self._factor) or self._factor.shape[1:] != st.thrust_noise.shape
                or (self._last is not None and st.thrust_noise is not self._last)):
            self._refill(st, max(self.block_steps, n_steps))  # also when st.thrust_noise was replaced
        k = self._next
        self._next += n_steps
        st.thrust_noise = self._last = self._noise[self._next - 1]
        return self._factor[k:self._next]

    def _refill(self, st: RigidBodyState, n: int) -> None:
        a = self.dyn.noise_a
        noise = self.rng.standard_normal((n,) + st.thrust_noise.shape, dtype=np.float32) * np.float64(self.dyn.noise_b)
        prev = st.thrust_noise
        for k in range(n):
            row = noise[k]
            row += a * prev
            prev = row
        self._noise = noise
        self._factor = noise + 1.0
        self._next = 0


def rotation_to_quat_xyzw(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions x, y, z, w with w >= 0.

    |x| = sqrt(1 + m00 - m11 - m22) / 2 (y, z, w likewise from the diagonal), the signs of x, y, z
    from m21 - m12, m02 - m20, m10 - m01, normalised (`native/dynamics.c: rotToQuat`).
    """
    lead = np.shape(rot)[:-2]
    flat = contiguous(np.reshape(rot, (-1, 9)))
    out = np.empty((flat.shape[0], 4))
    kernels().rotToQuat(flat.shape[0], ptr(flat), ptr(out))
    return out.reshape(lead + (4,))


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
    """(..., 3, 3) -> (...,) yaw of the body x axis projected on the world xy plane (rad); libm's atan2 on every CPU
    (`learn_hil.native.libm`: the training expert's ToF view reads it)."""
    return arctan2(rot[..., 1, 0], rot[..., 0, 0])
