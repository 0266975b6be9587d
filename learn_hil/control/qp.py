"""The SBC quadratic programs, solved with OSQP (warm-started, set up once, updated in place).

Each drone's problem has 3 variables (its acceleration a, m/s^2, world frame)::

    minimise  |a - a_des|^2   subject to   G a <= b  (active rows only),   -box <= a <= box

Two solvers with the same `solve` signature:

- `BatchOSQP`: all B problems as ONE block-diagonal OSQP problem (3 B variables). One setup;
  every call only updates q, the constraint values and the bounds, so the per-step cost is one
  warm-started ADMM solve with numpy-vectorised updates. A primal-infeasible block is found from
  OSQP's infeasibility certificate (its per-block Farkas value is negative), its rows are relaxed
  and the rest re-solved: one infeasible drone never spoils the others.
- `PerDroneOSQP`: one small OSQP object per problem (the natural layout; the baseline the batched
  solver is measured against, and what a single drone of the virtual fleet uses).
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse as sp

OSQP_INF = 1e30  # OSQP_INFTY
_MAX_INFEASIBLE_ROUNDS = 3  # solves per call when blocks are found infeasible
_SOLVED = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
_INFEASIBLE = (
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE_INACCURATE,
)
_SETTINGS = dict(
    verbose=False,
    eps_abs=1e-4,
    eps_rel=1e-4,
    eps_prim_inf=1e-4,
    max_iter=400,  # feasible blocks converge in ~25-75 warm-started iterations; bounds the bad cases
    polishing=False,
    warm_starting=True,
)


def _block_matrices(n_problems: int, n_rows: int) -> tuple[sp.csc_matrix, np.ndarray]:
    """Constraint pattern of B blocks (3 box rows + n_rows dense rows each) and the map from our
    value layout (box values (B, 3) then G (B, n_rows, 3), flattened) to OSQP's CSC data order."""
    rows_per = 3 + n_rows
    blk = np.arange(n_problems)
    box_r = (blk[:, None] * rows_per + np.arange(3)[None, :]).ravel()
    box_c = (blk[:, None] * 3 + np.arange(3)[None, :]).ravel()
    gen_r = np.broadcast_to(
        blk[:, None, None] * rows_per + 3 + np.arange(n_rows)[None, :, None], (n_problems, n_rows, 3)
    ).ravel()
    gen_c = np.broadcast_to(blk[:, None, None] * 3 + np.arange(3)[None, None, :], (n_problems, n_rows, 3)).ravel()
    rows = np.concatenate([box_r, gen_r])
    cols = np.concatenate([box_c, gen_c])
    ids = np.arange(rows.size, dtype=float) + 1.0
    a = sp.csc_matrix((ids, (rows, cols)), shape=(n_problems * rows_per, n_problems * 3))
    a.sort_indices()
    perm = a.data.astype(np.int64) - 1
    a.data = np.ones_like(a.data)  # nonzero placeholders keep OSQP's pattern; real values come by update
    return a, perm


