"""Round-2 fast paths of the simulator: each must equal the plain computation it replaces."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.onboard.neighbors import NeighborTable, neighbor_observation
from learn_hil.sim import tof
from learn_hil.sim.simulator import GoalCache, Simulator
from learn_hil.sim.world import make_scenario, with_trial_seed


def test_goal_cache_matches_trajectory_batch_goal_across_pieces():
    mission = make_scenario("straight-line", 4, seed=2)
    sim = Simulator([with_trial_seed(mission, k, 2) for k in range(3)], seed=2, tof=False)
    batch = sim.trajectory_batch
    assert np.max(batch.n_pieces) > 1  # piece changes inside chunks are exercised
    dt = sim.control_dt_s
    cache = GoalCache(batch, dt, chunk=7)
    end = cache.end_step + 5
    for k in range(0, end):
        ref = batch.goal(np.full(len(batch.total_s), k * dt))
        assert np.allclose(cache.at(k), ref, rtol=1e-12, atol=1e-12), k
    # the default chunk and the simulator's own goal agree too
    sim.step(np.full((3, 4, 4), 0.5))
    assert np.allclose(sim.goal.reshape(-1, 13), batch.goal(np.full(12, dt)), rtol=1e-12, atol=1e-12)


def test_receive_grouped_equals_receive():
    rng = np.random.default_rng(1)
    g, n = 5, 6
    ids = np.arange(n)
    a, b = NeighborTable(g * n, ids), NeighborTable(g * n, ids)
    for step in range(4):
        mask = (rng.random((g, n, n)) < 0.5) & ~np.eye(n, dtype=bool)[None]
        pos, vel = rng.normal(size=(g, n, 3)), rng.normal(size=(g, n, 3))
        got_a = a.receive(mask.reshape(g * n, n), np.repeat(pos, n, axis=0), np.repeat(vel, n, axis=0), 0.1 * step)
        got_b = b.receive_grouped(mask, pos, vel, 0.1 * step)
        assert np.array_equal(got_a, got_b)
        for f in ("pos", "vel", "heard_s", "valid"):
            assert np.array_equal(getattr(a, f), getattr(b, f)), f


@pytest.mark.parametrize("s", [3, 12, 20])
def test_argmin_selection_equals_sorted_selection(s):
    rng = np.random.default_rng(s)
    b = 200
    self_pos, self_vel = rng.normal(size=(b, 3)), rng.normal(size=(b, 3))
    pos = np.round(rng.normal(size=(b, s, 3)), 1)  # many exact ties in |dp|
    pos[:, 1] = pos[:, 0]
    vel = rng.normal(size=(b, s, 3))
    valid = rng.random((b, s)) < 0.6
    valid[:3] = False
    valid[3:6, :] = False
    valid[3:6, s // 2] = True  # exactly one valid entry
    obs, count = neighbor_observation(self_pos, self_vel, pos, vel, valid, np.arange(s), sorted_ids=True)
    ref_obs, ref_count = neighbor_observation(self_pos, self_vel, pos, vel, valid, np.arange(s), sorted_ids=False)
    assert np.array_equal(obs, ref_obs) and np.array_equal(count, ref_count)
    assert np.all(count[:3] == 0) and np.all(count[3:6] == 1)


def test_tof_culling_equals_all_obstacles():
    rng = np.random.default_rng(4)
    b, o = 40, 30
    origin = rng.uniform(-3.5, 3.5, size=(b, 2))
    yaw = rng.uniform(-np.pi, np.pi, size=b)
    xy = rng.uniform(-4, 4, size=(b, o, 2))
    r = rng.uniform(0.1, 0.4, size=(b, o))
    mask = rng.random((b, o)) < 0.8
    xy[0, 0], mask[0, 0] = origin[0], True  # a drone inside a cylinder reads 0
    half = np.full((b, 2), 4.0)
    culled = tof.cast_rays(origin, yaw, xy, r, mask, half)
    # one drone at a time (too few for the culling) gives the exact reference
    ref = np.concatenate([tof.cast_rays(origin[i:i + 1], yaw[i:i + 1], xy[i:i + 1], r[i:i + 1], mask[i:i + 1],
                                        half[i:i + 1]) for i in range(b)])
    assert np.array_equal(culled, ref)
    assert np.all(culled[0] == 0.0) and np.any(culled < 2.0) and np.any(culled == 2.0)
