"""Parity: the torch policy and the C core (host build, and the Cortex-M4 ELF under unicorn).

Three checks on the same raw inputs (state, goal, neighbor packets, ToF millimetres + status),
so the observation building is covered as well as the network:

1. random: `n_random` independent drones, each with random state/goal (unit quaternions), a
   random neighbor table (ids, positions up to +-10 m so the clips act, receive times of which
   some are older than the timeout) and a random ToF frame with invalid zones. Python side:
   `neighbors.NeighborTable` -> `observation.tof_mm_to_m` -> `build_observation_torch` ->
   `LearnActor.forward`; C side: one fresh context per drone, `learnCoreNeighborUpdate` per
   entry, `learnCoreSetTofFrame`, `learnCoreStep`.
2. sequences: `OnboardLoop` (the Python reference of the onboard loop) and the C core stepped
   side by side at 100 Hz through smooth flights with ToF frames at 15 Hz, neighbor packets at
   50 Hz with dropouts (entries age out), an ablation toggle, a ToF filter, a thrust offset and a
   ToF outage long enough to trigger the stale hover hold: the asynchronous encoder caches.
3. mcu (emulate=True): a few hundred of the random inputs through the ARM ELF under unicorn.

Tolerance: max |difference| <= 1e-5 in thrusts and attention weights.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout

TOLERANCE = 1e-5
NEIGHBOR_SLOTS = 4
SELF_ID = 0


def random_inputs(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Random raw inputs for `n` drones (see module docstring). Arrays have leading dim n."""
    rng = np.random.default_rng(seed)
    f32 = np.float32
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    state = np.concatenate([rng.uniform(-4, 4, (n, 3)), rng.normal(0, 1, (n, 3)), q,
                            rng.normal(0, 2, (n, 3))], axis=1).astype(f32)
    goal = np.concatenate([state[:, 0:3] + rng.normal(0, 0.5, (n, 3)), rng.normal(0, 0.5, (n, 6)),
                           rng.normal(0, 1, (n, 3)), rng.uniform(-np.pi, np.pi, (n, 1))], axis=1).astype(f32)
    now_ms = rng.integers(2000, 100000, n).astype(np.int64)
    nbr_pos = (state[:, None, 0:3] + rng.uniform(-10, 10, (n, NEIGHBOR_SLOTS, 3))).astype(f32)
    nbr_vel = rng.normal(0, 3, (n, NEIGHBOR_SLOTS, 3)).astype(f32)
    heard = rng.random((n, NEIGHBOR_SLOTS)) < 0.75
    age_ms = rng.integers(0, 900, (n, NEIGHBOR_SLOTS))
    tof_mm = rng.integers(-50, 4500, (n, layout.TOF_DIM)).astype(np.int16)
    status = rng.choice(np.array([5, 9, 5, 9, 5, 0, 4, 255], np.uint8), size=(n, layout.TOF_DIM))
    return {"state": state, "goal": goal, "now_ms": now_ms, "nbr_pos": nbr_pos, "nbr_vel": nbr_vel,
            "heard": heard, "heard_ms": now_ms[:, None] - age_ms, "tof_mm": tof_mm, "tof_status": status,
            "nbr_ids": np.arange(1, NEIGHBOR_SLOTS + 1)}


