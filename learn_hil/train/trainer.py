"""The training run: stage 1 (DAgger), optional stage 2 (PPO), checkpoints, evaluation, curves.

Output directory layout::

    out/config.yaml           the resolved config (with the seed actually used)
    out/curves.csv            one row per iteration (losses, rollout stats, held-out metrics)
    out/ckpt_XXX.pt           checkpoint of every iteration (stage 1: dagger_XXX, stage 2: ppo_XXX)
    out/best.pt               the checkpoint with the best held-out score so far
    out/average.pt            with dagger.average_from = K: the mean weights of dagger_K .. the last
                              (with dagger.average_epochs: of every fitting epoch of those, out/epochs/)
    out/summary.json          history, best iteration and its evaluation

Warm start: with `init_checkpoint` the actor starts from that checkpoint (its path and hash go
into every checkpoint's meta as init_checkpoint / init_hash). Selection of best.pt: the highest
held-out score among the evaluated checkpoints whose hover final error is <= HOVER_LIMIT_M
(or the smaller `evaluation.hover_select_m`)
(a checkpoint that fails the hover check is only chosen while no other was evaluated).
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Callable
from pathlib import Path

from learn_hil.train.config import TrainConfig

HOVER_LIMIT_M = 0.1


class CurveLog:
    """Appends iteration records to a CSV (the header grows as new keys appear)."""

    def __init__(self, path: Path):
        self.path = path
        self.rows: list[dict] = []

    def add(self, record: dict) -> None:
        self.rows.append({k: v for k, v in record.items() if isinstance(v, (int, float, str, bool))})
        keys: list[str] = []
        for row in self.rows:
            keys += [k for k in row if k not in keys]
        with self.path.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=keys)
            writer.writeheader()
            writer.writerows(self.rows)


def flat_eval(result: dict) -> dict:
    out = {}
    for name, row in result.items():
        key = name.replace("-", "_")
        for col in ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision"):
            out[f"eval_{key}_{col}"] = row["learn"][col]
    return out


def train(cfg: TrainConfig, out_dir: str | Path, *, device: str | None = None,
          progress: Callable[[str, dict], None] | None = None, max_steps: int | None = None,
          evaluate: bool = True, workers: int = 1, fit_threads: int | None = None, dataset=None,
          optimizer_state: dict | None = None) -> dict:
    """Run the configured stages; returns the summary dict (also written to out/summary.json, all but its
    `dataset`, the DAgger aggregate the run ended with, and `optimizer_state`, its optimiser's state at the end).
    `dataset` (`dagger.Dataset`): start with those samples (a chain's `carry_dataset`); summary["carried_samples"]
    says how many it kept under this recipe's caps. `optimizer_state`: start DAgger's optimiser from it (a chain's
    `carry_optimizer`).
    `workers` > 1: each DAgger iteration's rollout batches fly in that many processes at once (same samples).
    `fit_threads`: torch threads of the fitting step (default `dagger.FIT_THREADS`; the weights depend on it).

    progress(event, record) is called with event "batch" (a rollout finished) and "iteration".
    """
    import torch

    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint
    from learn_hil.train.dagger import FIT_THREADS, run_dagger
    from learn_hil.train.evaluate import evaluate_policy, hover_error, score
    from learn_hil.train.rollout import rollout_pool

    torch.set_num_threads(1)  # tiny networks: one thread is fastest (and the cores are shared)
    torch.manual_seed(cfg.seed)
    device = device or cfg.device
    if device == "cuda" and not torch.cuda.is_available():
        from learn_hil.train.config import TrainConfigError

        raise TrainConfigError("device: cuda requested but torch sees no CUDA device")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(cfg.to_yaml())
    curves = CurveLog(out / "curves.csv")
    init_meta: dict = {}
    if cfg.init_checkpoint is not None:
        from learn_hil.policy.checkpoint import load_checkpoint
        from learn_hil.train.config import TrainConfigError, resolve_init_checkpoint

        init_path = resolve_init_checkpoint(cfg)
        actor, ck_meta = load_checkpoint(init_path)
        if cfg.init_checkpoint_hash is not None and ck_meta["hash"] != cfg.init_checkpoint_hash:
            raise TrainConfigError(f"{cfg.source_path}: init_checkpoint_hash: {init_path} has hash {ck_meta['hash']}, "
                                   f"expected {cfg.init_checkpoint_hash}")
        if actor.hidden != cfg.hidden:
            raise TrainConfigError(f"{cfg.source_path}: hidden: {cfg.hidden} but {init_path} has {actor.hidden}")
        init_meta = {"init_checkpoint": str(cfg.init_checkpoint), "init_hash": ck_meta["hash"]}
        actor = actor.to(device)
    else:
        actor = fresh_actor(seed=cfg.seed, hidden=cfg.hidden).to(device)
    best = {"score": -1.0, "iteration": None, "path": None, "eval": None, "hover_ok": False}
    t0 = time.perf_counter()
    e = cfg.evaluation

    def checkpoint_and_eval(record: dict, name: str, last: bool) -> None:
        ck_path = out / f"{name}.pt"
        meta = {"seed": cfg.seed, "config": cfg.to_dict(), "stage": record["stage"], "iteration": record["iteration"],
                "loss": record.get("loss"), **init_meta}
        record["hash"] = save_checkpoint(ck_path, actor.to("cpu"), meta=meta)
        actor.to(device)
        if evaluate and (record["iteration"] % e.every == 0 or last):
            t_e = time.perf_counter()
            res = evaluate_policy(actor.to("cpu"), e.scenarios, trials=e.worlds, drones=e.drones, seed=e.seed)
            hov = hover_error(actor)
            actor.to(device)
            s = score(res)
            record.update(flat_eval(res))
            record.update({"eval_score": s, "hover_max_error_m": hov["max_error_last_m"],
                           "eval_s": time.perf_counter() - t_e})
            hover_ok = hov["final_error_m"] <= min(HOVER_LIMIT_M, e.hover_select_m)
            record["hover_final_error_m"] = hov["final_error_m"]
            better = (hover_ok and not best["hover_ok"]) or (hover_ok == best["hover_ok"] and s > best["score"])
            if better:
                best.update(score=s, iteration=f"{record['stage']}:{record['iteration']}", path=str(ck_path),
                            eval=res, hover=hov, hover_ok=hover_ok)
                save_checkpoint(out / "best.pt", actor.to("cpu"), meta={**meta, "eval_score": s})
                actor.to(device)
        record["elapsed_total_s"] = time.perf_counter() - t0
        curves.add(record)
        if progress is not None:
            progress("iteration", record)

    def on_dagger_iteration(record: dict) -> None:
        checkpoint_and_eval(record, f"dagger_{record['iteration']:03d}", record["iteration"] == cfg.dagger.iterations - 1)

    def on_batch(stats: dict) -> None:
        if progress is not None:
            progress("batch", stats)

    def on_epoch(iteration: int, epoch: int) -> None:
        if iteration >= cfg.dagger.average_from:
            save_checkpoint(epoch_path(out, iteration, epoch), actor.to("cpu"),
                            meta={"seed": cfg.seed, "stage": "dagger-epoch", "iteration": iteration, "epoch": epoch,
                                  **init_meta})
            actor.to(device)

    summary: dict = {"config": cfg.to_dict(), "fit_threads": fit_threads or FIT_THREADS}
    pool = rollout_pool(min(workers, cfg.dagger.batches_per_iteration))
    try:
        stage1 = run_dagger(cfg, actor, device=device, on_iteration=on_dagger_iteration, on_batch=on_batch,
                            max_steps=max_steps, warm=cfg.init_checkpoint is not None,
                            on_epoch=on_epoch if cfg.dagger.average_epochs else None, pool=pool,
                            fit_threads=summary["fit_threads"], dataset=dataset, optimizer_state=optimizer_state)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    summary["dagger"] = stage1["history"]
    summary["carried_samples"] = stage1["carried_samples"]
    if cfg.dagger.average_from is not None:
        summary["average"] = write_average(cfg, out, init_meta, evaluate)
    if cfg.ppo.enabled:
        from learn_hil.train.ppo import run_ppo

        def on_ppo_iteration(record: dict) -> None:
            checkpoint_and_eval(record, f"ppo_{record['iteration']:03d}", record["iteration"] == cfg.ppo.iterations - 1)

        summary["ppo"] = run_ppo(cfg, actor, device=device, on_iteration=on_ppo_iteration, max_steps=max_steps,
                                 stage1_data=stage1["dataset"])["history"]
    if best["path"] is None:  # evaluation off: the last checkpoint is the result
        last = sorted(out.glob("*_[0-9][0-9][0-9].pt"))[-1]
        best.update(path=str(last))
        (out / "best.pt").write_bytes(last.read_bytes())
    summary["best"] = {k: v for k, v in best.items()}
    summary["train_s"] = time.perf_counter() - t0
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    summary["dataset"] = stage1["dataset"]
    summary["optimizer_state"] = stage1["optimizer_state"]
    return summary


def write_average(cfg: TrainConfig, out: Path, init_meta: dict, evaluate: bool) -> dict:
    """out/average.pt from the DAgger checkpoints of iterations >= dagger.average_from; evaluated like
    the others (held-out score and hover) when `evaluate`. Returns its summary record."""
    from learn_hil.policy.checkpoint import save_checkpoint
    from learn_hil.train.averaging import average_actor
    from learn_hil.train.evaluate import evaluate_policy, hover_error, score

    its = range(cfg.dagger.average_from, cfg.dagger.iterations)
    if cfg.dagger.average_epochs:
        paths = [epoch_path(out, i, e) for i in its for e in range(cfg.dagger.epochs)]
    else:
        paths = [out / f"dagger_{i:03d}.pt" for i in its]
    mean_actor = average_actor(paths)
    meta = {"seed": cfg.seed, "config": cfg.to_dict(), "stage": "dagger-average",
            "averaged_iterations": list(its), **init_meta}
    record = {"path": str(out / "average.pt"), "iterations": list(its), "snapshots": len(paths),
              "hash": save_checkpoint(out / "average.pt", mean_actor, meta=meta)}
    if evaluate:
        e = cfg.evaluation
        res = evaluate_policy(mean_actor, e.scenarios, trials=e.worlds, drones=e.drones, seed=e.seed)
        record.update(eval=res, eval_score=score(res), hover=hover_error(mean_actor))
    return record


def epoch_path(out: Path, iteration: int, epoch: int) -> Path:
    return out / "epochs" / f"dagger_{iteration:03d}_e{epoch:02d}.pt"


def default_workers() -> int:
    """Rollout processes by default: one per core (`train` uses at most one per rollout batch of an iteration)."""
    import os

    return max(1, os.cpu_count() or 1)

