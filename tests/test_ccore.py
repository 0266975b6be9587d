"""The host C core through CorePolicy: observation building, neighbor table, asynchrony, batch."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil import wire
from learn_hil.onboard import layout
from learn_hil.onboard.ccore import CorePolicy
from learn_hil.onboard.neighbors import NeighborTable
from learn_hil.onboard.observation import tof_mm_to_m
from learn_hil.policy.checkpoint import fresh_actor, policy_hash

PLACEHOLDER = np.array([5, 5, 5, 0, 0, 0] * 2, np.float32)


@pytest.fixture(scope="module")
def actor():
    a = fresh_actor(seed=7, hidden=16)
    rng = np.random.default_rng(7)
    a.set_normalization(rng.normal(0, 0.3, 62), rng.uniform(0.5, 2.0, 62))
    return a


@pytest.fixture()
def core(actor):
    return CorePolicy(3, weights=actor)


def _hover():
    state = np.array([0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0], np.float32)
    goal = np.array([0, 0, 1] + [0] * 9 + [0], np.float32)
    return state, goal


def test_hash_shapes_and_ranges(core, actor):
    assert core.policy_hash == policy_hash(actor) and core.hidden == 16
    state, goal = _hover()
    thrust, att, nbr = core.step(0, state, goal, 0)
    assert thrust.shape == (4,) and att.shape == (9,) and nbr.shape == (12,)
    assert np.all((thrust >= 0) & (thrust <= 1))
    np.testing.assert_allclose(att.reshape(3, 3).sum(axis=1), 1.0, atol=1e-6)
    np.testing.assert_array_equal(nbr, PLACEHOLDER)  # nobody heard yet


def test_tof_invalid_zones_negative_and_far_ranges(core):
    mm = np.full(32, 1234, np.int16)
    mm[0], mm[1], mm[2], mm[3] = -40, 2500, 30000, 700
    status = np.full(32, 5, np.uint8)
    status[3] = 4  # invalid: reads max range regardless of the value
    status[4] = 9  # also valid
    status[5] = 0
    core.set_tof_frame(0, mm, status)
    core.step(0, *_hover(), 0)
    tof = core.observation(0)[layout.TOF_SLICE]
    assert tof[0] == 0.0 and tof[1] == 2.0 and tof[2] == 2.0 and tof[3] == 2.0
    assert tof[4] == np.float32(1.234) and tof[5] == 2.0
    np.testing.assert_array_equal(tof, tof_mm_to_m(mm, status))
    # without a status every zone is valid
    core.set_tof_frame(1, mm)
    core.step(1, *_hover(), 0)
    np.testing.assert_array_equal(core.observation(1)[layout.TOF_SLICE], tof_mm_to_m(mm))


def test_tof_filter(core):
    core.set_params(0, tof_alpha=0.25)
    core.set_tof_frame(0, np.full(32, 1000, np.int16))
    core.set_tof_frame(0, np.full(32, 2000, np.int16))
    core.step(0, *_hover(), 0)
    np.testing.assert_allclose(core.observation(0)[layout.TOF_SLICE], 0.25 * 2.0 + 0.75 * 1.0, rtol=1e-6)


def test_neighbor_table_matches_python_table(core):
    rng = np.random.default_rng(3)
    ids = np.array([3, 9, 12, 20, 41])
    for trial in range(200):
        core.reset(0)
        # positions on a 1/1024 m grid: the tie distances below are exact in float32 and float64
        p_self = (np.round(rng.uniform(-3, 3, 3) * 1024) / 1024).astype(np.float32)
        v_self = rng.normal(0, 1, 3).astype(np.float32)
        state = np.concatenate([p_self, v_self, [0, 0, 0, 1], [0, 0, 0]]).astype(np.float32)
        pos = (p_self + rng.uniform(-9, 9, (5, 3))).astype(np.float32)
        if trial % 5 == 0:  # ties in distance go to the lower id
            pos[1] = p_self + np.array([1, 0, 0], np.float32)
            pos[3] = p_self + np.array([0, 1, 0], np.float32)
        vel = rng.normal(0, 3, (5, 3)).astype(np.float32)
        heard = rng.random(5) < 0.7
        heard_ms = 10_000 - rng.integers(0, 800, 5)
        table = NeighborTable(1, ids)
        for s in np.flatnonzero(heard):
            core.neighbor_update(0, int(ids[s]), pos[s], vel[s], int(heard_ms[s]))
            mask = np.zeros((1, 5), bool)
            mask[0, s] = True
            table.receive(mask, pos[None].astype(np.float64), vel[None].astype(np.float64), heard_ms[s] / 1000)
        table.expire(10.0)
        expected, count = table.observation(p_self[None].astype(np.float64), v_self[None].astype(np.float64))
        _t, _a, nbr = core.step(0, state, state, 10_000)
        np.testing.assert_allclose(nbr, expected[0], atol=2e-6, err_msg=f"trial {trial}")
        assert core.neighbor_count(0) == int(count[0])


def test_neighbor_ageing_hold_and_own_id(core):
    state, goal = _hover()
    core.set_self_id(0, 7)
    core.neighbor_update(0, 7, [0.1, 0, 1], [0, 0, 0], 0)  # own broadcast: ignored
    core.neighbor_update(0, 2, [1.0, 0, 1], [0.5, 0, 0], 0)
    _, _, nbr = core.step(0, state, goal, 0)
    np.testing.assert_allclose(nbr[:6], [1, 0, 0, 0.5, 0, 0], atol=1e-6)
    np.testing.assert_array_equal(nbr[6:], PLACEHOLDER[:6])
    # the observation is held between packets even though the drone moved (asynchronous encoder)
    moved = state.copy()
    moved[0] = 0.4
    _, _, nbr2 = core.step(0, moved, goal, 100)
    np.testing.assert_array_equal(nbr2, nbr)
    # 500 ms after the packet it is still valid, at 501 ms it is dropped -> placeholder
    _, _, nbr3 = core.step(0, moved, goal, 500)
    np.testing.assert_array_equal(nbr3, nbr)
    _, _, nbr4 = core.step(0, moved, goal, 501)
    np.testing.assert_array_equal(nbr4, PLACEHOLDER)
    # ablation feeds the placeholder, and un-ablating rebuilds from the table
    core.neighbor_update(0, 2, [1.0, 0, 1], [0, 0, 0], 600)
    core.set_params(0, ablate_neighbors=True)
    _, _, nbr5 = core.step(0, moved, goal, 610)
    np.testing.assert_array_equal(nbr5, PLACEHOLDER)
    core.set_params(0, ablate_neighbors=False)
    _, _, nbr6 = core.step(0, moved, goal, 620)
    np.testing.assert_allclose(nbr6[:3], [0.6, 0, 0], atol=1e-6)


def test_neighbor_clipping(core):
    state, goal = _hover()
    core.neighbor_update(0, 1, [20.0, -20.0, 1.0], [9.0, -9.0, 0.0], 0)
    _, _, nbr = core.step(0, state, goal, 0)
    np.testing.assert_allclose(nbr[:6], [8, -8, 0, 4, -4, 0])


def test_stale_tof_hover_hold_mode(core):
    state, goal = _hover()
    core.set_tof_frame(0, np.full(32, 1500, np.int16))
    core.step(0, state, goal, 0)
    assert core.last_mode == wire.MODE_LEARN
    core.step(0, state, goal, 500)
    assert core.last_mode == wire.MODE_LEARN
    far_goal = goal.copy()
    far_goal[0] = 3.0
    core.step(0, state, far_goal, 501)
    assert core.last_mode == wire.MODE_STALE_HOLD
    # in the hold the goal is the hover point: the self observation has zero position error
    np.testing.assert_allclose(core.observation(0)[0:3], 0.0, atol=1e-7)
    core.set_tof_frame(0, np.full(32, 1500, np.int16))
    core.step(0, state, far_goal, 520)
    assert core.last_mode == wire.MODE_LEARN
    assert core.observation(0)[0] == pytest.approx(-layout.GOAL_POS_ERROR_CLIP_M)  # 3 m back, seen capped at 1 m
    assert core.tof_age_ms(0, 530) == 10


def test_contexts_are_independent_and_batch_equals_single(actor):
    rng = np.random.default_rng(1)
    n = 4
    a, b = CorePolicy(n, weights=actor), CorePolicy(n, weights=actor)
    for t in range(30):
        states = rng.normal(size=(n, 13)).astype(np.float32)
        goals = rng.normal(size=(n, 13)).astype(np.float32)
        tof = rng.integers(0, 2500, (n, 32)).astype(np.int16)
        tof_new = rng.random(n) < 0.3
        nobs = rng.normal(size=(n, 12)).astype(np.float32)
        nnew = rng.random(n) < 0.5
        thrust, att, nbr, modes = a.step_batch(states, goals, 10 * t, tof_mm=tof, tof_new=tof_new,
                                               neighbor_obs=nobs, neighbor_new=nnew)
        for d in range(n):
            if tof_new[d]:
                b.set_tof_frame(d, tof[d])
            if nnew[d]:
                b.set_neighbor_obs(d, nobs[d])
            th, at, nb = b.step(d, states[d], goals[d], 10 * t)
            np.testing.assert_array_equal(thrust[d], th)
            np.testing.assert_array_equal(att[d], at)
            np.testing.assert_array_equal(nbr[d], nb)
    assert modes.dtype == np.uint8


def test_bad_inputs_raise_firmware_error(core):
    from learn_hil.errors import FirmwareError

    with pytest.raises(FirmwareError, match="state13"):
        core.step(0, np.zeros(12), np.zeros(13), 0)
    with pytest.raises(FirmwareError, match="out of range"):
        core.step(5, np.zeros(13), np.zeros(13), 0)
    with pytest.raises(FirmwareError, match="tof_alpha"):
        core.set_params(0, tof_alpha=0.0)


def test_step_sequence_equals_stepwise(actor):
    rng = np.random.default_rng(2)
    t_steps = 40
    states = rng.normal(size=(t_steps, 13)).astype(np.float32)
    goals = rng.normal(size=(t_steps, 13)).astype(np.float32)
    tof = rng.integers(0, 2500, (t_steps, 32)).astype(np.int16)
    tof_new = np.arange(t_steps) % 7 == 0
    now = 10 * np.arange(t_steps)
    seq = CorePolicy(1, weights=actor)
    thrust, att, nbr, modes = seq.step_sequence(0, states, goals, now, tof_mm=tof, tof_new=tof_new)
    one = CorePolicy(1, weights=actor)
    for t in range(t_steps):
        if tof_new[t]:
            one.set_tof_frame(0, tof[t])
        th, at, _nb = one.step(0, states[t], goals[t], int(now[t]))
        np.testing.assert_array_equal(thrust[t], th)
        np.testing.assert_array_equal(att[t], at)
