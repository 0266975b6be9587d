"""`learn-hil firmware build|cost`: build the C policy core (host library, Cortex-M4F ELF) and
measure its onboard cost under unicorn."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table

CKPT_HELP = "policy checkpoint (default: the shipped policy, or a fresh H = 32 one while none is shipped)"


def register(app: typer.Typer, bench: typer.Typer) -> None:
    fw = typer.Typer(help="The onboard C policy core: builds and cost.", no_args_is_help=True)
    app.add_typer(fw, name="firmware")

    @fw.command("build")
    def build(checkpoint: Path | None = typer.Argument(None, help=CKPT_HELP),
              host: bool = typer.Option(False, "--host", help="host shared library (ctypes binding)"),
              arm: bool = typer.Option(False, "--arm", help="standalone Cortex-M4F ELF (for unicorn)"),
              json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Build the core for a policy (both targets unless --host or --arm); cached by policy hash."""
        from learn_hil.firmware.build import build_arm_elf, build_host_library

        do_host = host or not arm
        do_arm = arm or not host
        out = {}
        if do_host:
            b = build_host_library(checkpoint)
            out["host"] = {"path": str(b.path), "policy_hash": b.policy_hash, "hidden": b.hidden}
        if do_arm:
            b = build_arm_elf(checkpoint)
            out["arm"] = {"path": str(b.path), "policy_hash": b.policy_hash, "hidden": b.hidden}
        if json:
            print_json(out)
        else:
            for kind, info in out.items():
                print(f"{kind:5s} {info['path']} (policy {info['policy_hash']}, H={info['hidden']})")

    @fw.command("cost")
    def cost(json: bool = typer.Option(False, "--json", help="print JSON"),
             hidden: list[int] = typer.Option([16, 32, 64], "--hidden", help="widths to measure")) -> None:
        """Instructions per policy step, flash and RAM of the core on the Cortex-M4F (unicorn)."""
        from learn_hil.firmware.cost import measure_all

        result = measure_all(tuple(hidden))
        if json:
            print_json(result)
            return
        rows = []
        for r in result["widths"]:
            rows.append([r["hidden"], r["instructions_step_full"], r["instructions_step_no_tof"],
                         r["instructions_step_tof_and_neighbors"],
                         f"{r['time_us_full_at_168mhz'][0]:.0f}-{r['time_us_full_at_168mhz'][1]:.0f}",
                         r["flash_bytes"], r["ram_bytes"], r["ram_stack_high_water_bytes"]])
        print_table(["H", "instr full (new ToF)", "instr no ToF", "instr ToF+nbr", "us full @168MHz",
                     "flash B", "RAM B", "stack B"], rows)
        goal = result.get("goal_h32")
        if goal:
            print(f"goal at H=32: full step < {goal['instructions_full_lt']} instructions: "
                  f"{'met' if goal['instructions_met'] else 'NOT met'}; RAM < {goal['ram_bytes_lt']} B: "
                  f"{'met' if goal['ram_met'] else 'NOT met'}")

    @bench.command("ccore")
    def bench_ccore(n_drones: int = typer.Option(8, help="drones stepped per call"),
                    steps: int = typer.Option(2000, help="control steps"),
                    json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Steps/s of the C core (step_batch) vs the torch reference loop, and the real-time factor."""
        from learn_hil.firmware.bench import bench_ccore as run

        result = run(n_drones=n_drones, steps=steps)
        if json:
            print_json(result)
        else:
            print_table(list(result.keys()), [list(result.values())])
