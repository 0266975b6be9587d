"""Piecewise 7th-degree polynomials in x, y, z, yaw: what the Crazyflie's high-level commander flies.

Each piece holds 8 coefficients per axis in ascending powers of the local time t in
[0, duration] (seconds since the piece began), exactly as the poly4d memory layout stores them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import factorial

import numpy as np

from learn_hil.errors import TrajectoryError
from learn_hil.native import kernels, ptr
from learn_hil.native.libm import power
from learn_hil.trajectory.flat import GRAVITY_MPS2, flat_outputs, goal_from_derivatives

N_COEFFS = 8
N_AXES = 4  # x, y, z (m), yaw (rad)
MAX_DERIVATIVE = 7


def _derivative_factors() -> np.ndarray:
    """(8 derivatives, 8 powers) factor j!/(j-k)! mapping coefficient j to the power j-k term."""
    out = np.zeros((MAX_DERIVATIVE + 1, N_COEFFS))
    for k in range(MAX_DERIVATIVE + 1):
        for j in range(k, N_COEFFS):
            out[k, j] = factorial(j) / factorial(j - k)
    return out


DERIVATIVE_FACTORS = _derivative_factors()


def derivative_coefficients(coeffs: np.ndarray, max_derivative: int) -> np.ndarray:
    """Coefficients of derivatives 0..max_derivative, shifted so index m is the power t^m.

    coeffs: (..., 4, 8). Returns (..., max_derivative + 1, 4, 8).
    """
    out = np.zeros(coeffs.shape[:-2] + (max_derivative + 1,) + coeffs.shape[-2:])
    for k in range(max_derivative + 1):
        out[..., k, :, : N_COEFFS - k] = coeffs[..., k:] * DERIVATIVE_FACTORS[k, k:]
    return out


@dataclass
class PiecewisePolynomial:
    """A trajectory: `coeffs` (n_pieces, 4, 8) for axes x, y, z (m), yaw (rad) in ascending powers of
    local time, and `durations_s` (n_pieces,)."""

    coeffs: np.ndarray
    durations_s: np.ndarray
    _dcoeffs: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.coeffs = np.ascontiguousarray(self.coeffs, dtype=float)
        self.durations_s = np.ascontiguousarray(self.durations_s, dtype=float).reshape(-1)
        if self.coeffs.ndim != 3 or self.coeffs.shape[1:] != (N_AXES, N_COEFFS):
            raise TrajectoryError(f"coefficients must have shape (n_pieces, 4, 8), got {self.coeffs.shape}")
        if self.coeffs.shape[0] != self.durations_s.shape[0] or self.coeffs.shape[0] == 0:
            raise TrajectoryError(f"need one duration per piece and at least one piece, got "
                                  f"{self.coeffs.shape[0]} pieces and {self.durations_s.shape[0]} durations")
        if not np.all(self.durations_s > 0):
            raise TrajectoryError(f"piece durations must be > 0 s, got {self.durations_s.tolist()}")

    @property
    def n_pieces(self) -> int:
        return int(self.coeffs.shape[0])

    @property
    def total_duration_s(self) -> float:
        return float(self.durations_s.sum())

    @property
    def starts_s(self) -> np.ndarray:
        """Start time of each piece, (n_pieces,)."""
        return np.concatenate([[0.0], np.cumsum(self.durations_s)[:-1]])

    def _derivs(self) -> np.ndarray:
        if self._dcoeffs is None:
            self._dcoeffs = derivative_coefficients(self.coeffs, MAX_DERIVATIVE)
        return self._dcoeffs

    def _locate(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(t_s, 0.0, self.total_duration_s)
        starts = self.starts_s
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, self.n_pieces - 1)
        return idx, t - starts[idx]

    def derivatives(self, t_s, max_derivative: int = 4) -> np.ndarray:
        """Derivatives 0..max_derivative at t_s (scalar or (n,)) -> (..., max_derivative + 1, 4)."""
        t = np.asarray(t_s, dtype=float)
        idx, local = self._locate(t)
        powers = power(local[..., None], np.arange(N_COEFFS))  # (..., 8)
        dc = self._derivs()[idx, : max_derivative + 1]  # (..., d, 4, 8)
        return np.einsum("...dak,...k->...da", dc, powers)

    def evaluate(self, t_s, derivative: int = 0) -> np.ndarray:
        """Value (derivative 0) or a derivative of (x, y, z, yaw) at t_s clamped to [0, T] -> (..., 4)."""
        if not 0 <= derivative <= MAX_DERIVATIVE:
            raise TrajectoryError(f"derivative must be in 0..{MAX_DERIVATIVE}, got {derivative}")
        t = np.asarray(t_s, dtype=float)
        idx, local = self._locate(t)
        powers = power(local[..., None], np.arange(N_COEFFS))
        dc = self._derivs()[idx, derivative]  # (..., 4, 8)
        return np.einsum("...ak,...k->...a", dc, powers)

    def goal(self, t_s) -> np.ndarray:
        """The 13-value goal per layout.GOAL_DIM at t_s: p, v, a, omega_body, yaw -> (..., 13)."""
        return goal_from_derivatives(self.derivatives(t_s, 3))

    def attitude(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Flat-output rotation R (..., 3, 3) body to world and body rates (..., 3) at t_s."""
        d = self.derivatives(t_s, 3)
        return flat_outputs(d[..., 2, :3], d[..., 3, :3], d[..., 0, 3], d[..., 1, 3])

    def sample(self, n_per_piece: int = 16) -> np.ndarray:
        """Times (s) sampling every piece at n_per_piece points, including both ends, (m,)."""
        starts = self.starts_s
        frac = np.linspace(0.0, 1.0, n_per_piece, endpoint=False)
        t = (starts[:, None] + frac[None, :] * self.durations_s[:, None]).reshape(-1)
        return np.append(t, self.total_duration_s)

    def peak_speed_acc(self, n_per_piece: int = 32) -> tuple[float, float]:
        """Peak horizontal+vertical speed (m/s) and acceleration (m/s^2), sampled."""
        d = self.derivatives(self.sample(n_per_piece), 2)
        return (float(np.linalg.norm(d[:, 1, :3], axis=-1).max()),
                float(np.linalg.norm(d[:, 2, :3], axis=-1).max()))

    def time_scaled(self, factor: float) -> PiecewisePolynomial:
        """The same path flown `factor` times slower (durations x factor)."""
        scale = power(float(factor), -np.arange(N_COEFFS))
        return PiecewisePolynomial(self.coeffs * scale, self.durations_s * factor)

    def snap_cost(self) -> np.ndarray:
        """Integral of the squared snap per axis over the whole trajectory, (4,)."""
        from learn_hil.trajectory.minsnap import snap_cost

        return snap_cost(self.coeffs, self.durations_s)


