"""Run a family as a seeded sweep: parallel trials, resumable JSONL, Markdown + CSV tables.

Files in `out_dir`: `trials.jsonl` (one `run_trial` result per line, appended as trials finish;
a restart skips the keys already there), `table.md` and `table.csv` (the paper's columns, rebuilt
from all trials of this sweep, sorted, so the table is the same whatever order trials ended in).
"""

from __future__ import annotations

import csv
import json
import os
import sys
from pathlib import Path

import numpy as np

from learn_hil.errors import SimulationError
from learn_hil.experiments.registry import Family, controllers_for, get_family
from learn_hil.experiments.trial import KINEMATIC, run_trial, trial_key

RATE_COLUMNS = ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision")
TABLE_COLUMNS = (*RATE_COLUMNS, *KINEMATIC)


def trial_specs(family: Family, *, trials: int, seed: int, controllers: tuple[str, ...], policy: str | None,
                duration_s: float | None) -> list[dict]:
    if trials < 1:
        raise SimulationError(f"--trials must be >= 1, got {trials}")
    return [{"family": family.name, "condition": c.label, "scenario": c.scenario, "params": dict(c.params),
             "controller": ctrl, "seed": int(seed), "trial": k, "policy": policy, "duration_s": duration_s}
            for c in family.conditions for ctrl in controllers for k in range(trials)]


def read_done(path: Path) -> dict[str, dict]:
    """Results already in a JSONL (a torn last line from a killed sweep is ignored)."""
    done: dict[str, dict] = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(r, dict) and "key" in r:
                done[r["key"]] = r
    return done


def _iter_results(specs: list[dict], workers: int, ray_address: str | None):
    if ray_address:
        try:
            import ray
        except ImportError:
            raise SimulationError("--ray needs the optional Ray extra: pip install 'learn-hil[ray]'") from None
        ray.init(address=ray_address, ignore_reinit_error=True)
        remote = ray.remote(run_trial)
        pending = [remote.remote(s) for s in specs]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1, timeout=3600)
            if not ready:
                raise SimulationError(f"--ray {ray_address}: no trial finished within 3600 s")
            yield ray.get(ready[0])
        return
    if workers <= 1 or len(specs) <= 1:
        for s in specs:
            yield run_trial(s)
        return
    from learn_hil.workers import spawn_pool

    with spawn_pool(min(workers, len(specs))) as pool:
        yield from pool.imap_unordered(run_trial, specs)


def _mean_std(values) -> tuple[float, float]:
    v = np.asarray([x for x in values if x is not None], float)
    v = v[np.isfinite(v)]
    return (float(v.mean()), float(v.std())) if len(v) else (float("nan"), float("nan"))


def aggregate(results: list[dict]) -> dict:
    """The paper's columns over trials: rates mean/std over runs, kinematics pooled over quads."""
    row: dict = {"trials": len(results)}
    for col in RATE_COLUMNS:
        row[col], row[col + "_std"] = _mean_std(r["metrics"][col] for r in results)
    for col in KINEMATIC:
        row[col], row[col + "_std"] = _mean_std(v for r in results for v in r["per_quad"][col])
    trav = [r["metrics"].get("traversability") for r in results]
    if any(t is not None for t in trav):
        row["traversability"], row["traversability_std"] = _mean_std(trav)
    return row


def build_rows(family: Family, results: list[dict], n_bins: int = 4) -> list[dict]:
    results = sorted(results, key=lambda r: r["key"])
    rows = []
    if family.bins == "traversability":
        t = np.array([r["metrics"].get("traversability", np.nan) for r in results], float)
        ok = np.isfinite(t)
        if ok.any():
            edges = np.unique(np.quantile(t[ok], np.linspace(0, 1, n_bins + 1)))
            if len(edges) < 2:
                edges = np.array([t[ok].min(), t[ok].max() + 1e-9])
            which = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(edges) - 2)
            for ctrl in sorted({r["controller"] for r in results}):
                for b in range(len(edges) - 1):
                    group = [r for r, w, o in zip(results, which, ok, strict=True) if o and w == b
                             and r["controller"] == ctrl]
                    if group:
                        rows.append({"condition": f"T [{edges[b]:.2f}, {edges[b + 1]:.2f}]", "controller": ctrl,
                                     **aggregate(group)})
        return rows
    for cond in family.conditions:
        for ctrl in sorted({r["controller"] for r in results}, key=lambda c: (c != "learn", c)):
            group = [r for r in results if r["condition"] == cond.label and r["controller"] == ctrl]
            if group:
                rows.append({"condition": cond.label, "controller": ctrl, **aggregate(group)})
    return rows


