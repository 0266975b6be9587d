"""`learn-hil train CONFIG`: train a LEARN policy (DAgger imitation of the SBC, optional PPO)."""

from __future__ import annotations

import json as json_lib
import sys
from pathlib import Path

import typer

from learn_hil.cli._common import print_json


def _fmt(record: dict) -> str:
    keys = (("loss", "loss", ".4f"), ("beta", "beta", ".2f"), ("dataset", "data", "d"),
            ("samples_per_s", "smp/s", ".0f"), ("eval_straight_line_quad_success", "SL", ".2f"),
            ("eval_swap_goal_quad_success", "SG", ".2f"), ("hover_max_error_m", "hov_m", ".3f"),
            ("reward", "R", ".3f"))
    parts = []
    for key, short, f in keys:
        if key in record and record[key] is not None:
            parts.append(f"{short}={format(record[key], f)}")
    return " ".join(parts)


def _iterations(cfg) -> int:
    """The progress bar's length for one recipe: its DAgger and PPO iterations."""
    return cfg.dagger.iterations + (cfg.ppo.iterations if cfg.ppo.enabled else 0)


def _show(bar, event: str, record: dict, label: str = "") -> None:
    """One `train` progress event on the bar: a rollout's speed, or an iteration's line (`label` names a chain's leg)."""
    if event == "batch":
        bar.set_postfix_str(f"{label}rollout {record['kind']} {record['drone_steps_per_s']:.0f} drone-steps/s")
        return
    bar.update(1)
    bar.set_postfix_str(f"{label}{record['stage']} {_fmt(record)}")
    bar.write(f"[{label}{record['stage']} {record['iteration']:3d}] {_fmt(record)} "
              f"t={record.get('elapsed_total_s', 0):.0f}s")


def _same_as_recipe(record: dict) -> str:
    """A chain leg's or soup member's start, against the warm start its recipe names."""
    return {True: " (the recipe's warm start, bit for bit)",
            False: f" (its recipe names {record.get('recipe_start_hash')})"}.get(record.get("same_as_recipe"), "")


