"""`learn-hil bench telemetry`: 24 drones x 100 Hz into MCAP + Rerun, against the naive way.

Ours: FlightRecorder fed one sample per drone per call (as `fly` does), protobuf MCAP in small
zstd chunks and Rerun via batched `send_columns`. Baseline (same run): one JSON message per
sample into MCAP (1 MiB chunks) and per-sample `rr.log` calls into an .rrd. Rates are flight
seconds recorded per wall second (multiples of real time). Loss on kill: a child process
records at real-time pace and is SIGKILLed; the loss is the last flight time it had handed
to the recorder minus the last one recovered from the truncated file.

Imports (rerun, mcap, protobuf schemas) are warmed before timing: a flight pays them once at
start-up, and timing them made "ours" (run first) look slower than it is. Each way runs
`repeats` times, alternating, and best and median are reported for wall and process CPU time
(CPU time includes Rerun's own threads); the machine is shared, so wall time is noisy.

Also `python -m learn_hil.telemetry.bench child PATH N_DRONES RATE_HZ PACE` (the child).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from learn_hil.onboard import layout


def synthetic_mission(n_drones: int):
    from learn_hil.mission import Cylinder, Drone, Mission, World

    fleet = tuple(Drone(id=i + 1, name=f"cf{i + 1:02d}", uri=None, start_m=(-3.0 + 0.25 * i, -3.0, 0.0),
                        start_yaw_rad=0.0, waypoints_m=((3.0 - 0.25 * i, 3.0, 1.0),)) for i in range(n_drones))
    obstacles = tuple(Cylinder(x, y, 0.2) for x, y in ((0.0, 0.0), (1.0, -1.0), (-1.0, 1.2)))
    return Mission(name="bench", fleet=fleet, world=World(obstacles=obstacles))


def synthetic_trajectories(n_drones: int, duration_s: float = 10.0) -> dict:
    from learn_hil.telemetry.payload import StoredTrajectory

    out = {}
    for i in range(n_drones):
        c = np.zeros((1, 4, 8))
        c[0, :3, 0] = (-3.0 + 0.25 * i, -3.0, 1.0)
        c[0, :2, 1] = 6.0 / duration_s
        out[i + 1] = StoredTrajectory(c, np.array([duration_s]))
    return out


def synthetic_columns(drone_index: int, t_s: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Plausible samples of one drone at times t_s (n,): smooth motion plus sensor noise."""
    n = len(t_s)
    phase = 0.3 * drone_index
    pos = np.column_stack([np.cos(0.2 * t_s + phase) * 2, np.sin(0.2 * t_s + phase) * 2, np.full(n, 1.0)])
    pos += rng.normal(0, 0.002, (n, 3))
    vel = np.column_stack([-0.4 * np.sin(0.2 * t_s + phase), 0.4 * np.cos(0.2 * t_s + phase), np.zeros(n)])
    yaw = 0.2 * t_s + phase
    quat = np.column_stack([np.zeros(n), np.zeros(n), np.sin(yaw / 2), np.cos(yaw / 2)])
    frame = np.floor(t_s * layout.TOF_RATE_HZ).astype(np.int64)  # ToF frames at 15 Hz, held
    first, inverse = np.unique(frame, return_inverse=True)
    frames = np.full((len(first), layout.TOF_DIM), 2000, np.int16)
    hits = rng.random(frames.shape) < 0.3
    frames[hits] = rng.integers(300, 1999, hits.sum())
    tof = frames[inverse]
    goal = np.zeros((n, layout.GOAL_DIM))
    goal[:, :3] = pos + rng.normal(0, 0.02, (n, 3))
    goal[:, 3:6] = vel
    att = rng.random((n, 9))
    att /= att.reshape(n, 3, 3).sum(axis=2, keepdims=True).repeat(3, axis=2).reshape(n, 9)
    return {
        "t_s": t_s, "onboard_ms": (t_s * 1000).astype(np.uint32), "pos_m": pos, "vel_mps": vel,
        "quat_xyzw": quat, "omega_radps": rng.normal(0, 0.05, (n, 3)), "tof_mm": tof, "goal": goal,
        "neighbor_obs": rng.normal(0, 1, (n, layout.NEIGHBOR_DIM)), "thrust": 0.5 + rng.normal(0, 0.02, (n, 4)),
        "attention": att, "battery_v": np.full(n, 3.9), "link_quality": np.full(n, 0.98),
        "mode": np.ones(n, np.uint8), "step": np.arange(n, dtype=np.uint32),
    }


def _ticks(n_drones: int, rate_hz: float, duration_s: float, seed: int = 0):
    """Precomputed per-tick rows: list over ticks of list over drones of 1-sample column dicts."""
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    t = np.arange(n) / rate_hz
    per_drone = [synthetic_columns(i, t, rng) for i in range(n_drones)]
    return t, per_drone


