"""Exact solver for the SBC's tiny QPs: a dual active-set method (Goldfarb-Idnani).

Every problem has 3 variables (an acceleration, m/s^2)::

    minimise  |a - a_des|^2   subject to   n_j . a <= b_j   (its active rows and the 6 box rows)

The Hessian is the identity, so the method is plain geometry: start at the box-clipped a_des
with the clipped box faces active (a dual-feasible start: the multipliers are |a_des - clip|),
then repeatedly take the most violated row p and move x along the part z of n_p orthogonal to the
active normals until p is met (add p) or an active multiplier reaches zero first (drop it, keep
going with p). Every quantity needs only the <= 3 active normals: r = (A A^T)^-1 A n_p (a padded
3 x 3 solve), z = n_p - A^T r. When n_p lies in the span of the active
normals and no multiplier can shrink (r <= 0), no point meets the rows: the problem is
infeasible. That is an exact certificate, not an iteration limit, so infeasible problems cost as
little as feasible ones.

The method runs in C (`qpActiveSet`, learn_hil/native/active_set.c), one problem after another:
a few dozen flops per step, where a vectorised numpy loop spent its time in per-call overhead. It
terminates in finitely many steps (the dual objective rises strictly); the iteration bound only
guards against round-off cycling and is reported (`last_unfinished`).
"""

from __future__ import annotations

import numpy as np

OPTIMAL, INFEASIBLE, UNFINISHED = 1, 2, 3  # the kernel's status codes


def solve_active_set(
    a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray, box: float,
    *, tol: float = 1e-9, max_iter: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """a_des (B, 3), g (B, m, 3), b (B, m), active (B, m) bool, box (scalar m/s^2).

    -> x (B, 3), status (B,) int8 (OPTIMAL, INFEASIBLE or UNFINISHED), multipliers (B, m + 6)
    (the box rows +x, +y, +z, -x, -y, -z first), the most iterations any problem ran. For an
    INFEASIBLE problem x is only the iterate where the conflict was found (it may violate any row,
    the box included): use a fallback, as `SafetyFilter` does (last safe acceleration).
    tol: a row counts as met when n . x - b <= tol (1 + |b|). The method runs in the C kernel
    `qpActiveSet` (learn_hil/native/active_set.c), one problem after another.
    """
    from learn_hil.native import contiguous, kernels, ptr

    a_des = contiguous(np.asarray(a_des, dtype=float))
    n_prob = a_des.shape[0]
    g = contiguous(np.asarray(g, dtype=float)).reshape(n_prob, -1, 3)
    m = g.shape[1]
    b = contiguous(np.asarray(b, dtype=float)).reshape(n_prob, m)
    active = contiguous(np.asarray(active, dtype=bool).reshape(n_prob, m), np.uint8)
    if max_iter is None:
        max_iter = 4 * (m + 6)
    x = np.empty((n_prob, 3))
    status = np.empty(n_prob, dtype=np.int8)
    mult = np.empty((n_prob, m + 6))
    iterations = kernels().qpActiveSet(n_prob, m, ptr(a_des), ptr(g), ptr(b), ptr(active), float(box), float(tol),
                                       int(max_iter), ptr(x), ptr(status), ptr(mult))
    return x, status, mult, int(iterations)


class ActiveSetQP:
    """B SBC QPs solved exactly by `solve_active_set`; the `BatchOSQP.solve` contract.

    `last_iterations`, `last_infeasible` and `last_unfinished` describe the last call. Problems
    that hit the iteration bound (round-off cycling; not seen in tests) are re-checked: one whose
    point meets every row within 1e-6 is accepted, otherwise it is reported infeasible."""

    def __init__(self, n_problems: int, n_rows: int, box: float, *, screen: bool = True) -> None:
        self.n_problems = n_problems
        self.n_rows = n_rows
        self.box = float(box)
        self.screen = screen  # kept for the common signature: the method's first step is the screen
        self.last_iterations = 0
        self.last_infeasible = 0
        self.last_unfinished = 0
        self.last_status = ""

    def solve(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """a_des (B, 3), g (B, m, 3), b (B, m), active (B, m) bool -> (a (B, 3), feasible (B,) bool)."""
        a_des = np.asarray(a_des, dtype=float)
        if len(a_des) == 0:
            return np.zeros((0, 3)), np.ones(0, dtype=bool)
        # every problem goes to the kernel: its first step is the screen (the box-clipped a_des meeting every row is
        # the optimum, returned as it is)
        x, status, _, iterations = solve_active_set(a_des, g, b, active, self.box)
        ok = status == OPTIMAL
        unfinished = status == UNFINISHED
        if unfinished.any():
            slack = np.einsum("bmi,bi->bm", g, x) - b
            met = np.all(~active | (slack <= 1e-6), axis=1) & np.all(np.abs(x) <= self.box + 1e-6, axis=1)
            ok |= unfinished & met
        self.last_iterations = iterations
        self.last_infeasible = int(np.sum(status == INFEASIBLE))
        self.last_unfinished = int(unfinished.sum())
        self.last_status = "solved"
        return x, ok
