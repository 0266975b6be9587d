"""`learn-hil fly MISSION` and `learn-hil bench fleet` (heavy imports inside the bodies)."""

from __future__ import annotations

from pathlib import Path

import typer


def _load(mission_path: Path):
    from learn_hil.errors import MissionError
    from learn_hil.mission import load_mission

    if not mission_path.is_file():
        raise MissionError("no such mission file", file=str(mission_path))
    return load_mission(mission_path)


def _with_controller(mission, controller: str | None, policy: Path | None):
    """The mission with its policy section overridden from the command line (recorded as flown)."""
    import dataclasses

    from learn_hil.errors import MissionError

    if controller is None and policy is None:
        return mission
    if controller is not None and controller not in ("learn", "sbc", "tracking"):
        raise MissionError(f"--controller {controller!r}: expected learn, sbc or tracking")
    if policy is not None and controller not in (None, "learn"):
        raise MissionError(f"--policy flies the learned policy; it cannot go with --controller {controller}")
    if policy is not None and not policy.is_file():
        raise MissionError("policy checkpoint not found", file=str(policy))
    settings = dataclasses.replace(mission.policy, controller=controller or "learn",
                                   checkpoint=str(policy) if policy is not None else mission.policy.checkpoint)
    # source_text=None: the recording then carries the mission as flown, not the file's text
    return dataclasses.replace(mission, policy=settings, source_text=None)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("fly")
    def fly(
        mission_path: Path = typer.Argument(..., metavar="MISSION", help="mission YAML file"),
        backend: str = typer.Option("auto", help="auto | virtual | radio"),
        out: Path = typer.Option(Path("logs"), "--out", help="folder for the recording"),
        viewer: str = typer.Option("none", help="web | spawn | none (live Rerun viewer)"),
        json_out: bool = typer.Option(False, "--json", help="print the summary as JSON (no progress)"),
        controller: str | None = typer.Option(None, help="learn | sbc | tracking: override the mission's "
                                              "policy.controller"),
        policy: Path | None = typer.Option(None, "--policy", help="policy checkpoint to fly (implies "
                                           "--controller learn; default: the mission's, else the shipped one)"),
        sim_speed: float = typer.Option(1.0, "--sim-speed", help="virtual fleet only: simulated seconds per "
                                        "wall second, in [0.05, 1] (below 1: slow motion for a busy machine)"),
    ) -> None:
        """Fly a mission on real Crazyflies or the virtual fleet; record logs/<utc>_<mission>.mcap."""
        from learn_hil.cli._common import print_json, print_table
        from learn_hil.errors import FleetError
        from learn_hil.fleet import run_mission
        from learn_hil.fleet.backends import BACKENDS

        if backend not in BACKENDS:
            raise FleetError(f"--backend {backend!r} is unknown; expected one of {', '.join(BACKENDS)}")
        if viewer not in ("web", "spawn", "none"):
            raise FleetError(f"--viewer {viewer!r} is unknown; expected web, spawn or none")
        mission = _with_controller(_load(mission_path), controller, policy)
        summary = run_mission(mission, backend=backend, out_dir=out, viewer=viewer, progress=not json_out,
                              sim_speed=sim_speed)
        if json_out:
            print_json(summary.to_dict())
        else:
            headers, rows = summary.table()
            print_table(headers, rows)
            print(f"{summary.outcome}{': ' + summary.reason if summary.reason else ''}; "
                  f"min separation {summary.min_separation_m:.3f} m, {summary.collisions} collisions; "
                  f"log {summary.log_path}")
        if summary.outcome != "completed":
            raise typer.Exit(1)

    @bench.command("fleet")
    def bench_fleet(
        sizes: str = typer.Option("1,8,24", help="fleet sizes to connect"),
        fly_drones: int = typer.Option(24, "--fly", help="drones flying for the real-time test (0: skip)"),
        fly_s: float = typer.Option(6.0, help="seconds of logging flight for the real-time test"),
        json_out: bool = typer.Option(False, "--json"),
    ) -> None:
        """Connect + TOC + params + upload for 1/8/24 virtual drones (cold, cached) vs plain SyncCrazyflie."""
        from learn_hil.cli._common import print_json, print_table
        from learn_hil.fleet.bench import bench_fleet as run

        result = run([int(x) for x in sizes.split(",") if x.strip()], fly_drones=fly_drones, fly_s=fly_s)
        if json_out:
            print_json(result)
            return
        print_table(result["connect_headers"], result["connect_rows"])
        flights = [result[k] for k in ("flight", "flight_in_process") if result.get(k)]
        if flights:
            keys = [k for k in flights[0] if k in ("fleet", "drones", "packets_received", "packets_lost",
                                                   "late_fraction", "real_time_factor", "vcf_miss_fraction",
                                                   "vcf_real_time_factor", "vcf_mean_step_ms")]
            print_table(keys, [[f.get(k, "-") for k in keys] for f in flights])
