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

from learn_hil import wire
from learn_hil.errors import LearnHilError, PolicyError
from learn_hil.replay.compare import MATCH_TOL, divergence
from learn_hil.replay.inputs import DroneInputs, drone_inputs, missing_columns

IMPLEMENTATIONS = ("python", "c")


def resolve_policy(recording, policy: str | Path | None = None):
    """(actor, hash, source, matches_recording) for replay.

    With `policy` that checkpoint is used. Otherwise the policy whose hash equals the recording's:
    the mission's checkpoint, the recording's `policy_checkpoint` metadata, the shipped default, or a fresh actor (seed 0; H = 32, 16, 64).
    """
    from learn_hil.policy.checkpoint import default_checkpoint_path, fresh_actor, load_checkpoint, policy_hash

    want = (recording.info.get("policy_hash") or "").strip().lower()
    if policy is not None:
        actor, meta = load_checkpoint(policy)
        h = meta["hash"]
        return actor, h, str(policy), (h == want) if want else None
    candidates: list[tuple[str, object]] = []
    for ckpt in (getattr(getattr(recording.mission, "policy", None), "checkpoint", None),
                 recording.info.get("policy_checkpoint")):
        if ckpt and str(ckpt) not in [c for c, _ in candidates]:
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
            "stale_ms": num("stale_ms", DEFAULT_STALE_MS, lambda v: int(round(float(v))))}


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
    flown_by_policy = False
    for d, inp in enumerate(inputs):
        entry: dict = {"samples": len(inp), "dropped_rows": inp.dropped_rows,
                       "t_range_s": [float(inp.t_s[0]), float(inp.t_s[-1])] if len(inp) else None}
        policy_rows, classic_rows, entry["flown_by"] = split_rows(inp)
        entry["compared_rows"] = int(policy_rows.sum())
        flown_by_policy |= bool(policy_rows.any())
        recorded = {"thrust": inp.thrust, "attention": inp.attention}
        for impl, outs in outputs.items():
            div = divergence(inp.t_s[policy_rows], _rows(recorded, policy_rows), _rows(outs[d], policy_rows),
                             top_k=top_k, tol=tol)
            if inp.mode is not None:
                div["mode_mismatches"] = int(np.sum(outs[d]["mode"][policy_rows] != inp.mode[policy_rows]))
            entry[impl] = div
            if classic_rows.any():  # what the policy would have done where the classical controller flew
                what_if = divergence(inp.t_s[classic_rows], {"thrust": inp.thrust[classic_rows]},
                                     _rows(outs[d], classic_rows), top_k=3, tol=tol,
                                     series_points=50)
                entry.setdefault("policy_vs_classic", {})[impl] = {
                    "rows": int(classic_rows.sum()), "max_abs": what_if["max_abs"],
                    "mean_abs": what_if["thrust"]["mean_abs"] if what_if["thrust"] else None,
                    "largest": what_if["largest"], "series": what_if["series"]}
        if "python" in outputs and "c" in outputs:
            cross = divergence(inp.t_s, outputs["python"][d], outputs["c"][d], top_k=3, tol=tol, series_points=0)
            entry["python_vs_c_max_abs"] = cross["max_abs"]
        if keep_outputs:
            entry["outputs"] = {impl: outs[d] for impl, outs in outputs.items()}
        report["drones"][str(inp.drone_id)] = entry
    report["flown_by_policy"] = flown_by_policy if inputs else None
    verdicts = {}
    for impl in implementations:
        if not inputs:  # nothing replayable (a recording without the policy inputs)
            verdicts[impl] = {"max_abs": None, "verdict": "no replayable drone"}
            continue
        if not flown_by_policy:
            what_if = [e["policy_vs_classic"][impl]["max_abs"] for e in report["drones"].values()
                       if impl in e.get("policy_vs_classic", {})]
            verdicts[impl] = {"max_abs": None, "verdict": "not flown by the policy",
                              "policy_vs_classic_max_abs": max(what_if, default=None)}
            continue
        worst = max((e[impl]["max_abs"] for e in report["drones"].values()), default=0.0)
        verdicts[impl] = {"max_abs": worst, "verdict": "match" if worst <= tol else "diverged"}
    report["verdict"] = verdicts
    report["match"] = bool(verdicts) and all(v["verdict"] == "match" for v in verdicts.values())
    report["summary"] = summary_line(report)
    return report


POLICY_MODES = (wire.MODE_LEARN, wire.MODE_STALE_HOLD)
MODE_NAMES = {wire.MODE_IDLE: "idle", wire.MODE_LEARN: "learn", wire.MODE_CLASSIC: "classic",
              wire.MODE_STALE_HOLD: "stale_hold", wire.MODE_EMERGENCY: "emergency"}


def split_rows(inp: DroneInputs) -> tuple[np.ndarray, np.ndarray, dict[str, int] | None]:
    """(rows the policy flew (n,) bool, rows the classical controller flew (n,) bool, counts by mode).

    From the recorded learnInfo.mode: LEARN and STALE_HOLD rows carry the policy's thrusts (parity
    is checked there), CLASSIC rows the classical controller's (SBC / PID), IDLE and EMERGENCY
    rows motors off. Without a mode column every row is compared.
    """
    n = len(inp)
    if inp.mode is None:
        return np.ones(n, bool), np.zeros(n, bool), None
    counts = {MODE_NAMES.get(int(m), f"mode{int(m)}"): int(c) for m, c in zip(*np.unique(inp.mode, return_counts=True),
                                                                           strict=True)}
    return np.isin(inp.mode, POLICY_MODES), inp.mode == wire.MODE_CLASSIC, counts


def _rows(outs: dict[str, np.ndarray], rows: np.ndarray) -> dict[str, np.ndarray]:
    return {k: v[rows] for k, v in outs.items() if k in ("thrust", "attention")}


def summary_line(report: dict) -> str:
    """One sentence: who flew, and what the replay says."""
    if not report["drones"]:
        return "no replayable drone: the recording lacks the policy inputs (" + \
            "; ".join(f"drone {d}: {why}" for d, why in report["skipped"].items()) + ")"
    counts: dict[str, int] = {}
    for e in report["drones"].values():
        for k, c in (e.get("flown_by") or {}).items():
            counts[k] = counts.get(k, 0) + c
    total = sum(counts.values())
    who = ", ".join(f"{k} {c}/{total} rows" for k, c in sorted(counts.items(), key=lambda kv: -kv[1]))
    if report.get("flown_by_policy") is False:
        worst = max((v.get("policy_vs_classic_max_abs") or 0.0) for v in report["verdict"].values())
        return (f"NOT flown by the policy: learnInfo.mode says {who}; the recorded thrusts came from the classical "
                f"controller (stabilizer.controller / no policy onboard), so there is no parity to check. "
                f"The policy was replayed on the recorded observations anyway: it differs from the classical "
                f"controller's thrusts by up to {worst:.3f} (what-if, not an error).")
    verdict = "MATCH" if report["match"] else "DIVERGED"
    return f"flown by the policy ({who or 'mode not recorded: every row compared'}); parity on those rows: {verdict}"
