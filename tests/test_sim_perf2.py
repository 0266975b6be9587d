"""Round-2 fast paths of the simulator: each must equal the plain computation it replaces."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.onboard.neighbors import neighbor_observation, neighbor_observation_into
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


@pytest.mark.parametrize("loss, latency_s", [(0.0, 0.0), (0.3, 0.0), (0.2, 0.03)])
def test_radio_kernel_delivery_equals_the_per_receiver_table_path(loss, latency_s):
    from learn_hil.sim.radio import Radio, RadioConfig

    w, n = 3, 5
    ids = np.tile(np.arange(n) + 2, (w, 1))
    cfg = RadioConfig(rate_hz=35.0, latency_s=latency_s, loss=loss)
    fast, plain = Radio(w, n, ids, cfg, np.random.default_rng(9)), Radio(w, n, ids, cfg, np.random.default_rng(9))
    plain.table.receive = plain.table.receive  # an instance attribute: the wrapped (virtual fleet) path
    rng = np.random.default_rng(1)
    for step in range(120):
        pos, vel = rng.normal(size=(w, n, 3)), rng.normal(size=(w, n, 3))
        got_f = fast.update(0.01 * (step + 1), pos, vel)
        got_p = plain.update(0.01 * (step + 1), pos, vel)
        assert np.array_equal(got_f, got_p), step
        for f in ("pos", "vel", "heard_s", "valid"):
            assert np.array_equal(getattr(fast.table, f), getattr(plain.table, f)), (step, f)
        assert np.array_equal(fast.obs, plain.obs) and np.array_equal(fast.count, plain.count)
    assert fast.sent_total == plain.sent_total > 0 and fast.delivered_total == plain.delivered_total > 0
    if loss == 0:
        assert fast.delivered_total == fast.sent_total * (n - 1)


def _reference_selection(self_pos, self_vel, pos, vel, valid, ids):
    """Rules 4-7 row by row in plain Python: sort the valid entries by (|dp|, id)."""
    out = np.empty((len(valid), 12), dtype=np.float32)
    count = np.zeros(len(valid), dtype=int)
    for b in range(len(valid)):
        row_ids = ids[b] if ids.ndim == 2 else ids
        cand = sorted((float(np.sqrt(np.sum((pos[b, s] - self_pos[b]) ** 2))), int(row_ids[s]), s)
                      for s in range(valid.shape[1]) if valid[b, s])[:2]
        count[b] = len(cand)
        for k in range(2):
            if k < len(cand):
                s = cand[k][2]
                out[b, 6 * k:6 * k + 3] = np.clip(pos[b, s] - self_pos[b], -8.0, 8.0)
                out[b, 6 * k + 3:6 * k + 6] = np.clip(vel[b, s] - self_vel[b], -4.0, 4.0)
            else:
                out[b, 6 * k:6 * k + 6] = (5.0, 5.0, 5.0, 0.0, 0.0, 0.0)
    return out, count


@pytest.mark.parametrize("s", [3, 12, 20])
@pytest.mark.parametrize("ids_kind", ["ascending", "shuffled", "per-row"])
def test_selection_equals_sorting_by_distance_then_id(s, ids_kind):
    rng = np.random.default_rng(s)
    b = 200
    self_pos, self_vel = rng.normal(size=(b, 3)), rng.normal(size=(b, 3)) * 3
    pos = np.round(rng.normal(size=(b, s, 3)) * 4, 1)  # many exact ties in |dp|, some beyond the clip
    pos[:, 1] = pos[:, 0]
    vel = rng.normal(size=(b, s, 3)) * 3
    valid = rng.random((b, s)) < 0.6
    valid[:3] = False
    valid[3:6, :] = False
    valid[3:6, s // 2] = True  # exactly one valid entry
    ids = {"ascending": np.arange(s), "shuffled": rng.permutation(s) + 3,
           "per-row": np.argsort(rng.random((b, s)), axis=1)}[ids_kind]
    obs, count = neighbor_observation(self_pos, self_vel, pos, vel, valid, ids)
    ref_obs, ref_count = _reference_selection(self_pos, self_vel, pos, vel, valid, ids)
    assert np.array_equal(obs, ref_obs) and np.array_equal(count, ref_count)
    assert np.all(count[:3] == 0) and np.all(count[3:6] == 1)
    # in place, selected rows only: the others keep what they held
    held = np.full((b, 12), -7.0, dtype=np.float32)
    held_count = np.full(b, -1, dtype=np.int64)
    select = rng.random(b) < 0.5
    neighbor_observation_into(held, held_count, select, self_pos, self_vel, pos, vel, valid, ids)
    assert np.array_equal(held[select], ref_obs[select]) and np.all(held[~select] == -7.0)
    assert np.array_equal(held_count[select], ref_count[select]) and np.all(held_count[~select] == -1)


def _reference_rays(origin, yaw, xy, r, mask, half):
    """The analytic ray-circle and ray-plane intersections, one drone, one ray at a time."""
    out = np.empty((len(origin), 32))
    for b in range(len(origin)):
        inside = any(mask[b, k] and np.sum((origin[b] - xy[b, k]) ** 2) <= r[b, k] ** 2 for k in range(xy.shape[1]))
        for j, body in enumerate(tof.RAY_YAW_BODY_RAD):
            d = np.array([np.cos(yaw[b] + body), np.sin(yaw[b] + body)])
            best = min((half[b, a] - np.sign(d[a]) * origin[b, a]) / abs(d[a]) for a in range(2))
            for k in range(xy.shape[1]):
                e = xy[b, k] - origin[b]
                proj = d @ e
                disc = proj * proj - e @ e + r[b, k] ** 2
                if mask[b, k] and proj > 0 and disc >= 0:
                    best = min(best, proj - np.sqrt(disc))
            out[b, j] = 0.0 if inside else min(max(best, 0.0), 2.0)
    return out


def test_tof_rays_equal_the_analytic_intersections():
    rng = np.random.default_rng(4)
    b, o = 40, 30
    origin = rng.uniform(-3.5, 3.5, size=(b, 2))
    yaw = rng.uniform(-np.pi, np.pi, size=b)
    xy = rng.uniform(-4, 4, size=(b, o, 2))
    r = rng.uniform(0.1, 0.4, size=(b, o))
    mask = rng.random((b, o)) < 0.8
    xy[0, 0], mask[0, 0] = origin[0], True  # a drone inside a cylinder reads 0
    xy[1, 1], mask[1] = origin[1], False  # ... but not inside an absent slot
    half = np.full((b, 2), 4.0)
    got = tof.cast_rays(origin, yaw, xy, r, mask, half)
    ref = _reference_rays(origin, yaw, xy, r, mask, half)
    assert np.allclose(got, ref, rtol=0, atol=1e-12)
    assert np.all(got[0] == 0.0) and np.any(got[1] > 0) and np.any(got < 2.0) and np.any(got == 2.0)


def test_native_kernels_compile_warning_free(tmp_path):
    from learn_hil.firmware import build as fb
    from learn_hil.native import NATIVE_DIR, SOURCES

    fb.strict_compile(fb.HOST_CC, ["-std=c11", "-O2", "-fPIC", "-ffp-contract=off", *fb.WARNING_FLAGS], list(SOURCES),
                      [NATIVE_DIR], tmp_path)
    assert len(SOURCES) >= 6 and all((tmp_path / (src.stem + ".o")).is_file() for src in SOURCES)


def test_ptr_is_the_arrays_data_address():
    from learn_hil.native import ptr

    a = np.arange(24.0).reshape(4, 6)
    for x in (a, a[1:], a[2], np.zeros(0), np.ones(3, np.float32), np.array(3.0), a.view(np.uint8)):
        assert ptr(x) == x.__array_interface__["data"][0]
    assert ptr(None) is None


def test_kernels_read_converted_copies_of_their_inputs():
    """Inputs that need a copy (float32, strided, a bool mask as ints) give what their contiguous float64 forms give:
    each copy is held until the kernel returns (a temporary freed once its address is taken would be read after
    its memory went to the next copy)."""
    rng = np.random.default_rng(4)
    b, s = 64, 6
    self_pos, self_vel = rng.normal(0, 1, (b, 3)), rng.normal(0, 1, (b, 3))
    nbr_pos, nbr_vel = rng.normal(0, 1, (b, s, 3)), rng.normal(0, 1, (b, s, 3))
    valid, ids = rng.random((b, s)) < 0.7, np.arange(s)
    want = neighbor_observation(self_pos, self_vel, nbr_pos, nbr_vel, valid, ids)
    wide = lambda x: np.repeat(x, 2, axis=-1)[..., ::2]  # noqa: E731 - the same values, strided
    got = neighbor_observation(wide(self_pos), wide(self_vel), wide(nbr_pos), wide(nbr_vel), valid.astype(np.int8),
                               ids.astype(np.int32))
    assert np.array_equal(want[0], got[0]) and np.array_equal(want[1], got[1])
    xy = rng.uniform(-2, 2, (b, 2))
    obstacles, radius = rng.uniform(-3, 3, (b, 5, 2)), rng.uniform(0.1, 0.4, (b, 5))
    mask, half_room = np.ones((b, 5), bool), np.full((b, 2), 4.0)
    yaw = rng.uniform(-3, 3, b)
    want = tof.cast_rays(xy, yaw, obstacles, radius, mask, half_room)
    got = tof.cast_rays(wide(xy), wide(yaw[:, None])[:, 0], wide(obstacles), wide(radius), mask, wide(half_room))
    assert np.array_equal(want, got)
