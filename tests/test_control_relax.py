"""Infeasible SBC QPs: neighbor rows relaxed, obstacles/walls/box hard; the deadlock bias helpers; the
training-time expert options (ToF-view obstacles, capped tracking pull)."""

from __future__ import annotations

import numpy as np

from learn_hil.control.active_set import OPTIMAL, solve_active_set
from learn_hil.control.deadlock import biased_acceleration, blocked_mask, right_hand_direction
from learn_hil.control.sbc import SafetyFilter, SBCConfig


def squeeze(cfg: SBCConfig):
    """One drone: neighbor row demands a_x >= 1.5, obstacle row demands a_x <= -0.5 (opposite normals)."""
    m = cfg.n_rows
    g = np.zeros((1, m, 3))
    b = np.zeros((1, m))
    active = np.zeros((1, m), dtype=bool)
    g[0, 0] = [-1.0, 0.0, 0.0]  # neighbor at -x pushes: -a_x <= -1.5
    b[0, 0] = -1.5
    k = cfg.neighbor_k
    g[0, k] = [1.0, 0.0, 0.0]  # obstacle at +x: a_x <= -0.5
    b[0, k] = -0.5
    active[0, [0, k]] = True
    return np.array([[0.3, 0.2, 0.0]]), g, b, np.ones((1, m)), active


def test_infeasible_neighbor_vs_obstacle_is_relaxed_keeping_the_obstacle_hard():
    cfg = SBCConfig()
    flt = SafetyFilter(1, cfg)
    flt.last_safe[:] = [9.0, 9.0, 9.0]  # would be visible if the fallback were used
    a = flt.filter(*squeeze(cfg))
    assert flt.infeasible_count == 1 and flt.relaxed_count == 1 and flt.fallback_count == 0
    assert a[0, 0] <= -0.5 + 1e-9  # the obstacle row holds exactly
    assert abs(a[0, 1] - 0.2) < 1e-9  # the free axis follows a_des


def test_without_relaxation_the_last_safe_acceleration_is_used():
    cfg = SBCConfig(relax_neighbors_when_infeasible=False)
    flt = SafetyFilter(1, cfg)
    flt.last_safe[:] = [0.1, -0.1, 0.0]
    a = flt.filter(*squeeze(cfg))
    assert flt.fallback_count == 1 and flt.relaxed_count == 0
    np.testing.assert_allclose(a[0], [0.1, -0.1, 0.0])


def two_obstacles(cfg: SBCConfig):
    """`squeeze` with the neighbor row swapped for a second obstacle: a_x <= -0.5 against a_x >= 1.5."""
    a_des, g, b, h, active = squeeze(cfg)
    k = cfg.neighbor_k
    g[0, 0] = 0.0
    active[0, 0] = False
    g[0, k + 1] = [-1.0, 0.0, 0.0]
    b[0, k + 1] = -1.5
    active[0, k + 1] = True
    return a_des, g, b, h, active


def test_obstacle_vs_obstacle_infeasible_still_falls_back():
    cfg = SBCConfig()
    a_des, g, b, h, active = two_obstacles(cfg)
    flt = SafetyFilter(1, cfg)
    flt.filter(a_des, g, b, h, active)
    assert flt.fallback_count == 1 and flt.relaxed_count == 0


def obstacle_deep_inside(cfg: SBCConfig):
    """One drone past an obstacle's margin: its row asks a_x <= -5 (more than the 2 m/s^2 box gives), a
    wall row a_y <= 0.4; a_des points into the obstacle."""
    a_des, g, b, h, active = squeeze(cfg)
    k = cfg.neighbor_k
    active[0, 0] = False
    b[0, k] = -5.0
    g[0, k + 2] = [0.0, 1.0, 0.0]
    b[0, k + 2] = 0.4
    active[0, k + 2] = True
    return np.array([[1.0, 1.0, 0.3]]), g, b, h, active


