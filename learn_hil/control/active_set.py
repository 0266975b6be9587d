"""Exact vectorised solver for the SBC's tiny QPs: a dual active-set method (Goldfarb-Idnani).

Every problem has 3 variables (an acceleration, m/s^2)::

    minimise  |a - a_des|^2   subject to   n_j . a <= b_j   (its active rows and the 6 box rows)

The Hessian is the identity, so the method is plain geometry: start at the box-clipped a_des
with the clipped box faces active (a dual-feasible start: the multipliers are |a_des - clip|),
then repeatedly take the most violated row p and move x along the part z of n_p orthogonal to the
active normals until p is met (add p) or an active multiplier reaches zero first (drop it, keep
going with p). Every quantity needs only the <= 3 active normals: r = (A A^T)^-1 A n_p (a padded
3 x 3 solve, batched over problems), z = n_p - A^T r. When n_p lies in the span of the active
normals and no multiplier can shrink (r <= 0), no point meets the rows: the problem is
infeasible. That is an exact certificate, not an iteration limit, so infeasible problems cost as
little as feasible ones.

All problems run in lock-step with masks; each iteration works only on the problems still
running. The method terminates in finitely many steps (the dual objective rises strictly); the
iteration bound only guards against round-off cycling and is reported (`last_unfinished`).
"""

from __future__ import annotations

import numpy as np

RUNNING, OPTIMAL, INFEASIBLE, UNFINISHED = 0, 1, 2, 3
_DEPENDENT = 1e-10  # |z|^2 below this (unit normals): n_p is in the span of the active normals


