"""`learn-hil mission check FILE...` and `learn-hil mission schema`."""

from __future__ import annotations

import sys
from pathlib import Path

import typer


def check_files(paths: list[Path]) -> tuple[list[dict], list[str]]:
    """Load and plan every file: (one result dict per good file, one error line per bad file)."""
    from learn_hil.errors import LearnHilError
    from learn_hil.mission import load_mission
    from learn_hil.trajectory import plan_mission, trajectory_bytes

    results, errors = [], []
    for path in paths:
        try:
            mission = load_mission(path)
            trajectories = plan_mission(mission)
        except LearnHilError as exc:
            errors.append(str(exc))
            continue
        fmt = mission.trajectory.format
        results.append({
            "file": str(path), "name": mission.name, "drones": len(mission.fleet),
            "pieces_max": max(t.n_pieces for t in trajectories.values()),
            "bytes_max": max(trajectory_bytes(t, fmt) for t in trajectories.values()),
            "duration_s_max": max(t.total_duration_s for t in trajectories.values()),
        })
    return results, errors


def register(app: typer.Typer, bench: typer.Typer) -> None:
    mission_app = typer.Typer(help="Mission files: validate them, print their JSON Schema.", no_args_is_help=True)
    app.add_typer(mission_app, name="mission")

    @mission_app.command("check")
    def check(files: list[Path] = typer.Argument(..., help="mission YAML files"),
              json_out: bool = typer.Option(False, "--json", help="print results as JSON")) -> None:
        """Load, validate and plan each mission; exit 2 if any has a problem."""
        results, errors = check_files(files)
        if json_out:
            from learn_hil.cli._common import print_json

            print_json({"ok": results, "errors": errors})
        else:
            for r in results:
                print(f"OK {r['file']}: {r['name']}, {r['drones']} drone(s), up to {r['pieces_max']} pieces "
                      f"({r['bytes_max']} B), {r['duration_s_max']:.1f} s")
        for line in errors:
            print(f"learn-hil: error: {line}", file=sys.stderr)
        if errors:
            sys.exit(2)  # not typer.Exit: non-standalone click would swallow its code

    @mission_app.command("schema")
    def schema() -> None:
        """Print the JSON Schema of mission files (for editor completion)."""
        from learn_hil.cli._common import print_json
        from learn_hil.mission import mission_json_schema

        print_json(mission_json_schema())
