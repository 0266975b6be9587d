"""The left-right mirror used to augment imitation data is a symmetry of the whole closed loop:
a mission flown in a mirror gives the mirrored observations and the permuted expert thrusts."""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from learn_hil.control import SBCController
from learn_hil.mission import Cylinder
from learn_hil.onboard import layout
from learn_hil.onboard.observation import build_observation
from learn_hil.policy.checkpoint import DEFAULT_RECIPE_FILE
from learn_hil.sim.radio import RadioConfig
from learn_hil.sim.simulator import Simulator
from learn_hil.sim.world import make_scenario, mission_obstacles
from learn_hil.train.config import expert_config, load_config
from learn_hil.train.mirror import (
    ACTION_INDEX,
    OBS_INDEX,
    OBS_SIGN,
    TorchMirror,
    mirror_observation,
    mirror_thrusts,
)

SHIPPED_RECIPE = DEFAULT_RECIPE_FILE  # the shipped policy's recipe: its training expert


def mirrored_mission(mission):
    """The mission reflected in the plane y = 0: starts, waypoints, obstacles; yaws negated."""
    def flip(p):
        return (p[0], -p[1], *p[2:])

    fleet = tuple(dataclasses.replace(d, start_m=flip(d.start_m), start_yaw_rad=-d.start_yaw_rad,
                                      waypoints_m=tuple(flip(w) for w in d.waypoints_m),
                                      goal_yaw_rad=None if d.goal_yaw_rad is None else -d.goal_yaw_rad)
                  for d in mission.fleet)
    obstacles = tuple(Cylinder(o.x_m, -o.y_m, o.radius_m) for o in mission_obstacles(mission))
    world = dataclasses.replace(mission.world, obstacles=obstacles, random_obstacles=None)
    return dataclasses.replace(mission, fleet=fleet, world=world, source_text=None)


def fly(mission, steps):
    """(steps, N, 62) observations and (steps, N, 4) expert thrusts of the SBC flying `mission`."""
    sim = Simulator(mission, seed=3, noise=False, radio=RadioConfig(rate_hz=50.0, loss=0.0))
    expert = SBCController(expert_config(load_config(SHIPPED_RECIPE)))  # the shipped policy's training expert
    expert.reset(sim)
    obs, thrusts = [], []
    for _ in range(steps):
        o = sim.observe()
        obs.append(build_observation(o["estimate"], o["goal"], o["neighbor_obs"], o["tof_m"])[0])
        u = expert.act(sim)
        thrusts.append(u[0])
        sim.step(u)
    return np.array(obs), np.array(thrusts)


def test_a_mirrored_flight_sees_the_mirrored_observations_and_flies_the_permuted_thrusts():
    mission = make_scenario("swap-goal", 4, seed=7, density=1.0)
    steps = 800  # 8 s: take-off, then into the obstacle field (ToF down to 0.14 m, plan errors of 0.2 m)
    obs, u = fly(mission, steps)
    obs_m, u_m = fly(mirrored_mission(mission), steps)
    assert np.ptp(obs[..., layout.TOF_SLICE]) > 0.5  # obstacles are in view
    assert np.abs(obs[..., layout.SELF_DIM + 1]).max() > 0.5  # neighbors to the side
    roll = (u[..., 2] + u[..., 3]) - (u[..., 0] + u[..., 1])
    assert np.abs(roll).max() > 1e-3  # the expert rolls
    # the mirror is not the identity on these flights: without it the two differ
    assert np.abs(obs_m - obs).max() > 0.1
    np.testing.assert_allclose(mirror_observation(obs), obs_m, atol=1e-6)
    np.testing.assert_allclose(mirror_thrusts(u), u_m, atol=1e-6)


def test_the_mirror_is_an_involution_that_keeps_a_missing_neighbor():
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(5, layout.OBS_DIM)).astype(np.float32)
    base = layout.SELF_DIM + layout.NEIGHBOR_FEATURES  # the second neighbor is missing
    obs[:, base:base + 3] = layout.NEIGHBOR_PLACEHOLDER_DP_M
    obs[:, base + 3:base + 6] = 0.0
    m = mirror_observation(obs)
    np.testing.assert_array_equal(m[:, base:base + 6], obs[:, base:base + 6])
    assert np.all(m[:, 1] == -obs[:, 1]) and np.all(m[:, 0] == obs[:, 0])
    np.testing.assert_array_equal(mirror_observation(m), obs)
    assert sorted(OBS_INDEX) == list(range(layout.OBS_DIM)) and sorted(ACTION_INDEX) == [0, 1, 2, 3]


def test_the_torch_mirror_matches_numpy():
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(6, layout.OBS_DIM)).astype(np.float32)
    obs[2, layout.SELF_DIM:layout.SELF_DIM + 3] = layout.NEIGHBOR_PLACEHOLDER_DP_M
    y = rng.normal(size=(6, 4)).astype(np.float32)
    mirror = TorchMirror(torch)
    np.testing.assert_array_equal(mirror.observations(torch.from_numpy(obs)).numpy(), mirror_observation(obs))
    np.testing.assert_array_equal(mirror.thrusts(torch.from_numpy(y)).numpy(), mirror_thrusts(y))
    # the signed permutation itself, but a missing neighbor's placeholder kept
    expect = (obs[:, OBS_INDEX] * OBS_SIGN).astype(np.float32)
    expect[2, layout.SELF_DIM + 1] = obs[2, layout.SELF_DIM + 1]
    np.testing.assert_array_equal(mirror_observation(obs), expect)
    out = torch.full((6, layout.OBS_DIM), float("nan"))  # the fit's buffer: written whole, in place
    assert mirror.observations(torch.from_numpy(obs), out=out) is out
    np.testing.assert_array_equal(out.numpy(), expect)
