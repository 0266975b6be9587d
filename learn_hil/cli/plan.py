"""`learn-hil plan MISSION [--json] [--plot PNG]` and `learn-hil bench minsnap`."""

from __future__ import annotations

from pathlib import Path

import typer


def plan_report(mission_path: Path) -> tuple[object, dict, dict]:
    """(mission, trajectories, JSON-ready report) for a mission file."""
    from learn_hil.mission import load_mission
    from learn_hil.trajectory import TRAJECTORY_MEMORY_BYTES, plan_mission, trajectory_bytes

    mission = load_mission(mission_path)
    trajectories = plan_mission(mission)
    fmt = mission.trajectory.format
    drones = []
    for drone in mission.fleet:
        traj = trajectories[drone.id]
        peak_v, peak_a = traj.peak_speed_acc()
        drones.append({
            "id": drone.id, "name": drone.name, "uri": drone.uri,
            "n_pieces": traj.n_pieces, "total_duration_s": traj.total_duration_s,
            "peak_speed_mps": peak_v, "peak_acc_mps2": peak_a,
            "bytes": trajectory_bytes(traj, fmt), "format": fmt,
            "pieces": [{"duration_s": float(d), "coefficients": {axis: c.tolist() for axis, c in
                                                                   zip(("x", "y", "z", "yaw"), coeffs, strict=True)}}
                       for d, coeffs in zip(traj.durations_s, traj.coeffs, strict=True)],
        })
    report = {"mission": mission.name, "file": str(mission_path), "memory_bytes": TRAJECTORY_MEMORY_BYTES,
              "limits": {"speed_mps": mission.trajectory.speed_mps, "max_speed_mps": mission.trajectory.max_speed_mps,
                         "max_acc_mps2": mission.trajectory.max_acc_mps2},
              "coefficient_order": "ascending powers of local time; yaw in rad", "drones": drones}
    return mission, trajectories, report


