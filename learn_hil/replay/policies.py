"""Open-loop replay of one drone's recorded inputs through the two policy implementations.

Python (torch actor), vectorised over all n rows of a drone and exact w.r.t. the onboard loop
(`learn_hil.onboard.loop.OnboardLoop`): e_s is computed for every row; e_o only for the rows that
fed a new ToF frame and e_n only for rows with a new neighbor observation, then forward-filled
(each row uses the embedding of the latest feed at or before it, as the cache does onboard); the
stale-ToF hover hold is reproduced from the frame ages; attention + head run on all rows at once.

C core (`learn_hil.onboard.ccore.CorePolicy`, the code that flies): the drone's timeline is cut
into segments at rows that feed a ToF frame (only as many as there are worker threads); each
segment runs in its own context through ONE `step_sequence` call, segments on parallel threads.
A segment starts with the ToF frame and the
neighbor observation of its first row fed, so its context state equals the sequential one (frame
age 0, hold cleared, same embeddings): exact, and one C call per segment. (With the ToF filter
on, tof_alpha < 1, the filter state carries over frames and the timeline runs as one segment.)
"""

from __future__ import annotations

import contextlib

import numpy as np

from learn_hil import wire
from learn_hil.onboard import layout
from learn_hil.onboard.observation import build_observation, filter_tof, tof_mm_to_m
from learn_hil.replay.inputs import DroneInputs, last_index

CHUNK_ROWS = 65536


@contextlib.contextmanager
def torch_threads(n: int = 1):
    """Run torch with `n` intra-op threads (small matrices: threads only contend), then restore."""
    import torch

    old = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


def filtered_tof_m(inp: DroneInputs, tof_alpha: float = 1.0) -> np.ndarray:
    """(n, 32) metres the policy saw: frames converted, filtered at the feed rows, held between."""
    tof_m = tof_mm_to_m(inp.tof_mm)
    if tof_alpha >= 1.0:
        return tof_m
    feed = np.flatnonzero(inp.tof_new)
    out = tof_m.copy()
    prev = None
    for k in feed:  # the filter is a recurrence over frames (15 Hz: few)
        prev = filter_tof(prev, tof_m[k], tof_alpha)
        out[k] = prev
    return out[last_index(inp.tof_new)]


def effective_goal(inp: DroneInputs, stale_ms: int = 500) -> tuple[np.ndarray, np.ndarray]:
    """(goal (n, 13) after the stale-ToF hover hold, mode (n,) uint8) as the onboard loop computes."""
    n = len(inp)
    feed_ms = inp.now_ms[last_index(inp.tof_new)]
    age = inp.now_ms - feed_ms
    stale = (age > stale_ms) if stale_ms > 0 else np.zeros(n, bool)
    mode = np.where(stale, wire.MODE_STALE_HOLD, wire.MODE_LEARN).astype(np.uint8)
    if not stale.any():
        return inp.goal, mode
    start = stale & ~np.concatenate([[False], stale[:-1]])
    first = last_index(start | (np.arange(n) == 0))
    goal = inp.goal.copy()
    hold = np.zeros((n, layout.GOAL_DIM), np.float32)
    hold[:, 0:3] = inp.state[first, 0:3]
    hold[:, 12] = inp.goal[first, 12]
    goal[stale] = hold[stale]
    return goal, mode


def replay_python(actor, inp: DroneInputs, *, thrust_offset: float = 0.0, tof_alpha: float = 1.0,
                  stale_ms: int = 500) -> dict[str, np.ndarray]:
    """-> {"thrust" (n, 4), "attention" (n, 9), "raw" (n, 4) float32, "mode" (n,) uint8}."""
    import torch

    from learn_hil.onboard.loop import apply_thrust_offset

    n = len(inp)
    tof_m = filtered_tof_m(inp, tof_alpha)
    goal, mode = effective_goal(inp, stale_ms)
    obs_self = build_observation(inp.state, goal, inp.neighbor_obs, tof_m)[:, layout.SELF_SLICE]
    tof_rows = np.flatnonzero(inp.tof_new)
    nbr_rows = np.flatnonzero(inp.neighbor_new)
    tof_slot = np.searchsorted(tof_rows, last_index(inp.tof_new))
    nbr_slot = np.searchsorted(nbr_rows, last_index(inp.neighbor_new))
    raw = np.empty((n, layout.ACTION_DIM), np.float32)
    att = np.empty((n, layout.ATTENTION_DIM), np.float32)
    with torch.no_grad():
        e_o = actor.encode_obstacles(torch.from_numpy(np.ascontiguousarray(tof_m[tof_rows])))
        e_n = actor.encode_neighbors(torch.from_numpy(np.ascontiguousarray(inp.neighbor_obs[nbr_rows])))
        for a in range(0, n, CHUNK_ROWS):
            b = min(n, a + CHUNK_ROWS)
            e_s = actor.encode_self(torch.from_numpy(np.ascontiguousarray(obs_self[a:b])))
            r, A = actor.head(e_s, e_n[torch.from_numpy(nbr_slot[a:b])], e_o[torch.from_numpy(tof_slot[a:b])])
            raw[a:b] = r.numpy()
            att[a:b] = A.reshape(b - a, -1).numpy()
    return {"thrust": apply_thrust_offset(raw, thrust_offset), "attention": att, "raw": raw, "mode": mode}


