"""Recordings made in simulation with the onboard loop in charge (tests, benchmarks, demos).

`fly_and_record` flies a mission in the simulator with every drone driven by the onboard policy
loop (`impl="python"`: `OnboardLoop` per drone; `impl="c"`: the C core, all drones in one batch
call) fed exactly as onboard: a ToF frame when the simulator has a new one, the neighbor
observation when the radio delivered one, the estimator state and goal every control step. It
writes what a drone logs (state, goal, neighbor obs fed, ToF, thrust, attention, mode) with
`FlightRecorder`. `perturb` (drone, t_s, actor) switches that drone to another actor from then on,
to make a recording that a replay through the original policy must flag at that drone and time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.onboard import layout


def fly_and_record(mission, actor, path: str | Path, *, duration_s: float = 2.0, seed: int = 0,
                   impl: str = "python", perturb: tuple[int, float, object] | None = None,
                   noise: bool = True) -> Path:
    """Fly `mission` for `duration_s` with `actor` onboard every drone and record it to `path`."""
    from learn_hil.policy.checkpoint import policy_hash
    from learn_hil.sim.simulator import Simulator
    from learn_hil.telemetry import FlightRecorder

    sim = Simulator(mission, seed=seed, noise=noise)
    n = sim.n_drones
    steps = int(round(duration_s / sim.control_dt_s))
    ids = [d.id for d in mission.fleet]
    cols = {k: [] for k in ("t_s", "onboard_ms", "pos_m", "vel_mps", "quat_xyzw", "omega_radps", "tof_mm", "goal",
                            "neighbor_obs", "thrust", "attention", "mode", "step")}
    if impl == "python":
        from learn_hil.onboard.loop import OnboardLoop

        loops = [OnboardLoop(actor) for _ in range(n)]
        other = OnboardLoop(perturb[2]) if perturb is not None else None
    elif impl == "c":
        from learn_hil.onboard.ccore import CorePolicy

        core = CorePolicy(n, weights=actor)
        other_core = CorePolicy(n, weights=perturb[2]) if perturb is not None else None
    else:
        raise ValueError(f"impl must be 'python' or 'c', got {impl!r}")
    for k in range(steps):
        obs = sim.observe()
        est = np.asarray(obs["estimate"][0], np.float32)
        goal = np.asarray(obs["goal"][0], np.float32)
        now_ms = int(round(sim.t_s * 1000))
        tof_new, nbr_new = obs["tof_new"][0], obs["neighbor_new"][0]
        tof_mm, nbr = obs["tof_mm"][0], obs["neighbor_obs"][0]
        thrust = np.empty((n, 4), np.float32)
        att = np.empty((n, 9), np.float32)
        fed = np.empty((n, 12), np.float32)
        mode = np.empty(n, np.uint8)
        if impl == "python":
            for i in range(n):
                targets = [loops[i]] + ([other] if perturb is not None and perturb[0] == ids[i] else [])
                for lp in targets:
                    if tof_new[i] or k == 0:
                        lp.set_tof_frame(tof_mm[i])
                    if nbr_new[i] or k == 0:
                        lp.set_neighbor_obs(nbr[i])
                outs = [lp.step(est[i], goal[i], now_ms) for lp in targets]
                out = outs[-1] if (perturb is not None and perturb[0] == ids[i] and sim.t_s >= perturb[1]) \
                    else outs[0]
                thrust[i], att[i], fed[i], mode[i] = out.thrust, out.attention, out.neighbor_obs, out.mode
        else:
            first = np.full(n, k == 0)
            args = dict(tof_mm=tof_mm, tof_new=tof_new | first, neighbor_obs=nbr, neighbor_new=nbr_new | first)
            thrust, att, fed, mode = core.step_batch(est, goal, now_ms, **args)
            if perturb is not None:
                t2, a2, f2, m2 = other_core.step_batch(est, goal, now_ms, **args)
                if sim.t_s >= perturb[1]:
                    i = ids.index(perturb[0])
                    thrust[i], att[i], fed[i], mode[i] = t2[i], a2[i], f2[i], m2[i]
        for key, val in (("t_s", np.full(n, sim.t_s)), ("onboard_ms", np.full(n, now_ms)), ("pos_m", est[:, 0:3]),
                         ("vel_mps", est[:, 3:6]), ("quat_xyzw", est[:, 6:10]), ("omega_radps", est[:, 10:13]),
                         ("tof_mm", tof_mm), ("goal", goal), ("neighbor_obs", fed), ("thrust", thrust),
                         ("attention", att), ("mode", mode), ("step", np.full(n, k))):
            cols[key].append(np.array(val))
        sim.step(thrust[None].astype(np.float64))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FlightRecorder(path, mission, trajectories=sim.trajectories[0], backend="sim",
                        policy_hash=policy_hash(actor), rrd=False) as rec:
        for i, drone_id in enumerate(ids):
            rec.add_samples(drone_id, {key: np.stack([v[i] for v in vals]) for key, vals in cols.items()})
    return path


def perturbed_actor(actor, scale: float = 0.05, seed: int = 1):
    """A copy of `actor` with its head's output bias shifted (a different policy hash)."""
    import copy

    import torch

    other = copy.deepcopy(actor)
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        other.head2.bias.add_(scale * torch.randn(other.head2.bias.shape, generator=gen))
    return other.eval()


__all__ = ["fly_and_record", "perturbed_actor", "layout"]
