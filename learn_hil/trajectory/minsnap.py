"""Minimum-snap trajectories (Mellinger & Kumar 2011) through waypoints, per axis x, y, z, yaw.

Formulation. Each piece i of duration T_i is a 7th-degree polynomial, fixed by its end-point
derivatives 0..3 at both ends (Hermite data). Sharing those derivatives between neighbouring
pieces makes the spline C3 by construction; positions are fixed at every waypoint, derivatives
1..3 at the two ends are given (zero: rest to rest), and derivatives 1..3 at the interior
waypoints are the unknowns. Minimising the summed squared snap over them is an unconstrained
quadratic problem whose optimum is C6 at interior waypoints (so continuous up to snap, as the
constrained formulation of the paper asks, which the tests check against a dense KKT solve).

Conditioning. Each piece works in normalised time tau = t / T_i in [0, 1], where the Hermite
map and the snap Hessian are constant 8 x 8 matrices; unknown derivatives are scaled by the
local piece duration at their waypoint (d_k * s^k), and the reduced system is Jacobi-scaled
before one dense solve shared by the four axes (the Hessian only depends on the durations).
This stays well conditioned for hundreds of pieces, where the unscaled KKT system in power
coefficients does not.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from learn_hil.errors import TrajectoryError
from learn_hil.native.libm import power
from learn_hil.trajectory.piecewise import N_COEFFS, PiecewisePolynomial

N_DERIVS = 4  # derivatives 0..3 stored per waypoint


def _hermite_inverse() -> np.ndarray:
    """A^-1 where A maps normalised coefficients a (8,) to [d^k q(0), d^k q(1)] for k = 0..3."""
    a = np.zeros((8, 8))
    for k in range(N_DERIVS):
        a[k, k] = factorial(k)  # derivative k at tau = 0
        for j in range(k, N_COEFFS):
            a[N_DERIVS + k, j] = factorial(j) / factorial(j - k)  # at tau = 1
    return np.linalg.inv(a)


def _snap_hessian_normalised() -> np.ndarray:
    """Q with a^T Q a = integral over tau in [0, 1] of (d^4 q / d tau^4)^2, (8, 8)."""
    q = np.zeros((8, 8))
    for i in range(4, 8):
        for j in range(4, 8):
            q[i, j] = (factorial(i) / factorial(i - 4)) * (factorial(j) / factorial(j - 4)) / (i + j - 7)
    return q


HERMITE_INV = _hermite_inverse()
SNAP_Q = _snap_hessian_normalised()
HERMITE_SNAP = HERMITE_INV.T @ SNAP_Q @ HERMITE_INV  # snap Hessian on normalised Hermite data
_K = np.arange(N_DERIVS)
_J = np.arange(N_COEFFS)


def snap_cost(coeffs: np.ndarray, durations_s: np.ndarray) -> np.ndarray:
    """Integral of squared snap per axis: coeffs (n_pieces, n_axes, 8), durations (n_pieces,) -> (n_axes,)."""
    t = np.asarray(durations_s, dtype=float)
    a = coeffs * power(t[:, None, None], _J)  # normalised coefficients
    per_piece = np.einsum("pai,ij,paj->pa", a, SNAP_Q, a) / power(t[:, None], 7)
    return per_piece.sum(axis=0)


def subdivide(points: np.ndarray, max_piece_length_m: float | None) -> np.ndarray:
    """Split every segment longer than max_piece_length_m into equal parts (all columns linear).

    points: (n + 1, k) -> (m + 1, k). With pieces of bounded length the time allocation gives a
    cruise at the desired speed instead of one long piece whose peak speed is 2.2x the mean.
    """
    pts = np.asarray(points, dtype=float)
    if max_piece_length_m is None or max_piece_length_m <= 0:
        return pts
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        parts = max(1, int(np.ceil(np.linalg.norm(b[:3] - a[:3]) / max_piece_length_m - 1e-9)))
        frac = np.arange(1, parts + 1)[:, None] / parts
        out.append(a + frac * (b - a))
    return np.vstack(out)


# A rest-to-rest single piece peaks at 35/16 = 2.19x its mean speed; end pieces of a longer
# trajectory accelerate from rest, so they get about twice the cruise time.
SINGLE_PIECE_FACTOR = 35.0 / 16.0


def allocate_durations(points: np.ndarray, speed_mps: float, *, min_piece_s: float = 0.3,
                       max_yaw_rate_radps: float = 1.0, uniform: bool = False,
                       end_factor: float = 1.0) -> np.ndarray:
    """Piece durations from the distance between waypoints at the desired speed.

    points: (n + 1, 3 or 4) waypoints (x, y, z[, yaw]). Returns (n,) durations: distance / speed
    (or the mean of those with `uniform`), the first and last piece x end_factor (a single piece
    x 2.19 when end_factor > 1, so its peak speed is the desired speed), at least the yaw change /
    max_yaw_rate and min_piece_s.
    """
    if speed_mps <= 0:
        raise TrajectoryError(f"speed must be > 0 m/s, got {speed_mps}")
    pts = np.asarray(points, dtype=float)
    dist = np.linalg.norm(np.diff(pts[:, :3], axis=0), axis=1)
    durations = dist / speed_mps
    if uniform:
        durations = np.full_like(durations, durations.mean())
    if end_factor != 1.0:
        if len(durations) == 1:
            durations = durations * (SINGLE_PIECE_FACTOR if end_factor > 1.0 else end_factor)
        else:
            durations[[0, -1]] *= end_factor
    if pts.shape[1] > 3:
        durations = np.maximum(durations, np.abs(np.diff(pts[:, 3])) / max_yaw_rate_radps)
    return np.maximum(durations, min_piece_s)


def solve_min_snap(values: np.ndarray, durations_s: np.ndarray, start_derivs: np.ndarray | None = None,
                   end_derivs: np.ndarray | None = None) -> np.ndarray:
    """Minimum-snap coefficients through `values` for every axis at once.

    values: (n + 1, n_axes) waypoint values; durations_s: (n,); start_derivs / end_derivs:
    (3, n_axes) derivatives 1..3 at the ends (None: zero, rest to rest).
    Returns coefficients (n, n_axes, 8) in ascending powers of local time.
    """
    vals = np.asarray(values, dtype=float)
    t = np.asarray(durations_s, dtype=float).reshape(-1)
    n = t.shape[0]
    n_axes = vals.shape[1]
    if vals.shape[0] != n + 1:
        raise TrajectoryError(f"need n + 1 = {n + 1} waypoints for {n} durations, got {vals.shape[0]}")
    if n == 0 or not np.all(t > 0):
        raise TrajectoryError(f"need at least one piece and positive durations, got {t.tolist()}")
    zeros = np.zeros((N_DERIVS - 1, n_axes))
    start = zeros if start_derivs is None else np.asarray(start_derivs, dtype=float).reshape(3, n_axes)
    end = zeros if end_derivs is None else np.asarray(end_derivs, dtype=float).reshape(3, n_axes)

    # Derivative scale per waypoint: the mean duration of the pieces that meet there.
    knot_scale = np.empty(n + 1)
    knot_scale[0], knot_scale[-1] = t[0], t[-1]
    knot_scale[1:-1] = 0.5 * (t[:-1] + t[1:])
    # Unknowns e[i, k] = d^k p(t_i) * s_i^k. Piece i sees Hermite data b = G e with
    # G = diag((T_i / s_i)^k, (T_i / s_{i+1})^k), and costs T_i^-7 b^T H b.
    g = np.concatenate([power((t / knot_scale[:-1])[:, None], _K), power((t / knot_scale[1:])[:, None], _K)], axis=1)
    blocks = power(t, -7.0)[:, None, None] * g[:, :, None] * HERMITE_SNAP * g[:, None, :]  # (n, 8, 8)

    e = np.zeros((n + 1, N_DERIVS, n_axes))
    e[:, 0] = vals
    e[0, 1:] = start * power(knot_scale[0], _K[1:, None])
    e[-1, 1:] = end * power(knot_scale[-1], _K[1:, None])
    if n > 1:
        # Assemble the block-tridiagonal Hessian over all waypoint derivatives, (n+1, 4, n+1, 4).
        hess = np.zeros((n + 1, N_DERIVS, n + 1, N_DERIVS))
        i = np.arange(n)
        hess[i, :, i, :] += blocks[:, :4, :4]
        hess[i, :, i + 1, :] += blocks[:, :4, 4:]
        hess[i + 1, :, i, :] += blocks[:, 4:, :4]
        hess[i + 1, :, i + 1, :] += blocks[:, 4:, 4:]
        size = (n + 1) * N_DERIVS
        hess = hess.reshape(size, size)
        free = np.zeros((n + 1, N_DERIVS), dtype=bool)
        free[1:-1, 1:] = True
        free = free.reshape(-1)
        e_flat = e.reshape(size, n_axes)
        h_ff = hess[np.ix_(free, free)]
        rhs = -hess[np.ix_(free, ~free)] @ e_flat[~free]
        jacobi = 1.0 / np.sqrt(np.diag(h_ff))
        y = np.linalg.solve(h_ff * jacobi[:, None] * jacobi[None, :], rhs * jacobi[:, None])
        e_flat[free] = y * jacobi[:, None]
        e = e_flat.reshape(n + 1, N_DERIVS, n_axes)

    # Back to Hermite data per piece, then to coefficients in local time.
    b = np.concatenate([e[:-1], e[1:]], axis=1) * g[:, :, None]  # (n, 8, n_axes)
    a = np.einsum("ij,pja->pai", HERMITE_INV, b)  # normalised coefficients, (n, n_axes, 8)
    return a / power(t[:, None, None], _J)


def plan_min_snap(waypoints: np.ndarray, durations_s: np.ndarray | None = None, *, speed_mps: float = 0.5,
                  yaw_rad: np.ndarray | float | None = None, min_piece_s: float = 0.3,
                  max_speed_mps: float | None = None, max_acc_mps2: float | None = None,
                  max_yaw_rate_radps: float = 1.0, uniform_time: bool = False,
                  max_piece_length_m: float | None = None, end_factor: float = 1.0,
                  start_derivs: np.ndarray | None = None,
                  end_derivs: np.ndarray | None = None) -> PiecewisePolynomial:
    """Minimum-snap trajectory through waypoints (m), rest to rest unless boundary derivatives given.

    waypoints: (n + 1, 3) positions, or (n + 1, 4) with yaw (rad) as the 4th column.
    durations_s: (n,) piece durations; None: allocated from speed_mps (see allocate_durations).
    yaw_rad: scalar or (n + 1,) yaw at the waypoints (overrides a 4th column; default 0).
    max_speed_mps / max_acc_mps2: if given, time is stretched uniformly until both hold.
    max_piece_length_m: split longer segments (see `subdivide`); end_factor: see allocate_durations.
    start_derivs / end_derivs: (3, 4) derivatives 1..3 of (x, y, z, yaw) at the ends.
    """
    pts = np.asarray(waypoints, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (3, 4) or pts.shape[0] < 2:
        raise TrajectoryError(f"waypoints must have shape (n >= 2, 3 or 4), got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise TrajectoryError("waypoints must be finite numbers")
    values = np.zeros((pts.shape[0], 4))
    values[:, : pts.shape[1]] = pts
    if yaw_rad is not None:
        values[:, 3] = np.broadcast_to(np.asarray(yaw_rad, dtype=float), (pts.shape[0],))
    if durations_s is None:
        values = subdivide(values, max_piece_length_m)
        durations = allocate_durations(values, speed_mps, min_piece_s=min_piece_s,
                                       max_yaw_rate_radps=max_yaw_rate_radps, uniform=uniform_time,
                                       end_factor=end_factor)
    else:
        durations = np.asarray(durations_s, dtype=float).reshape(-1)
    traj = PiecewisePolynomial(solve_min_snap(values, durations, start_derivs, end_derivs), durations)
    if max_speed_mps is not None or max_acc_mps2 is not None:
        peak_v, peak_a = traj.peak_speed_acc()
        factor = 1.0
        if max_speed_mps is not None and peak_v > max_speed_mps:
            factor = max(factor, peak_v / max_speed_mps)
        if max_acc_mps2 is not None and peak_a > max_acc_mps2:
            factor = max(factor, float(np.sqrt(peak_a / max_acc_mps2)))
        if factor > 1.0:
            # Min-snap paths are time-scale covariant: stretching every duration by k gives the
            # optimum for the stretched durations, with v / k and a / k^2.
            traj = traj.time_scaled(factor * 1.001)
    return traj


# --- the straightforward reference: dense KKT in raw power coefficients (for tests and bench) ---

def min_snap_kkt_matrices(durations_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unscaled snap Hessian Q (8n, 8n) and constraint matrix A (6n + 2, 8n) over raw coefficients.

    Constraint rows: position at both ends of every piece (2n), derivatives 1..3 at the start
    and the end (6), continuity of derivatives 1..4 at interior waypoints (4 (n - 1)).
    """
    t = np.asarray(durations_s, dtype=float)
    n = len(t)
    q = np.zeros((8 * n, 8 * n))
    for p in range(n):
        for i in range(4, 8):
            for j in range(4, 8):
                f = (factorial(i) / factorial(i - 4)) * (factorial(j) / factorial(j - 4))
                q[8 * p + i, 8 * p + j] = f * t[p] ** (i + j - 7) / (i + j - 7)
    rows = []

    def deriv_row(p: int, k: int, tau: float) -> np.ndarray:
        r = np.zeros(8 * n)
        for j in range(k, 8):
            r[8 * p + j] = factorial(j) / factorial(j - k) * tau ** (j - k)
        return r

    for p in range(n):
        rows.append(deriv_row(p, 0, 0.0))
        rows.append(deriv_row(p, 0, t[p]))
    for k in range(1, 4):
        rows.append(deriv_row(0, k, 0.0))
        rows.append(deriv_row(n - 1, k, t[-1]))
    for p in range(n - 1):
        for k in range(1, 5):
            rows.append(deriv_row(p, k, t[p]) - deriv_row(p + 1, k, 0.0))
    return q, np.array(rows)