class TrajectoryBatch:
    """Many trajectories evaluated at once (padded arrays, no Python loop over trajectories).

    Attributes: `dcoeffs` (n_traj, max_pieces, 4 derivatives x 4 axes = 16, 8), `starts_s`
    (n_traj, max_pieces) with +inf for padding, `total_s` (n_traj,), `n_pieces` (n_traj,).
    """

    def __init__(self, dcoeffs: np.ndarray, starts_s: np.ndarray, total_s: np.ndarray,
                 n_pieces: np.ndarray) -> None:
        self.dcoeffs = dcoeffs
        self.starts_s = starts_s
        self.total_s = total_s
        self.n_pieces = n_pieces
        self._dcoeffs = np.ascontiguousarray(dcoeffs, dtype=float)  # the kernel's copies
        self._starts = np.ascontiguousarray(starts_s, dtype=float)
        self._total = np.ascontiguousarray(total_s, dtype=float)
        self._n_pieces = np.ascontiguousarray(n_pieces, dtype=np.int64)

    @classmethod
    def stack(cls, trajs: list[PiecewisePolynomial]) -> TrajectoryBatch:
        if not trajs:
            raise TrajectoryError("TrajectoryBatch.stack needs at least one trajectory")
        n = len(trajs)
        max_pieces = max(t.n_pieces for t in trajs)
        dcoeffs = np.zeros((n, max_pieces, 4 * N_AXES, N_COEFFS))
        starts = np.full((n, max_pieces), np.inf)
        for i, traj in enumerate(trajs):
            dcoeffs[i, : traj.n_pieces] = traj._derivs()[:, :4].reshape(traj.n_pieces, 4 * N_AXES, N_COEFFS)
            starts[i, : traj.n_pieces] = traj.starts_s
        total = np.array([t.total_duration_s for t in trajs])
        n_pieces = np.array([t.n_pieces for t in trajs])
        return cls(dcoeffs, starts, total, n_pieces)

    def __len__(self) -> int:
        return len(self.total_s)

    def evaluate(self, t_s: np.ndarray, *, shared_times: bool = False, goals: bool = True) -> np.ndarray:
        """Goals (13) or derivatives 0..3 of (x, y, z, yaw) (16 = [derivative, axis]) of every trajectory.

        t_s (n_traj,): each trajectory at its own time -> (n_traj, 13 | 16); with `shared_times`,
        t_s (C,): every trajectory at each time -> (C, n_traj, 13 | 16). Times are clipped to
        [0, total]; one compiled pass (`native/trajectory.c: trajEvaluate`).
        """
        m, p = self.starts_s.shape
        t = np.ascontiguousarray(t_s, dtype=float)
        if shared_times:
            t = t.reshape(-1)
            c, strides = len(t), (1, 0)
        else:
            t = np.ascontiguousarray(np.broadcast_to(t, (m,)))
            c, strides = 1, (0, 1)
        out = np.empty((c, m, 13 if goals else 16))
        kernels().trajEvaluate(c, m, p, ptr(t), *strides, ptr(self._total), ptr(self._starts), ptr(self._n_pieces),
                               ptr(self._dcoeffs), GRAVITY_MPS2, None if goals else ptr(out), ptr(out) if goals else None)
        return out if shared_times else out[0]

    def derivatives(self, t_s: np.ndarray) -> np.ndarray:
        """Derivatives 0..3 of (x, y, z, yaw): t_s (n_traj,) -> (n_traj, 4, 4) [derivative, axis]."""
        return self.evaluate(t_s, goals=False).reshape(len(self.total_s), 4, N_AXES)

    def goal(self, t_s: np.ndarray) -> np.ndarray:
        """The 13-value goal of every trajectory at its own time: t_s (n_traj,) -> (n_traj, 13)."""
        return self.evaluate(t_s)
