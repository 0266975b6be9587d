"""Closed-loop replay: re-simulate a recorded flight and compare with what flew (sim-to-real gap).

The recording's mission (world, obstacles, starts) and its recorded trajectories are flown in the
simulator with a chosen controller (learn with any checkpoint, sbc, tracking) for the recorded
duration. Recorded flight time and simulation time are aligned by the trajectory start: the
offset that maps the recorded goal positions onto the trajectory (0 for simulator recordings).
Compared: the paper's metrics of both (THE metric function), final errors, minimum separations
and the path deviation |p_flown(t) - p_sim(t)| per drone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.errors import TelemetryError


def trajectory_offset_s(recording, *, max_rows: int = 400) -> float:
    """Flight time at which the trajectories started (median over moving rows of every drone)."""
    offsets = []
    for drone_id, cols in recording.drones.items():
        tr = recording.trajectories.get(drone_id)
        g, t = cols.get("goal"), cols.get("t_s")
        if tr is None or g is None or len(g) == 0 or not np.isfinite(g).all():
            continue
        moving = np.flatnonzero(np.linalg.norm(g[:, 3:6], axis=1) > 0.05)
        if len(moving) == 0:
            continue
        rows = moving[np.linspace(0, len(moving) - 1, min(max_rows, len(moving))).astype(int)]
        total = float(np.sum(tr.durations_s))
        tau = np.linspace(0, total, max(2, int(total / 0.005) + 1))
        q = np.asarray(tr.evaluate(tau))[:, :3]
        d = np.linalg.norm(g[rows, None, :3].astype(float) - q[None], axis=-1)
        offsets.append(t[rows] - tau[np.argmin(d, axis=1)])
    if not offsets:
        return 0.0
    off = float(np.median(np.concatenate(offsets)))
    return 0.0 if abs(off) < 0.0075 else off


def resimulate(path_or_recording, controller: str = "learn", *, policy: str | Path | None = None, seed: int = 0,
               duration_s: float | None = None) -> dict:
    """Fly the recorded mission again in simulation and compare (JSON-able dict)."""
    from learn_hil.analysis.flight import analyze_recording, drone_goals
    from learn_hil.analysis.geometry import contacts, separations
    from learn_hil.cli.sim import make_controller
    from learn_hil.sim.metrics import flight_metrics
    from learn_hil.sim.runner import run_closed_loop
    from learn_hil.sim.simulator import Simulator
    from learn_hil.telemetry import read_recording
    from learn_hil.trajectory import plan_mission

    rec = path_or_recording if hasattr(path_or_recording, "drones") else read_recording(path_or_recording)
    mission = rec.mission
    if mission is None:
        raise TelemetryError(f"{rec.path}: the recording carries no readable mission (attachment mission.yaml / "
                             "mission.json); closed-loop replay needs its world and starts")
    trajs = dict(rec.trajectories) or plan_mission(mission)
    missing = [d.id for d in mission.fleet if d.id not in trajs]
    if missing:
        planned = plan_mission(mission)
        trajs.update({i: planned[i] for i in missing})
    offset = trajectory_offset_s(rec)
    flown = analyze_recording(rec)
    grid = flown.pop("_grid")
    dur = float(duration_s) if duration_s is not None else max(rec.duration_s - offset, 0.1)
    if controller == "learn" and policy is None and rec.info.get("policy_hash"):
        # by default the policy that flew (found by its hash, as open-loop replay does)
        from learn_hil.policy.torch_controller import LearnController
        from learn_hil.replay.openloop import resolve_policy

        ctrl = LearnController(actor=resolve_policy(rec)[0])
    else:
        ctrl = make_controller(controller, policy)
    sim = Simulator(mission, seed=seed, trajectories=[trajs])
    res = run_closed_loop(mission, ctrl, seed=seed, duration_s=dur, sim=sim, with_traversability=False)
    ids = [d.id for d in mission.fleet]
    sim_pos = res.pos[0]  # (N, T, 3) at sim time res.t_s
    goals = drone_goals(rec, ids)
    qq, qo = contacts(sim_pos, rec.obstacles)
    sim_metrics = flight_metrics(sim_pos[None], goals[None], qq[None], qo[None], float(res.t_s[1] - res.t_s[0]))
    per_drone = {}
    for a, i in enumerate(ids):
        cols = rec.drones.get(i)
        entry: dict = {"sim_final_error_m": float(np.linalg.norm(sim_pos[a, -1] - goals[a]))}
        if cols is not None and cols.get("pos_m") is not None and len(cols["t_s"]):
            t_sim = cols["t_s"] - offset
            ok = (t_sim >= 0) & (t_sim <= res.t_s[-1]) & np.isfinite(cols["pos_m"]).all(axis=1)
            if ok.any():
                p_sim = np.stack([np.interp(t_sim[ok], res.t_s, sim_pos[a, :, c]) for c in range(3)], axis=1)
                dev = np.linalg.norm(cols["pos_m"][ok].astype(float) - p_sim, axis=1)
                k = int(np.argmax(dev))
                entry.update({"path_deviation_mean_m": float(dev.mean()), "path_deviation_max_m": float(dev[k]),
                              "path_deviation_max_t_s": float(cols["t_s"][ok][k]),
                              "path_deviation_final_m": float(dev[-1])})
            entry["flown_final_error_m"] = flown["per_drone"].get(str(i), {}).get("final_error_m")
        per_drone[str(i)] = entry
    gap = {c: (flown["metrics"][c] - sim_metrics[c]) for c in ("quad_success", "overall_success", "qq_collision",
                                                               "qo_collision", "distance_m", "velocity_mps")}
    return {"recording": str(rec.path), "controller": res.controller, "policy": str(policy) if policy else None,
            "seed": seed, "trajectory_offset_s": offset, "duration_s": dur, "recovered": bool(rec.recovered),
            "flown": {"metrics": flown["metrics"], "separations": flown["separations"]},
            "simulated": {"metrics": sim_metrics, "separations": separations(sim_pos, res.t_s, rec.obstacles, ids)},
            "flown_minus_sim": gap, "per_drone": per_drone, "grid_drones": grid.ids}