def python_reference(actor, inp: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Torch + the Python neighbor table / observation builder on `random_inputs`."""
    import torch

    from learn_hil.onboard.neighbors import NeighborTable
    from learn_hil.onboard.observation import build_observation_torch, tof_mm_to_m
    from learn_hil.policy.model import thrust_from_raw

    n = inp["state"].shape[0]
    table = NeighborTable(n, inp["nbr_ids"])
    table.pos[:] = inp["nbr_pos"]
    table.vel[:] = inp["nbr_vel"]
    table.heard_s[:] = np.where(inp["heard"], inp["heard_ms"] / 1000.0, -np.inf)
    table.valid[:] = inp["heard"]
    # each drone is evaluated at its own time: expire row by row
    now_s = inp["now_ms"] / 1000.0
    stale = table.valid & (now_s[:, None] - table.heard_s > table.timeout_s + 1e-9)
    table.valid &= ~stale
    nbr_obs, _count = table.observation(inp["state"][:, 0:3].astype(np.float64),
                                        inp["state"][:, 3:6].astype(np.float64),
                                        heading_rad=inp["goal"][:, 12].astype(np.float64))
    tof_m = tof_mm_to_m(inp["tof_mm"], inp["tof_status"])
    with torch.no_grad():
        obs = build_observation_torch(inp["state"], inp["goal"], nbr_obs, tof_m)
        raw, att = actor(obs)
        thrust = thrust_from_raw(raw)
    return {"obs": obs.numpy(), "thrust": thrust.numpy(), "attention": att.reshape(n, 9).numpy()}


def c_random(core, inp: dict[str, np.ndarray], drones: range | None = None) -> dict[str, np.ndarray]:
    """The same inputs through a C core object (CorePolicy, or the unicorn ArmCore) one drone each."""
    n = inp["state"].shape[0]
    drones = range(n) if drones is None else drones
    out = {"obs": [], "thrust": [], "attention": []}
    for i in drones:
        d = i if core.n_drones > 1 else 0
        if core.n_drones == 1:
            core.reset(0)
        core.set_self_id(d, SELF_ID)
        for s in range(NEIGHBOR_SLOTS):
            if inp["heard"][i, s]:
                core.neighbor_update(d, int(inp["nbr_ids"][s]), inp["nbr_pos"][i, s], inp["nbr_vel"][i, s],
                                     int(inp["heard_ms"][i, s]))
        core.set_tof_frame(d, inp["tof_mm"][i], inp["tof_status"][i])
        thrust, att, _nbr = core.step(d, inp["state"][i], inp["goal"][i], int(inp["now_ms"][i]))
        out["thrust"].append(thrust)
        out["attention"].append(att)
        out["obs"].append(core.observation(d))
    return {k: np.asarray(v, np.float32) for k, v in out.items()}


def _max_diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64)))) if a.size else 0.0


def _compare(py: dict, c: dict, rows=slice(None)) -> dict:
    return {"max_abs_thrust": _max_diff(py["thrust"][rows], c["thrust"]),
            "max_abs_attention": _max_diff(py["attention"][rows], c["attention"]),
            "max_abs_observation": _max_diff(py["obs"][rows], c["obs"])}


def run_sequences(actor, core_factory, *, n_seq: int = 4, steps: int = 400, seed: int = 1) -> dict:
    """Step `OnboardLoop` and a C core side by side (see module docstring, check 2)."""
    from learn_hil.onboard.loop import OnboardLoop

    rng = np.random.default_rng(seed)
    worst = {"max_abs_thrust": 0.0, "max_abs_attention": 0.0, "max_abs_neighbor_obs": 0.0}
    modes_seen: set[int] = set()
    n_steps = 0
    nbr_ids = (1, 2, 3)
    for k in range(n_seq):
        core = core_factory()
        core.set_self_id(0, SELF_ID)
        direct = k == n_seq - 1  # the last sequence feeds neighbor observations directly (simulator path)
        loop = OnboardLoop(actor, own_id=SELF_ID)
        alpha = 1.0 if k % 2 == 0 else 0.6
        offset = 0.0 if k < 2 else 0.05
        loop.set_params(tof_alpha=alpha, thrust_offset=offset)
        core.set_params(0, tof_alpha=alpha, thrust_offset=offset)
        center = rng.uniform(-2, 2, 3)
        nbr_phase = rng.uniform(0, 2 * np.pi, len(nbr_ids))
        outage = (int(steps * 0.55), int(steps * 0.55) + 70)  # 0.7 s without ToF frames
        dropout = (int(steps * 0.3), int(steps * 0.3) + 80)  # neighbor 2 silent for 0.8 s
        for t in range(steps):
            now_ms = 1000 + 10 * t
            ts = t * 0.01
            p = center + np.array([np.cos(0.5 * ts), np.sin(0.5 * ts), 1.0 + 0.2 * np.sin(ts)])
            v = np.array([-0.5 * np.sin(0.5 * ts), 0.5 * np.cos(0.5 * ts), 0.2 * np.cos(ts)])
            yaw = 0.3 * np.sin(0.2 * ts)
            q = np.array([0.05 * np.sin(ts), 0.05 * np.cos(1.3 * ts), np.sin(yaw / 2), np.cos(yaw / 2)])
            q /= np.linalg.norm(q)
            state = np.concatenate([p + rng.normal(0, 0.01, 3), v + rng.normal(0, 0.02, 3), q,
                                    rng.normal(0, 0.3, 3)]).astype(np.float32)
            goal = np.concatenate([p + 0.1, v, rng.normal(0, 0.1, 3), np.zeros(3), [yaw + 0.05]]).astype(np.float32)
            if t % 7 == 0 and not outage[0] <= t < outage[1]:  # ~15 Hz
                mm = rng.integers(100, 2600, layout.TOF_DIM).astype(np.int16)
                status = rng.choice(np.array([5, 9, 5, 2], np.uint8), layout.TOF_DIM)
                loop.set_tof_frame(mm, status)
                core.set_tof_frame(0, mm, status)
            if t % 2 == 0:  # 50 Hz packets
                for j, nid in enumerate(nbr_ids):
                    if nid == 2 and dropout[0] <= t < dropout[1]:
                        continue
                    ang = nbr_phase[j] + 0.3 * ts
                    npos = (p + 1.5 * np.array([np.cos(ang), np.sin(ang), 0.1 * j])).astype(np.float32)
                    nvel = (0.45 * np.array([-np.sin(ang), np.cos(ang), 0.0])).astype(np.float32)
                    if direct:
                        continue
                    loop.neighbor_update(nid, npos, nvel, now_ms)
                    core.neighbor_update(0, nid, npos, nvel, now_ms)
            if direct and t % 3 == 0:
                obs12 = rng.normal(0, 1.5, layout.NEIGHBOR_DIM).astype(np.float32)
                loop.set_neighbor_obs(obs12)
                core.set_neighbor_obs(0, obs12)
            if t == steps // 4 or t == steps // 4 + 30:  # ablation on for 0.3 s
                ablate = t == steps // 4
                loop.set_params(ablate_neighbors=ablate)
                core.set_params(0, ablate_neighbors=ablate)
            ref = loop.step(state, goal, now_ms)
            thrust, att, nbr = core.step(0, state, goal, now_ms)
            modes_seen.add(int(ref.mode))
            if getattr(core, "last_mode", ref.mode) != ref.mode:
                raise PolicyError(f"parity sequence {k} step {t}: C mode {core.last_mode} != Python mode {ref.mode}")
            worst["max_abs_thrust"] = max(worst["max_abs_thrust"], _max_diff(ref.thrust, thrust))
            worst["max_abs_attention"] = max(worst["max_abs_attention"], _max_diff(ref.attention, att))
            worst["max_abs_neighbor_obs"] = max(worst["max_abs_neighbor_obs"], _max_diff(ref.neighbor_obs, nbr))
            n_steps += 1
    return {"n_sequences": n_seq, "n_steps": n_steps, "modes_seen": sorted(modes_seen), **worst}


def _passed(section: dict) -> bool:
    return section["max_abs_thrust"] <= TOLERANCE and section["max_abs_attention"] <= TOLERANCE


def run_parity(checkpoint: str | Path | None = None, n_random: int = 10000, sequences: bool = True,
               emulate: bool = False, *, actor=None, n_emulate: int = 300, n_seq: int = 4, seq_steps: int = 400,
               seed: int = 0, json: bool | None = None) -> dict:
    """Compare torch with the host C core (and with emulate=True the Cortex-M4 ELF).

    `checkpoint`: a policy file, or None for the shipped policy (a fresh H = 32 one while none
    is shipped); `actor` overrides it. Returns a dict of max abs differences per check and
    `passed`. With `json` given (CLI use) the result is printed, and a failure raises PolicyError.
    """
    from learn_hil.onboard.ccore import CorePolicy
    from learn_hil.policy.checkpoint import policy_hash, resolve_actor

    if actor is None:
        actor, _meta, source = resolve_actor(checkpoint)
    else:
        source = "actor"
    actor = actor.eval()
    result: dict = {"source": source, "policy_hash": policy_hash(actor), "hidden": actor.hidden,
                    "tolerance": TOLERANCE}
    inp = random_inputs(max(n_random, n_emulate if emulate else 0), seed=seed)
    py = python_reference(actor, inp)
    if n_random > 0:
        core = CorePolicy(n_random, weights=actor)
        if core.policy_hash != result["policy_hash"]:
            raise PolicyError(f"C core reports hash {core.policy_hash}, torch actor hashes to {result['policy_hash']}")
        c = c_random(core, inp, range(n_random))
        result["random"] = {"n": n_random, **_compare(py, c, slice(0, n_random))}
    if sequences:
        result["sequences"] = run_sequences(actor, lambda: CorePolicy(1, weights=actor), n_seq=n_seq,
                                            steps=seq_steps, seed=seed + 1)
    if emulate:
        from learn_hil.firmware.emulate import ArmCore

        arm = ArmCore.for_policy(actor)
        if arm.policy_hash != result["policy_hash"]:
            raise PolicyError(f"ARM core reports hash {arm.policy_hash}, expected {result['policy_hash']}")
        c = c_random(arm, inp, range(n_emulate))
        result["mcu"] = {"n": n_emulate, **_compare(py, c, slice(0, n_emulate))}
    sections = [result[k] for k in ("random", "sequences", "mcu") if k in result]
    result["passed"] = all(_passed(s) for s in sections)
    if json is not None:
        _print(result, json)
        if not result["passed"]:
            raise PolicyError(f"parity failed: a difference exceeds {TOLERANCE} (see above)")
    return result


def _print(result: dict, as_json: bool) -> None:
    from learn_hil.cli._common import print_json, print_table

    if as_json:
        print_json(result)
        return
    print(f"policy {result['source']} hash {result['policy_hash']} H={result['hidden']} "
          f"tolerance {result['tolerance']:g}")
    rows = []
    for key in ("random", "sequences", "mcu"):
        if key in result:
            s = result[key]
            n = s.get("n", s.get("n_steps"))
            rows.append([key, n, f"{s['max_abs_thrust']:.2e}", f"{s['max_abs_attention']:.2e}",
                         "ok" if _passed(s) else "FAIL"])
    print_table(["check", "inputs", "max |d thrust|", "max |d attention|", "result"], rows)