def _cell(row: dict, col: str) -> str:
    v, s = row.get(col), row.get(col + "_std")
    if v is None or (isinstance(v, float) and np.isnan(v)):
        return "-"
    return f"{v:.3f} ± {s:.3f}" if s is not None and np.isfinite(s) else f"{v:.3f}"


def write_tables(family: Family, rows: list[dict], out_dir: Path, header_notes: list[str]) -> tuple[Path, Path]:
    cols = list(TABLE_COLUMNS) + (["traversability"] if any("traversability" in r for r in rows) else [])
    md = [f"# {family.title}", ""] + [f"> {n}" for n in header_notes] + ([""] if header_notes else [])
    md += ["| condition | controller | trials | " + " | ".join(cols) + " |", "|" + "---|" * (3 + len(cols))]
    for r in rows:
        md.append(f"| {r['condition']} | {r['controller']} | {r['trials']} | "
                  + " | ".join(_cell(r, c) for c in cols) + " |")
    md_path, csv_path = out_dir / "table.md", out_dir / "table.csv"
    md_path.write_text("\n".join(md) + "\n")
    fields = ["condition", "controller", "trials"] + [x for c in cols for x in (c, c + "_std")]
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return md_path, csv_path


def policy_notes(controllers: tuple[str, ...], policy: str | None) -> tuple[list[str], str | None]:
    """Header notes about the LEARN policy (a clear warning when it is a fresh, untrained one)."""
    if "learn" not in controllers:
        return [], None
    from learn_hil.policy.checkpoint import resolve_actor

    _actor, meta, source = resolve_actor(policy)
    h = meta.get("hash")
    if source.startswith("fresh"):
        return [f"WARNING: no trained policy shipped (learn_hil/policies/default.pt missing); the LEARN rows use a "
                f"freshly initialised, untrained actor {source}, hash {h}. They are NOT the paper's policy."], h
    return [f"LEARN policy: {source} (hash {h})"], h


def run_experiment(name: str, *, trials: int = 50, seed: int = 0, controller: str = "both", policy: str | None = None,
                   out_dir: str | Path | None = None, workers: int | None = None, ray_address: str | None = None,
                   duration_s: float | None = None, progress: bool = True) -> dict:
    """Run (or resume) a sweep and write its tables; returns a summary with the rows."""
    family = get_family(name)
    controllers = controllers_for(family, controller)
    out = Path(out_dir) if out_dir is not None else Path("results") / name
    out.mkdir(parents=True, exist_ok=True)
    notes, h = policy_notes(controllers, None if policy is None else str(policy))
    specs = trial_specs(family, trials=trials, seed=seed, controllers=controllers,
                        policy=None if policy is None else str(policy), duration_s=duration_s)
    jsonl = out / "trials.jsonl"
    done = read_done(jsonl)
    todo = [s for s in specs if trial_key(s) not in done]
    workers = os.cpu_count() or 1 if workers is None else int(workers)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(specs), initial=len(specs) - len(todo), desc=name, unit="trial", file=sys.stderr)
    with jsonl.open("a") as f:
        for r in _iter_results(todo, workers, ray_address):
            done[r["key"]] = r
            f.write(json.dumps(r, default=float) + "\n")
            f.flush()
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    wanted = {trial_key(s) for s in specs}
    results = [done[k] for k in sorted(wanted)]
    rows = build_rows(family, results)
    if duration_s is not None:
        notes.append(f"episodes capped at {duration_s} s (not the paper's full runs)")
    md_path, csv_path = write_tables(family, rows, out, notes)
    return {"experiment": name, "title": family.title, "trials": trials, "seed": seed, "controllers": list(controllers),
            "policy_hash": h, "notes": notes, "rows": rows, "resumed": len(specs) - len(todo), "ran": len(todo),
            "out_dir": str(out), "table_md": str(md_path), "table_csv": str(csv_path), "jsonl": str(jsonl)}
