"""Closed loop in the real Simulator: tracking holds hover and a line; the SBC keeps D_s apart."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from learn_hil.control import SBCConfig, SBCController, SingleDroneSBC, TrackingController
from learn_hil.mission import Cylinder, Drone, Mission, World
from learn_hil.sim.simulator import Simulator

MISSIONS = Path(__file__).resolve().parents[1] / "missions"
D_S = SBCConfig().safety_distance_m


def make_mission(name: str, starts, goals, obstacles=()) -> Mission:
    fleet = tuple(
        Drone(id=i, name=f"cf{i + 1:02d}", uri=None, start_m=(s[0], s[1], 0.0), start_yaw_rad=0.0, waypoints_m=(tuple(g),))
        for i, (s, g) in enumerate(zip(starts, goals, strict=True))
    )
    return Mission(name=name, fleet=fleet, world=World(obstacles=tuple(obstacles)))


def fly(missions, controller, duration_s: float, seed: int = 0):
    """-> positions (T, W, N, 3), goal positions (T, W, N, 3), the simulator."""
    sim = Simulator(missions, seed=seed)
    controller.reset(sim)
    pos, goal = [], []
    while sim.t_s < duration_s - 1e-9:
        sim.step(controller.act(sim))
        pos.append(sim.pos.copy())
        goal.append(sim.goal[..., :3].copy())
    return np.array(pos), np.array(goal), sim


def hover_mission() -> Mission:
    path = MISSIONS / "hover.yaml"
    if path.exists():
        from learn_hil.mission import load_mission

        return load_mission(path)
    return make_mission("hover", [(0.0, 0.0)], [(0.0, 0.0, 0.8)])


@pytest.mark.parametrize("controller_cls", [TrackingController, SBCController])
def test_hover_is_held_within_5_cm(controller_cls):
    pos, goal, _ = fly(hover_mission(), controller_cls(), duration_s=5.0)
    err = np.linalg.norm(pos - goal, axis=-1)[100:]  # after 1 s
    assert err.max() < 0.05, f"hover error {err.max():.3f} m"


def test_straight_line_tracking_error_is_bounded_and_goal_reached():
    mission = make_mission("line", [(-2.0, 0.0)], [(2.0, 0.0, 0.8)])
    pos, goal, sim = fly(mission, TrackingController(), duration_s=sim_duration(mission) + 2.0)
    err = np.linalg.norm(pos - goal, axis=-1)
    assert err.max() < 0.05, f"max tracking error {err.max():.3f} m"
    assert np.linalg.norm(pos[-1, 0, 0] - np.array([2.0, 0.0, 0.8])) < 0.1  # delta of the paper
    assert not sim.collided.any()


def sim_duration(mission: Mission) -> float:
    return Simulator(mission, seed=0).trajectory_duration_s


SWAP = dict(starts=[(-1.5, 0.0), (1.5, 0.0)], goals=[(1.5, 0.0, 0.8), (-1.5, 0.0, 0.8)])


def separation(pos: np.ndarray) -> np.ndarray:
    return np.linalg.norm(pos[:, :, 0] - pos[:, :, 1], axis=-1)  # (T, W)


def test_head_on_swap_collides_without_barrier():
    pos, _, sim = fly([make_mission("swap", **SWAP)] * 2, TrackingController(), duration_s=10.0)
    assert separation(pos).min() < D_S, "plain tracking should fly through the other drone"
    assert sim.qq_collisions.sum() > 0


def test_head_on_swap_with_sbc_keeps_safety_distance_and_both_arrive():
    controller = SBCController()
    pos, _, sim = fly([make_mission("swap", **SWAP)] * 3, controller, duration_s=12.0, seed=1)
    assert separation(pos).min() >= D_S, f"min separation {separation(pos).min():.3f} m < D_s"
    assert sim.qq_collisions.sum() == 0
    assert controller.infeasible_count == 0
    goals = np.array([g for g in SWAP["goals"]])
    assert np.linalg.norm(pos[-1] - goals, axis=-1).max() < 0.1, "both drones should reach their goals"


def test_sbc_goes_around_an_obstacle_that_tracking_hits():
    obstacle = Cylinder(0.0, 0.0, 0.3)
    mission = make_mission("pillar", [(-2.0, 0.05)], [(2.0, 0.05, 0.8)], obstacles=[obstacle])
    duration = sim_duration(mission) + 4.0
    pos_t, _, sim_t = fly(mission, TrackingController(), duration)
    assert sim_t.qo_collisions.sum() > 0
    pos, _, sim = fly(mission, SBCController(), duration)
    horizontal = np.linalg.norm(pos[:, 0, 0, :2], axis=-1)
    assert horizontal.min() >= obstacle.radius_m + D_S / 2 - 0.01, f"closest {horizontal.min():.3f} m"
    assert sim.qo_collisions.sum() == 0
    assert np.linalg.norm(pos[-1, 0, 0] - np.array([2.0, 0.05, 0.8])) < 0.1


def test_per_drone_sbc_with_known_neighbors_keeps_the_swap_safe():
    mission = make_mission("swap", **SWAP)
    sim = Simulator(mission, seed=2)
    drones = [SingleDroneSBC(mission.world.room_size_m, mission.world.obstacles) for _ in range(2)]
    min_sep = np.inf
    while sim.t_s < 10.0:
        thrust = np.zeros((1, 2, 4))
        for i, sbc in enumerate(drones):
            other = 1 - i
            thrust[0, i] = sbc.thrusts(sim.pos[0, i], sim.vel[0, i], sim.rot[0, i], sim.omega[0, i], sim.goal[0, i],
                                       sim.pos[0, other][None], sim.vel[0, other][None])
        sim.step(thrust)
        min_sep = min(min_sep, float(np.linalg.norm(sim.pos[0, 0] - sim.pos[0, 1])))
    assert min_sep >= D_S
    assert sum(d.infeasible_count for d in drones) == 0
    assert not sim.collided.any()


def test_osqp_reference_solver_still_flies_the_swap_and_agrees_with_active_set():
    mission = make_mission("swap", **SWAP)
    pos_osqp, _, sim = fly(mission, SBCController(solver="osqp-batch"), duration_s=8.0, seed=4)
    pos_as, _, _ = fly(mission, SBCController(solver="active-set"), duration_s=8.0, seed=4)
    assert separation(pos_osqp).min() >= D_S
    assert sim.qq_collisions.sum() == 0
    # same noise seed, exact vs eps-1e-4 solver: the flights stay within a few millimetres
    assert np.abs(pos_osqp - pos_as).max() < 0.02