def min_snap_kkt_rhs(values: np.ndarray, n: int) -> np.ndarray:
    """Right-hand side of the constraints of `min_snap_kkt_matrices` (rest to rest), (6n + 2, n_axes)."""
    vals = np.asarray(values, dtype=float)
    rhs = np.zeros((6 * n + 2, vals.shape[1]))
    rhs[0 : 2 * n : 2] = vals[:-1]
    rhs[1 : 2 * n : 2] = vals[1:]
    return rhs


def solve_min_snap_dense_reference(values: np.ndarray, durations_s: np.ndarray) -> np.ndarray:
    """The textbook solve: build the full unscaled KKT system and solve it densely (rest to rest).

    Returns coefficients (n, n_axes, 8). Used as the baseline of `learn-hil bench minsnap`.
    """
    t = np.asarray(durations_s, dtype=float)
    n = len(t)
    q, a = min_snap_kkt_matrices(t)
    m = a.shape[0]
    kkt = np.zeros((8 * n + m, 8 * n + m))
    kkt[: 8 * n, : 8 * n] = 2 * q
    kkt[: 8 * n, 8 * n :] = a.T
    kkt[8 * n :, : 8 * n] = a
    rhs = np.zeros((8 * n + m, np.asarray(values).shape[1]))
    rhs[8 * n :] = min_snap_kkt_rhs(values, n)
    sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    return sol[: 8 * n].reshape(n, 8, -1).transpose(0, 2, 1)