def test_soft_fallback_pushes_as_hard_as_the_box_allows_whatever_the_history():
    cfg = SBCConfig(soft_fallback=True)
    pushes = []
    for last in ([9.0, 9.0, 9.0], [0.0, 0.0, 0.0]):  # two histories, one state
        flt = SafetyFilter(1, cfg)
        flt.last_safe[:] = last
        pushes.append(flt.filter(*obstacle_deep_inside(cfg)))
        assert flt.fallback_count == 1
    np.testing.assert_allclose(pushes[0], pushes[1], atol=1e-9)
    a = pushes[0][0]
    # the whole box away from the obstacle; the other axes as close to a_des as the (slackened) rows let
    assert abs(a[0] + cfg.alpha_max_mps2) < 1e-5
    assert abs(a[1] - 1.0) < 1e-6 and abs(a[2] - 0.3) < 1e-9  # the wall row, slackened by 3, no longer binds
    # the reference holds the last safe acceleration
    ref = SafetyFilter(1, SBCConfig())
    ref.last_safe[:] = [0.1, 0.2, 0.3]
    np.testing.assert_allclose(ref.filter(*obstacle_deep_inside(cfg))[0], [0.1, 0.2, 0.3])


def test_soft_fallback_meets_the_rows_with_the_smallest_slack():
    cfg = SBCConfig(soft_fallback=True)
    a_des, g, b, h, active = obstacle_deep_inside(cfg)
    k = cfg.neighbor_k
    g[0, k + 1] = [-1.0, 0.0, 0.0]  # a second obstacle on the other side: a_x >= 1 (opposite the first)
    b[0, k + 1] = -1.0
    active[0, k + 1] = True
    flt = SafetyFilter(1, cfg)
    a = flt.filter(a_des, g, b, h, active)[0]
    # a_x <= -5 + t and a_x >= 1 - t: the least uniform slack is t = 3, met at a_x = -2
    assert flt.fallback_count == 1
    assert abs(a[0] + 2.0) < 1e-5
    violation = np.einsum("mi,i->m", g[0], a) - b[0]
    assert np.max(violation[active[0]]) <= 3.0 + 1e-5


def test_soft_fallback_between_two_obstacles_splits_the_slack_by_bisection():
    # a_x <= -0.5 and a_x >= 1.5: each row alone fits in the box (no one-row bound), together they need t = 1
    cfg = SBCConfig(soft_fallback=True)
    a_des, g, b, h, active = two_obstacles(cfg)
    for solver in ("active-set", "osqp-batch"):
        flt = SafetyFilter(1, cfg, solver=solver)
        a = flt.filter(a_des, g, b, h, active)[0]
        assert flt.fallback_count == 1
        assert abs(a[0] - 0.5) < 2e-3 and abs(a[1] - 0.2) < 1e-3


def test_osqp_reference_relaxes_too():
    cfg = SBCConfig()
    flt = SafetyFilter(1, cfg, solver="osqp-batch")
    a = flt.filter(*squeeze(cfg))
    assert flt.relaxed_count == 1 and flt.fallback_count == 0
    assert a[0, 0] <= -0.5 + 1e-3


def test_active_set_with_four_rows_meeting_in_three_dimensions_does_not_overflow():
    # three box faces active and a fourth row through the same corner (regression: slot index 3)
    g = np.array([[[0.6, 0.6, 0.52915026], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]])
    b = np.array([[0.6 * 2 + 0.6 * 2 + 0.52915026 * 2, 2.0, 2.0, 2.0]])
    x, status, _, _ = solve_active_set(np.array([[5.0, 5.0, 5.0]]), g, b - 1e-3, np.ones((1, 4), bool), 2.0)
    assert status[0] == OPTIMAL
    assert np.all(np.einsum("bmi,bi->bm", g, x) <= b - 1e-3 + 1e-6)


def test_right_hand_direction_and_bias():
    # obstacle ahead (+x) of a drone flying +x: normal -x; right hand (z up) is -y
    g = np.array([[[1.0, 0.0, 0.0]]])  # G = -normal
    d = right_hand_direction(g, np.array([[True]]))
    np.testing.assert_allclose(d[0], [0.0, -1.0, 0.0], atol=1e-12)
    # the symmetric drone (obstacle/neighbor at -x, flying -x) turns to its right too: +y
    d2 = right_hand_direction(-g, np.array([[True]]))
    np.testing.assert_allclose(d2[0], [0.0, 1.0, 0.0], atol=1e-12)
    on = blocked_mask(np.array([0.05, 0.5]), np.array([1.0, 1.0]), np.array([[True], [True]]), 0.15, 0.3)
    assert on.tolist() == [True, False]
    a = biased_acceleration(np.array([[9.0, 0.0, 0.0], [9.0, 0.0, 0.0]]), np.vstack([d, d]), on, 1.5, 1.0)
    np.testing.assert_allclose(a[0], [1.5, -1.0, 0.0])
    np.testing.assert_allclose(a[1], [9.0, 0.0, 0.0])


