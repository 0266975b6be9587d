"""The SBC's QP (OSQP, batched and per drone) against a brute-force KKT oracle, and the barrier math."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from learn_hil.control.qp import BatchOSQP, PerDroneOSQP
from learn_hil.control.sbc import (
    SafetyFilter,
    SBCConfig,
    all_rows,
    neighbor_rows,
    obstacle_rows,
    wall_rows,
)

BOX = 2.0


def brute_force_qp(a_des: np.ndarray, g: np.ndarray, b: np.ndarray, box: float) -> np.ndarray | None:
    """Exact minimiser of |a - a_des|^2 s.t. g a <= b, |a| <= box by enumerating active sets (<= 3)."""
    eye = np.eye(3)
    rows = list(zip(g, b, strict=True)) + [(eye[i], box) for i in range(3)] + [(-eye[i], box) for i in range(3)]
    best: tuple[float, np.ndarray] | None = None
    for k in range(4):
        for subset in itertools.combinations(range(len(rows)), k):
            if k == 0:
                x = a_des.copy()
            else:
                n = np.array([rows[i][0] for i in subset])
                c = np.array([rows[i][1] for i in subset])
                gram = n @ n.T
                if abs(np.linalg.det(gram)) < 1e-10:
                    continue
                lam = np.linalg.solve(gram, n @ a_des - c)
                if np.any(lam < -1e-9):
                    continue
                x = a_des - n.T @ lam
            if all(r @ x <= rb + 1e-7 for r, rb in rows):
                f = float(np.sum((x - a_des) ** 2))
                if best is None or f < best[0]:
                    best = (f, x)
    return None if best is None else best[1]


def random_problems(seed: int, n: int = 30, m: int = 5):
    rng = np.random.default_rng(seed)
    a_des = rng.normal(0.0, 2.0, (n, 3))
    g = rng.normal(size=(n, m, 3))
    g /= np.linalg.norm(g, axis=2, keepdims=True)
    b = rng.normal(0.5, 1.0, (n, m))
    active = rng.random((n, m)) < 0.7
    return a_des, g, b, active


@pytest.mark.parametrize("solver_cls", [BatchOSQP, PerDroneOSQP])
def test_osqp_matches_brute_force_and_flags_exactly_the_infeasible_problems(solver_cls):
    a_des, g, b, active = random_problems(seed=0)
    solver = solver_cls(len(a_des), g.shape[1], BOX)
    x, feasible = solver.solve(a_des, g, b, active)
    n_infeasible = 0
    for k in range(len(a_des)):
        ref = brute_force_qp(a_des[k], g[k][active[k]], b[k][active[k]], BOX)
        if ref is None:
            n_infeasible += 1
            assert not feasible[k], f"problem {k} has no solution but was reported feasible"
            continue
        assert feasible[k], f"problem {k} is feasible but was reported infeasible"
        np.testing.assert_allclose(x[k], ref, atol=2e-3, err_msg=f"problem {k}")
        assert np.all(np.abs(x[k]) <= BOX + 1e-3), "box violated"
        slack = g[k][active[k]] @ x[k] - b[k][active[k]]
        assert np.all(slack <= 1e-3), f"barrier row violated by {slack.max()}"
    assert 0 < n_infeasible < len(a_des), "the random set should mix feasible and infeasible problems"


def test_batch_solver_warm_start_tracks_changing_problems():
    solver = BatchOSQP(30, 5, BOX)
    for seed in range(3):
        a_des, g, b, active = random_problems(seed)
        x, feasible = solver.solve(a_des, g, b, active)
        for k in np.flatnonzero(feasible)[:10]:
            ref = brute_force_qp(a_des[k], g[k][active[k]], b[k][active[k]], BOX)
            np.testing.assert_allclose(x[k], ref, atol=2e-3)


def test_inactive_rows_are_ignored_and_no_rows_means_box_clip():
    a_des = np.array([[3.0, -0.5, -4.0]])
    g = np.array([[[1.0, 0.0, 0.0]]])
    b = np.array([[-10.0]])  # impossible if it were active
    x, feasible = BatchOSQP(1, 1, BOX).solve(a_des, g, b, np.array([[False]]))
    assert feasible[0]
    np.testing.assert_allclose(x[0], [2.0, -0.5, -2.0], atol=1e-5)


def test_safety_filter_falls_back_to_last_safe_acceleration_and_counts():
    # row 0 is a neighbor row: pin the reference behaviour (no relaxation; test_control_relax covers it)
    filt = SafetyFilter(2, SBCConfig(max_obstacles=0, neighbor_k=1, relax_neighbors_when_infeasible=False))
    m = filt.config.n_rows
    g = np.zeros((2, m, 3))
    g[:, 0] = [-1.0, 0.0, 0.0]  # -a_x <= b  ->  a_x >= -b
    active = np.zeros((2, m), dtype=bool)
    active[:, 0] = True
    h = np.ones((2, m))
    b = np.full((2, m), 1.0)
    a1 = filt.filter(np.array([[-1.5, 0.0, 0.0], [0.5, 0.0, 0.0]]), g, b, h, active)
    np.testing.assert_allclose(a1, [[-1.0, 0.0, 0.0], [0.5, 0.0, 0.0]], atol=1e-5)
    b[1, 0] = -3.0  # drone 1 needs a_x >= 3 > box: infeasible
    a2 = filt.filter(np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), g, b, h, active)
    assert filt.infeasible_count == 1
    assert list(filt.last_feasible) == [True, False]
    np.testing.assert_allclose(a2[0], [0.0, 0.0, 0.0], atol=1e-5)
    np.testing.assert_allclose(a2[1], a1[1], atol=1e-9, err_msg="infeasible drone must keep its last safe acceleration")


def test_pair_barrier_derivative_matches_finite_difference():
    """h_dot = n^T (a_i - a_j) + c, where the row is -n^T a_i <= share (c + gamma h^3)."""
    cfg = SBCConfig()
    rng = np.random.default_rng(3)
    alpha = cfg.alpha_max_mps2
    for _ in range(20):
        p_i, p_j = rng.normal(0, 1, 3), rng.normal(0, 1, 3)
        if np.linalg.norm(p_i - p_j) < 0.3:
            continue
        v_i, v_j, a_i, a_j = (rng.normal(0, 0.7, 3) for _ in range(4))

        def h_of(t, p_i=p_i, v_i=v_i, a_i=a_i, p_j=p_j, v_j=v_j, a_j=a_j):
            dp = (p_i + v_i * t + 0.5 * a_i * t * t) - (p_j + v_j * t + 0.5 * a_j * t * t)
            dv = (v_i + a_i * t) - (v_j + a_j * t)
            d = np.linalg.norm(dp)
            return np.sqrt(4 * alpha * (d - cfg.safety_distance_m)) + dp @ dv / d

        g, b, h, _ = (r[0, 0] for r in neighbor_rows(p_i[None], v_i[None], p_j[None, None], v_j[None, None],
                                                     np.ones((1, 1), bool), cfg))
        c = b / 0.5 - cfg.class_k_gain * h**3
        eps = 1e-6
        h_dot_fd = (h_of(eps) - h_of(-eps)) / (2 * eps)
        assert h == pytest.approx(h_of(0.0))
        assert h_dot_fd == pytest.approx(-(g @ a_i) + (g @ a_j) + c, rel=1e-5, abs=1e-6)


def test_wall_rows_stop_a_drone_before_the_margin():
    """A double integrator driven at the +x wall with the filter never crosses wall - D_s/2."""
    cfg = SBCConfig()
    filt = SafetyFilter(1, cfg)
    pos = np.array([[2.0, 0.0, 1.0]])
    vel = np.array([[1.5, 0.0, 0.0]])
    room = np.array([8.0, 8.0, 3.0])
    dt = 0.01
    max_x = -np.inf
    for _ in range(600):
        rows = all_rows(pos, vel, np.full((1, 2, 3), 1e3), np.zeros((1, 2, 3)), np.zeros((1, 2), bool),
                        np.full((1, cfg.max_obstacles, 2), 1e3), np.zeros((1, cfg.max_obstacles)),
                        np.zeros((1, cfg.max_obstacles), bool), room, cfg)
        a = filt.filter(np.array([[2.0, 0.0, 0.0]]), *rows)
        vel = vel + a * dt
        pos = pos + vel * dt
        max_x = max(max_x, pos[0, 0])
    assert filt.infeasible_count == 0
    assert max_x <= 4.0 - cfg.wall_distance_m + 1e-3, f"crossed the wall margin: x = {max_x}"
    assert max_x > 3.5, "the filter should let the drone get close to the wall"


def test_wall_rows_normals_point_into_the_room():
    g, b, h, active = wall_rows(np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 3)), np.array([8.0, 8.0, 3.0]), SBCConfig())
    # row G a <= b with G = -normal: pushing into the -x wall (a_x very negative) must violate row 0
    assert g[0, 0] @ np.array([-100.0, 0, 0]) > b[0, 0]
    assert g[0, 1] @ np.array([100.0, 0, 0]) > b[0, 1]
    assert g[0, 4] @ np.array([0, 0, -100.0]) > b[0, 4]  # floor
    assert g[0, 5] @ np.array([0, 0, 100.0]) > b[0, 5]  # ceiling
    assert active.all() and np.all(h > 0)


def test_obstacle_margin_moves_the_obstacle_barrier_only():
    """SBCConfig.obstacle_margin_m replaces D_s / 2 in the obstacle rows; neighbor rows keep D_s."""
    pos, vel = np.array([[0.0, 0.0, 1.0]]), np.array([[0.2, 0.0, 0.0]])
    obs_xy, obs_r, mask = np.array([[[0.4, 0.0]]]), np.array([[0.3]]), np.array([[True]])  # surface 0.1 m ahead
    _, b_ref, h_ref, _ = obstacle_rows(pos, vel, obs_xy, obs_r, mask, SBCConfig())
    _, b_far, h_far, _ = obstacle_rows(pos, vel, obs_xy, obs_r, mask, SBCConfig(obstacle_margin_m=0.08))
    gap_ref, gap_far = 0.1 - 0.05, 0.1 - 0.08
    np.testing.assert_allclose(h_ref, np.sqrt(2 * 2.0 * gap_ref) - 0.2)
    np.testing.assert_allclose(h_far, np.sqrt(2 * 2.0 * gap_far) - 0.2)
    assert b_far[0, 0] < b_ref[0, 0]  # less acceleration towards the obstacle is allowed
    nbr = (pos, vel, np.array([[[0.5, 0.0, 1.0]]]), np.zeros((1, 1, 3)), np.array([[True]]))
    np.testing.assert_array_equal(neighbor_rows(*nbr, SBCConfig())[1], neighbor_rows(*nbr, SBCConfig(obstacle_margin_m=0.08))[1])
