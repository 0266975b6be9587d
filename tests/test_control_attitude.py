"""Geometric attitude loop and the mixer path to normalised rotor thrusts."""

from __future__ import annotations

import math

import numpy as np

from learn_hil.control.attitude import (
    AttitudeGains,
    acceleration_to_thrusts,
    desired_rotation,
    geometric_wrench,
    limit_acceleration,
    wrench_to_normalized,
)
from learn_hil.sim.params import CF21, hover_thrust_normalized, mixer_matrix


def level(yaw_rad: float = 0.0) -> np.ndarray:
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_zero_acceleration_level_drone_gives_hover_thrust_on_every_rotor():
    u = acceleration_to_thrusts(np.zeros((2, 3, 3)), np.zeros((2, 3)), np.broadcast_to(level(), (2, 3, 3, 3)), np.zeros((2, 3, 3)))
    assert u.shape == (2, 3, 4)
    np.testing.assert_allclose(u, hover_thrust_normalized(), atol=1e-12)


def test_desired_rotation_points_thrust_along_force_and_keeps_yaw():
    force = np.array([1.0, -0.5, 9.81])
    rot = desired_rotation(force, np.array(0.7))
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(rot[:, 2], force / np.linalg.norm(force), atol=1e-12)
    x_c = np.array([math.cos(0.7), math.sin(0.7), 0.0])
    assert abs(rot[:, 1] @ x_c) < 1e-12  # body y is orthogonal to the heading direction
    assert rot[:, 0] @ x_c > 0.95
    level_rot = desired_rotation(np.array([0.0, 0.0, 9.81]), np.array(0.7))
    np.testing.assert_allclose(level_rot, level(0.7), atol=1e-12)


def test_roll_error_produces_restoring_torque_and_yaw_error_a_yaw_torque():
    # body rolled right (+x rotation) -> restoring torque about -x
    roll = 0.2
    rot = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    _, torque = geometric_wrench(np.zeros(3), np.array(0.0), rot, np.zeros(3))
    assert torque[0] < 0 and abs(torque[1]) < 1e-12
    _, torque = geometric_wrench(np.zeros(3), np.array(0.3), level(), np.zeros(3))
    assert torque[2] > 0 and abs(torque[0]) < 1e-12 and abs(torque[1]) < 1e-12


def test_mixer_output_reproduces_the_requested_wrench_when_unsaturated():
    collective = 0.5
    torque = np.array([1e-4, -2e-4, 3e-5])
    u = wrench_to_normalized(np.array(collective), torque)
    wrench = mixer_matrix(CF21) @ (u * CF21.max_rotor_thrust_n)
    np.testing.assert_allclose(wrench, [collective, *torque], rtol=1e-9, atol=1e-12)


def test_saturation_keeps_commands_in_range_and_torque_sign():
    torque = np.array([5e-3, 0.0, 0.0])  # far beyond authority
    u = wrench_to_normalized(np.array(4 * CF21.max_rotor_thrust_n), torque)
    assert np.all((u >= 0) & (u <= 1))
    wrench = mixer_matrix(CF21) @ (u * CF21.max_rotor_thrust_n)
    assert wrench[1] > 0


def test_tilt_limit_caps_horizontal_acceleration():
    gains = AttitudeGains(max_tilt_rad=math.radians(30))
    acc = limit_acceleration(np.array([20.0, 0.0, 0.0]), gains, 9.81)
    assert acc[0] == np.float64(math.tan(math.radians(30)) * 9.81)