def _train_parts(run, configs: list, *, part: str, desc: str, out: Path, json: bool, interrupted) -> dict:
    """`run(progress)` (`train_chain` or `train_soup`) under one progress bar over its parts' recipes `configs`
    (`part` names one: leg, member); Ctrl-C prints what `interrupted()` says and exits 130."""
    from tqdm import tqdm

    bar = tqdm(total=sum(map(_iterations, configs)), desc=desc, unit="it", disable=json, dynamic_ncols=True)

    def progress(k: int, event: str, record: dict) -> None:
        if event == "kept":
            bar.update(_iterations(configs[k - 1]))
            bar.write(f"[{part} {k}] kept from {out}: {record['hash']}")
            return
        _show(bar, event, record, f"{part} {k} ")

    try:
        result = run(progress)
    except KeyboardInterrupt:
        bar.close()
        print(f"learn-hil: {interrupted()}", file=sys.stderr)
        raise typer.Exit(130) from None
    bar.close()
    return result


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("train")
    def train_cmd(config: Path = typer.Argument(..., help="training config YAML (see learn_hil/policies/default_train.yaml)"),
                  device: str | None = typer.Option(None, help="cpu or cuda (default: the config's)"),
                  out: Path = typer.Option(Path("train_runs/latest"), "--out", help="output directory"),
                  seed: int | None = typer.Option(None, help="override the config's seed"),
                  seed_offset: int = typer.Option(0, "--seed-offset", help="add this to the seed (a chain: to every "
                                                  "leg's): another draw of the same recipe"),
                  no_eval: bool = typer.Option(False, "--no-eval", help="skip held-out evaluation"),
                  workers: int | None = typer.Option(None, help="processes flying each iteration's rollout batches "
                                                                 "(default: cores; the same samples for any count)"),
                  fit_threads: int | None = typer.Option(None, help="torch threads of the fitting step (default 2; "
                                                         "the weights depend on the count: use 1 beside other work)"),
                  json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
                  show_config: bool = typer.Option(False, "--show-config",
                                                   help="print the resolved recipe (base: chain merged) and exit"),
                  resume: bool = typer.Option(False, "--resume", help="a chain or soup recipe: keep the legs or "
                                              "members --out already holds from the same recipes, train the rest")) -> None:
        """Train: rollouts, checkpoints every iteration (out/*.pt, best.pt), curves in out/curves.csv."""
        from tqdm import tqdm

        from learn_hil.train.chain import read_chain
        from learn_hil.train.config import TrainConfigError, load_config, with_seed
        from learn_hil.train.soup import read_soup
        from learn_hil.train.trainer import default_workers, train

        if device is not None and device not in ("cpu", "cuda"):
            raise TrainConfigError(f"--device: expected cpu or cuda, got {device!r}")
        if workers is not None and workers < 1:
            raise TrainConfigError(f"--workers: expected a count >= 1, got {workers}")
        if fit_threads is not None and fit_threads < 1:
            raise TrainConfigError(f"--fit-threads: expected a count >= 1, got {fit_threads}")
        if read_chain(config) is not None:
            _train_chain(config, out, device=device, seed=seed, seed_offset=seed_offset, no_eval=no_eval,
                         workers=workers, fit_threads=fit_threads, json=json, show_config=show_config,
                         resume=resume)
            return
        if read_soup(config) is not None:
            _train_soup(config, out, device=device, seed=seed, seed_offset=seed_offset, no_eval=no_eval,
                        workers=workers, fit_threads=fit_threads, json=json, show_config=show_config, resume=resume)
            return
        if resume:
            raise TrainConfigError(f"--resume: {config} is not a chain or soup recipe; only their finished legs or "
                                   "members are kept")
        cfg = with_seed(load_config(config), seed, seed_offset, named=f"--seed/--seed-offset: {config}")
        if show_config:
            print(cfg.to_yaml(), end="")
            return
        bar = tqdm(total=_iterations(cfg), desc="train", unit="it", disable=json, dynamic_ncols=True)

        def progress(event: str, record: dict) -> None:
            _show(bar, event, record)

        summary = train(cfg, out, device=device, progress=progress, evaluate=not no_eval,
                        workers=default_workers() if workers is None else workers, fit_threads=fit_threads)
        bar.close()
        if json:
            print_json({"out": str(out), "best": summary["best"], "train_s": summary["train_s"],
                        "dagger": summary["dagger"], "ppo": summary.get("ppo"), "average": summary.get("average")})
        else:
            print(f"done in {summary['train_s']:.0f} s; best {summary['best'].get('iteration')} "
                  f"-> {summary['best'].get('path')} (score {summary['best'].get('score')})")
            if "average" in summary:
                avg = summary["average"]
                print(f"average of iterations {avg['iterations'][0]}-{avg['iterations'][-1]} -> {avg['path']} "
                      f"(hash {avg['hash']}, score {avg.get('eval_score')})")

    def _train_chain(config: Path, out: Path, *, device: str | None, seed: int | None, seed_offset: int,
                     no_eval: bool,
                     workers: int | None, fit_threads: int | None, json: bool, show_config: bool,
                     resume: bool) -> None:
        """`learn-hil train CHAIN`: every leg of a chain recipe (`learn_hil/train/chain.py`)."""

        from learn_hil.train.chain import load_chain, train_chain
        from learn_hil.train.config import TrainConfigError
        from learn_hil.train.trainer import default_workers

        if seed is not None:
            raise TrainConfigError(f"--seed: {config} is a chain recipe; each leg's recipe sets its seed "
                                   "(--seed-offset K adds K to every leg's)")
        legs = load_chain(config, seed_offset)
        if show_config:
            for k, cfg in enumerate(legs, start=1):
                print(f"# leg {k}: {cfg.source_path}")
                print(cfg.to_yaml(), end="")
            return
        again = f" --seed-offset {seed_offset}" if seed_offset else ""

        def interrupted() -> str:
            done = out / "chain.json"  # written after every leg
            leg = len(json_lib.loads(done.read_text())["legs"]) + 1 if done.is_file() else 1
            return (f"interrupted in leg {leg}; `learn-hil train {config} --out {out}{again} --resume` keeps the legs "
                    "before it and goes on")

        result = _train_parts(
            lambda progress: train_chain(config, out, device=device, progress=progress, evaluate=not no_eval,
                                         workers=default_workers() if workers is None else workers,
                                         fit_threads=fit_threads, resume=resume, seed_offset=seed_offset),
            legs, part="leg", desc="chain", out=out, json=json, interrupted=interrupted)
        if json:
            print_json(result)
            return
        for leg in result["legs"]:
            same = _same_as_recipe(leg)
            carried = [f"{leg['carried_samples']} carried samples"] if leg["carried_samples"] else []
            carried += ["the carried optimiser"] if leg.get("carried_optimizer") else []
            carried = f" with {' and '.join(carried)}" if carried else ""
            print(f"leg {leg['leg']} {Path(leg['recipe']).name}: from {leg['start']}{same}{carried} -> {leg['hash']} "
                  f"in {leg['minutes']:.1f} min")
        print(f"done in {result['minutes']:.1f} min -> {result.get('average')} (hash {result.get('hash')})")

    def _train_soup(config: Path, out: Path, *, device: str | None, seed: int | None, seed_offset: int,
                    no_eval: bool, workers: int | None, fit_threads: int | None, json: bool, show_config: bool,
                    resume: bool) -> None:
        """`learn-hil train SOUP`: every member of a soup recipe, then the mean of their weights
        (`learn_hil/train/soup.py`)."""

        from learn_hil.train.config import TrainConfigError
        from learn_hil.train.soup import load_soup, train_soup
        from learn_hil.train.trainer import default_workers

        if seed is not None:
            raise TrainConfigError(f"--seed: {config} is a soup recipe; each member's recipe sets its seed "
                                   "(--seed-offset K adds K to every member's)")
        members, configs = load_soup(config, seed_offset)
        if show_config:
            for k, (member, cfg) in enumerate(zip(members, configs, strict=True), start=1):
                start = "" if member.start is None else f" (from member {member.start}'s average)"
                print(f"# member {k}: {cfg.source_path}{start}")
                print(cfg.to_yaml(), end="")
            return
        again = f" --seed-offset {seed_offset}" if seed_offset else ""
        result = _train_parts(
            lambda progress: train_soup(config, out, device=device, progress=progress, evaluate=not no_eval,
                                        workers=default_workers() if workers is None else workers,
                                        fit_threads=fit_threads, resume=resume, seed_offset=seed_offset),
            configs, part="member", desc="soup", out=out, json=json,
            interrupted=lambda: (f"interrupted; `learn-hil train {config} --out {out}{again} --resume` keeps the "
                                 "finished members and goes on"))
        if json:
            print_json(result)
            return
        for m in result["members"]:
            print(f"member {m['member']} {Path(m['recipe']).name}: from {m['start']}{_same_as_recipe(m)} -> {m['hash']} "
                  f"in {m['minutes']:.1f} min")
        print(f"done in {result['minutes']:.1f} min -> {result['average']} (the mean of "
              f"{len(result['members'])} members' weights, hash {result['hash']})")

    @bench.command("fit")
    def bench_fit(steps: int = typer.Option(40, help="minibatches of the shipped recipe's batch size"),
                  json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """The DAgger fitting step: one torch thread vs dagger.FIT_THREADS (same weights and minibatches), the
        same samples in 2x and 4x the recipe's minibatch (time per sample), and the compiled attention kernel vs
        torch's batched matmuls (medians of alternated runs)."""
        from learn_hil.cli._common import print_table
        from learn_hil.train.bench import run_fit_bench

        if steps < 1:
            raise typer.BadParameter("--steps must be >= 1")
        out = run_fit_bench(steps=steps)
        if json:
            print_json(out)
            return
        print_table(["steps", "batch", "threads", "one thread ms/step", "ms/step", "x one thread", "loss 1 thread",
                     "loss"],
                    [[out["steps"], out["batch_size"], out["fit_threads"], out["one_thread_ms_per_step"],
                      out["fit_threads_ms_per_step"], out["speedup"], out["one_thread_loss"], out["fit_threads_loss"]]])
        base_us = out["us_per_sample"][out["batch_size"]]
        print_table(["batch", "steps", "us/sample", "x recipe batch"],
                    [[batch, out["steps"] * out["batch_size"] // batch, us, base_us / us]
                     for batch, us in out["us_per_sample"].items()])
        print_table(["threads", "torch ms/step", "kernel ms/step", "x torch", "loss torch", "loss kernel"],
                    [[threads, a["reference_ms_per_step"], a["kernel_ms_per_step"], a["speedup"], a["reference_loss"],
                      a["kernel_loss"]] for threads, a in out["kernel"].items()])

    @bench.command("rollouts")
    def bench_rollouts(batches: int = typer.Option(2, help="rollout batches (16 worlds x 8 drones each)"),
                       workers: int = typer.Option(2, help="processes for the parallel run"),
                       max_steps: int | None = typer.Option(None, help="cap the control steps of each batch"),
                       json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """A DAgger iteration's rollout batches one after another vs in parallel processes (same samples), and with the
        student's forward through the fit kernel vs torch's module (the baseline)."""
        from learn_hil.cli._common import print_table
        from learn_hil.train.bench import run_rollout_bench

        if batches < 1 or workers < 1:
            raise typer.BadParameter("--batches and --workers must be >= 1")
        out = run_rollout_bench(batches=batches, workers=workers, max_steps=max_steps)
        if json:
            print_json(out)
            return
        print_table(["batches", "workers", "drone-steps", "samples", "one process s", "parallel s", "x one process",
                     "same samples"],
                    [[out["batches"], out["workers"], out["drone_steps"], out["samples"], out["sequential_s"],
                      out["parallel_s"], out["speedup"], out["same_samples"]]])
        st = out["student"]
        print_table(["one process: torch student s", "kernel student s", "x torch", "student's part: torch s",
                     "kernel s", "x torch"],
                    [[st["torch_s"], st["kernel_s"], st["speedup"], st["torch_student_s"], st["kernel_student_s"],
                      st["student_speedup"]]])
