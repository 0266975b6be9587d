"""`learn-hil replay LOG`: open-loop replay through both policies (or closed loop); `bench replay`."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table


def _print_openloop(rep: dict) -> None:
    match = rep["policy_matches_recording"]
    print(f"{rep['recording']}: {rep['duration_s']:.2f} s" + (" (truncated, recovered)" if rep["recovered"] else ""))
    print(f"policy {rep['policy_hash']} from {rep['policy_source']}; recorded {rep['recorded_policy_hash'] or '-'}"
          + ("" if match is None else (" (same policy)" if match else " (DIFFERENT policy: what-if replay)")))
    impls = list(rep["verdict"])
    rows = []
    for d, e in rep["drones"].items():
        flown = e.get("flown_by")
        row = [d, e["samples"], "-" if flown is None else " ".join(f"{k}:{c}" for k, c in flown.items()),
               e.get("compared_rows", e["samples"])]
        for impl in impls:
            x = e[impl]
            row += ["-" if not x["samples"] else f"{x['max_abs']:.2e}",
                    "-" if x["first_above_tol_t_s"] is None else f"{x['first_above_tol_t_s']:.3f}"]
            what_if = e.get("policy_vs_classic", {}).get(impl)
            row.append("-" if what_if is None else f"{what_if['max_abs']:.3f}")
        rows.append(row)
    headers = ["drone", "samples", "flown by (learnInfo.mode)", "policy rows"] + [
        h for impl in impls for h in (f"{impl} max|d|", f"{impl} first>tol [s]", f"{impl} vs classic")]
    print_table(headers, rows)
    for d, e in rep["drones"].items():
        for impl in impls:
            big = [x for x in e[impl]["largest"] if x["diff"] > rep["tolerance"]][:3]
            for x in big:
                print(f"  drone {d} {impl}: t = {x['t_s']:.3f} s {x['output']}[{x['channel']}] recorded "
                      f"{x['recorded']:.5f} replayed {x['replayed']:.5f} (|d| {x['diff']:.2e})")
    for d, why in rep["skipped"].items():
        print(f"  drone {d} skipped: {why}")
    for impl, v in rep["verdict"].items():
        if v["max_abs"] is None:
            print(f"verdict {impl}: {v['verdict'].upper()}")
            continue
        print(f"verdict {impl}: {v['verdict'].upper()} (max |d| {v['max_abs']:.2e}, tolerance {rep['tolerance']:g})")
    if rep.get("summary"):
        print(rep["summary"])


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("replay")
    def replay_cmd(log: Path = typer.Argument(..., help="recording (.mcap); truncated files are read as far as they go"),
                   policy: Path | None = typer.Option(None, help="checkpoint: what would this policy have done"),
                   closed_loop: bool = typer.Option(False, "--closed-loop",
                                                    help="re-simulate the flight instead and compare outcomes"),
                   controller: str = typer.Option("learn", help="closed loop: learn | sbc | tracking"),
                   implementation: str = typer.Option("both", help="open loop: python | c | both"),
                   seed: int = typer.Option(0, help="closed loop: simulator seed"),
                   json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Replay LOG open loop through the Python policy and the C core and compare with what was flown."""
        if closed_loop:
            from learn_hil.replay.closedloop import resimulate

            out = resimulate(log, controller, policy=policy, seed=seed)
            if json:
                print_json(out)
                return
            print(f"{out['recording']}: re-simulated with {out['controller']} for {out['duration_s']:.2f} s "
                  f"(trajectory offset {out['trajectory_offset_s']:.2f} s)")
            cols = ("quad_success", "qq_collision", "qo_collision", "distance_m", "velocity_mps")
            print_table(["metric", "flown", "simulated"],
                        [[c, out["flown"]["metrics"][c], out["simulated"]["metrics"][c]] for c in cols]
                        + [["min drone-drone [m]", out["flown"]["separations"].get("drone_drone_min_m"),
                            out["simulated"]["separations"].get("drone_drone_min_m")],
                           ["min drone-obstacle [m]", out["flown"]["separations"].get("drone_obstacle_min_m"),
                            out["simulated"]["separations"].get("drone_obstacle_min_m")]])
            print_table(["drone", "flown final err", "sim final err", "path dev mean", "path dev max"],
                        [[d, e.get("flown_final_error_m"), e["sim_final_error_m"], e.get("path_deviation_mean_m"),
                          e.get("path_deviation_max_m")] for d, e in out["per_drone"].items()])
            return
        from learn_hil.errors import PolicyError
        from learn_hil.replay import replay_recording

        impls = {"both": ("python", "c"), "python": ("python",), "c": ("c",)}.get(implementation)
        if impls is None:
            raise PolicyError(f"--implementation {implementation!r}: expected python, c or both")
        rep = replay_recording(log, policy, implementations=impls)
        if json:
            print_json(rep)
            return
        _print_openloop(rep)

    @bench.command("replay")
    def bench_replay(drones: int = typer.Option(8, help="quads in the benchmark recording"),
                     duration: float = typer.Option(20.0, "--duration-s", help="recorded flight time"),
                     trials: int = typer.Option(0, help="also time `experiment straight-line --trials N` (0: skip)"),
                     workers: int | None = typer.Option(None, help="workers for the experiment (default: cores)"),
                     json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Replay speed (x real time) of the Python batched and C core replays vs naive per-sample loops."""
        from learn_hil.replay.bench import run_bench

        out = run_bench(drones=drones, duration_s=duration, experiment_trials=trials, workers=workers)
        if json:
            print_json(out)
            return
        print(f"{out['drones']} drones, {out['flight_s']:.1f} s flight, {out['samples']} samples, policy "
              f"{out['policy_hash']} ({out['policy']}); naive loops measured on {out['naive_measured_on_samples']} "
              "samples of one drone")
        print_table(["implementation", "wall s", "x real time", "x real time per drone", "x naive", "us/sample"],
                    [[r["implementation"], r["wall_s"], r["rtf"], r["rtf_per_drone"], r["speedup_vs_naive"],
                      r["us_per_sample"]] for r in out["rows"]])
        for goal, ok in out["goals"].items():
            print(f"goal {goal}: {'met' if ok else 'NOT met'}")
        if "experiment_straight_line" in out:
            e = out["experiment_straight_line"]
            print(f"experiment straight-line --trials {e['trials']}: {e['wall_s']:.1f} s wall")