def test_deadlock_resolution_biases_a_blocked_drone_then_the_qp_decides():
    cfg = SBCConfig(deadlock_resolution=True)
    flt = SafetyFilter(1, cfg)
    a_des, g, b, h, active = squeeze(cfg)
    active[0, 0] = False  # obstacle row only: feasible, binding
    flt.filter(np.array([[3.0, 0.0, 0.0]]), g, b, h, active)
    out = flt.resolve_deadlock(np.array([[3.0, 0.0, 0.0]]), np.zeros((1, 3)), np.array([2.0]), 0.01)
    assert flt.blocked[0]
    np.testing.assert_allclose(out[0], [1.5, -1.0, 0.0])
    a = flt.filter(out, g, b, h, active)
    assert a[0, 0] <= -0.5 + 1e-9  # the barrier still holds


def test_tof_view_keeps_only_obstacles_a_sensor_sees():
    from learn_hil.control.sbc import in_tof_view

    pos = np.zeros((1, 1, 3))
    # ahead (front sensor); at 45 deg, small and far (between the front and left fields of view);
    # at 45 deg but wide enough to reach into them; beyond the 2 m range; the drone inside one;
    # an absent slot ahead
    xy = np.array([[[[1.0, 0.0], [1.0, 1.0], [0.5, 0.5], [2.5, 0.0], [0.0, 0.05], [0.5, 0.0]]]])
    r = np.array([[[0.2, 0.05, 0.3, 0.2, 0.2, 0.2]]])
    mask = np.array([[[True, True, True, True, True, False]]])
    seen = in_tof_view(pos, np.zeros((1, 1)), xy, r, mask)
    assert seen[0, 0].tolist() == [True, False, True, False, True, False]
    # turned by 45 deg the small far one is straight ahead, the one ahead before now is off-axis
    turned = in_tof_view(pos, np.full((1, 1), np.pi / 4), xy, r, mask)
    assert turned[0, 0, 1] and not turned[0, 0, 0]


def test_tof_view_and_radio_view_experts_fly_the_straight_line_benchmark():
    from learn_hil.control.sbc import SBCConfig
    from learn_hil.control.sbc_controller import SBCController
    from learn_hil.sim.runner import run_closed_loop
    from learn_hil.sim.world import make_scenario

    missions = [make_scenario("straight-line", 8, seed=100000 + k) for k in range(2)]
    res = run_closed_loop(missions, SBCController(SBCConfig(tof_view_only=True)), seed=100000,
                          with_traversability=False)
    assert res.metrics["quad_success"] >= 0.8 and res.metrics["qq_collision"] == 0.0
    both = SBCController(SBCConfig(tof_view_only=True, radio_view_only=True))
    res = run_closed_loop(missions, both, seed=100000, with_traversability=False)
    assert res.metrics["quad_success"] >= 0.8 and res.metrics["qq_collision"] == 0.0


def test_capped_tracking_error_limits_the_pull_but_keeps_its_direction():
    from learn_hil.control.tracking import KD_VEL_PER_S, KP_POS_PER_S2, tracking_acceleration

    pos = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    vel = np.zeros((2, 3))
    goal = np.zeros((2, 13))
    goal[0, 0:3] = [3.0, 4.0, 1.0]  # 5 m ahead: capped to 0.6 m along the same direction
    goal[1, 0:3] = [0.3, 0.0, 1.0]  # within the cap: unchanged
    goal[:, 3:6] = [0.5, 0.0, 0.0]  # the velocity term is not capped
    a = tracking_acceleration(pos, vel, goal, max_error_m=0.6)
    np.testing.assert_allclose(a[0], KP_POS_PER_S2 * 0.6 * np.array([0.6, 0.8, 0.0]) + [KD_VEL_PER_S * 0.5, 0, 0])
    np.testing.assert_allclose(a[1], tracking_acceleration(pos, vel, goal)[1])
    assert np.linalg.norm(tracking_acceleration(pos, vel, goal)[0]) > np.linalg.norm(a[0]) + 10.0


