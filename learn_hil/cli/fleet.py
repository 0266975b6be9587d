"""`learn-hil fleet up MISSION`: the virtual Crazyflie fleet in the foreground until Ctrl-C."""

from __future__ import annotations

import typer


def register(app: typer.Typer, bench: typer.Typer) -> None:
    fleet = typer.Typer(help="The virtual Crazyflie fleet (CRTP over UDP, for any cflib client).",
                        no_args_is_help=True)
    app.add_typer(fleet, name="fleet")

    @fleet.command("up")
    def up(
        mission: str = typer.Argument(..., help="Mission YAML file."),
        base_port: int = typer.Option(19850, "--base-port", help="UDP port of the first drone."),
        host: str = typer.Option("127.0.0.1", "--host", help="Address to bind."),
        controller: str = typer.Option("auto", "--controller",
                                       help="auto | learn | sbc | tracking"),
        duration_s: float = typer.Option(0.0, "--duration", help="Stop after this many seconds (0: Ctrl-C)."),
        sim_speed: float = typer.Option(1.0, "--sim-speed", help="simulated seconds per wall second, in [0.05, 1] "
                                        "(below 1: slow motion for a busy machine)"),
        json_out: bool = typer.Option(False, "--json", help="Print the final status as JSON."),
    ) -> None:
        """Serve one virtual drone per mission drone on udp://HOST:BASE_PORT+i until Ctrl-C."""
        import time

        from learn_hil.cli._common import print_json, print_table
        from learn_hil.mission import load_mission
        from learn_hil.vcf import VirtualFleet

        m = load_mission(mission)
        with VirtualFleet(m, base_port=base_port, host=host, controller=controller, speed=sim_speed) as vf:
            if not json_out:
                print_table(["drone", "uri"], [[d.name, u] for d, u in zip(m.fleet, vf.uris, strict=True)])
                print(f"world {vf.world.name}, controller {vf.controller}; Ctrl-C to stop", flush=True)
            end = time.monotonic() + duration_s if duration_s > 0 else None
            try:
                while end is None or time.monotonic() < end:
                    time.sleep(0.2)
            except KeyboardInterrupt:
                pass
            status = vf.status()
        if json_out:
            print_json(status)
        else:
            print_table(["key", "value"], [[k, v] for k, v in status.items()])

    @bench.command("vcf")
    def bench_vcf(
        drones: str = typer.Option("1,8,24", "--drones", help="Comma-separated fleet sizes."),
        controller: str = typer.Option("auto", "--controller"),
        duration_s: float = typer.Option(5.0, "--duration"),
        base_port: int = typer.Option(19850, "--base-port"),
        json_out: bool = typer.Option(False, "--json"),
    ) -> None:
        """Connect (cached TOC), 100 Hz logging and hover of N virtual drones: real-time factor,
        deadline misses and log loss; the 1-drone run is the baseline of the ratios."""
        from learn_hil.cli._common import print_json, print_table
        from learn_hil.vcf.bench import run

        rows = [run(int(n), controller=controller, duration_s=duration_s, base_port=base_port)
                for n in drones.split(",")]
        base = rows[0]["mean_step_ms"] or 1e-9
        for r in rows:
            r["step_cost_ratio"] = r["mean_step_ms"] / base
        if json_out:
            print_json(rows)
            return
        keys = list(rows[0])
        print_table(keys, [[r[k] for k in keys] for r in rows])