def plot_plan(mission, trajectories: dict, png: Path) -> None:
    """Top-down view of obstacles and planned paths, and the speed profile of each drone."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from learn_hil.mission import mission_obstacles

    fig, (top, speed) = plt.subplots(1, 2, figsize=(12, 5.5), gridspec_kw={"width_ratios": [1.1, 1]})
    sx, sy, _ = mission.world.room_size_m
    top.add_patch(plt.Rectangle((-sx / 2, -sy / 2), sx, sy, fill=False, lw=1.5, color="k"))
    for cyl in mission_obstacles(mission):
        top.add_patch(plt.Circle((cyl.x_m, cyl.y_m), cyl.radius_m, color="0.45"))
    for drone in mission.fleet:
        traj = trajectories[drone.id]
        t = np.linspace(0.0, traj.total_duration_s, 400)
        p = traj.evaluate(t)
        (line,) = top.plot(p[:, 0], p[:, 1], lw=1.5, label=drone.name)
        top.plot(*drone.start_m[:2], "o", color=line.get_color())
        top.plot(*drone.goal_m[:2], "*", ms=11, color=line.get_color())
        speed.plot(t, np.linalg.norm(traj.evaluate(t, 1)[:, :3], axis=1), color=line.get_color(), label=drone.name)
    top.set_aspect("equal")
    top.set_xlim(-sx / 2 - 0.2, sx / 2 + 0.2)
    top.set_ylim(-sy / 2 - 0.2, sy / 2 + 0.2)
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title(f"{mission.name}: planned paths (o start, * goal)")
    speed.axhline(mission.trajectory.speed_mps, ls="--", color="0.5", lw=1)
    speed.set_xlabel("trajectory time (s)")
    speed.set_ylabel("speed (m/s)")
    speed.set_title("speed profile")
    speed.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def bench_minsnap(repeats: int = 50) -> list[dict]:
    """Time plan_min_snap (4 axes) vs the dense unscaled KKT reference for 2, 5, 10, 30 waypoints."""
    import time

    import numpy as np

    from learn_hil.trajectory import allocate_durations, plan_min_snap, solve_min_snap_dense_reference
    from learn_hil.trajectory.minsnap import solve_min_snap

    rng = np.random.default_rng(0)
    rows = []
    for n_waypoints in (2, 5, 10, 30):
        points = np.cumsum(rng.normal(size=(n_waypoints, 3)), axis=0)
        values = np.column_stack([points, np.linspace(0.0, 1.0, n_waypoints)])
        durations = allocate_durations(values, 0.5)

        def best_of(fn, reps: int) -> float:
            fn()
            best = float("inf")
            for _ in range(3):
                start = time.perf_counter()
                for _ in range(reps):
                    fn()
                best = min(best, (time.perf_counter() - start) / reps)
            return best

        ours_s = best_of(lambda values=values: plan_min_snap(values), repeats)
        solve_s = best_of(lambda values=values, d=durations: solve_min_snap(values, d), repeats)
        ref_s = best_of(lambda values=values, d=durations: solve_min_snap_dense_reference(values, d),
                        max(3, repeats // 10))
        ours = solve_min_snap(values, durations)
        ref = solve_min_snap_dense_reference(values, durations)
        rows.append({"waypoints": n_waypoints, "pieces": n_waypoints - 1, "plan_ms": ours_s * 1e3,
                     "solve_ms": solve_s * 1e3, "dense_kkt_ms": ref_s * 1e3, "speedup": ref_s / solve_s,
                     "max_coeff_diff": float(np.abs(ours - ref).max())})
    return rows


def register(app: typer.Typer, bench: typer.Typer) -> None:
    @app.command("plan")
    def plan(mission: Path = typer.Argument(..., help="mission YAML file"),
             json_out: bool = typer.Option(False, "--json", help="print pieces, sizes and limits as JSON"),
             plot: Path | None = typer.Option(None, "--plot", help="write a PNG: top-down paths + speed profile")) -> None:
        """Min-snap trajectories per drone: pieces, durations, peak speed/acceleration, bytes used."""
        from learn_hil.cli._common import print_json, print_table

        mission_obj, trajectories, report = plan_report(mission)
        if plot is not None:
            plot_plan(mission_obj, trajectories, plot)
        if json_out:
            print_json(report)
            return
        print(f"{report['mission']}: {len(report['drones'])} drone(s), trajectory memory "
              f"{report['memory_bytes']} B, speed {report['limits']['speed_mps']} m/s")
        print_table(["drone", "pieces", "duration_s", "peak_mps", "peak_mps2", "bytes"],
                    [[d["name"], d["n_pieces"], d["total_duration_s"], d["peak_speed_mps"], d["peak_acc_mps2"],
                      f"{d['bytes']} ({d['format']})"] for d in report["drones"]])
        if plot is not None:
            print(f"plot: {plot}")

    @bench.command("minsnap")
    def minsnap(json_out: bool = typer.Option(False, "--json", help="print results as JSON"),
                repeats: int = typer.Option(50, help="timed repetitions per size")) -> None:
        """Min-snap planning time (4 axes) vs a dense unscaled KKT solve, 2/5/10/30 waypoints."""
        from learn_hil.cli._common import print_json, print_table

        rows = bench_minsnap(repeats)
        if json_out:
            print_json({"benchmark": "minsnap", "baseline": "dense unscaled KKT (numpy lstsq)", "rows": rows})
            return
        print_table(["waypoints", "plan_ms", "solve_ms", "dense_kkt_ms", "speedup", "max_coeff_diff"],
                    [[r["waypoints"], r["plan_ms"], r["solve_ms"], r["dense_kkt_ms"], f"{r['speedup']:.1f}x",
                      f"{r['max_coeff_diff']:.1e}"] for r in rows])
        print("plan = allocation + solve + limit check; solve = the scaled reduced system; "
              "speedup = dense_kkt / solve")
