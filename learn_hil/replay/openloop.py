"""Open-loop replay of a recording through the Python policy and the C core.

`replay_recording(path)` reads the recording (truncated files: as far as they go), finds the
policy that flew (by the recording's policy hash) or uses `policy=CKPT` ("what would this policy
have done"), replays every drone with recorded policy inputs through both implementations and
compares with the recorded thrust and attention (see `learn_hil.replay.compare`).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from learn_hil.errors import LearnHilError, PolicyError
from learn_hil.replay.compare import MATCH_TOL, divergence
from learn_hil.replay.inputs import DroneInputs, drone_inputs, missing_columns

IMPLEMENTATIONS = ("python", "c")


def resolve_policy(recording, policy: str | Path | None = None):
    """(actor, hash, source, matches_recording) for replay.

    With `policy` that checkpoint is used. Otherwise the policy whose hash equals the recording's:
    the mission's checkpoint, the shipped default, or a fresh actor (seed 0; H = 32, 16, 64).
    """
    from learn_hil.policy.checkpoint import default_checkpoint_path, fresh_actor, load_checkpoint, policy_hash

    want = (recording.info.get("policy_hash") or "").strip().lower()
    if policy is not None:
        actor, meta = load_checkpoint(policy)
        h = meta["hash"]
        return actor, h, str(policy), (h == want) if want else None
    candidates: list[tuple[str, object]] = []
    ckpt = getattr(getattr(recording.mission, "policy", None), "checkpoint", None)
    if ckpt:
        candidates.append((str(ckpt), lambda c=ckpt: load_checkpoint(c)[0]))
    default = default_checkpoint_path()
    if default is not None:
        candidates.append((str(default), lambda: load_checkpoint(default)[0]))
    for hidden in (32, 16, 64):
        candidates.append((f"fresh(seed=0, hidden={hidden})", lambda h=hidden: fresh_actor(0, h)))
    tried = []
    for source, make in candidates:
        try:
            actor = make()
        except LearnHilError:
            continue
        h = policy_hash(actor)
        tried.append(f"{source}={h}")
        if not want or h == want:
            return actor, h, source, (h == want) if want else None
    raise PolicyError(f"{recording.path}: flown with policy hash {want!r}, which none of the known policies "
                      f"has ({', '.join(tried)}); pass --policy CKPT")


def recording_params(recording) -> dict:
    """Onboard params recorded in the metadata (defaults: offset 0, filter off, stale 500 ms)."""
    from learn_hil.onboard.loop import DEFAULT_STALE_MS

    info = recording.info

    def num(key, default, cast=float):
        try:
            return cast(info[key]) if key in info and info[key] != "" else default
        except ValueError:
            return default

    return {"thrust_offset": num("thrust_offset", 0.0), "tof_alpha": num("tof_alpha", 1.0),
            "stale_ms": num("stale_ms", DEFAULT_STALE_MS, int)}


def replay_inputs(recording, params: dict) -> tuple[list[DroneInputs], dict[int, str]]:
    """Per-drone inputs of a recording, and {drone: why skipped} for drones replay cannot use."""
    inputs, skipped = [], {}
    for drone_id, cols in sorted(recording.drones.items()):
        miss = missing_columns(cols)
        if miss:
            skipped[drone_id] = f"missing columns {', '.join(miss)}"
            continue
        inputs.append(drone_inputs(drone_id, cols, stale_ms=params["stale_ms"], tof_alpha=params["tof_alpha"],
                                   source=str(recording.path)))
    return inputs, skipped


def replay_recording(path_or_recording, policy: str | Path | None = None, *,
                     implementations: tuple[str, ...] = IMPLEMENTATIONS, top_k: int = 5,
                     tol: float = MATCH_TOL, keep_outputs: bool = False) -> dict:
    """Open-loop replay report (JSON-able dict); see the module docstring."""
    from learn_hil.telemetry import read_recording

    rec = path_or_recording if hasattr(path_or_recording, "drones") else read_recording(path_or_recording)
    for impl in implementations:
        if impl not in IMPLEMENTATIONS:
            raise PolicyError(f"replay implementation {impl!r}: expected one of {', '.join(IMPLEMENTATIONS)}")
    actor, h, source, matches = resolve_policy(rec, policy)
    params = recording_params(rec)
    inputs, skipped = replay_inputs(rec, params)
    report: dict = {
        "recording": str(rec.path), "recovered": bool(rec.recovered), "lost_bytes": int(rec.lost_bytes),
        "recorded_policy_hash": rec.info.get("policy_hash", ""), "policy_hash": h, "policy_source": source,
        "policy_matches_recording": matches, "params": params, "tolerance": tol,
        "duration_s": float(rec.duration_s), "drones": {}, "skipped": {str(k): v for k, v in skipped.items()},
        "timing": {},
    }
    outputs: dict[str, list[dict]] = {}
    if "python" in implementations:
        from learn_hil.replay.policies import replay_python, torch_threads

        t0 = time.perf_counter()
        with torch_threads(1):
            outputs["python"] = [replay_python(actor, i, **params) for i in inputs]
        report["timing"]["python_s"] = time.perf_counter() - t0
    if "c" in implementations and inputs:
        from learn_hil.onboard.ccore import CorePolicy
        from learn_hil.replay.policies import replay_c

        t0 = time.perf_counter()
        outputs["c"] = replay_c(lambda m: CorePolicy(m, weights=actor), inputs, **params)
        report["timing"]["c_s"] = time.perf_counter() - t0
    for d, inp in enumerate(inputs):
        entry: dict = {"samples": len(inp), "dropped_rows": inp.dropped_rows,
                       "t_range_s": [float(inp.t_s[0]), float(inp.t_s[-1])] if len(inp) else None}
        recorded = {"thrust": inp.thrust, "attention": inp.attention}
        for impl, outs in outputs.items():
            div = divergence(inp.t_s, recorded, outs[d], top_k=top_k, tol=tol)
            if inp.mode is not None:
                div["mode_mismatches"] = int(np.sum(outs[d]["mode"] != inp.mode))
            entry[impl] = div
        if "python" in outputs and "c" in outputs:
            cross = divergence(inp.t_s, outputs["python"][d], outputs["c"][d], top_k=3, tol=tol, series_points=0)
            entry["python_vs_c_max_abs"] = cross["max_abs"]
        if keep_outputs:
            entry["outputs"] = {impl: outs[d] for impl, outs in outputs.items()}
        report["drones"][str(inp.drone_id)] = entry
    verdicts = {}
    for impl in implementations:
        if not inputs:  # nothing replayable (e.g. `sim --record` logs no policy inputs)
            verdicts[impl] = {"max_abs": None, "verdict": "no replayable drone"}
            continue
        worst = max((e[impl]["max_abs"] for e in report["drones"].values()), default=0.0)
        verdicts[impl] = {"max_abs": worst, "verdict": "match" if worst <= tol else "diverged"}
    report["verdict"] = verdicts
    report["match"] = bool(verdicts) and all(v["verdict"] == "match" for v in verdicts.values())
    return report
