"""ONE trial: a pure function of (scenario, seed, controller, params) -> a JSON-able result dict.

The same function runs inline, in a process pool or as a Ray task. Seeds: the world of trial k
of a sweep with seed S is `make_scenario(scenario, n, seed=derive(S, k))`, the same for every
controller and condition of that trial index (paired comparisons); the simulator seed too.
Per-quad values come from THE metric function applied to each quad alone, so tables can pool
quads over trials (mean and std over quads) exactly as `flight_metrics` does over runs.
"""

from __future__ import annotations

import numpy as np

KINEMATIC = ("distance_m", "velocity_mps", "acceleration_mps2", "jerk_mps3")


def derive_seed(seed: int, trial: int) -> int:
    return int(np.random.SeedSequence([int(seed), int(trial)]).generate_state(1)[0] & 0x7FFFFFFF)


def trial_key(spec: dict) -> str:
    """Identity of a trial in a sweep's JSONL (what resume skips)."""
    return f"{spec['family']}|{spec['condition']}|{spec['controller']}|{spec['seed']}|{spec['trial']}"


def make_trial_controller(name: str, policy: str | None):
    import torch

    torch.set_num_threads(1)
    from learn_hil.cli.sim import make_controller

    return make_controller(name, policy)


def run_trial(spec: dict) -> dict:
    """spec: family, condition, scenario, params, controller, seed, trial, policy, duration_s."""
    import time

    from learn_hil.sim.metrics import flight_metrics
    from learn_hil.sim.radio import RadioConfig
    from learn_hil.sim.runner import run_closed_loop
    from learn_hil.sim.world import make_scenario

    t0 = time.perf_counter()
    params = dict(spec.get("params") or {})
    rate = params.pop("radio_rate_hz", None)
    n = params.pop("n_drones", None)
    world_seed = derive_seed(spec["seed"], spec["trial"])
    mission = make_scenario(spec["scenario"], n, seed=world_seed, **params)
    rs = mission.radio
    radio = RadioConfig(rate_hz=float(rate) if rate else rs.neighbor_rate_hz, latency_s=rs.latency_s, loss=rs.loss)
    ctrl = make_trial_controller(spec["controller"], spec.get("policy"))
    res = run_closed_loop(mission, ctrl, seed=world_seed, duration_s=spec.get("duration_s"), radio=radio)
    c_other = (res.wall_collisions > 0) | res.crashed
    dt = float(res.t_s[1] - res.t_s[0])
    per_quad = {k: [] for k in (*KINEMATIC, "success", "qq", "qo", "arrived")}
    err = np.linalg.norm(res.pos[0, :, -1] - res.goal_final[0], axis=1)
    for i in range(res.pos.shape[1]):
        m = flight_metrics(res.pos[:, i:i + 1], res.goal_final[:, i:i + 1], res.qq_collisions[:, i:i + 1],
                           res.qo_collisions[:, i:i + 1], dt, other_collided=c_other[:, i:i + 1])
        for k in KINEMATIC:
            per_quad[k].append(m[k])
        per_quad["success"].append(m["quad_success"])
        per_quad["qq"].append(m["qq_collision"])
        per_quad["qo"].append(m["qo_collision"])
        per_quad["arrived"].append(bool(err[i] <= 0.1))
    return {"key": trial_key(spec), "family": spec["family"], "condition": spec["condition"],
            "scenario": spec["scenario"], "controller": spec["controller"], "seed": spec["seed"],
            "trial": spec["trial"], "world_seed": world_seed, "params": spec.get("params") or {},
            "metrics": res.metrics, "per_quad": per_quad, "policy_hash": getattr(ctrl, "policy_hash", None),
            "duration_s": res.info["duration_s"], "wall_s": time.perf_counter() - t0,
            "qp_infeasible": res.info.get("qp_infeasible")}