def _with_box(g: np.ndarray, b: np.ndarray, active: np.ndarray, box: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (B, m + 6, 3) and bounds (B, m + 6); inactive rows get bound +inf (never violated).

    The box rows come first: +x, +y, +z <= box, then -x, -y, -z <= box."""
    n = g.shape[0]
    eye = np.eye(3)
    box_n = np.broadcast_to(np.concatenate([eye, -eye])[None], (n, 6, 3))
    rows = np.concatenate([box_n, np.where(active[..., None], g, 0.0)], axis=1)
    bounds = np.concatenate([np.full((n, 6), float(box)), np.where(active, b, np.inf)], axis=1)
    return rows, bounds


def solve_active_set(
    a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray, box: float,
    *, tol: float = 1e-9, max_iter: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """a_des (B, 3), g (B, m, 3), b (B, m), active (B, m) bool, box (scalar m/s^2).

    -> x (B, 3), status (B,) int8 (OPTIMAL, INFEASIBLE or UNFINISHED), multipliers (B, m + 6)
    (box rows first, as in `_with_box`), iterations run. For an INFEASIBLE problem x is only the
    iterate where the conflict was found (it may violate any row, the box included): use a
    fallback, as `SafetyFilter` does (last safe acceleration).
    tol: a row counts as met when n . x - b <= tol (1 + |b|).
    """
    a_des = np.asarray(a_des, dtype=float)
    n_prob = a_des.shape[0]
    rows, bounds = _with_box(np.asarray(g, float), np.asarray(b, float), np.asarray(active, bool), box)
    n_rows = rows.shape[1]
    if max_iter is None:
        max_iter = 4 * n_rows
    # dual-feasible start: the clipped box faces active, multipliers = the clipping distance
    x = np.clip(a_des, -box, box)
    act = np.full((n_prob, 3), -1, dtype=np.int64)  # active row indices per slot, -1 unused
    u = np.zeros((n_prob, 3))
    hi, lo = a_des > box, a_des < -box
    for axis in range(3):
        on = hi[:, axis] | lo[:, axis]
        act[on, axis] = np.where(hi[on, axis], axis, axis + 3)
        u[on, axis] = np.abs(a_des[on, axis]) - box
    # compact the slots: used ones first
    order = np.argsort(act < 0, axis=1, kind="stable")
    act = np.take_along_axis(act, order, axis=1)
    u = np.take_along_axis(u, order, axis=1)
    k_act = np.sum(act >= 0, axis=1)
    p = np.full(n_prob, -1, dtype=np.int64)  # row being added, -1: choose the next one
    u_p = np.zeros(n_prob)
    status = np.zeros(n_prob, dtype=np.int8)
    tol_rows = tol * (1.0 + np.abs(np.where(np.isfinite(bounds), bounds, 0.0)))
    iterations = 0
    run = np.arange(n_prob)
    while run.size and iterations < max_iter:
        iterations += 1
        # 1. problems without a row in hand pick the most violated one (or are optimal)
        choose = p[run] < 0
        if choose.any():
            ci = np.flatnonzero(choose)
            rc = run[ci]
            viol = np.einsum("bmi,bi->bm", rows[rc], x[rc]) - bounds[rc] - tol_rows[rc]
            j = np.argmax(viol, axis=1)
            done = viol[np.arange(ci.size), j] <= 0.0
            status[rc[done]] = OPTIMAL
            p[rc[~done]] = j[~done]
            u_p[rc[~done]] = 0.0
            if done.any():
                keep = np.ones(run.size, dtype=bool)
                keep[ci[done]] = False
                run = run[keep]
                if run.size == 0:
                    break
        nr = run.size
        idx = np.arange(nr)
        xr, pr, ar, kr, ur = x[run], p[run], act[run], k_act[run], u[run]
        n_p = rows[run, pr]  # (n, 3)
        used = ar >= 0
        a_mat = np.where(used[..., None], rows[run[:, None], np.maximum(ar, 0)], 0.0)  # (n, 3, 3)
        gram = a_mat @ a_mat.transpose(0, 2, 1) + np.where(used, 0.0, 1.0)[:, :, None] * np.eye(3)
        r = np.linalg.solve(gram, np.einsum("bki,bi->bk", a_mat, n_p)[..., None])[..., 0]
        r = np.where(used, r, 0.0)
        z = n_p - np.einsum("bki,bk->bi", a_mat, r)
        zz = np.einsum("bi,bi->b", z, z)
        # three active normals span R^3: n_p is in their span (z is round-off only)
        dependent = (zz < _DEPENDENT) | (kr >= 3)
        # 2. partial step: the first active multiplier to reach zero
        shrink = used & (r > 1e-12)
        ratio = np.where(shrink, ur / np.where(shrink, r, 1.0), np.inf)
        k_drop = np.argmin(ratio, axis=1)
        t1 = ratio[idx, k_drop]
        # 3. full step: until row p is met
        v = np.einsum("bi,bi->b", n_p, xr) - bounds[run, pr]
        t2 = np.where(dependent, np.inf, np.maximum(v, 0.0) / np.where(dependent, 1.0, zz))
        infeasible = dependent & ~np.isfinite(t1)
        if infeasible.any():
            status[run[infeasible]] = INFEASIBLE
        step = ~infeasible
        t = np.where(step, np.minimum(t1, t2), 0.0)
        x[run] = xr - t[:, None] * np.where(dependent[:, None], 0.0, z)
        u_new = np.maximum(ur - t[:, None] * r, 0.0)
        u_p[run] += t
        add = step & (t2 <= t1)
        drop = step & ~add
        # add p into the next free slot
        ai = np.flatnonzero(add)
        if ai.size:
            slot = kr[ai]
            ar[ai, slot] = pr[ai]
            u_new[ai, slot] = u_p[run[ai]]
            kr[ai] += 1
            p[run[ai]] = -1
        # drop slot k_drop: move the last used slot into it
        di = np.flatnonzero(drop)
        if di.size:
            last = kr[di] - 1
            kd = k_drop[di]
            ar[di, kd] = ar[di, last]
            u_new[di, kd] = u_new[di, last]
            ar[di, last] = -1
            u_new[di, last] = 0.0
            kr[di] -= 1
        act[run], u[run], k_act[run] = ar, np.where(ar >= 0, u_new, 0.0), kr
        run = run[~infeasible]
    status[run] = UNFINISHED
    mult = np.zeros((n_prob, n_rows))
    has = act >= 0
    bi = np.broadcast_to(np.arange(n_prob)[:, None], act.shape)
    mult[bi[has], act[has]] = u[has]
    return x, status, mult, iterations


class ActiveSetQP:
    """B SBC QPs solved exactly by `solve_active_set`; the `BatchOSQP.solve` contract.

    `last_iterations`, `last_infeasible` and `last_unfinished` describe the last call. Problems
    that hit the iteration bound (round-off cycling; not seen in tests) are re-checked: one whose
    point meets every row within 1e-6 is accepted, otherwise it is reported infeasible."""

    def __init__(self, n_problems: int, n_rows: int, box: float, *, screen: bool = True) -> None:
        self.n_problems = n_problems
        self.n_rows = n_rows
        self.box = float(box)
        self.screen = screen  # kept for the common signature: the method needs no screening
        self.last_iterations = 0
        self.last_infeasible = 0
        self.last_unfinished = 0
        self.last_status = ""

    def solve(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """a_des (B, 3), g (B, m, 3), b (B, m), active (B, m) bool -> (a (B, 3), feasible (B,) bool)."""
        a_des = np.asarray(a_des, dtype=float)
        x = np.clip(a_des, -self.box, self.box)
        feasible = np.ones(len(a_des), dtype=bool)
        self.last_iterations = self.last_infeasible = self.last_unfinished = 0
        self.last_status = "screened"
        # the clipped a_des meeting every row is the optimum (what the method's first step checks)
        slack = np.einsum("bmi,bi->bm", g, x) - b
        hard = np.flatnonzero(np.any(active & (slack > 0.0), axis=1))
        if hard.size == 0:
            return x, feasible
        xh, status, _, iterations = solve_active_set(a_des[hard], g[hard], b[hard], active[hard], self.box)
        ok = status == OPTIMAL
        unfinished = status == UNFINISHED
        if unfinished.any():
            slack_h = np.einsum("bmi,bi->bm", g[hard], xh) - b[hard]
            met = np.all(~active[hard] | (slack_h <= 1e-6), axis=1) & np.all(np.abs(xh) <= self.box + 1e-6, axis=1)
            ok |= unfinished & met
        x[hard] = xh
        feasible[hard] = ok
        self.last_iterations = iterations
        self.last_infeasible = int(np.sum(status == INFEASIBLE))
        self.last_unfinished = int(unfinished.sum())
        self.last_status = "solved"
        return x, feasible
