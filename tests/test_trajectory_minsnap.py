"""Min-snap solver: continuity, boundary conditions, optimality, conditioning, time scaling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space

from learn_hil.errors import TrajectoryError
from learn_hil.trajectory import PiecewisePolynomial, plan_min_snap, snap_cost, solve_min_snap
from learn_hil.trajectory.minsnap import (
    min_snap_kkt_matrices,
    min_snap_kkt_rhs,
    solve_min_snap_dense_reference,
    subdivide,
)


def _problem(seed: int, n_pieces: int):
    rng = np.random.default_rng(seed)
    values = rng.normal(size=(n_pieces + 1, 4))
    durations = rng.uniform(0.3, 3.0, size=n_pieces)
    return values, durations


def _joint_jumps(traj: PiecewisePolynomial, max_derivative: int) -> np.ndarray:
    """|left - right| of derivatives 0..max_derivative at every interior joint, (n - 1, d + 1, 4)."""
    ends = np.cumsum(traj.durations_s)[:-1]
    jumps = []
    for i, t_end in enumerate(ends):
        left = PiecewisePolynomial(traj.coeffs[i : i + 1], traj.durations_s[i : i + 1]).derivatives(
            traj.durations_s[i], max_derivative)
        right = traj.derivatives(t_end, max_derivative)  # searchsorted puts t_end in the next piece
        assert np.isclose(traj.starts_s[i + 1], t_end)
        jumps.append(np.abs(left - right) / (1.0 + np.abs(left)))
    return np.array(jumps)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n_pieces=st.integers(2, 14))
def test_continuous_up_to_snap_at_every_joint(seed, n_pieces):
    values, durations = _problem(seed, n_pieces)
    traj = PiecewisePolynomial(solve_min_snap(values, durations), durations)
    assert _joint_jumps(traj, 4).max() < 1e-6


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n_pieces=st.integers(1, 14))
def test_passes_waypoints_and_is_at_rest_at_both_ends(seed, n_pieces):
    values, durations = _problem(seed, n_pieces)
    traj = PiecewisePolynomial(solve_min_snap(values, durations), durations)
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    np.testing.assert_allclose(traj.evaluate(knots), values, atol=1e-9)
    for t in (0.0, traj.total_duration_s):
        np.testing.assert_allclose(traj.derivatives(t, 3)[1:], 0.0, atol=1e-9)


def test_given_boundary_derivatives_hold():
    values, durations = _problem(3, 5)
    rng = np.random.default_rng(4)
    start, end = rng.normal(size=(3, 4)), rng.normal(size=(3, 4))
    traj = PiecewisePolynomial(solve_min_snap(values, durations, start, end), durations)
    np.testing.assert_allclose(traj.derivatives(0.0, 3)[1:], start, atol=1e-9)
    np.testing.assert_allclose(traj.derivatives(traj.total_duration_s, 3)[1:], end, atol=1e-9)


@pytest.mark.parametrize("n_pieces", [2, 4, 9])
def test_perturbing_free_coefficients_never_lowers_the_snap_cost(n_pieces):
    values, durations = _problem(n_pieces, n_pieces)
    coeffs = solve_min_snap(values, durations)
    q, a = min_snap_kkt_matrices(durations)
    x = coeffs.transpose(0, 2, 1).reshape(8 * n_pieces, 4)  # stacked per piece, ascending powers
    np.testing.assert_allclose(a @ x, min_snap_kkt_rhs(values, n_pieces), atol=1e-7)
    basis = null_space(a)  # directions that keep every constraint
    assert basis.shape[1] > 0
    base_cost = np.einsum("ia,ij,ja->a", x, q, x)
    np.testing.assert_allclose(base_cost, snap_cost(coeffs, durations), rtol=1e-9)
    rng = np.random.default_rng(0)
    for scale in (1e-3, 1e-1, 10.0):
        for _ in range(20):
            dx = basis @ rng.normal(size=(basis.shape[1], 4)) * scale
            cost = np.einsum("ia,ij,ja->a", x + dx, q, x + dx)
            assert np.all(cost >= base_cost * (1 - 1e-9) - 1e-9)
            # The gradient in the null space is zero: the cost rises quadratically.
            assert np.all(cost - base_cost >= -1e-9 * np.abs(base_cost))


@pytest.mark.parametrize("n_pieces", [1, 3, 8])
def test_matches_the_dense_kkt_reference(n_pieces):
    values, durations = _problem(10 + n_pieces, n_pieces)
    np.testing.assert_allclose(solve_min_snap(values, durations),
                               solve_min_snap_dense_reference(values, durations), atol=1e-6)


def test_well_conditioned_for_many_pieces():
    values, durations = _problem(7, 80)
    durations = durations * np.random.default_rng(1).uniform(0.1, 5.0, size=80)  # 0.03 .. 15 s
    traj = PiecewisePolynomial(solve_min_snap(values, durations), durations)
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    np.testing.assert_allclose(traj.evaluate(knots), values, atol=1e-7)
    assert _joint_jumps(traj, 4).max() < 1e-5


def test_time_allocation_cruises_near_the_desired_speed():
    traj = plan_min_snap(np.array([[0.0, 0, 1], [4.0, 0, 1]]), speed_mps=0.5, max_piece_length_m=1.0,
                         end_factor=2.0)
    peak_v, _ = traj.peak_speed_acc()
    assert 0.45 < peak_v < 0.6
    assert traj.n_pieces == 4


def test_time_scaling_enforces_speed_and_acceleration_limits():
    pts = np.array([[0.0, 0, 1], [1.0, 1, 1], [2.0, -1, 1.5], [3.0, 0, 1]])
    fast = plan_min_snap(pts, speed_mps=3.0)
    v_fast, a_fast = fast.peak_speed_acc()
    assert v_fast > 1.0 and a_fast > 1.0
    limited = plan_min_snap(pts, speed_mps=3.0, max_speed_mps=1.0, max_acc_mps2=1.0)
    v, a = limited.peak_speed_acc(64)
    assert v <= 1.0 + 1e-3 and a <= 1.0 + 1e-3
    np.testing.assert_allclose(limited.evaluate(limited.total_duration_s)[:3], pts[-1], atol=1e-9)


def test_yaw_is_the_fourth_axis():
    traj = plan_min_snap(np.array([[0.0, 0, 1], [1.0, 0, 1]]), yaw_rad=[0.0, 1.5])
    assert traj.evaluate(0.0)[3] == pytest.approx(0.0)
    assert traj.evaluate(traj.total_duration_s)[3] == pytest.approx(1.5)
    assert traj.total_duration_s >= 1.5  # yaw rate limit 1 rad/s


def test_subdivide_splits_long_segments_evenly():
    out = subdivide(np.array([[0.0, 0, 0, 0], [2.5, 0, 0, 1]]), 1.0)
    np.testing.assert_allclose(out[:, 0], [0, 2.5 / 3, 5 / 3, 2.5])
    np.testing.assert_allclose(out[:, 3], [0, 1 / 3, 2 / 3, 1])


def test_bad_input_is_a_trajectory_error():
    with pytest.raises(TrajectoryError, match="shape"):
        plan_min_snap(np.zeros((1, 3)))
    with pytest.raises(TrajectoryError, match="positive"):
        solve_min_snap(np.zeros((3, 4)), np.array([1.0, 0.0]))
    with pytest.raises(TrajectoryError, match="speed"):
        plan_min_snap(np.zeros((2, 3)), speed_mps=0.0)
