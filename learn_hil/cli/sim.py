"""`learn-hil sim MISSION`: closed-loop simulation with the paper's metrics; `learn-hil bench sim`."""

from __future__ import annotations

from pathlib import Path

import typer

from learn_hil.cli._common import print_json, print_table
from learn_hil.errors import LearnHilError, SimulationError

CONTROLLERS = ("sbc", "tracking", "learn")


def make_controller(name: str, policy: Path | None = None):
    """The controller named on the command line (imported lazily)."""
    if name not in CONTROLLERS:
        raise SimulationError(f"--controller {name!r}: expected one of {', '.join(CONTROLLERS)}")
    if name in ("sbc", "tracking"):
        try:
            from learn_hil.control import SBCController, TrackingController
        except ImportError as exc:
            raise LearnHilError(f"--controller {name}: learn_hil.control is not available ({exc})") from exc
        return SBCController() if name == "sbc" else TrackingController()
    try:
        from learn_hil.policy.torch_controller import LearnController
    except ImportError as exc:
        raise LearnHilError(f"--controller learn: the policy controller is not available ({exc})") from exc
    return LearnController(policy)


def load_missions(mission: str, trials: int, seed: int, n_drones: int | None = None) -> list:
    """`trials` worlds of a mission file (or a scenario name), random obstacles re-drawn per trial."""
    from learn_hil.sim.world import SCENARIOS, make_scenario, with_trial_seed

    path = Path(mission)
    if path.exists():
        from learn_hil.mission import load_mission

        base = load_mission(path)
    elif mission in SCENARIOS:
        base = make_scenario(mission, n_drones, seed=seed)
    else:
        raise SimulationError(f"{mission}: no such mission file, and not a scenario name "
                              f"({', '.join(SCENARIOS)})")
    if trials < 1:
        raise SimulationError(f"--trials must be >= 1, got {trials}")
    return [with_trial_seed(base, k, seed) for k in range(trials)]


def simulate(mission: str, controller: str = "sbc", *, policy: Path | None = None, trials: int = 1,
             seed: int = 0, duration_s: float | None = None, drones: int | None = None, record: Path | None = None,
             radio_latency_s: float | None = None, radio_rate_hz: float | None = None) -> dict:
    """What `learn-hil sim` prints, as a dict."""
    import time

    from learn_hil.sim.radio import RadioConfig
    from learn_hil.sim.runner import run_closed_loop

    missions = load_missions(mission, trials, seed, drones)
    ctrl = make_controller(controller, policy)
    rs = missions[0].radio
    radio = RadioConfig(rate_hz=radio_rate_hz or rs.neighbor_rate_hz,
                        latency_s=rs.latency_s if radio_latency_s is None else radio_latency_s, loss=rs.loss)
    recorder = None
    if record is not None:
        from learn_hil.replay.simrecord import RecordingController

        ctrl = recorder = RecordingController(ctrl)
    t0 = time.perf_counter()
    result = run_closed_loop(missions, ctrl, seed=seed, duration_s=duration_s, radio=radio)
    wall = time.perf_counter() - t0
    sim_s = result.info["duration_s"]
    out = {"mission": missions[0].name, "controller": result.controller, "trials": trials, "seed": seed,
           "metrics": result.metrics, "info": {**result.info, "wall_s": wall, "rtf": sim_s / wall}}
    if recorder is not None:
        from learn_hil.replay.simrecord import write_recordings

        out["recordings"] = [str(p) for p in write_recordings(record, missions, recorder)]
    return out


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("sim")
    def sim_cmd(mission: str = typer.Argument(..., help="mission YAML, or a scenario name (straight-line, "
                                              "swap-goal, gap, unilateral-swap, bilateral-swap, high-conflict, "
                                              "circle-swap, wall-swap)"),
                controller: str = typer.Option("sbc", help="sbc | tracking | learn"),
                policy: Path | None = typer.Option(None, help="checkpoint for --controller learn"),
                trials: int = typer.Option(1, help="independent worlds run in one batch (obstacles re-drawn)"),
                seed: int = typer.Option(0, help="seed of the run and of the re-drawn obstacle fields"),
                duration: float | None = typer.Option(None, "--duration-s",
                                                      help="episode length; default trajectory + 5 s"),
                drones: int | None = typer.Option(None, help="drone count for scenario names"),
                record: Path | None = typer.Option(None, help="record to this MCAP (what each drone saw and "
                                                    "commanded; trial k > 0 to <stem>_trialKKK.mcap)"),
                json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Fly MISSION closed loop in simulation (as fast as possible) and print the paper's metrics."""
        out = simulate(mission, controller, policy=policy, trials=trials, seed=seed, duration_s=duration,
                       drones=drones, record=record)
        if json:
            print_json(out)
            return
        m = out["metrics"]
        print(f"{out['mission']}: {out['controller']}, {out['trials']} trials x {m['drones']} quads, "
              f"{out['info']['duration_s']:.1f} s simulated in {out['info']['wall_s']:.1f} s")
        from learn_hil.sim.metrics import COLUMNS

        rows = [[c, m[c], m.get(c + "_std", "")] for c in COLUMNS]
        if "traversability" in m:
            rows.append(["traversability", m["traversability"], m["traversability_std"]])
        print_table(["metric", "mean", "std"], rows)
        for p in out.get("recordings", []):
            print(f"recording: {p}")

    @bench.command("sim")
    def bench_sim(steps: int = typer.Option(300, help="control steps per configuration"),
                  json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Simulator steps/s and real-time factor (1, 8, 24 drones; 64 x 8) vs a per-drone Python loop."""
        from learn_hil.sim.bench import run_bench

        out = run_bench(steps)
        if json:
            print_json(out)
            return
        print_table(["worlds", "drones", "physics steps/s", "rtf", "world rtf", "loop rtf", "x loop"],
                    [[r["worlds"], r["drones"], r["physics_steps_per_s"], r["rtf"], r["world_rtf"], r["loop_rtf"],
                      r["speedup_vs_loop"]] for r in out["rows"]])
        for goal, ok in out["goals"].items():
            print(f"goal {goal}: {'met' if ok else 'NOT met'}")
        for note in out.get("notes", []):
            print(f"note: {note}")
