"""The onboard loop reference and the batched torch controller: asynchronous encoders as onboard."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from learn_hil import wire
from learn_hil.onboard.loop import PLACEHOLDER_NEIGHBOR_OBS, OnboardLoop, apply_thrust_offset
from learn_hil.onboard.observation import build_observation, tof_mm_to_m
from learn_hil.policy.checkpoint import fresh_actor
from learn_hil.policy.torch_controller import LearnController


def sync_forward(actor, state, goal, nbr, tof_m):
    """Reference: the full forward on the full observation -> (thrust, attention (9,), raw)."""
    obs = build_observation(state, goal, nbr, tof_m)
    with torch.no_grad():
        raw, att = actor(torch.from_numpy(obs.reshape(-1, 62)))
    raw = raw.numpy().reshape(*obs.shape[:-1], 4)
    return 0.5 * (np.clip(raw, -1, 1) + 1), att.numpy().reshape(*obs.shape[:-1], 9), raw


def random_inputs(rng, n):
    state = rng.normal(size=(n, 13)) * 0.5
    state[:, 6:10] = rng.normal(size=(n, 4))
    goal = rng.normal(size=(n, 13)) * 0.5
    nbr = rng.normal(size=(n, 12)).astype(np.float32) * 2
    tof = rng.uniform(0, 2, size=(n, 32)).astype(np.float32)
    return state, goal, nbr, tof


@pytest.fixture(scope="module")
def actor():
    a = fresh_actor(seed=11, hidden=32)
    rng = np.random.default_rng(5)
    a.set_normalization(rng.normal(size=62) * 0.1, rng.uniform(0.5, 1.5, size=62))
    return a


def test_async_loop_equals_sync_forward_when_every_step_has_new_data(actor):
    rng = np.random.default_rng(0)
    state, goal, nbr, tof = random_inputs(rng, 20)
    loop = OnboardLoop(actor, stale_ms=0)
    for t in range(20):
        loop.set_tof_m(tof[t])
        loop.set_neighbor_obs(nbr[t])
        out = loop.step(state[t], goal[t], now_ms=10 * t)
        thrust, att, _ = sync_forward(actor, state[t], goal[t], nbr[t], tof[t])
        np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
        np.testing.assert_allclose(out.attention, att, atol=1e-6)
        np.testing.assert_array_equal(out.neighbor_obs, nbr[t])
        assert out.mode == wire.MODE_LEARN


def test_async_loop_holds_cached_embeddings_between_new_data(actor):
    rng = np.random.default_rng(1)
    state, goal, nbr, tof = random_inputs(rng, 12)
    loop = OnboardLoop(actor, stale_ms=0)
    current_tof, current_nbr = tof[0], nbr[0]
    for t in range(12):
        if t % 3 == 0:  # ToF at a third of the control rate
            loop.set_tof_m(tof[t])
            current_tof = tof[t]
        if t % 2 == 0:
            loop.set_neighbor_obs(nbr[t])
            current_nbr = nbr[t]
        out = loop.step(state[t], goal[t], now_ms=10 * t)
        thrust, att, _ = sync_forward(actor, state[t], goal[t], current_nbr, current_tof)
        np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
        np.testing.assert_allclose(out.attention, att, atol=1e-6)
        # and it differs from what the newest (unseen) data would give
        if t % 3 != 0:
            stale_thrust, _, _ = sync_forward(actor, state[t], goal[t], current_nbr, tof[t])
            assert not np.allclose(out.thrust, stale_thrust, atol=1e-6)


def test_loop_before_any_frame_uses_max_range_and_placeholder(actor):
    loop = OnboardLoop(actor, stale_ms=0)
    state = np.zeros(13)
    state[9] = 1.0
    out = loop.step(state, np.zeros(13), now_ms=0)
    thrust, _, _ = sync_forward(actor, state, np.zeros(13), PLACEHOLDER_NEIGHBOR_OBS, np.full(32, 2.0))
    np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
    np.testing.assert_array_equal(out.neighbor_obs, np.tile([5, 5, 5, 0, 0, 0], 2))
    assert out.tof_age_ms == 65535


def test_tof_frame_in_millimetres_with_invalid_zones_and_filter(actor):
    mm = np.full(32, 1000, np.int16)
    status = np.full(32, 5)
    status[3] = 0  # invalid zone reads 2.0 m
    loop = OnboardLoop(actor, stale_ms=0, tof_alpha=0.5)
    loop.set_tof_frame(mm, status)
    loop.step(np.r_[np.zeros(9), 1.0, np.zeros(3)], np.zeros(13), 0)
    first = tof_mm_to_m(mm, status)
    assert first[3] == 2.0 and first[0] == pytest.approx(1.0)
    loop.set_tof_frame(np.full(32, 0, np.int16), np.full(32, 9))
    state = np.r_[np.zeros(9), 1.0, np.zeros(3)]
    out = loop.step(state, np.zeros(13), 10)
    expected_tof = 0.5 * first  # alpha * 0 + (1 - alpha) * first
    thrust, _, _ = sync_forward(actor, state, np.zeros(13), PLACEHOLDER_NEIGHBOR_OBS, expected_tof)
    np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)


def test_thrust_offset_and_ablation(actor):
    rng = np.random.default_rng(2)
    state, goal, nbr, tof = random_inputs(rng, 1)
    loop = OnboardLoop(actor, stale_ms=0, thrust_offset=0.1, ablate_neighbors=True)
    loop.set_tof_m(tof[0])
    loop.set_neighbor_obs(nbr[0])
    out = loop.step(state[0], goal[0], 0)
    thrust, _, raw = sync_forward(actor, state[0], goal[0], PLACEHOLDER_NEIGHBOR_OBS, tof[0])
    np.testing.assert_allclose(out.thrust, np.clip(thrust + 0.1, 0, 1), atol=1e-6)
    np.testing.assert_array_equal(out.neighbor_obs, PLACEHOLDER_NEIGHBOR_OBS)
    loop.set_params(ablate_neighbors=False, thrust_offset=0.0)  # un-ablating re-encodes the neighbors
    out = loop.step(state[0], goal[0], 10)
    thrust, _, _ = sync_forward(actor, state[0], goal[0], nbr[0], tof[0])
    np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
    np.testing.assert_allclose(apply_thrust_offset(np.array([2.0, -2.0, 0.0, 0.5]), 0.2), [1.0, 0.2, 0.7, 0.95])


def test_stale_tof_holds_position(actor):
    loop = OnboardLoop(actor, stale_ms=100)
    tof = np.full(32, 1.5, np.float32)
    state = np.r_[[1.0, 2.0, 0.5], [0.3, 0, 0], [0, 0, math.sin(0.2), math.cos(0.2)], np.zeros(3)]
    goal = np.r_[[3.0, 2.0, 0.5], [0.5, 0, 0], np.zeros(6), 0.7]
    loop.set_tof_m(tof)
    assert loop.step(state, goal, 0).mode == wire.MODE_LEARN
    assert loop.step(state, goal, 100).mode == wire.MODE_LEARN
    out = loop.step(state, goal, 150)
    assert out.mode == wire.MODE_STALE_HOLD and out.tof_age_ms == 150
    hold_goal = np.r_[state[0:3], np.zeros(9), 0.7]
    thrust, _, _ = sync_forward(actor, state, hold_goal, PLACEHOLDER_NEIGHBOR_OBS, tof)
    np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
    moved = state.copy()
    moved[0] += 0.2  # the hold point stays where the hold began
    out = loop.step(moved, goal, 160)
    thrust, _, _ = sync_forward(actor, moved, hold_goal, PLACEHOLDER_NEIGHBOR_OBS, tof)
    np.testing.assert_allclose(out.thrust, thrust, atol=1e-6)
    loop.set_tof_m(tof)
    assert loop.step(moved, goal, 170).mode == wire.MODE_LEARN


def test_neighbor_table_path_selects_nearest_and_ages_out(actor):
    loop = OnboardLoop(actor, stale_ms=0, own_id=3)
    state = np.r_[[0.0, 0, 1], [0.1, 0, 0], [0, 0, 0, 1], np.zeros(3)]
    loop.neighbor_update(7, [2.0, 0, 1], [0, 0, 0], now_ms=0)
    loop.neighbor_update(9, [0.5, 0, 1], [0, 0.2, 0], now_ms=0)
    loop.neighbor_update(3, [0.1, 0, 1], [0, 0, 0], now_ms=0)  # own id: ignored
    loop.neighbor_update(8, [-3.0, 0, 1], [0, 0, 0], now_ms=0)
    out = loop.step(state, np.zeros(13), now_ms=10)
    np.testing.assert_allclose(out.neighbor_obs, [0.5, 0, 0, -0.1, 0.2, 0, 2.0, 0, 0, -0.1, 0, 0], atol=1e-6)
    assert out.neighbor_count == 2
    loop.neighbor_update(8, [-3.0, 0, 1], [0, 0, 0], now_ms=400)
    out = loop.step(state, np.zeros(13), now_ms=600)  # 7 and 9 older than 0.5 s: dropped
    np.testing.assert_allclose(out.neighbor_obs, [-3.0, 0, 0, -0.1, 0, 0, 5, 5, 5, 0, 0, 0], atol=1e-6)
    assert out.neighbor_count == 1


class FakeSim:
    """Produces observe() dicts like `Simulator.observe()` with controllable update flags."""

    def __init__(self, w, n, seed=0):
        self.rng = np.random.default_rng(seed)
        self.w, self.n = w, n
        self.obs = None

    def advance(self, p_tof, p_nbr):
        w, n = self.w, self.n
        state, goal, nbr, tof = random_inputs(self.rng, w * n)
        self.obs = {"estimate": state.reshape(w, n, 13), "goal": goal.reshape(w, n, 13),
                    "neighbor_obs": nbr.reshape(w, n, 12), "tof_m": tof.reshape(w, n, 32),
                    "tof_new": self.rng.random((w, n)) < p_tof, "neighbor_new": self.rng.random((w, n)) < p_nbr}

    def observe(self):
        return self.obs


def test_controller_equals_per_drone_onboard_loops(actor):
    w, n = 2, 3
    sim = FakeSim(w, n, seed=3)
    ctrl = LearnController(actor=actor)
    loops = [[OnboardLoop(actor, stale_ms=0) for _ in range(n)] for _ in range(w)]
    ctrl.reset(sim)
    for step in range(8):
        sim.advance(p_tof=0.3, p_nbr=0.5)
        obs = sim.observe()
        thrust = ctrl.act(sim)
        assert thrust.shape == (w, n, 4) and ctrl.last_attention.shape == (w, n, 3, 3)
        for i in range(w):
            for j in range(n):
                loop = loops[i][j]
                if step == 0 or obs["tof_new"][i, j]:
                    loop.set_tof_m(obs["tof_m"][i, j])
                if step == 0 or obs["neighbor_new"][i, j]:
                    loop.set_neighbor_obs(obs["neighbor_obs"][i, j])
                out = loop.step(obs["estimate"][i, j], obs["goal"][i, j], 10 * step)
                np.testing.assert_allclose(thrust[i, j], out.thrust, atol=1e-6)
                np.testing.assert_allclose(ctrl.last_attention[i, j].reshape(-1), out.attention, atol=1e-6)


def test_controller_with_all_flags_equals_batched_forward(actor):
    sim = FakeSim(3, 4, seed=4)
    ctrl = LearnController(actor=actor)
    for _ in range(3):
        sim.advance(p_tof=1.0, p_nbr=1.0)
        o = sim.observe()
        thrust = ctrl.act(sim)
        ref, att, _ = sync_forward(actor, o["estimate"], o["goal"], o["neighbor_obs"], o["tof_m"])
        np.testing.assert_allclose(thrust, ref, atol=1e-6)
        np.testing.assert_allclose(ctrl.last_attention.reshape(3, 4, 9), att, atol=1e-6)
        np.testing.assert_allclose(ctrl.last_observation,
                                   build_observation(o["estimate"], o["goal"], o["neighbor_obs"], o["tof_m"]))


def test_controller_defaults_to_shipped_or_fresh_policy():
    ctrl = LearnController()
    assert ctrl.name == "learn" and len(ctrl.policy_hash) == 8


def test_controller_flies_the_real_simulator_for_a_few_steps():
    import learn_hil.sim.simulator as sim_module
    import learn_hil.sim.world as world
    missions = [world.make_scenario("swap-goal", 2, seed=s) for s in range(2)]
    sim = sim_module.Simulator(missions, seed=0)
    ctrl = LearnController(actor=fresh_actor(0, hidden=16))
    ctrl.reset(sim)
    for _ in range(5):
        thrust = ctrl.act(sim)
        assert thrust.shape == (2, 2, 4) and np.all((thrust >= 0) & (thrust <= 1))
        sim.step(thrust)
    assert np.all(np.isfinite(ctrl.last_observation))
    np.testing.assert_allclose(ctrl.last_attention.sum(-1), 1.0, atol=1e-6)