def test_sbc_config_cap_reaches_the_expert_acceleration():
    from learn_hil.control.sbc_controller import SBCController
    from learn_hil.sim.simulator import Simulator
    from learn_hil.sim.world import make_scenario

    sim = Simulator(make_scenario("gap", 1, seed=0), seed=0)
    sim.goal = sim.goal.copy()
    sim.goal[..., 0:3] = sim.pos + np.array([0.0, 0.0, 3.0])  # far above: the room's ceiling is 3 m
    free = SBCController(SBCConfig()).safe_acceleration(sim)
    capped = SBCController(SBCConfig(max_tracking_error_m=0.2)).safe_acceleration(sim)
    assert capped[0, 0, 2] < 0.2 * 4.5 + 1e-6 < free[0, 0, 2]


def test_single_drone_sbc_honours_the_same_tracking_cap():
    """The virtual fleet's per-drone SBC and the batched one read the cap from the same SBCConfig."""
    from learn_hil.control.sbc_controller import SingleDroneSBC

    goal = np.zeros(13)
    goal[0:3] = [0.0, 0.0, 2.5]  # 1.5 m straight above, no obstacles, walls far
    pos, vel = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    free = SingleDroneSBC((8.0, 8.0, 3.0)).safe_acceleration(pos, vel, goal)
    capped = SingleDroneSBC((8.0, 8.0, 3.0), config=SBCConfig(max_tracking_error_m=0.2)).safe_acceleration(pos, vel, goal)
    assert capped[2] < 0.2 * 4.5 + 1e-6 < free[2]



def test_radio_neighbors_are_the_radio_tables_dp_dv_placed_at_the_drone():
    from learn_hil.control.sbc import radio_neighbors
    from learn_hil.onboard import layout

    pos = np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]])
    vel = np.array([[[0.1, 0.0, 0.0], [0.0, 0.2, 0.0]]])
    obs = np.zeros((1, 2, layout.NEIGHBOR_DIM))
    obs[0, 0, 0:6] = [0.9, 0.1, 0.0, -0.1, 0.3, 0.0]  # drone 0 heard one neighbor (a stale dp), one slot empty
    obs[0, 0, 6:9] = layout.NEIGHBOR_PLACEHOLDER_DP_M
    obs[0, 1, 0:6] = [2.5, 0.0, 0.0, 0.0, 0.0, 0.0]  # drone 1: beyond the 2 m sensing range
    obs[0, 1, 6:9] = layout.NEIGHBOR_PLACEHOLDER_DP_M
    nbr_pos, nbr_vel, mask = radio_neighbors(pos, vel, obs, np.array([[1, 1]]), SBCConfig())
    assert mask.tolist() == [[[True, False], [False, False]]]
    np.testing.assert_allclose(nbr_pos[0, 0, 0], [0.9, 0.1, 1.0])
    np.testing.assert_allclose(nbr_vel[0, 0, 0], [0.0, 0.3, 0.0])


def test_radio_view_neighbors_are_the_true_ones_on_a_perfect_radio_and_none_when_ablated():
    """On a radio at 100 Hz (no loss, no latency, no noise) the radio-view neighbors are the true nearest
    ones, one broadcast old; with the neighbors ablated there are none."""
    from learn_hil.control.sbc import nearest_neighbors, radio_neighbors
    from learn_hil.sim.radio import RadioConfig
    from learn_hil.sim.simulator import Simulator
    from learn_hil.sim.world import make_scenario

    missions = make_scenario("swap-goal", 4, seed=3)
    sim = Simulator(missions, seed=0, noise=False, radio=RadioConfig(rate_hz=100.0))
    hover = np.full(sim.pos.shape[:2] + (4,), 0.5)
    for _ in range(3):
        sim.step(hover)
    cfg = SBCConfig(radio_view_only=True)
    r_pos, r_vel, r_mask = radio_neighbors(sim.pos, sim.vel, sim.neighbor_obs, sim.neighbor_count, cfg)
    t_pos, t_vel, t_mask = nearest_neighbors(sim.pos, sim.vel, cfg)
    assert r_mask.any() and (r_mask == t_mask).all()
    np.testing.assert_allclose(r_pos[r_mask], t_pos[t_mask], atol=0.02)  # one control step of broadcast age
    blind = Simulator(missions, seed=0, noise=False, radio=RadioConfig(ablate_neighbors=True))
    blind.step(hover)
    assert not radio_neighbors(blind.pos, blind.vel, blind.neighbor_obs, blind.neighbor_count, cfg)[2].any()
