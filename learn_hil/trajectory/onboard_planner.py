"""What the Crazyflie's onboard planner builds on top of uploaded trajectories.

The high-level commander flies `PiecewisePolynomial`s; besides the uploaded ones it plans its own
go-to / takeoff / land piece (one 7th-degree piece from the current setpoint's position,
velocity and acceleration, zero start jerk, to rest at the target), and transforms an uploaded
trajectory when it is started: time scale (`PiecewisePolynomial.time_scaled`), reversed,
relative position and relative yaw. A setpoint past the end of a trajectory holds its last
position with zero derivatives (`held_derivatives`).

Derivative arrays are indexed [derivative, axis] with axes x, y, z (m), yaw (rad).
"""

from __future__ import annotations

import math

import numpy as np

from learn_hil.native.libm import power
from learn_hil.trajectory.minsnap import solve_min_snap
from learn_hil.trajectory.piecewise import N_COEFFS, PiecewisePolynomial

_POW = np.arange(N_COEFFS)
# _BINOM_SIGN[k, m] = C(k, m) (-1)^m for m <= k: q(tau) = p(d - tau) expanded in powers of tau.
_BINOM_SIGN = np.array([[math.comb(k, m) * (-1) ** m if m <= k else 0 for m in range(N_COEFFS)]
                        for k in range(N_COEFFS)], dtype=float)


def hermite_piece(duration_s: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(4, 8) coefficients of the 7th-degree piece matching derivatives 0..3 at both ends.

    start, end: (4, 4) [derivative 0..3, axis]. A single minimum-snap piece with fixed end
    derivatives has no free unknowns: it is exactly this Hermite interpolant.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    return solve_min_snap(np.stack([start[0], end[0]]), np.array([float(duration_s)]), start[1:4], end[1:4])[0]


def planner_go_to(start: np.ndarray, target_pos_m: np.ndarray, target_yaw_rad: float, duration_s: float,
                  *, linear: bool = False) -> PiecewisePolynomial:
    """The firmware planner's go-to (also takeoff and land): from `start` (4, 4) derivatives of
    the current setpoint to rest at the target, yaw the short way round. `linear`: a straight
    constant-velocity piece instead (go_to2's linear flag)."""
    start = np.asarray(start, dtype=float)
    yaw0 = start[0, 3]
    yaw1 = yaw0 + (target_yaw_rad - yaw0 + math.pi) % (2 * math.pi) - math.pi
    duration_s = max(float(duration_s), 1e-3)
    end = np.zeros((4, 4))
    end[0, :3], end[0, 3] = target_pos_m, yaw1
    if linear:
        c = np.zeros((4, N_COEFFS))
        c[:, 0] = start[0]
        c[:, 1] = (end[0] - start[0]) / duration_s
    else:
        s = start.copy()
        s[3] = 0.0  # the firmware plans with zero start jerk
        c = hermite_piece(duration_s, s, end)
    return PiecewisePolynomial(c[None], np.array([duration_s]))


def reversed_trajectory(traj: PiecewisePolynomial) -> PiecewisePolynomial:
    """q(t) = p(T - t): pieces in reverse order, each reparametrised tau -> d - tau."""
    c = traj.coeffs[::-1]
    d = traj.durations_s[::-1]
    # m[p, k, m] = C(k, m) (-1)^m d_p^(k - m)
    expo = np.maximum(_POW[:, None] - _POW[None, :], 0)
    m = _BINOM_SIGN[None] * power(d[:, None, None], expo[None])
    return PiecewisePolynomial(np.einsum("pak,pkm->pam", c, m), d.copy())


def relative_trajectory(traj: PiecewisePolynomial, offset_m: np.ndarray, yaw_offset_rad: float,
                        pivot_m: np.ndarray) -> PiecewisePolynomial:
    """Rotate x, y about `pivot_m` (3,) by `yaw_offset_rad` (adding it to yaw), then shift
    positions by `offset_m` (3,): start_trajectory's relative position / relative yaw."""
    c = traj.coeffs.copy()
    if yaw_offset_rad != 0.0:
        cs, sn = math.cos(yaw_offset_rad), math.sin(yaw_offset_rad)
        x, y = c[:, 0].copy(), c[:, 1].copy()
        x[:, 0] -= pivot_m[0]
        y[:, 0] -= pivot_m[1]
        c[:, 0] = cs * x - sn * y
        c[:, 1] = sn * x + cs * y
        c[:, 0, 0] += pivot_m[0]
        c[:, 1, 0] += pivot_m[1]
        c[:, 3, 0] += yaw_offset_rad
    c[:, :3, 0] += np.asarray(offset_m, dtype=float)
    return PiecewisePolynomial(c, traj.durations_s.copy())


def planner_spiral(start: np.ndarray, *, sideways: bool, clockwise: bool, phi_rad: float, r0_m: float,
                   rf_m: float, dz_m: float, duration_s: float) -> PiecewisePolynomial:
    """The planner's spiral about a centre r0 to the drone's left (right when clockwise), as
    7th-degree Hermite pieces (at most 45 degrees each) through exact samples of position,
    velocity and acceleration of the closed form."""
    yaw0 = float(start[0, 3])
    sgn = -1.0 if clockwise else 1.0
    left = np.array([-math.sin(yaw0), math.cos(yaw0)]) * sgn
    centre = start[0, :2] + left * r0_m
    a0 = math.atan2(-left[1], -left[0])
    n = max(1, math.ceil(abs(phi_rad) / (math.pi / 4)))
    dt = duration_s / n
    rate = sgn * phi_rad / duration_s  # angle rate (rad/s)
    dr = (rf_m - r0_m) / duration_s  # radius rate (m/s)

    def sample(t: float) -> np.ndarray:
        ang, r = a0 + rate * t, r0_m + dr * t
        ca, sa = math.cos(ang), math.sin(ang)
        out = np.zeros((4, 4))
        out[0] = [centre[0] + r * ca, centre[1] + r * sa, start[0, 2] + dz_m * t / duration_s,
                  yaw0 + rate * t if sideways else yaw0]
        out[1] = [dr * ca - r * rate * sa, dr * sa + r * rate * ca, dz_m / duration_s, rate if sideways else 0.0]
        out[2, :2] = [-2 * dr * rate * sa - r * rate**2 * ca, 2 * dr * rate * ca - r * rate**2 * sa]
        return out

    pieces = [hermite_piece(dt, sample(i * dt), sample((i + 1) * dt)) for i in range(n)]
    return PiecewisePolynomial(np.stack(pieces), np.full(n, dt))


def held_derivatives(derivs: np.ndarray, local_t_s: np.ndarray, total_s: np.ndarray) -> np.ndarray:
    """Zero derivatives 1.. where local time is outside [0, total]: the setpoint holds there.

    derivs (..., d, 4) as evaluated at the clamped time; local_t_s, total_s (...,). In place.
    """
    outside = (np.asarray(local_t_s) > np.asarray(total_s)) | (np.asarray(local_t_s) < 0)
    derivs[..., 1:, :] *= ~outside[..., None, None]
    return derivs
