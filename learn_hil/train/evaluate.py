"""Held-out evaluation: the LEARN policy and the SBC expert on the paper's benchmarks, side by side.

Each scenario is flown as one batch of `trials` worlds (8 drones each by default) built by
`make_scenario(name, drones, seed=seed + k)` with the benchmark defaults (0.5 m/s, 0.8 m,
density 0.5); seeds from `EvaluationConfig.seed` (100000) up are never used in training. Metrics
are the simulator's `flight_metrics` via `run_closed_loop`. `hover_error` flies missions/hover.yaml.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from learn_hil.sim.metrics import COLUMNS

MAIN_COLUMNS = ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision", "distance_m",
                "velocity_mps", "acceleration_mps2", "jerk_mps3")
HOVER_MISSION = Path(__file__).resolve().parents[2] / "missions" / "hover.yaml"


def benchmark_missions(name: str, trials: int, drones: int, seed: int) -> list:
    from learn_hil.sim.world import make_scenario

    if name == "hover":
        from learn_hil.train.rollout import hover_mission

        rng = np.random.default_rng(seed)
        return [hover_mission(drones, rng, seed + k, speed_mps=0.3, height_m=0.8) for k in range(trials)]
    return [make_scenario(name, drones, seed=seed + k) for k in range(trials)]


def evaluate_controller(controller, name: str, *, trials: int, drones: int = 8, seed: int = 100_000,
                        chunk: int = 25) -> dict:
    """Metrics (the paper's columns) of `controller` on `trials` held-out worlds of scenario `name`."""
    from learn_hil.sim.metrics import flight_metrics
    from learn_hil.sim.runner import run_closed_loop

    t0 = time.perf_counter()
    runs = []
    for start in range(0, trials, chunk):
        missions = benchmark_missions(name, min(chunk, trials - start), drones, seed + start)
        runs.append(run_closed_loop(missions, controller, seed=seed + start, with_traversability=False))
    if len(runs) == 1:
        metrics = dict(runs[0].metrics)
    else:
        pos = np.concatenate([r.pos for r in runs])
        goal = np.concatenate([r.goal_final for r in runs])
        qq = np.concatenate([r.qq_collisions for r in runs])
        qo = np.concatenate([r.qo_collisions for r in runs])
        other = np.concatenate([(r.wall_collisions > 0) | r.crashed for r in runs])
        metrics = flight_metrics(pos, goal, qq, qo, float(runs[0].t_s[1] - runs[0].t_s[0]), other_collided=other)
    metrics["wall_s"] = time.perf_counter() - t0
    return metrics


def learn_controller(actor):
    from learn_hil.policy.torch_controller import LearnController

    return LearnController(actor=actor)


def evaluate_policy(actor, scenarios, *, trials: int, drones: int = 8, seed: int = 100_000,
                    with_expert: bool = False) -> dict:
    """{scenario: {"learn": metrics, "sbc": metrics?}} on held-out seeds."""
    from learn_hil.control import SBCController

    out = {}
    for name in scenarios:
        row = {"learn": evaluate_controller(learn_controller(actor), name, trials=trials, drones=drones, seed=seed)}
        if with_expert:
            row["sbc"] = evaluate_controller(SBCController(), name, trials=trials, drones=drones, seed=seed)
        out[name] = row
    return out


def hover_error(actor, mission_path: str | Path = HOVER_MISSION, *, seed: int = 0, hold_s: float = 3.0) -> dict:
    """Fly the hover mission with the policy: final error and max error over the last `hold_s`."""
    from learn_hil.mission import load_mission
    from learn_hil.sim.runner import run_closed_loop

    mission = load_mission(mission_path)
    res = run_closed_loop(mission, learn_controller(actor), seed=seed, with_traversability=False)
    err = np.linalg.norm(res.pos - res.goal_final[:, :, None, :], axis=-1)  # (1, N, T)
    k = max(1, int(round(hold_s / float(res.t_s[1] - res.t_s[0]))))
    return {"final_error_m": float(err[..., -1].max()), "max_error_last_m": float(err[..., -k:].max()),
            "mean_error_last_m": float(err[..., -k:].mean())}


def score(result: dict) -> float:
    """Selection score of an evaluation: mean over scenarios of (quad-level + overall success) / 2."""
    vals = [(row["learn"]["quad_success"] + row["learn"]["overall_success"]) / 2 for row in result.values()]
    return float(np.mean(vals)) if vals else 0.0


def table_markdown(result: dict, *, title: str = "") -> str:
    """The paper's columns as a Markdown table, one LEARN and one SBC row per scenario."""
    result = {k: v for k, v in result.items() if k != "hover"}
    cols = [c for c in MAIN_COLUMNS if c in COLUMNS]
    lines = [f"### {title}" if title else "", "", "| Scenario | Controller | N | " + " | ".join(cols) + " |",
             "|" + "---|" * (len(cols) + 3)]
    for name, row in result.items():
        for ctrl, m in row.items():
            cells = []
            for c in cols:
                v = m.get(c, float("nan"))
                std = m.get(c + "_std")
                cells.append(f"{v:.3f}" if std is None or c.endswith("success") or c in ("incomplete",)
                             else f"{v:.3f} ± {std:.3f}")
            lines.append(f"| {name} | {ctrl.upper()} | {m.get('runs', '?')} | " + " | ".join(cells) + " |")
    return "\n".join(lines).strip() + "\n"


def main(argv: list[str] | None = None) -> None:
    """`python -m learn_hil.train.evaluate [--checkpoint P] [--controllers learn,sbc] [--trials N] --out J`."""
    import argparse
    import json

    import torch

    torch.set_num_threads(1)
    ap = argparse.ArgumentParser(description="held-out evaluation of a policy and/or the SBC expert")
    ap.add_argument("--checkpoint", default=None)
    ap.add_argument("--controllers", default="learn,sbc")
    ap.add_argument("--scenarios", default="straight-line,swap-goal")
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--drones", type=int, default=8)
    ap.add_argument("--seed", type=int, default=100_000)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    from learn_hil.control import SBCController

    result: dict = {}
    actor = None
    if "learn" in args.controllers:
        from learn_hil.policy.checkpoint import resolve_actor

        actor, _meta, _src = resolve_actor(args.checkpoint)
    for name in args.scenarios.split(","):
        row = {}
        for ctrl in args.controllers.split(","):
            c = learn_controller(actor) if ctrl == "learn" else SBCController()
            row[ctrl] = evaluate_controller(c, name, trials=args.trials, drones=args.drones, seed=args.seed)
            print(name, ctrl, {k: round(row[ctrl][k], 3) for k in MAIN_COLUMNS}, flush=True)
        result[name] = row
    if actor is not None:
        result["hover"] = {"learn": hover_error(actor)}
    Path(args.out).write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()


def merge_reports(paths: list[str | Path]) -> dict:
    """Merge evaluation JSONs ({scenario: {controller: metrics}}) written by `main`."""
    import json

    out: dict = {}
    for p in paths:
        for name, row in json.loads(Path(p).read_text()).items():
            out.setdefault(name, {}).update(row)
    return out


def report_markdown(result: dict, *, header: str = "") -> str:
    """The evaluation as Markdown: the paper's table (LEARN vs SBC) plus the hover check."""
    table = {k: v for k, v in result.items() if k != "hover"}
    text = (header + "\n\n" if header else "") + table_markdown(table)
    hov = result.get("hover", {}).get("learn")
    if hov:
        text += (f"\nHover (missions/hover.yaml, LEARN): final error {hov['final_error_m']:.3f} m, max error over the "
                 f"last 3 s {hov['max_error_last_m']:.3f} m.\n")
    return text
