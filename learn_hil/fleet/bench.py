"""`learn-hil bench fleet`: connecting and flying virtual fleets through cflib, against a baseline.

Baseline (measured in the same run, same servers): cflib's plain sequential way, one
`SyncCrazyflie` after the other with no TOC cache, `wait_for_params`, `param.set_value` and
`write_data_sync` for the trajectory (what crazyswarm2's cflib backend and most scripts do).
Ours: `connect_all` in parallel with the persistent TOC cache (cold = empty cache, cached = a
second connect), params set *and verified*, trajectory written and read back.

Then the real-time test: `fly_drones` virtual drones take off and hover for `fly_s` while
logging the default telemetry plan; we count log packets per block from the onboard
timestamps (lost = expected - received), the real-time factor (onboard clock / wall clock) and
late packets (inter-arrival gap over 2 periods, seen on the ground).
"""

from __future__ import annotations

import tempfile
import threading
import time

import numpy as np

from learn_hil.fleet.connect import close_all, connect_all, run_parallel
from learn_hil.fleet.logblocks import VIRTUAL_BUDGET_PACKETS_S, plan_log_blocks
from learn_hil.fleet.preflight import flight_params, set_params
from learn_hil.fleet.state import DroneState
from learn_hil.fleet.upload import pack_trajectory, upload_trajectory

BASE_PORT = 19950


