"""The exact active-set SBC QP solver against a vectorised brute-force enumeration and OSQP."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from learn_hil.control import SBCController, SingleDroneSBC
from learn_hil.control.active_set import INFEASIBLE, OPTIMAL, ActiveSetQP, solve_active_set
from learn_hil.control.qp import BatchOSQP
from learn_hil.control.sbc import SafetyFilter
from learn_hil.errors import SimulationError

BOX = 2.0


def brute_force(a_des, g, b, active, box, tol=1e-7):
    """Vectorised enumeration of every active set of <= 3 rows (box rows included) ->
    (x (B, 3), feasible (B,)): the best KKT point that meets all rows."""
    n = len(a_des)
    eye = np.eye(3)
    rows = np.concatenate([np.broadcast_to(np.concatenate([eye, -eye])[None], (n, 6, 3)),
                           np.where(active[..., None], g, 0.0)], axis=1)
    bound = np.concatenate([np.full((n, 6), box), np.where(active, b, np.inf)], axis=1)
    finite = np.where(np.isfinite(bound), bound, 0.0)
    best_f, best_x = np.full(n, np.inf), np.zeros((n, 3))
    for k in range(4):
        for subset in itertools.combinations(range(rows.shape[1]), k):
            if k == 0:
                x, ok = a_des.copy(), np.ones(n, dtype=bool)
            else:
                a = rows[:, list(subset)]
                c = bound[:, list(subset)]
                gram = a @ a.transpose(0, 2, 1)
                ok = np.all(np.isfinite(c), axis=1) & (np.abs(np.linalg.det(gram)) > 1e-10)
                gram[~ok] = np.eye(k)
                rhs = np.einsum("bki,bi->bk", a, a_des) - np.where(ok[:, None], c, 0.0)
                lam = np.linalg.solve(gram, rhs[..., None])[..., 0]
                ok &= np.all(lam >= -1e-9, axis=1)
                x = a_des - np.einsum("bki,bk->bi", a, lam)
            meets = np.all(np.einsum("bri,bi->br", rows, x) - bound <= tol * (1 + np.abs(finite)), axis=1)
            f = np.sum((x - a_des) ** 2, axis=1)
            better = ok & meets & (f < best_f)
            best_f[better], best_x[better] = f[better], x[better]
    return best_x, np.isfinite(best_f)


def random_problems(seed: int, n: int, m: int):
    rng = np.random.default_rng(seed)
    a_des = rng.normal(0.0, 2.0, (n, 3))
    g = rng.normal(size=(n, m, 3))
    g /= np.linalg.norm(g, axis=2, keepdims=True)
    b = rng.normal(0.5, 1.0, (n, m))
    active = rng.random((n, m)) < 0.7
    return a_des, g, b, active


def test_matches_brute_force_on_thousands_of_random_problems():
    a_des, g, b, active = random_problems(seed=10, n=2000, m=6)
    x_ref, feasible_ref = brute_force(a_des, g, b, active, BOX)
    x, status, mult, _ = solve_active_set(a_des, g, b, active, BOX)
    assert not np.any(status == 3), "no problem may hit the iteration bound"
    feasible = status == OPTIMAL
    assert 100 < (~feasible_ref).sum() < 1900, "the set should mix feasible and infeasible problems"
    np.testing.assert_array_equal(feasible, feasible_ref)
    np.testing.assert_allclose(x[feasible], x_ref[feasible], atol=1e-6)
    assert np.all(mult[feasible] >= 0.0)
    # KKT stationarity: a - a_des + sum mult_j n_j = 0 (box rows first in mult)
    eye = np.eye(3)
    rows = np.concatenate([np.broadcast_to(np.concatenate([eye, -eye])[None], (len(g), 6, 3)), g], axis=1)
    resid = x - a_des + np.einsum("bm,bmi->bi", mult, rows)
    assert np.abs(resid[feasible]).max() < 1e-9


def test_agrees_with_osqp_reference():
    a_des, g, b, active = random_problems(seed=11, n=400, m=8)
    x, feasible = ActiveSetQP(400, 8, BOX).solve(a_des, g, b, active)
    x_osqp, feasible_osqp = BatchOSQP(400, 8, BOX).solve(a_des, g, b, active)
    assert (feasible != feasible_osqp).sum() <= 4, "OSQP (eps 1e-4) may differ only on near-boundary problems"
    both = feasible & feasible_osqp
    assert np.median(np.abs(x[both] - x_osqp[both]).max(axis=1)) < 1e-4
    assert np.quantile(np.abs(x[both] - x_osqp[both]).max(axis=1), 0.95) < 5e-3


def test_degenerate_vertex_and_duplicate_rows():
    # four rows through the origin (more than 3 tight at the optimum) and a duplicated row
    g = np.array([[[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, 0, 0]]], dtype=float)
    g[0, 3] /= np.sqrt(3)
    b = np.zeros((1, 5))
    x, status, _, _ = solve_active_set(np.array([[1.0, 1.0, 1.0]]), g, b, np.ones((1, 5), bool), BOX)
    assert status[0] == OPTIMAL
    np.testing.assert_allclose(x[0], 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "rows,bounds",
    [
        ([[-1.0, 0, 0], [1.0, 0, 0]], [-1.0, -1.0]),  # a_x >= 1 and a_x <= -1
        ([[-1.0, 0, 0]], [-3.0]),  # a_x >= 3 beyond the box
        ([[-0.6, 0.8, 0], [0.6, -0.8, 0]], [-0.5, 0.2]),  # opposite normals, a neighbor vs an obstacle
    ],
)
def test_infeasible_problems_are_certified(rows, bounds):
    g = np.array([rows])
    b = np.array([bounds])
    x, status, _, iterations = solve_active_set(np.zeros((1, 3)), g, b, np.ones(b.shape, bool), BOX)
    assert status[0] == INFEASIBLE
    assert iterations <= 6


def test_inactive_rows_ignored_and_box_clip():
    a_des = np.array([[3.0, -0.5, -4.0]])
    x, feasible = ActiveSetQP(1, 1, BOX).solve(a_des, np.array([[[1.0, 0, 0]]]), np.array([[-10.0]]),
                                               np.array([[False]]))
    assert feasible[0]
    np.testing.assert_allclose(x[0], [2.0, -0.5, -2.0])


def test_solver_selection_and_defaults():
    assert SBCController().solver == "active-set"
    assert SingleDroneSBC((8.0, 8.0, 3.0)).filter.solver_name == "active-set"
    assert SingleDroneSBC((8.0, 8.0, 3.0), solver="osqp").filter.solver_name == "osqp"
    assert SafetyFilter(2).solver_name == "active-set"
    with pytest.raises(SimulationError, match="simplex"):
        SafetyFilter(2, solver="simplex")