def run_ours(out: Path, n_drones: int, rate_hz: float, duration_s: float) -> dict:
    from learn_hil.telemetry.recorder import FlightRecorder

    t, data = _ticks(n_drones, rate_hz, duration_s)
    rows = [[{k: v[j:j + 1] for k, v in d.items()} for d in data] for j in range(len(t))]
    mission = synthetic_mission(n_drones)
    path = out / "ours.mcap"
    start = time.perf_counter()
    cpu0 = time.process_time()
    with FlightRecorder(path, mission, trajectories=synthetic_trajectories(n_drones), backend="bench",
                        policy_hash=None) as rec:
        for tick in rows:
            for i, row in enumerate(tick):
                rec.add_samples(i + 1, row)
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu0
    return {"wall_s": wall, "cpu_s": cpu, "x_real_time": duration_s / wall, "x_real_time_cpu": duration_s / cpu,
            "mcap_bytes": path.stat().st_size, "rrd_bytes": path.with_suffix(".rrd").stat().st_size}


def run_baseline(out: Path, n_drones: int, rate_hz: float, duration_s: float) -> dict:
    """The naive way: JSON MCAP messages and per-sample rr.log calls."""
    import rerun as rr
    from mcap.writer import Writer

    t, data = _ticks(n_drones, rate_hz, duration_s)
    path = out / "baseline.mcap"
    rrd = out / "baseline.rrd"
    start = time.perf_counter()
    cpu0 = time.process_time()
    rec = rr.RecordingStream("learn-hil-baseline")
    rec.save(str(rrd))
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("DroneSample", "jsonschema", json.dumps({"type": "object"}).encode())
        chans = [w.register_channel(f"/cf{i + 1:02d}/telemetry", "json", sid) for i in range(n_drones)]
        for j, tj in enumerate(t.tolist()):
            rec.set_time("time", duration=tj)
            for i, d in enumerate(data):
                row = {k: v[j].tolist() for k, v in d.items()}
                ns = int(tj * 1e9)
                w.add_message(chans[i], ns, json.dumps(row).encode(), ns)
                p = f"/world/cf{i + 1:02d}"
                rec.log(p, rr.Transform3D(translation=row["pos_m"], quaternion=row["quat_xyzw"]))
                rec.log(f"/plots/cf{i + 1:02d}/tof", rr.Scalars(np.asarray(row["tof_mm"], np.float64) / 1000))
                rec.log(f"/plots/cf{i + 1:02d}/thrust", rr.Scalars(row["thrust"]))
                rec.log(f"/plots/cf{i + 1:02d}/attention", rr.Scalars(row["attention"]))
                rec.log(f"/plots/cf{i + 1:02d}/link", rr.Scalars(row["link_quality"]))
        w.finish()
    rec.flush()
    rec.disconnect()
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu0
    return {"wall_s": wall, "cpu_s": cpu, "x_real_time": duration_s / wall, "x_real_time_cpu": duration_s / cpu,
            "mcap_bytes": path.stat().st_size, "rrd_bytes": rrd.stat().st_size}


def measure_kill_loss(out: Path, n_drones: int = 24, rate_hz: float = 100.0, run_s: float = 2.0,
                      pace: float = 1.0, timeout_s: float = 60.0) -> dict:
    """SIGKILL a child recording at `pace` x real time after run_s seconds of feeding; -> loss."""
    from learn_hil.telemetry.mcap_reader import read_recording

    path = out / f"killed_{pace:g}.mcap"
    env = dict(os.environ, RERUN_ANALYTICS="0")
    proc = subprocess.Popen([sys.executable, "-m", "learn_hil.telemetry.bench", "child", str(path),
                             str(n_drones), str(rate_hz), str(pace)], stdout=subprocess.PIPE, text=True, env=env)
    fed = -1.0
    deadline = time.monotonic() + timeout_s
    started = None
    try:
        assert proc.stdout is not None
        for line in proc.stdout:
            if line.startswith("fed "):
                fed = float(line.split()[1])
                if started is None:
                    started = time.monotonic()
                if time.monotonic() - started >= run_s:
                    break
            if time.monotonic() > deadline:
                break
        proc.send_signal(signal.SIGKILL)
        # lines already written before the kill: the child may have fed more than we read
        rest = proc.communicate(timeout=10)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
    for line in rest.splitlines():
        if line.startswith("fed "):
            fed = float(line.split()[1])
    rec = read_recording(path)
    last = max((float(c["t_s"][-1]) for c in rec.drones.values() if len(c.get("t_s", ()))), default=0.0)
    counts = [len(c["t_s"]) for c in rec.drones.values()]
    return {"pace": pace, "fed_until_s": fed, "recovered_until_s": last, "lost_s": max(0.0, fed - last),
            "recovered": rec.recovered, "lost_bytes": rec.lost_bytes, "chunks": rec.chunks,
            "samples_recovered": int(sum(counts))}


