"""The virtual drone's high-level commander: planner polynomials and trajectory transforms."""

from __future__ import annotations

import struct

import numpy as np

from learn_hil.trajectory import PiecewisePolynomial, planner_go_to, relative_trajectory, reversed_trajectory
from learn_hil.vcf.hlcommander import HighLevelCommander, SetpointBatch


def random_plan(seed: int = 0) -> PiecewisePolynomial:
    rng = np.random.default_rng(seed)
    return PiecewisePolynomial(rng.normal(size=(3, 4, 8)) * 0.1, np.array([1.0, 0.5, 2.0]))


def test_go_to_is_7th_order_with_zero_end_derivatives():
    start = np.zeros((4, 4))
    start[0] = [0.0, 0.0, 0.5, 0.0]
    start[1] = [0.3, 0.0, 0.0, 0.0]  # moving at the start: the plan keeps that velocity
    plan = planner_go_to(start, np.array([1.0, 2.0, 1.0]), 0.5, 2.0)
    d0, d1 = plan.derivatives(0.0), plan.derivatives(2.0)
    assert np.allclose(d0[0], start[0]) and np.allclose(d0[1], start[1])
    assert np.allclose(d1[0], [1.0, 2.0, 1.0, 0.5])
    assert np.allclose(d1[1:4], 0.0, atol=1e-9)


def test_go_to_yaw_takes_the_short_way():
    start = np.zeros((4, 4))
    start[0, 3] = 3.0
    plan = planner_go_to(start, np.zeros(3), -3.0, 1.0)
    assert abs(plan.derivatives(1.0)[0, 3] - (2 * np.pi - 3.0)) < 1e-9


def test_time_scale_and_reverse():
    p = random_plan()
    s = p.time_scaled(2.0)
    for t in (0.0, 0.7, 2.1, 3.4):
        assert np.allclose(s.derivatives(2 * t)[0], p.derivatives(t)[0])
        assert np.allclose(s.derivatives(2 * t)[1], p.derivatives(t)[1] / 2)
    r = reversed_trajectory(p)
    total = p.total_duration_s
    for t in (0.0, 0.3, 1.2, 3.5):
        assert np.allclose(r.derivatives(t)[0], p.derivatives(total - t)[0])
        assert np.allclose(r.derivatives(t)[1], -p.derivatives(total - t)[1])


def test_relative_shift_and_yaw_rotation():
    p = random_plan(1)
    first = p.derivatives(0.0)[0]
    q = relative_trajectory(p, np.array([1.0, 2.0, 0.0]), np.pi / 2, first[:3])
    t = 1.3
    a, b = p.derivatives(t)[0], q.derivatives(t)[0]
    rel = a[:2] - first[:2]
    assert np.allclose(b[:2], first[:2] + [-rel[1], rel[0]] + [1.0, 2.0])
    assert np.isclose(b[3], a[3] + np.pi / 2)


def test_commander_sequence_and_errors():
    memory = bytearray(4096)
    plan = random_plan(2)
    for i in range(3):
        memory[i * 132:(i + 1) * 132] = struct.pack("<32ff", *plan.coeffs[i].reshape(-1), plan.durations_s[i])
    hl = HighLevelCommander("cf")
    pos = np.array([0.5, 0.0, 0.015])
    assert hl.apply(struct.pack("<BBff?f", 8, 0, 0.0, 0.0, False, 1.0), 0.0, pos, 0.0, memory) == 16
    assert hl.apply(struct.pack("<BBBBIB", 6, 1, 1, 0, 0, 3), 0.0, pos, 0.0, memory) == 0
    assert hl.apply(struct.pack("<BBff?f", 7, 0, 1.0, 0.0, True, 2.0), 0.0, pos, 0.0, memory) == 0
    assert np.allclose(hl.setpoint(2.0)[0, :3], [0.5, 0.0, 1.0])
    assert hl.apply(struct.pack("<BBBBBBf", 13, 0, 1, 0, 0, 1, 2.0), 3.0, pos, 0.0, memory) == 0
    start = plan.derivatives(0.0)[0]
    assert np.allclose(hl.setpoint(3.0 + 2 * 1.2)[0, :3], [0.5, 0, 1.0] + plan.derivatives(1.2)[0, :3] - start[:3])
    assert hl.apply(struct.pack("<BBBBBBf", 13, 0, 0, 0, 0, 7, 1.0), 3.0, pos, 0.0, memory) == 2  # undefined
    assert hl.apply(struct.pack("<BBff?f", 8, 0, 0.0, 0.0, True, 1.0), 20.0, pos, 0.0, memory) == 0
    hl.update(21.5)
    assert not hl.active()  # a finished landing stops the motors


def test_batched_setpoints_match_each_commander_and_hold_after_the_end():
    from learn_hil.trajectory import goal_from_derivatives

    hls = []
    for seed in range(3):
        hl = HighLevelCommander(f"cf{seed}")
        hl._start(random_plan(seed), 0.5 * seed, "flying")
        hls.append(hl)
    batch = SetpointBatch()
    for t in (0.1, 0.9, 1.7, 3.0, 9.0):
        d = batch.derivatives(hls, t)
        for hl, row in zip(hls, d, strict=True):
            assert np.allclose(row, hl.setpoint(t), atol=1e-9)
            local = t - hl.t_begin_s
            ref = hl.trajectory.goal(local)
            if 0.0 <= local <= hl.trajectory.total_duration_s:
                assert np.allclose(goal_from_derivatives(row), ref, atol=1e-9)
            else:  # outside the trajectory the setpoint holds its end position at rest
                assert np.allclose(row[0], hl.trajectory.evaluate(local)) and np.allclose(row[1:], 0.0)


def test_compressed_trajectory_from_memory():
    from learn_hil.trajectory import pack_compressed, plan_min_snap

    traj = plan_min_snap(np.array([[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [1.0, 1.0, 1.0]]))
    data = pack_compressed(traj)
    memory = bytearray(4096)
    memory[100:100 + len(data)] = data
    hl = HighLevelCommander("cf")
    pos = np.array([0.0, 0.0, 0.5])
    assert hl.apply(struct.pack("<BBff?f", 7, 0, 0.5, 0.0, False, 1.0), 0.0, pos, 0.0, memory) == 0
    assert hl.apply(struct.pack("<BBBBIB", 6, 3, 1, 1, 100, traj.n_pieces), 1.0, pos, 0.0, memory) == 0
    assert hl.apply(struct.pack("<BBBBBBf", 13, 0, 0, 0, 0, 3, 1.0), 1.0, pos, 0.0, memory) == 0
    for t in (0.0, 1.0, traj.total_duration_s):
        assert np.allclose(hl.setpoint(1.0 + t)[0], traj.evaluate(t), atol=2e-3)
