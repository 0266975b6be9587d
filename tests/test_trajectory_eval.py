"""Evaluation: clamping, flat outputs (R, body rates), the 13-value goal, TrajectoryBatch."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.onboard.layout import GOAL_DIM
from learn_hil.trajectory import PiecewisePolynomial, TrajectoryBatch, flat_outputs, plan_min_snap


@pytest.fixture
def traj() -> PiecewisePolynomial:
    rng = np.random.default_rng(2)
    pts = np.cumsum(rng.normal(size=(6, 3)), axis=0) * 0.7
    return plan_min_snap(pts, yaw_rad=np.linspace(0.0, 2.0, 6), speed_mps=0.8)


def test_evaluate_clamps_to_the_trajectory_span(traj):
    np.testing.assert_allclose(traj.evaluate(-5.0), traj.evaluate(0.0))
    np.testing.assert_allclose(traj.evaluate(1e6), traj.evaluate(traj.total_duration_s))
    assert traj.evaluate(np.linspace(0, 1, 7)).shape == (7, 4)


def test_derivatives_match_finite_differences(traj):
    t = np.linspace(0.1, traj.total_duration_s - 0.1, 200)
    h = 1e-5
    for k in range(4):
        numeric = (traj.evaluate(t + h, k) - traj.evaluate(t - h, k)) / (2 * h)
        np.testing.assert_allclose(numeric, traj.evaluate(t, k + 1), atol=2e-4 * (1 + np.abs(numeric).max()))


def test_attitude_aligns_thrust_with_acceleration_plus_gravity_and_yaw(traj):
    t = np.linspace(0, traj.total_duration_s, 300)
    rot, _ = traj.attitude(t)
    acc = traj.evaluate(t, 2)[:, :3] + [0, 0, 9.81]
    np.testing.assert_allclose(rot[:, :, 2], acc / np.linalg.norm(acc, axis=1, keepdims=True), atol=1e-12)
    np.testing.assert_allclose(np.einsum("nij,nik->njk", rot, rot), np.broadcast_to(np.eye(3), rot.shape),
                               atol=1e-12)
    yaw = traj.evaluate(t)[:, 3]
    x_c = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=1)
    np.testing.assert_allclose(np.einsum("ni,ni->n", rot[:, :, 1], x_c), 0.0, atol=1e-12)  # y_b _|_ heading
    assert np.all(np.einsum("ni,ni->n", rot[:, :, 0], x_c) > 0.7)  # x_b along the yaw, up to the tilt (< 40 deg)


def test_body_rates_match_the_derivative_of_the_rotation(traj):
    t = np.linspace(0.2, traj.total_duration_s - 0.2, 300)
    h = 1e-5
    rot, omega = traj.attitude(t)
    r_plus, _ = traj.attitude(t + h)
    r_minus, _ = traj.attitude(t - h)
    skew = np.einsum("nji,njk->nik", rot, (r_plus - r_minus) / (2 * h))  # R^T dR/dt = [omega]x
    numeric = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)
    np.testing.assert_allclose(numeric, omega, atol=1e-5)


def test_hover_is_level_with_zero_rates():
    rot, omega = flat_outputs(np.zeros(3), np.zeros(3), np.array(0.3), np.array(0.0))
    np.testing.assert_allclose(rot[:, 2], [0, 0, 1])
    np.testing.assert_allclose(omega, 0.0, atol=1e-15)


def test_goal_layout(traj):
    t = np.array([0.0, 1.0, 2.5])
    goal = traj.goal(t)
    assert goal.shape == (3, GOAL_DIM)
    np.testing.assert_allclose(goal[:, 0:3], traj.evaluate(t)[:, :3])
    np.testing.assert_allclose(goal[:, 3:6], traj.evaluate(t, 1)[:, :3])
    np.testing.assert_allclose(goal[:, 6:9], traj.evaluate(t, 2)[:, :3])
    np.testing.assert_allclose(goal[:, 9:12], traj.attitude(t)[1])
    np.testing.assert_allclose(goal[:, 12], traj.evaluate(t)[:, 3])


def test_batch_matches_single_trajectories(traj):
    short = plan_min_snap(np.array([[0.0, 0, 1], [1.0, 1, 1]]))
    trajs = [traj, short, traj.time_scaled(2.0)] * 5
    batch = TrajectoryBatch.stack(trajs)
    t = np.random.default_rng(0).uniform(-1.0, 2.5 * traj.total_duration_s, size=len(trajs))
    expected = np.array([tr.goal(ti) for tr, ti in zip(trajs, t, strict=True)])
    np.testing.assert_allclose(batch.goal(t), expected, atol=1e-12)
    assert batch.goal(np.zeros(len(trajs))).shape == (len(trajs), GOAL_DIM)


def test_time_scaled_flies_the_same_path_slower(traj):
    slow = traj.time_scaled(2.0)
    assert slow.total_duration_s == pytest.approx(2 * traj.total_duration_s)
    t = np.linspace(0, traj.total_duration_s, 50)
    np.testing.assert_allclose(slow.evaluate(2 * t), traj.evaluate(t), atol=1e-9)
    np.testing.assert_allclose(slow.evaluate(2 * t, 1), traj.evaluate(t, 1) / 2, atol=1e-9)