def grid_mission(n: int, *, name: str = "bench-hover", hover_s: float = 1.0):
    """n drones on a 0.6 m grid, each hovering over its pad."""
    from learn_hil.mission import Drone, Mission, TrajectorySettings

    cols = int(np.ceil(np.sqrt(n)))
    fleet = []
    for i in range(n):
        x = (i % cols - (cols - 1) / 2) * 0.6
        y = (i // cols - (cols - 1) / 2) * 0.6
        fleet.append(Drone(id=i, name=f"cf{i:02d}", uri=None, start_m=(x, y, 0.0), start_yaw_rad=0.0,
                           waypoints_m=((x + 0.2, y, 0.8), (x, y, 0.8))))
    return Mission(name=name, fleet=tuple(fleet),
                   trajectory=TrajectorySettings(hover_before_s=0.5, hover_after_s=hover_s))


class _RawElement:
    def __init__(self, data: bytes):
        self._data = data

    def pack(self) -> bytes:
        return self._data


def _baseline(uris, packed, params, timeout_s: float) -> float:
    """Sequential SyncCrazyflie, no cache (in a thread: its waits have no timeout over UDP)."""
    from cflib.crazyflie import Crazyflie
    from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

    from learn_hil.fleet.connect import init_drivers

    init_drivers()
    done = threading.Event()
    err: list[BaseException] = []

    def work():
        try:
            for i, uri in enumerate(uris):
                scf = SyncCrazyflie(uri, cf=Crazyflie())
                scf.open_link()
                try:
                    scf.wait_for_params()
                    for name, value in params.items():
                        if scf.cf.param.toc.get_element_by_complete_name(name) is not None:
                            scf.cf.param.set_value(name, value)
                    mem = scf.cf.mem.get_mems(0x12)[0]
                    mem.trajectory = [_RawElement(packed[i].data)]
                    if not mem.write_data_sync():
                        raise RuntimeError("baseline upload failed")
                    scf.cf.high_level_commander.define_trajectory(1, 0, packed[i].n_pieces)
                finally:
                    scf.close_link()
        except BaseException as exc:  # noqa: BLE001
            err.append(exc)
        finally:
            done.set()

    t0 = time.perf_counter()
    threading.Thread(target=work, daemon=True).start()
    if not done.wait(timeout_s):
        return float("nan")
    if err:
        raise err[0]
    return time.perf_counter() - t0


def _ours(uris, packed, params, cache_dir, timeout_s: float) -> float:
    t0 = time.perf_counter()
    links = connect_all(uris, names=[f"cf{i:02d}" for i in range(len(uris))], timeout_s=timeout_s,
                        cache_dir=cache_dir)
    try:
        states = [DroneState(link, None) for link in links]
        run_parallel(states, lambda s: set_params(s, params, 2.0), timeout_s=timeout_s, what="params")
        run_parallel(states, lambda s: upload_trajectory(s.link, packed[s.link.drone_id], timeout_s=4.0),
                     timeout_s=timeout_s, what="upload")
        return time.perf_counter() - t0
    finally:
        close_all(links)


def _fleet_class(fleet_process: bool):
    if fleet_process:
        from learn_hil.fleet.fleetproc import ChildFleet

        return ChildFleet
    from learn_hil.vcf import VirtualFleet

    return VirtualFleet


def bench_connect(n: int, *, timeout_s: float = 60.0, fleet_process: bool = True) -> dict:
    from learn_hil.trajectory import plan_mission

    VirtualFleet = _fleet_class(fleet_process)  # noqa: N806

    mission = grid_mission(n)
    trajs = plan_mission(mission)
    packed = [pack_trajectory(trajs[d.id]) for d in mission.fleet]
    params = flight_params(mission)
    with VirtualFleet(mission, base_port=BASE_PORT) as fleet, tempfile.TemporaryDirectory() as cache:
        uris = list(fleet.uris)
        base = _baseline(uris, packed, params, timeout_s)
        cold = _ours(uris, packed, params, cache, timeout_s)
        warm = _ours(uris, packed, params, cache, timeout_s)
    return {"drones": n, "baseline_s": base, "cold_s": cold, "cached_s": warm,
            "speedup_cold": base / cold, "speedup_cached": base / warm}


def bench_flight(n: int, fly_s: float, *, budget_packets_s: float = VIRTUAL_BUDGET_PACKETS_S,
                 fleet_process: bool = True) -> dict:
    VirtualFleet = _fleet_class(fleet_process)  # noqa: N806

    mission = grid_mission(n)
    with VirtualFleet(mission, base_port=BASE_PORT) as fleet:
        links = connect_all(list(fleet.uris), names=[d.name for d in mission.fleet], timeout_s=30.0)
        try:
            states = [DroneState(link, d) for link, d in zip(links, mission.fleet, strict=True)]
            plan = plan_log_blocks(mission.telemetry.groups, mission.telemetry.rate_hz, n_drones=n,
                                   budget_packets_s=budget_packets_s, available=links[0].log_toc_names())
            stamps: dict[tuple[int, str], list[tuple[float, int]]] = {}
            lock = threading.Lock()

            def tap(i):
                def cb(ts, _data, lc):
                    with lock:
                        stamps.setdefault((i, lc.name), []).append((time.monotonic(), ts))
                return cb

            for i, s in enumerate(states):
                s.start_logging(plan, 5.0)
                for lc in s.configs:
                    lc.data_received_cb.add_callback(tap(i))
            for s in states:
                s.link.cf.supervisor.send_arming_request(True)
                s.link.cf.high_level_commander.takeoff(0.8, 2.0)
            time.sleep(fly_s)
            for s in states:
                s.link.cf.high_level_commander.land(0.0, 1.0)
            vcf_stats = fleet.status() if hasattr(fleet, "status") else None
        finally:
            close_all(links)
    received = expected = late = 0
    rtf = []
    for (_i, _name), rows in stamps.items():
        host = np.array([r[0] for r in rows])
        ts = np.array([r[1] for r in rows], dtype=float)
        if len(ts) < 3:
            continue
        received += len(ts)
        expected += int(round((ts[-1] - ts[0]) / plan.period_ms)) + 1
        late += int(np.sum(np.diff(host) > 2 * plan.period_ms / 1000.0))
        rtf.append((ts[-1] - ts[0]) / 1000.0 / (host[-1] - host[0]))
    out = {"fleet": "child process" if fleet_process else "in process", "drones": n, "log_rate_hz": plan.rate_hz, "blocks_per_drone": len(plan.blocks),
           "packets_received": received, "packets_lost": max(0, expected - received),
           "late_fraction": late / max(1, received), "real_time_factor": float(np.median(rtf)) if rtf else float("nan")}
    if isinstance(vcf_stats, dict):
        out.update({f"vcf_{k}": v for k, v in vcf_stats.items() if isinstance(v, (int, float))})
    return out


def bench_fleet(sizes: list[int], *, fly_drones: int = 24, fly_s: float = 6.0, in_process_baseline: bool = True) -> dict:
    """Connect rows (fleet in its child process, as `fly` runs it) and the real-time flight test:
    the fleet in a child process (as `fly`), and as the baseline of the same run in this process."""
    rows = [bench_connect(n) for n in sizes]
    headers = ["drones", "baseline_s", "cold_s", "cached_s", "speedup_cold", "speedup_cached"]
    result = {"connect": rows, "connect_headers": headers, "connect_rows": [[r[h] for h in headers] for r in rows]}
    if fly_drones:
        result["flight"] = bench_flight(fly_drones, fly_s, fleet_process=True)
        if in_process_baseline:
            result["flight_in_process"] = bench_flight(fly_drones, fly_s, fleet_process=False)
    return result
