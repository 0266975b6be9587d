"""`learn-hil bench replay`: replay speed through each policy as a multiple of real time.

A recording of `drones` quads flying Straight Line for `duration_s` is made in simulation with
the C core onboard (`learn_hil.replay.synthetic`), then replayed open loop through
    python batched  (`replay_python`, vectorised over all samples of a drone),
    c sequence      (`replay_c`: one `step_sequence` C call per drone segment, segments on
                     worker threads, one per core; the CorePolicy made beforehand, and a row
                     that includes making it),
and, as the baseline of the same run, through the naive per-sample loops (`OnboardLoop.step`,
`CorePolicy.step` one sample at a time) on the first `naive_samples` samples of one drone,
extrapolated per sample. Real-time factor = recorded flight time / wall time for the whole
fleet (a per-drone figure, x drones, is also given). Optionally the wall time of
`experiment straight-line --trials N`.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path


def run_bench(*, drones: int = 8, duration_s: float = 20.0, naive_samples: int = 400,
              experiment_trials: int = 0, workers: int | None = None) -> dict:
    from learn_hil.onboard.ccore import CorePolicy
    from learn_hil.policy.checkpoint import resolve_actor
    from learn_hil.replay.openloop import recording_params, replay_inputs
    from learn_hil.replay.policies import replay_c, replay_c_naive, replay_python, replay_python_naive
    from learn_hil.replay.synthetic import fly_and_record
    from learn_hil.sim.world import make_scenario
    from learn_hil.telemetry import read_recording

    actor, meta, source = resolve_actor(None)
    out: dict = {"policy": source, "policy_hash": meta.get("hash"), "drones": drones, "rows": []}
    with tempfile.TemporaryDirectory() as tmp:
        mission = make_scenario("straight-line", drones, seed=0)
        t0 = time.perf_counter()
        path = fly_and_record(mission, actor, Path(tmp) / "bench.mcap", duration_s=duration_s, impl="c")
        out["record_wall_s"] = time.perf_counter() - t0
        rec = read_recording(path)
        params = recording_params(rec)
        inputs, _ = replay_inputs(rec, params)
        flight_s = float(rec.duration_s)
        samples = sum(len(i) for i in inputs)
        out.update({"flight_s": flight_s, "samples": samples})

        def timed(fn):
            t = time.perf_counter()
            res = fn()
            return time.perf_counter() - t, res

        from learn_hil.replay.policies import torch_threads

        threads = torch_threads(1)
        threads.__enter__()
        replay_python(actor, inputs[0], **params)  # warm-up (first torch calls allocate)
        wall_py, _ = timed(lambda: [replay_python(actor, i, **params) for i in inputs])
        # The C library is built and its weights hashed once (CorePolicy() costs ~20 ms, a one-off
        # per replay like the build): made outside the timing with enough contexts; also timed with.
        pre = CorePolicy(max(64, 2 * drones), weights=actor)

        def factory(m):
            return pre if m <= pre.n_drones else CorePolicy(m, weights=actor)

        replay_c(factory, inputs[:1], **params)  # warm-up (thread pool, page faults)
        wall_c, _ = timed(lambda: replay_c(factory, inputs, **params))
        wall_c_setup, _ = timed(lambda: replay_c(lambda m: CorePolicy(m, weights=actor), inputs, **params))
        sub = inputs[0]
        k = min(naive_samples, len(sub))
        from learn_hil.replay.inputs import DroneInputs

        part = DroneInputs(sub.drone_id, *(getattr(sub, f)[:k] for f in (
            "t_s", "now_ms", "state", "goal", "neighbor_obs", "tof_mm", "tof_new", "neighbor_new", "thrust",
            "attention")), None)
        wall_py_naive, _ = timed(lambda: replay_python_naive(actor, part, **params))
        core1 = CorePolicy(1, weights=actor)
        wall_c_naive, _ = timed(lambda: replay_c_naive(core1, part, **params))
        threads.__exit__(None, None, None)
        per_py_naive = wall_py_naive / k * samples
        per_c_naive = wall_c_naive / k * samples
        for name, wall, base in (("python batched", wall_py, per_py_naive), ("c step_sequence", wall_c, per_c_naive),
                                 ("c step_sequence + CorePolicy()", wall_c_setup, per_c_naive),
                                 ("python naive loop (baseline)", per_py_naive, per_py_naive),
                                 ("c naive loop (baseline)", per_c_naive, per_c_naive)):
            out["rows"].append({"implementation": name, "wall_s": wall, "rtf": flight_s / wall,
                                "rtf_per_drone": flight_s * drones / wall, "speedup_vs_naive": base / wall,
                                "us_per_sample": wall / samples * 1e6})
        out["goals"] = {"python batched >= 100x real time": out["rows"][0]["rtf"] >= 100,
                        "c core >= 1000x real time": out["rows"][1]["rtf"] >= 1000}
        out["naive_measured_on_samples"] = k
    if experiment_trials > 0:
        from learn_hil.experiments import run_experiment

        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_experiment("straight-line", trials=experiment_trials, out_dir=tmp, workers=workers, progress=False)
            out["experiment_straight_line"] = {"trials": experiment_trials, "wall_s": time.perf_counter() - t0,
                                               "workers": workers}
    return out
