"""`learn-hil bench ccore`: throughput of the host C core against the torch reference loop."""

from __future__ import annotations

import time

import numpy as np

from learn_hil.onboard import layout


def bench_ccore(n_drones: int = 8, steps: int = 2000, seed: int = 0) -> dict:
    """Drone-steps/s of CorePolicy.step_batch / step_sequence and of OnboardLoop (baseline), same run."""
    from learn_hil.onboard.ccore import CorePolicy
    from learn_hil.onboard.loop import OnboardLoop
    from learn_hil.policy.checkpoint import fresh_actor

    rng = np.random.default_rng(seed)
    actor = fresh_actor(seed, 32)
    core = CorePolicy(n_drones, weights=actor)
    states = rng.normal(size=(steps, n_drones, layout.STATE_DIM)).astype(np.float32)
    goals = rng.normal(size=(steps, n_drones, layout.GOAL_DIM)).astype(np.float32)
    tof = rng.integers(0, 2000, (steps, n_drones, layout.TOF_DIM)).astype(np.int16)
    t0 = time.perf_counter()
    for t in range(steps):
        core.step_batch(states[t], goals[t], 10 * t, tof_mm=tof[t], tof_new=np.full(n_drones, t % 7 == 0))
    c_s = time.perf_counter() - t0
    seq = CorePolicy(1, weights=actor)
    t0 = time.perf_counter()
    seq.step_sequence(0, states[:, 0], goals[:, 0], 10 * np.arange(steps), tof_mm=tof[:, 0],
                      tof_new=np.arange(steps) % 7 == 0)
    seq_s = time.perf_counter() - t0
    loop = OnboardLoop(actor)
    n_ref = min(steps, 200)
    t0 = time.perf_counter()
    for t in range(n_ref):
        if t % 7 == 0:
            loop.set_tof_frame(tof[t, 0])
        loop.step(states[t, 0], goals[t, 0], 10 * t)
    ref_s = time.perf_counter() - t0
    c_rate = steps * n_drones / c_s
    ref_rate = n_ref / ref_s
    return {"n_drones": n_drones, "c_drone_steps_per_s": round(c_rate), "torch_loop_steps_per_s": round(ref_rate),
            "ratio_c_over_torch": round(c_rate / ref_rate, 1),
            "real_time_factor_at_100hz": round(c_rate / (n_drones * layout.CONTROL_RATE_HZ), 1),
            "sequence_steps_per_s": round(steps / seq_s),
            "sequence_real_time_factor_per_drone": round(steps / seq_s / layout.CONTROL_RATE_HZ, 1)}