def _bounds(box: float, b: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, 3 + m) lower and upper bounds for the rows of each block."""
    n_problems = b.shape[0]
    lower = np.full((n_problems, 3 + b.shape[1]), -OSQP_INF)
    lower[:, :3] = -box
    upper = np.empty_like(lower)
    upper[:, :3] = box
    upper[:, 3:] = np.where(active, np.minimum(b, OSQP_INF), OSQP_INF)
    return lower, upper


class _BlockOSQP:
    """B 3-variable box QPs as one block-diagonal OSQP problem, set up once."""

    def __init__(self, n_problems: int, n_rows: int, box: float) -> None:
        self.n_problems = n_problems
        self.n_rows = n_rows
        self.box = float(box)
        self._a, self._perm = _block_matrices(n_problems, n_rows)
        self._box_values = np.ones((n_problems, 3))
        n_var = 3 * n_problems
        lower, upper = _bounds(self.box, np.zeros((n_problems, n_rows)), np.zeros((n_problems, n_rows), bool))
        self._solver = osqp.OSQP()
        self._solver.setup(
            sp.identity(n_var, format="csc"), np.zeros(n_var), self._a, lower.ravel(), upper.ravel(), **_SETTINGS
        )

    def solve(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray,
        x0: np.ndarray | None = None, y0: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, str]:
        """-> x (B, 3), duals y (B, 3 + m), feasible (B,), ADMM iterations, final status name."""
        values = np.concatenate([self._box_values.ravel(), np.where(active[..., None], g, 0.0).ravel()])
        self._solver.update(q=-np.asarray(a_des, float).ravel(), Ax=values[self._perm])
        if x0 is not None and y0 is not None:
            self._solver.warm_start(x=x0.ravel(), y=y0.ravel())
        feasible = np.ones(self.n_problems, dtype=bool)
        lower, upper = _bounds(self.box, b, active)
        iterations = 0
        for _ in range(_MAX_INFEASIBLE_ROUNDS):
            self._solver.update(l=lower.ravel(), u=upper.ravel())
            res = self._solver.solve(raise_error=False)
            iterations += res.info.iter
            status = osqp.SolverStatus(res.info.status_val)
            if status not in _INFEASIBLE:
                break
            # Farkas certificate y: A^T y = 0 and u^T y+ + l^T y- < 0 summed over blocks; a block
            # whose own part is negative is infeasible by itself.
            y = res.prim_inf_cert.reshape(self.n_problems, -1)
            bound = np.where(y > 0, upper, lower)
            bound = np.where(np.abs(bound) >= OSQP_INF, 0.0, bound)
            score = np.sum(np.where(np.abs(y) > 0, bound * y, 0.0), axis=1)
            bad = feasible & (score < -1e-6 * np.abs(y).sum())  # numerical noise is far smaller
            if not bad.any():
                bad = feasible & (score == score[feasible].min())
            feasible &= ~bad
            upper[~feasible, 3:] = OSQP_INF
        x = np.asarray(res.x, dtype=float).reshape(self.n_problems, 3)
        y = np.asarray(res.y, dtype=float).reshape(self.n_problems, -1)
        if status not in _SOLVED:
            # max iterations (or still infeasible after the rounds): the blocks are independent in
            # ADMM, so a block whose x meets its rows has converged; the others have no solution
            feasible &= _satisfied(x, g, b, active, self.box, tol=1e-3)
        return x, y, feasible, iterations, status.name


class BatchOSQP:
    """B independent 3-variable box QPs, the hard ones batched into one OSQP problem.

    Screening first: where the box-clipped a_des already meets every active row it IS the optimum
    (the projection onto the box satisfies the remaining constraints), so no solve is needed. The
    others are packed into a block-diagonal OSQP problem of the next power-of-two size (one
    solver object per size, set up once), warm-started from each drone's last primal and dual
    solution. `screen=False` sends every problem to OSQP.
    """

    def __init__(self, n_problems: int, n_rows: int, box: float, *, screen: bool = True) -> None:
        self.n_problems = n_problems
        self.n_rows = n_rows
        self.box = float(box)
        self.screen = screen
        self._blocks: dict[int, _BlockOSQP] = {}
        self._x = np.zeros((n_problems, 3))
        self._y = np.zeros((n_problems, 3 + n_rows))
        self.last_iterations = 0
        self.last_status = ""
        self.last_solved = 0  # problems sent to OSQP in the last call

    def _block(self, size: int) -> _BlockOSQP:
        if size not in self._blocks:
            self._blocks[size] = _BlockOSQP(size, self.n_rows, self.box)
        return self._blocks[size]

    def solve(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """a_des (B, 3), g (B, m, 3), b (B, m), active (B, m) bool -> (a (B, 3), feasible (B,) bool).

        Rows of infeasible problems are relaxed; their `a` is then only the box-clipped a_des.
        """
        a_des = np.asarray(a_des, dtype=float)
        x = np.clip(a_des, -self.box, self.box)
        feasible = np.ones(self.n_problems, dtype=bool)
        if self.screen:
            hard = np.flatnonzero(~_satisfied(x, g, b, active, self.box, tol=0.0))
        else:
            hard = np.arange(self.n_problems)
        self.last_solved = len(hard)
        self.last_iterations = 0
        self.last_status = "screened"
        if len(hard) == 0:
            return x, feasible
        size = min(1 << int(np.ceil(np.log2(len(hard)))), self.n_problems) if self.screen else self.n_problems
        pad = size - len(hard)
        idx = np.concatenate([hard, np.full(pad, hard[0])])
        act = active[idx].copy()
        act[len(hard):] = False  # padding: box-only copies, harmless
        xs, ys, ok, iterations, status = self._block(size).solve(
            a_des[idx], g[idx], b[idx], act, self._x[idx], self._y[idx]
        )
        n = len(hard)
        x[hard] = xs[:n]
        feasible[hard] = ok[:n]
        self._x[hard] = xs[:n]
        self._y[hard] = ys[:n]
        self.last_iterations = iterations
        self.last_status = status
        return x, feasible


class PerDroneOSQP:
    """One small warm-started OSQP object per problem (3 variables, 3 + m rows).

    `screen` as in `BatchOSQP`: problems whose box-clipped a_des meets every row skip OSQP."""

    def __init__(self, n_problems: int, n_rows: int, box: float, *, screen: bool = True) -> None:
        self.screen = screen
        self.n_problems = n_problems
        self.n_rows = n_rows
        self.box = float(box)
        self._a, self._perm = _block_matrices(1, n_rows)
        lower, upper = _bounds(self.box, np.zeros((1, n_rows)), np.zeros((1, n_rows), bool))
        self._solvers = []
        for _ in range(n_problems):
            solver = osqp.OSQP()
            solver.setup(sp.identity(3, format="csc"), np.zeros(3), self._a, lower.ravel(), upper.ravel(), **_SETTINGS)
            self._solvers.append(solver)
        self.last_iterations = 0

    def solve(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Same contract as `BatchOSQP.solve`."""
        x = np.clip(np.asarray(a_des, float), -self.box, self.box)
        feasible = np.ones(self.n_problems, dtype=bool)
        lower, upper = _bounds(self.box, b, active)
        gz = np.where(active[..., None], g, 0.0)
        iterations = 0
        skip = _satisfied(x, g, b, active, self.box, tol=0.0) if self.screen else np.zeros(self.n_problems, bool)
        for k, solver in enumerate(self._solvers):
            if skip[k]:
                continue
            values = np.concatenate([np.ones(3), gz[k].ravel()])
            solver.update(q=-np.asarray(a_des[k], dtype=float), Ax=values[self._perm], l=lower[k], u=upper[k])
            res = solver.solve(raise_error=False)
            iterations += res.info.iter
            status = osqp.SolverStatus(res.info.status_val)
            if status in _SOLVED or status == osqp.SolverStatus.OSQP_MAX_ITER_REACHED:
                x[k] = res.x
                feasible[k] = status in _SOLVED or bool(_satisfied(x[k : k + 1], g[k : k + 1], b[k : k + 1], active[k : k + 1], self.box)[0])
            else:
                feasible[k] = False
        self.last_iterations = iterations
        return x, feasible


def _satisfied(
    x: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray, box: float, tol: float = 1e-4
) -> np.ndarray:
    """(B,) whether x (B, 3) meets every active row and the box within tol."""
    slack = np.einsum("bmi,bi->bm", g, x) - b
    rows_ok = np.all(~active | (slack <= tol), axis=1)
    return rows_ok & np.all(np.abs(x) <= box + tol, axis=1)
