"""Neighbor table and radio, world generation and scenarios, metrics, runner and CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from learn_hil.errors import SimulationError
from learn_hil.mission import RandomObstacles
from learn_hil.onboard import layout
from learn_hil.onboard.neighbors import NeighborTable, neighbor_observation
from learn_hil.sim.metrics import flight_metrics, traversability
from learn_hil.sim.params import hover_thrust_normalized
from learn_hil.sim.radio import RadioConfig
from learn_hil.sim.simulator import Simulator
from learn_hil.sim.world import SCENARIOS, generate_obstacles, make_scenario, with_trial_seed


def test_neighbor_selection_nearest_two_ties_placeholder_clip():
    self_pos = np.zeros((1, 3))
    self_vel = np.zeros((1, 3))
    pos = np.array([[[3.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0], [20.0, 0, 0]]])
    vel = np.array([[[0, 0, 0], [9.0, 0, 0], [0, -1.0, 0], [0, 0, 0]]])
    valid = np.array([[True, True, True, True]])
    obs, count = neighbor_observation(self_pos, self_vel, pos, vel, valid, np.array([4, 7, 2, 1]))
    assert count[0] == 2 and obs.dtype == np.float32
    # tie between id 7 (x) and id 2 (y) at |dp| = 1: lower id first
    assert np.allclose(obs[0, :6], [0, 1, 0, 0, -1, 0])
    assert np.allclose(obs[0, 6:], [1, 0, 0, layout.NEIGHBOR_VEL_CLIP_MPS, 0, 0])  # dv clipped
    valid = np.array([[False, False, False, True]])
    obs, count = neighbor_observation(self_pos, self_vel, pos, vel, valid, np.arange(4))
    assert count[0] == 1
    assert np.allclose(obs[0, :3], [layout.NEIGHBOR_POS_CLIP_M, 0, 0])  # dp clipped
    assert np.allclose(obs[0, 6:], list(layout.NEIGHBOR_PLACEHOLDER_DP_M) + [0, 0, 0])


def test_neighbor_table_ageing():
    t = NeighborTable(1, np.arange(3))
    mask = np.array([[False, True, True]])
    assert t.receive(mask, np.ones((1, 3, 3)), np.zeros((1, 3, 3)), now_s=1.0)[0]
    assert not t.expire(1.0 + layout.NEIGHBOR_TIMEOUT_S)[0]
    assert t.expire(1.0 + layout.NEIGHBOR_TIMEOUT_S + 0.01)[0]
    assert not t.valid.any()


def test_radio_rate_latency_and_loss():
    m = make_scenario("swap-goal", 4, seed=0)
    u = np.full((1, 4, 4), hover_thrust_normalized())
    sim = Simulator(m, seed=0, radio=RadioConfig(rate_hz=10.0, latency_s=0.05), noise=False, tof=False)
    news = []
    for _ in range(100):
        sim.step(u)
        news.append(sim.neighbor_new[0].copy())
    news = np.array(news)
    # 3 senders at 10 Hz each -> at most 30 table changes per second per receiver, at least 10
    assert np.all(news.sum(axis=0) <= 31) and np.all(news.sum(axis=0) >= 10)
    assert np.all(sim.neighbor_count[0] == 2)
    dp0 = sim.neighbor_obs[0, 0, :3]
    assert np.linalg.norm(dp0) < 4.0
    lossy = Simulator(m, seed=0, radio=RadioConfig(loss=1.0), noise=False, tof=False)
    for _ in range(60):
        lossy.step(u)
    assert np.all(lossy.neighbor_count == 0)
    assert np.allclose(lossy.neighbor_obs[0, 0, :3], layout.NEIGHBOR_PLACEHOLDER_DP_M)


def test_generate_obstacles_follows_the_paper_design():
    spec = RandomObstacles(seed=3, density=0.5, region_m=(6.0, 4.0))
    cyl = generate_obstacles(spec, (8.0, 8.0, 3.0))
    assert len(cyl) == 12
    assert cyl == generate_obstacles(spec, (8.0, 8.0, 3.0))
    for c in cyl:
        assert 0.1 - 1e-9 <= c.radius_m <= 0.425 + 1e-9
        cx, cy = c.x_m + 3.0, c.y_m + 2.0  # cell coordinates
        fx, fy = cx - np.floor(cx), cy - np.floor(cy)
        assert min(fx, 1 - fx, fy, 1 - fy) >= c.radius_m + spec.clearance_m - 1e-9
    for a in cyl:
        for b in cyl:
            if a is not b:
                assert np.hypot(a.x_m - b.x_m, a.y_m - b.y_m) - a.radius_m - b.radius_m >= 0.15 - 1e-9
    full = generate_obstacles(RandomObstacles(seed=1, density=1.0, region_m=(4.0, 6.0)))
    assert len(full) == 24
    with pytest.raises(SimulationError, match="density"):
        generate_obstacles(RandomObstacles(seed=1, density=1.5))


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenarios_build_and_start_hovering(name):
    m = make_scenario(name, seed=4)
    sim = Simulator(m, seed=0, noise=False)
    assert np.allclose(sim.pos[0, :, 2], 0.8)
    assert np.allclose(sim.pos[0, :, :2], [d.start_m[:2] for d in m.fleet])
    assert not sim.collided.any()
    starts = sim.pos[0]
    goals = np.array([d.goal_m for d in m.fleet])
    for pts in (starts, goals):
        d = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.eye(len(pts)) * 9
        assert d.min() > 0.3


@pytest.mark.parametrize("name", ["circle-swap", "wall-swap", "bilateral-swap", "unilateral-swap", "high-conflict"])
def test_multi_heading_scenarios_face_each_drone_along_its_line_and_swap_head_on(name):
    for seed in range(6):
        m = make_scenario(name, seed=seed)
        starts = np.array([d.start_m[:2] for d in m.fleet])
        goals = np.array([d.goal_m[:2] for d in m.fleet])
        travel = goals - starts
        yaw = np.array([d.start_yaw_rad for d in m.fleet])
        np.testing.assert_allclose(np.stack([np.cos(yaw), np.sin(yaw)], 1),
                                   travel / np.linalg.norm(travel, axis=1, keepdims=True), atol=1e-12)
        half_room = np.array(m.world.room_size_m[:2]) / 2
        assert (np.abs(np.concatenate([starts, goals])) < half_room - 0.3).all()
        if name in ("circle-swap", "wall-swap"):  # each drone's goal is another's start: pairs swap head-on
            into = np.linalg.norm(goals[:, None] - starts[None], axis=-1).argmin(axis=1)
            np.testing.assert_allclose(goals, starts[into], atol=1e-12)
            np.testing.assert_array_equal(into[into], np.arange(len(starts)))
    wall = [make_scenario("wall-swap", seed=s) for s in range(20)]
    assert len({m.world.room_size_m for m in wall}) == 20 and all(m.world.obstacles for m in wall)
    for m in wall:
        ys = np.sort([o.y_m for o in m.world.obstacles])
        gaps = np.diff(ys) - 2 * m.world.obstacles[0].radius_m
        assert ((gaps > 0.4 - 1e-9) & (gaps < 0.7)).all() and all(o.x_m == 0.0 for o in m.world.obstacles)


def test_swap_goal_mirrors_y_and_trials_redraw():
    m = make_scenario("swap-goal", 8, seed=1)
    for d in m.fleet:
        assert d.goal_m[0] == pytest.approx(-d.start_m[0]) and d.goal_m[1] == pytest.approx(-d.start_m[1])
    a, b = with_trial_seed(m, 0, 0), with_trial_seed(m, 1, 0)
    assert a.world.random_obstacles.seed != b.world.random_obstacles.seed


def test_metrics_on_synthetic_traces():
    dt = 0.1
    t = np.arange(0, 10 + dt / 2, dt)
    # 2 runs x 2 quads moving along x at 0.5 m/s for 8 s then hovering
    x = np.minimum(t, 8.0) * 0.5
    pos = np.zeros((2, 2, len(t), 3))
    pos[..., 0] = x
    pos[:, 1, :, 1] = 1.0
    goals = np.zeros((2, 2, 3))
    goals[..., 0] = 4.0
    goals[:, 1, 1] = 1.0
    goals[1, 1, 0] = 4.5  # run 1, quad 1 ends 0.5 m short -> incomplete
    qq = np.array([[False, False], [False, False]])
    qo = np.array([[True, False], [False, False]])  # run 0, quad 0 hit an obstacle
    m = flight_metrics(pos, goals, qq, qo, dt)
    assert m["quad_success"] == pytest.approx(0.5)
    assert m["overall_success"] == 0.0
    assert m["incomplete"] == pytest.approx(0.5)
    assert m["qo_collision"] == pytest.approx(0.25) and m["qq_collision"] == 0.0
    assert m["distance_m"] == pytest.approx(4.0)
    assert m["velocity_mps"] == pytest.approx(0.5, abs=0.03)
    assert m["acceleration_mps2"] < 0.5 and m["jerk_mps3"] < 5.0
    ok = flight_metrics(pos[:1, 1:], goals[:1, 1:], qq[:1, 1:], qo[:1, 1:], dt)
    assert ok["quad_success"] == 1.0 and ok["overall_success"] == 1.0 and ok["incomplete"] == 0.0


def test_traversability_free_room_and_cluttered():
    free = traversability(np.zeros((0, 2)), np.zeros(0), (8.0, 8.0, 3.0), 1, region_m=(4.0, 4.0))
    spec = RandomObstacles(seed=2, density=1.0, region_m=(4.0, 4.0))
    cyl = generate_obstacles(spec)
    xy = np.array([(c.x_m, c.y_m) for c in cyl])
    r = np.array([c.radius_m for c in cyl])
    dense = traversability(xy, r, (8.0, 8.0, 3.0), 1, region_m=(4.0, 4.0))
    assert free > dense > 0
    assert 3.0 / 0.046 < free < 6.0 / 0.046  # mean free length in an 8 m room from its centre region


def test_run_closed_loop_tracking_and_cli(capsys):
    from learn_hil.cli import main

    main(["sim", "gap", "--controller", "tracking", "--trials", "2", "--json", "--duration-s", "3"])
    out = json.loads(capsys.readouterr().out)
    for key in ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision",
                "distance_m", "velocity_mps", "acceleration_mps2", "jerk_mps3", "traversability"):
        assert key in out["metrics"]
    assert out["trials"] == 2 and out["metrics"]["runs"] == 2
    with pytest.raises(SystemExit) as exc:
        main(["sim", "no-such-mission.yaml"])
    assert exc.value.code == 2


def test_rotate_mission_turns_starts_goals_and_obstacles_about_the_centre():
    from learn_hil.sim.world import mission_obstacles, rotate_mission

    m = make_scenario("straight-line", 8, seed=5)
    assert rotate_mission(m, 0) is m
    half = rotate_mission(m, 2)
    for a, b in zip(m.fleet, half.fleet, strict=True):
        assert np.allclose(b.start_m[:2], [-a.start_m[0], -a.start_m[1]])
        assert np.allclose(b.goal_m, [-a.goal_m[0], -a.goal_m[1], a.goal_m[2]])
        assert b.start_yaw_rad == a.start_yaw_rad
    quarter = rotate_mission(m, 1)  # (x, y) -> (-y, x): the +x traverse becomes +y
    d0 = quarter.fleet[0]
    assert np.allclose(d0.start_m[:2], [-m.fleet[0].start_m[1], m.fleet[0].start_m[0]])
    assert d0.goal_m[1] > d0.start_m[1] + 6.0
    obs, turned = mission_obstacles(m), mission_obstacles(quarter)
    assert len(turned) == len(obs) > 0 and quarter.world.random_obstacles is None
    assert np.allclose([(o.x_m, o.y_m, o.radius_m) for o in turned], [(-o.y_m, o.x_m, o.radius_m) for o in obs])
    full = rotate_mission(rotate_mission(quarter, 1), 2)
    assert np.allclose([d.start_m for d in full.fleet], [d.start_m for d in m.fleet])