def child(path: str, n_drones: int, rate_hz: float, pace: float) -> None:
    """Record synthetic samples forever at pace x real time, printing 'fed T' after each tick."""
    from learn_hil.telemetry.recorder import FlightRecorder

    rng = np.random.default_rng(1)
    rec = FlightRecorder(path, synthetic_mission(n_drones), trajectories=synthetic_trajectories(n_drones),
                         backend="bench", policy_hash=None, rrd=True)
    t0 = time.monotonic()
    block = 10  # samples per drone per call
    j = 0
    while True:
        t = (j + np.arange(block)) / rate_hz
        for i in range(n_drones):
            rec.add_samples(i + 1, synthetic_columns(i, t, rng))
        j += block
        print(f"fed {t[-1]:.4f}", flush=True)
        if pace > 0:
            ahead = t[-1] / pace - (time.monotonic() - t0)
            if ahead > 0:
                time.sleep(ahead)


def warm_imports() -> None:
    """Import what both ways use before timing (a flight pays this once, not per second)."""
    import foxglove_schemas_protobuf.FrameTransforms_pb2  # noqa: F401
    import mcap.writer  # noqa: F401
    import rerun  # noqa: F401
    import zstandard  # noqa: F401

    from learn_hil.telemetry import recorder, rerun_sink, schema, topics  # noqa: F401

    schema.sample_descriptor_set()
    for name in (topics.SCHEMA_FRAME_TRANSFORMS, topics.SCHEMA_SCENE_UPDATE, topics.SCHEMA_POSES_IN_FRAME,
                 topics.SCHEMA_LOG):
        schema.foxglove_descriptor_set(name)


def _summarise(runs: list[dict]) -> dict:
    """The median run (by wall rate) plus best/median of the wall and CPU rates over all runs."""
    by_wall = sorted(runs, key=lambda r: r["x_real_time"])
    out = dict(by_wall[len(by_wall) // 2])
    wall = [r["x_real_time"] for r in runs]
    cpu = [r["x_real_time_cpu"] for r in runs]
    out.update({"runs": len(runs), "x_real_time_best": max(wall), "x_real_time_median": float(np.median(wall)),
                "x_real_time_cpu_best": max(cpu), "x_real_time_cpu_median": float(np.median(cpu))})
    return out


def bench(n_drones: int = 24, rate_hz: float = 100.0, duration_s: float = 20.0,
          baseline_s: float = 4.0, kill: bool = True, repeats: int = 3) -> dict:
    """Ours and the baseline `repeats` times each, alternating (the machine is shared: a load
    spike hits both), imports warmed first; ratios are median over median (and best over best)."""
    warm_imports()
    with tempfile.TemporaryDirectory(prefix="learn-hil-bench-") as tmp:
        out = Path(tmp)
        ours_runs, base_runs = [], []
        for _ in range(max(1, int(repeats))):
            ours_runs.append(run_ours(out, n_drones, rate_hz, duration_s))
            base_runs.append(run_baseline(out, n_drones, rate_hz, baseline_s))
        ours, base = _summarise(ours_runs), _summarise(base_runs)
        drone_minutes_ours = n_drones * duration_s / 60.0
        drone_minutes_base = n_drones * baseline_s / 60.0
        result = {
            "drones": n_drones, "rate_hz": rate_hz, "flight_s": duration_s, "baseline_flight_s": baseline_s,
            "ours": ours, "baseline": base,
            "ours_mcap_bytes_per_drone_minute": ours["mcap_bytes"] / drone_minutes_ours,
            "ours_rrd_bytes_per_drone_minute": ours["rrd_bytes"] / drone_minutes_ours,
            "baseline_mcap_bytes_per_drone_minute": base["mcap_bytes"] / drone_minutes_base,
            "baseline_rrd_bytes_per_drone_minute": base["rrd_bytes"] / drone_minutes_base,
            "speedup_vs_baseline": ours["x_real_time_median"] / base["x_real_time_median"],
            "speedup_vs_baseline_best": ours["x_real_time_best"] / base["x_real_time_best"],
            "speedup_vs_baseline_cpu": ours["x_real_time_cpu_median"] / base["x_real_time_cpu_median"],
        }
        result["mcap_size_ratio_baseline_over_ours"] = (result["baseline_mcap_bytes_per_drone_minute"]
                                                        / result["ours_mcap_bytes_per_drone_minute"])
        if kill:
            result["kill_real_time"] = measure_kill_loss(out, n_drones, rate_hz, run_s=2.0, pace=1.0)
            result["kill_flat_out"] = measure_kill_loss(out, n_drones, rate_hz, run_s=2.0, pace=0.0)
        return result


if __name__ == "__main__":
    if len(sys.argv) == 6 and sys.argv[1] == "child":
        child(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
    else:
        print("usage: python -m learn_hil.telemetry.bench child PATH N_DRONES RATE_HZ PACE", file=sys.stderr)
        sys.exit(2)
