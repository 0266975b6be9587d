"""`learn-hil bench sbc`: the SBC QP (active-set vs OSQP) per control step and closed-loop speed."""

from __future__ import annotations

import typer

from learn_hil.cli._common import print_json, print_table


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @bench.command("sbc")
    def bench_sbc(duration_s: float = typer.Option(3.0, "--duration-s", help="flight seconds per configuration"),
                  repeats: int = typer.Option(3, help="timed repeats (best is reported)"),
                  density: float = typer.Option(0.5, help="obstacle density of the straight-line field"),
                  seed: int = typer.Option(0, help="scenario seed of world 0"),
                  json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """SBC QP ms per control step for 8 and 64 x 8 drones and closed-loop rtf, active-set vs OSQP."""
        from learn_hil.control.bench import run_bench

        out = run_bench(duration_s, repeats=repeats, seed=seed, density=density)
        if json:
            print_json(out)
            return
        print_table(
            ["worlds", "drones", "steps", "active-set qp ms", "osqp qp ms", "x qp", "active-set rtf", "osqp rtf",
             "x rtf", "infeasible as/osqp"],
            [[r["worlds"], r["drones"], r["steps"], r["active-set_qp_ms"], r["osqp-batch_qp_ms"], r["qp_speedup"],
              r["active-set_rtf"], r["osqp-batch_rtf"], r["rtf_speedup"],
              f"{r['active-set_infeasible']}/{r['osqp-batch_infeasible']}"] for r in out["rows"]],
        )
        print(f"baseline: osqp-batch measured in the same run; straight-line, density {out['density']}, "
              f"{out['duration_s']} s flown per configuration")
