"""`learn-hil analyze LOG`: the paper's metrics of a flight, separations, link stats, plots, report."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("analyze")
    def analyze_cmd(log: Path = typer.Argument(..., help="recording (.mcap)"),
                    report: Path | None = typer.Option(None, help="write a Markdown report (plots next to it)"),
                    plots: Path | None = typer.Option(None, help="folder for the PNG plots (default: beside --report)"),
                    json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Analyse a recorded flight (metrics via the simulator's metric function; plots; report)."""
        from learn_hil.analysis import analyze_recording
        from learn_hil.telemetry import read_recording

        rec = read_recording(log)
        out = analyze_recording(rec)
        out.pop("_grid", None)
        if report is not None or plots is not None:
            from learn_hil.analysis.plots import make_plots
            from learn_hil.analysis.report import write_report

            plot_dir = plots if plots is not None else report.with_name(report.stem + "_plots")
            made = make_plots(rec, plot_dir)
            out["plots"] = {k: str(v) for k, v in made.items()}
            if report is not None:
                out["report"] = str(write_report(out, made, report))
        if json:
            print_json(out)
            return
        from learn_hil.sim.metrics import COLUMNS

        m = out["metrics"]
        print(f"{out['recording']}: {out['mission']} ({out['backend']}), {out['drones']} drones, "
              f"{out['duration_s']:.2f} s" + (" (truncated, recovered)" if out["recovered"] else ""))
        print_table(["metric", "value", "std"], [[c, m[c], m.get(c + "_std", "")] for c in COLUMNS])
        s = out["separations"]
        print(f"min drone-drone {s.get('drone_drone_min_m')} m; min drone-obstacle {s.get('drone_obstacle_min_m')} m")
        if out.get("landing_command_t_s") is not None:
            print(f"arrival judged at the landing command (t = {out['landing_command_t_s']:.2f} s); "
                  f"estimate smoothed over {out['smoothing_s']} s")
        print_table(["drone", "final err", "landed xy err", "arrived", "Q-Q", "Q-O", "track mean", "rate Hz", "max gap s"],
                    [[d, e["final_error_m"], "-" if e.get("landed_xy_error_m") is None else e["landed_xy_error_m"],
                      e["arrived"], e["qq_contact"], e["qo_contact"],
                      (e["tracking"] or {}).get("mean_m", "-"), e["link"].get("rate_hz", "-"),
                      e["link"].get("max_gap_s", "-")] for d, e in out["per_drone"].items()])
        if "report" in out:
            print(f"report: {out['report']}")
