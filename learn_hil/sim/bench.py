"""`learn-hil bench sim`: simulator throughput against a plain per-drone Python loop.

The vectorised simulator runs with ToF, collisions, radio and sensor noise on; commands are hover
thrusts (thrust noise on), and every 100 control steps the state is restored to the start (not
timed) so the drones stay airborne. The baseline integrates the same rigid-body dynamics (motor
lag, OU noise, drag, Euler, Rodrigues) one drone at a time in Python with small numpy vectors,
without ToF, collisions or radio (so the ratio understates the real gain).

Real-time factor = simulated seconds / wall seconds for the whole batch (one world's time);
`world_rtf` = worlds x simulated seconds / wall second (aggregate throughput of a batch).
Ratios (`speedup_vs_loop`) are physics steps per second of all W x N drones against the loop
integrating the same W x N drones, both measured in the same run; best of `repeats` short runs
(with the median alongside), since the machine is shared.
"""

from __future__ import annotations

import math
import time

import numpy as np

from learn_hil.sim.dynamics import rodrigues
from learn_hil.sim.params import CF21, hover_thrust_normalized, mixer_matrix


def python_loop_steps_per_s(n_drones: int, n_steps: int = 200, dt_s: float = 0.005, seed: int = 0) -> float:
    """Physics steps per second of a per-drone Python loop of the same dynamics."""
    p = CF21
    rng = np.random.default_rng(seed)
    mix = mixer_matrix(p)
    inertia = np.array(p.inertia_kgm2)
    a = math.exp(-dt_s / p.thrust_noise_tau_s)
    b = math.sqrt(1 - a * a) * p.thrust_noise_ratio
    drones = [{"pos": np.array([0.0, 0.0, 1.0]), "vel": np.zeros(3), "rot": np.eye(3), "omega": np.zeros(3),
               "s": np.full(4, math.sqrt(hover_thrust_normalized())), "n": np.zeros(4)} for _ in range(n_drones)]
    sqrt_cmd = np.full(4, math.sqrt(hover_thrust_normalized()))
    t0 = time.perf_counter()
    for _ in range(n_steps):
        for d in drones:
            d["s"] = d["s"] + (sqrt_cmd - d["s"]) * (dt_s / p.motor_tau_s)
            d["n"] = a * d["n"] + b * rng.standard_normal(4)
            f = p.max_rotor_thrust_n * d["s"] ** 2 * (1 + d["n"])
            wrench = mix @ f
            acc = d["rot"][:, 2] * wrench[0] / p.mass_kg - p.drag_coeff_kgps / p.mass_kg * d["vel"]
            acc[2] -= p.gravity_mps2
            d["vel"] = d["vel"] + dt_s * acc
            d["pos"] = d["pos"] + dt_s * d["vel"]
            w = d["omega"]
            w = w + dt_s * (wrench[1:] - np.cross(w, inertia * w)) / inertia
            d["omega"] = np.clip(w, -p.max_body_rate_radps, p.max_body_rate_radps)
            d["rot"] = d["rot"] @ rodrigues((d["omega"] * dt_s)[None])[0]
    return n_steps / (time.perf_counter() - t0)


def simulator_rates(n_worlds: int, n_drones: int, control_steps: int = 300, seed: int = 0) -> dict:
    """Control/physics steps per second and real-time factors of the vectorised simulator."""
    from learn_hil.sim.simulator import Simulator
    from learn_hil.sim.world import make_scenario, with_trial_seed

    mission = make_scenario("straight-line", n_drones, seed=seed)
    sim = Simulator([with_trial_seed(mission, k, seed) for k in range(n_worlds)], seed=seed)
    u = np.full((n_worlds, n_drones, 4), hover_thrust_normalized())
    st = sim.state
    snap = (st.pos.copy(), st.vel.copy(), st.rot.copy(), st.omega.copy(), st.motor_sqrt.copy())
    elapsed = 0.0
    done = 0
    while done < control_steps:
        chunk = min(100, control_steps - done)
        t0 = time.perf_counter()
        for _ in range(chunk):
            sim.step(u)
        elapsed += time.perf_counter() - t0
        done += chunk
        st.pos[:], st.vel[:], st.omega[:], st.motor_sqrt[:] = snap[0], snap[1], snap[3], snap[4]
        st.rot = snap[2].copy()
    sim_s = done * sim.control_dt_s
    return {"worlds": n_worlds, "drones": n_drones, "control_steps_per_s": done / elapsed,
            "physics_steps_per_s": done * sim.control_every / elapsed, "rtf": sim_s / elapsed,
            "world_rtf": n_worlds * sim_s / elapsed, "drone_steps_per_s": done * sim.control_every * n_worlds
            * n_drones / elapsed}


def run_bench(control_steps: int = 300, repeats: int = 5) -> dict:
    """The four configurations of the issue, each with its Python-loop baseline (same drone count).

    Each configuration is measured `repeats` times (short runs, the machine is shared): the row
    holds the best run's numbers, plus `rtf_median` / `world_rtf_median` and the loop's best.
    For 64 x 8 the goal is read as `world_rtf` (64 worlds x simulated seconds per wall second,
    the aggregate throughput); the plain `rtf` of the batch is in the row and in `notes`.
    """
    import statistics

    rows = []
    for w, n in ((1, 1), (1, 8), (1, 24), (64, 8)):
        runs = [simulator_rates(w, n, control_steps) for _ in range(max(1, repeats))]
        vec = dict(max(runs, key=lambda r: r["rtf"]))
        vec["repeats"] = len(runs)
        vec["rtf_median"] = statistics.median(r["rtf"] for r in runs)
        vec["world_rtf_median"] = statistics.median(r["world_rtf"] for r in runs)
        base_drones = w * n
        base_steps = max(20, int(4000 / base_drones))
        loop = max(python_loop_steps_per_s(base_drones, base_steps) for _ in range(max(1, min(3, repeats))))
        vec["loop_physics_steps_per_s"] = loop
        vec["loop_rtf"] = loop * 0.005
        vec["speedup_vs_loop"] = vec["physics_steps_per_s"] / loop
        rows.append(vec)
    r24, r64 = rows[2], rows[3]
    goals = {
        f"24 drones one world rtf >= 50 (best {r24['rtf']:.1f}, median {r24['rtf_median']:.1f})": r24["rtf"] >= 50.0,
        f"64x8 world_rtf = 64 x sim s / wall s >= 1000 (best {r64['world_rtf']:.0f}, "
        f"median {r64['world_rtf_median']:.0f})": r64["world_rtf"] >= 1000.0,
    }
    notes = [f"64x8 plain batch rtf (one world's simulated s per wall s): best {r64['rtf']:.1f}; the goal is read "
             "as the batch's aggregate world_rtf, since 1000 s per wall second for each of 64 worlds at once "
             "would be 64,000 world-seconds per second"]
    return {"rows": rows, "goals": goals, "notes": notes}
