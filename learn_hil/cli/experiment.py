"""`learn-hil experiment NAME`: seeded sweeps reproducing the paper's tables (parallel, resumable)."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table

NAMES = ("straight-line, swap-goal, comm-frequency, scaling, gap, unilateral-swap, bilateral-swap, high-conflict, "
         "traversability")


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("experiment")
    def experiment_cmd(name: str = typer.Argument(..., help=NAMES),
                       trials: int = typer.Option(50, help="randomized trials per condition and controller"),
                       seed: int = typer.Option(0, help="sweep seed (same seed, same results)"),
                       controller: str = typer.Option("both", help="learn | sbc | tracking | both"),
                       policy: Path | None = typer.Option(None, help="checkpoint for the LEARN rows (default: shipped)"),
                       out: Path | None = typer.Option(None, help="output folder (default results/NAME); resumes"),
                       workers: int | None = typer.Option(None, help="parallel processes (default: cores)"),
                       ray: str | None = typer.Option(None, "--ray", help="Ray cluster address (pip install "
                                                      "'learn-hil[ray]')"),
                       duration: float | None = typer.Option(None, "--duration-s",
                                                             help="cap each episode (default trajectory + 5 s)"),
                       json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Run (or resume) experiment NAME and write table.md, table.csv and trials.jsonl."""
        from learn_hil.experiments import run_experiment

        res = run_experiment(name, trials=trials, seed=seed, controller=controller,
                             policy=None if policy is None else str(policy), out_dir=out, workers=workers,
                             ray_address=ray, duration_s=duration, progress=not json)
        if json:
            print_json(res)
            return
        print(res["title"])
        for n in res["notes"]:
            print(n)
        cols = ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision", "distance_m",
                "velocity_mps")
        print_table(["condition", "controller", "trials", *cols],
                    [[r["condition"], r["controller"], r["trials"], *(r[c] for c in cols)] for r in res["rows"]])
        print(f"{res['ran']} trials run, {res['resumed']} resumed; tables: {res['table_md']}, {res['table_csv']}")
