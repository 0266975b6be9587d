"""Piecewise 7th-order polynomials as the onboard planner uses them (x, y, z, yaw per piece).

`Plan` holds coeffs (n_pieces, 4, 8) in ascending powers of local time and durations (n,);
it is what the high-level commander evaluates at 100 Hz. Helpers build the firmware planner's
7th-order pieces (position, velocity, acceleration at the start; zero derivatives at the end),
and transform uploaded trajectories (time scale, reversal, relative position / yaw).
The goal vector follows `layout.GOAL_DIM`: p, v, a, omega_body (flat outputs), yaw.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

_POW = np.arange(8)
# _DERIV[d][k] = k!/(k-d)! for k >= d: coefficient factor of the d-th derivative.
_DERIV = np.array([[math.perm(k, d) if k >= d else 0 for k in range(8)] for d in range(5)], dtype=float)


@dataclass
class Plan:
    coeffs: np.ndarray  # (n_pieces, 4, 8)
    durations_s: np.ndarray  # (n_pieces,)

    @property
    def total_s(self) -> float:
        return float(self.durations_s.sum())

    def __post_init__(self) -> None:
        self._ends = np.cumsum(self.durations_s).tolist()
        # (n, 5, 4, 8): coefficients of derivative d as polynomials in ascending powers of tau
        dc = np.zeros((len(self.durations_s), 5, 4, 8))
        for d in range(5):
            dc[:, d, :, : 8 - d] = self.coeffs[:, :, d:] * _DERIV[d, d:]
        self._dcoeffs = dc

    def derivatives(self, t_s: float, n: int = 5) -> np.ndarray:
        """(n, 4): derivatives 0..n-1 of x, y, z, yaw at t (clamped to the plan)."""
        total = self._ends[-1]
        t = min(max(t_s, 0.0), total)
        i = min(bisect.bisect_left(self._ends, t), len(self._ends) - 1)
        tau = t - (self._ends[i] - float(self.durations_s[i]))
        out = self._dcoeffs[i, :n] @ (tau ** _POW)
        if t_s > total or t_s < 0:  # held at the ends: derivatives vanish
            out[1:] = 0.0
        return out

    def goal(self, t_s: float) -> np.ndarray:
        """(13,) goal: p, v, a, omega_body, yaw."""
        return goal_from_derivatives(self.derivatives(t_s, 4))


def goal_from_derivatives(d: np.ndarray) -> np.ndarray:
    """(13,) goal from derivatives (>= 4, 4) of (x, y, z, yaw)."""
    return goals_from_derivatives(np.asarray(d)[None, :4])[0]


def goals_from_derivatives(d: np.ndarray) -> np.ndarray:
    """(N, 13) goals from derivatives (N, 4, 4): the trajectory package's flat-output goal
    (p, v, a, omega_body, yaw), so the fleet's goals are the sim's and training's exactly."""
    from learn_hil.trajectory.flat import goal_from_derivatives as flat_goal

    return flat_goal(np.asarray(d, dtype=float))


def hermite7(duration_s: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(4, 8) coefficients matching derivatives 0..3 at both ends; start/end are (4, 4) (deriv, axis)."""
    T = float(duration_s)
    m = np.zeros((8, 8))
    for d in range(4):
        m[d] = _DERIV[d] * np.where(_POW == d, 1.0, 0.0)
        m[4 + d] = _DERIV[d] * np.where(_POW >= d, T ** np.maximum(_POW - d, 0), 0.0)
    rhs = np.concatenate([start, end], axis=0)  # (8, 4)
    return np.linalg.solve(m, rhs).T


def go_to_plan(start: np.ndarray, target_pos: np.ndarray, target_yaw: float, duration_s: float,
               *, linear: bool = False) -> Plan:
    """The planner's go-to: from the current setpoint derivatives `start` (4, 4) to rest at the target."""
    yaw0 = start[0, 3]
    yaw1 = yaw0 + (target_yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi  # shortest way
    duration_s = max(float(duration_s), 1e-3)
    end = np.zeros((4, 4))
    end[0, :3], end[0, 3] = target_pos, yaw1
    if linear:
        c = np.zeros((4, 8))
        c[:, 0] = start[0]
        c[:, 1] = (end[0] - start[0]) / duration_s
    else:
        s = start.copy()
        s[3] = 0.0  # the firmware plans with zero start jerk
        c = hermite7(duration_s, s, end)
    return Plan(c[None], np.array([duration_s]))


def time_scaled(plan: Plan, scale: float) -> Plan:
    """Every piece lasts `scale` times longer (> 1 is slower)."""
    factors = scale ** -_POW.astype(float)
    return Plan(plan.coeffs * factors, plan.durations_s * scale)


def reversed_plan(plan: Plan) -> Plan:
    """p'(t) = p(T - t): pieces in reverse order, each reparametrised tau -> d - tau."""
    out = np.zeros_like(plan.coeffs)
    for i, (c, d) in enumerate(zip(plan.coeffs[::-1], plan.durations_s[::-1], strict=True)):
        # q(tau) = sum_k c_k (d - tau)^k = sum_k c_k sum_m C(k,m) d^(k-m) (-tau)^m
        for k in range(8):
            for m_ in range(k + 1):
                out[i, :, m_] += c[:, k] * math.comb(k, m_) * d ** (k - m_) * (-1) ** m_
    return Plan(out, plan.durations_s[::-1].copy())


def shifted(plan: Plan, dpos: np.ndarray, dyaw: float, pivot: np.ndarray) -> Plan:
    """Rotate x, y about `pivot` by dyaw, add dyaw to yaw, then shift positions by dpos."""
    c = plan.coeffs.copy()
    if dyaw != 0.0:
        cs, sn = math.cos(dyaw), math.sin(dyaw)
        x = c[:, 0].copy()
        y = c[:, 1].copy()
        x[:, 0] -= pivot[0]
        y[:, 0] -= pivot[1]
        c[:, 0] = cs * x - sn * y
        c[:, 1] = sn * x + cs * y
        c[:, 0, 0] += pivot[0]
        c[:, 1, 0] += pivot[1]
        c[:, 3, 0] += dyaw
    c[:, :3, 0] += dpos
    return Plan(c, plan.durations_s.copy())
