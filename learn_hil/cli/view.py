"""`learn-hil view LOG.mcap` (MCAP -> Rerun) and `learn-hil bench telemetry` (heavy imports inside)."""

from __future__ import annotations

import time
from pathlib import Path

import typer


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("view")
    def view(
        log: Path = typer.Argument(..., metavar="LOG.mcap", help="a recording written by fly or sim --record"),
        rrd: Path = typer.Option(None, "--rrd", help="where to write the .rrd (default: next to the MCAP)"),
        serve: bool = typer.Option(False, "--serve", help="also serve a web viewer on 127.0.0.1 until Ctrl-C"),
        web_port: int = typer.Option(9090, help="web viewer port (with --serve)"),
        json_out: bool = typer.Option(False, "--json", help="print what was converted as JSON"),
    ) -> None:
        """Convert a recording to Rerun (3-D world, per-drone plots, default layout); optionally serve it."""
        from learn_hil.cli._common import print_json
        from learn_hil.errors import TelemetryError
        from learn_hil.telemetry.convert import convert_recording
        from learn_hil.telemetry.mcap_reader import read_recording

        if not log.is_file():
            raise TelemetryError(f"{log}: no such recording")
        rec = read_recording(log)
        out = rrd if rrd is not None else log.with_suffix(".rrd")
        sink = convert_recording(rec, out, viewer="web" if serve else "none", web_port=web_port)
        info = {"mcap": str(log), "rrd": str(out), "drones": len(rec.drones), "duration_s": rec.duration_s,
                "samples": int(sum(len(c.get("t_s", ())) for c in rec.drones.values())),
                "events": len(rec.events), "recovered": rec.recovered, "lost_bytes": rec.lost_bytes,
                "viewer_url": sink.url}
        if json_out:
            print_json(info)
        else:
            note = f" (truncated file: recovered {rec.chunks} chunks, {rec.lost_bytes} B lost)" if rec.recovered else ""
            print(f"{log}: {info['drones']} drones, {info['duration_s']:.2f} s, {info['samples']} samples, "
                  f"{info['events']} events{note} -> {out}")
        if serve:
            print(f"serving the web viewer on http://127.0.0.1:{web_port} (grpc {sink.url}); Ctrl-C to stop")
            try:
                while True:
                    time.sleep(0.5)
            except KeyboardInterrupt:
                pass
            finally:
                sink.close()

    @bench.command("telemetry")
    def bench_telemetry(
        drones: int = typer.Option(24, help="drones"),
        rate_hz: float = typer.Option(100.0, help="samples per drone per second"),
        flight_s: float = typer.Option(20.0, help="flight seconds recorded by ours"),
        baseline_s: float = typer.Option(4.0, help="flight seconds recorded by the baseline (slow)"),
        kill: bool = typer.Option(True, help="also measure data lost when the writer is SIGKILLed"),
        repeats: int = typer.Option(3, help="runs of each (alternating); best and median are reported"),
        json_out: bool = typer.Option(False, "--json"),
    ) -> None:
        """24 drones x 100 Hz into MCAP + Rerun (ours, batched) vs JSON MCAP + per-sample rr.log."""
        from learn_hil.cli._common import print_json, print_table
        from learn_hil.telemetry.bench import bench as run

        res = run(drones, rate_hz, flight_s, baseline_s, kill, repeats)
        if json_out:
            print_json(res)
            return
        o, b = res["ours"], res["baseline"]
        print_table(["", "x real time (best / median)", "x real time cpu (best / median)", "MCAP B/drone-min",
                     "RRD B/drone-min"], [
            ["ours (bulk protobuf MCAP + send_columns)",
             f"{o['x_real_time_best']:.2f} / {o['x_real_time_median']:.2f}",
             f"{o['x_real_time_cpu_best']:.2f} / {o['x_real_time_cpu_median']:.2f}",
             int(res["ours_mcap_bytes_per_drone_minute"]), int(res["ours_rrd_bytes_per_drone_minute"])],
            ["baseline (JSON MCAP + per-sample rr.log)",
             f"{b['x_real_time_best']:.2f} / {b['x_real_time_median']:.2f}",
             f"{b['x_real_time_cpu_best']:.2f} / {b['x_real_time_cpu_median']:.2f}",
             int(res["baseline_mcap_bytes_per_drone_minute"]), int(res["baseline_rrd_bytes_per_drone_minute"])],
        ])
        print(f"{o['runs']} runs each; speed-up vs baseline (median wall / best wall / median cpu): "
              f"{res['speedup_vs_baseline']:.2f}x / {res['speedup_vs_baseline_best']:.2f}x / "
              f"{res['speedup_vs_baseline_cpu']:.2f}x; MCAP size baseline/ours: "
              f"{res['mcap_size_ratio_baseline_over_ours']:.2f}x")
        for key in ("kill_real_time", "kill_flat_out"):
            if key in res:
                k = res[key]
                print(f"SIGKILL ({'real-time feed' if k['pace'] else 'flat-out feed'}): fed to "
                      f"{k['fed_until_s']:.2f} s, recovered to {k['recovered_until_s']:.2f} s: "
                      f"lost {k['lost_s']:.3f} s ({k['chunks']} chunks recovered)")