def replay_python_naive(actor, inp: DroneInputs, *, thrust_offset: float = 0.0, tof_alpha: float = 1.0,
                        stale_ms: int = 500) -> dict[str, np.ndarray]:
    """Baseline: the onboard Python loop, one sample at a time (what `replay_python` must equal)."""
    from learn_hil.onboard.loop import OnboardLoop

    loop = OnboardLoop(actor, thrust_offset=thrust_offset, tof_alpha=tof_alpha, stale_ms=stale_ms)
    n = len(inp)
    thrust = np.empty((n, layout.ACTION_DIM), np.float32)
    att = np.empty((n, layout.ATTENTION_DIM), np.float32)
    mode = np.empty(n, np.uint8)
    for k in range(n):
        if inp.tof_new[k]:
            loop.set_tof_frame(inp.tof_mm[k])
        if inp.neighbor_new[k]:
            loop.set_neighbor_obs(inp.neighbor_obs[k])
        out = loop.step(inp.state[k], inp.goal[k], int(inp.now_ms[k]))
        thrust[k], att[k], mode[k] = out.thrust, out.attention, out.mode
    return {"thrust": thrust, "attention": att, "mode": mode}


def _segments(inp: DroneInputs, target: int, exact_cuts: bool) -> list[tuple[int, int]]:
    """Cut [0, n) into about `target` segments starting at ToF feed rows."""
    n = len(inp)
    if not exact_cuts or target <= 1 or n < 2 * target:
        return [(0, n)]
    feeds = np.flatnonzero(inp.tof_new)
    want = np.linspace(0, n, target, endpoint=False)
    starts = np.unique(feeds[np.clip(np.searchsorted(feeds, want), 0, len(feeds) - 1)])
    starts = np.unique(np.concatenate([[0], starts]))
    ends = np.concatenate([starts[1:], [n]])
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _segment_count(n_drones: int, threads: int) -> int:
    """Segments per drone so that every worker thread has work (1 when drones >= threads)."""
    return max(1, -(-threads // max(n_drones, 1)))


def replay_c(core_factory, inputs: list[DroneInputs], *, thrust_offset: float = 0.0, tof_alpha: float = 1.0,
             stale_ms: int = 500, segments_per_drone: int | None = None,
             threads: int | None = None) -> list[dict[str, np.ndarray]]:
    """Replay every drone through the C core: `core_factory(n_contexts)` -> CorePolicy.

    Each segment runs in its own context through `CorePolicy.step_sequence` (one C call for the
    whole segment, per-row new-frame flags; the first row feeds its ToF frame and neighbor
    observation). Segments run on `threads` worker threads (ctypes releases the GIL during the
    call; default: the CPU count). Returns one dict per drone: thrust (n, 4), attention (n, 9),
    neighbor_obs fed (n, 12), mode (n,).
    """
    import os
    from concurrent.futures import ThreadPoolExecutor

    threads = max(1, int(threads if threads is not None else (os.cpu_count() or 1)))
    per_drone = segments_per_drone if segments_per_drone is not None else _segment_count(len(inputs), threads)
    segs = []  # (drone index, start, end)
    for d, inp in enumerate(inputs):
        for a, b in _segments(inp, per_drone, tof_alpha >= 1.0):
            if b > a:
                segs.append((d, a, b))
    outs = [{"thrust": np.zeros((len(i), layout.ACTION_DIM), np.float32),
             "attention": np.zeros((len(i), layout.ATTENTION_DIM), np.float32),
             "neighbor_obs": np.zeros((len(i), layout.NEIGHBOR_DIM), np.float32),
             "mode": np.zeros(len(i), np.uint8)} for i in inputs]
    if not segs:
        return outs
    core = core_factory(len(segs))

    def run(c: int) -> None:
        d, a, b = segs[c]
        inp = inputs[d]
        core.reset(c)
        core.set_params(c, thrust_offset=thrust_offset, tof_alpha=tof_alpha, stale_ms=stale_ms)
        tof_new = inp.tof_new[a:b].copy()
        nbr_new = inp.neighbor_new[a:b].copy()
        tof_new[0] = nbr_new[0] = True
        res = core.step_sequence(c, inp.state[a:b], inp.goal[a:b], inp.now_ms[a:b], tof_mm=inp.tof_mm[a:b],
                                 tof_new=tof_new, neighbor_obs=inp.neighbor_obs[a:b], neighbor_new=nbr_new)
        for key, val in zip(("thrust", "attention", "neighbor_obs", "mode"), res, strict=True):
            outs[d][key][a:b] = val

    if threads == 1 or len(segs) == 1:
        for c in range(len(segs)):
            run(c)
    else:
        with ThreadPoolExecutor(min(threads, len(segs))) as pool:
            list(pool.map(run, range(len(segs))))
    return outs


def replay_c_naive(core, inp: DroneInputs, *, thrust_offset: float = 0.0, tof_alpha: float = 1.0,
                   stale_ms: int = 500) -> dict[str, np.ndarray]:
    """Baseline: one `CorePolicy.step` per sample through context 0 of `core`."""
    core.reset(0)
    core.set_params(0, thrust_offset=thrust_offset, tof_alpha=tof_alpha, stale_ms=stale_ms)
    n = len(inp)
    thrust = np.empty((n, layout.ACTION_DIM), np.float32)
    att = np.empty((n, layout.ATTENTION_DIM), np.float32)
    for k in range(n):
        if inp.tof_new[k]:
            core.set_tof_frame(0, inp.tof_mm[k])
        if inp.neighbor_new[k]:
            core.set_neighbor_obs(0, inp.neighbor_obs[k])
        thrust[k], att[k], _ = core.step(0, inp.state[k], inp.goal[k], int(inp.now_ms[k]))
    return {"thrust": thrust, "attention": att}
