"""Measure the virtual fleet: connect times, log rates, real-time factor and deadline misses.

Each drone gets one 100 Hz log block (the state group, 6 floats); all drones take off to
hover and stay there for `duration_s` while the loop statistics are sampled.
"""

from __future__ import annotations

import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from learn_hil.mission import Drone, Mission


def grid_mission(n: int, spacing_m: float = 0.7) -> Mission:
    side = int(np.ceil(np.sqrt(n)))
    fleet = []
    for i in range(n):
        x = (i % side - (side - 1) / 2) * spacing_m
        y = (i // side - (side - 1) / 2) * spacing_m
        fleet.append(Drone(i + 1, f"cf{i + 1:02d}", None, (x, y, 0.0), 0.0, ((x, y, 0.6),)))
    return Mission(name=f"grid-{n}", fleet=tuple(fleet))


def run(n: int, *, controller: str = "auto", duration_s: float = 5.0, base_port: int = 19850) -> dict:
    from cflib.crazyflie.log import LogConfig

    from learn_hil.fleet.connect import DroneLink
    from learn_hil.vcf.fleet import VirtualFleet

    mission = grid_mission(n)
    out: dict = {"drones": n}
    cache = tempfile.mkdtemp(prefix="vcf-toc-")
    with VirtualFleet(mission, base_port=base_port, controller=controller) as fleet:
        out["controller"] = fleet.controller
        t0 = time.perf_counter()
        def connect(uri: str) -> DroneLink:
            link = DroneLink(uri, cache_dir=cache)
            link.open(20.0)
            return link

        first = connect(fleet.uris[0])  # fills the TOC cache
        out["connect_one_cold_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        with ThreadPoolExecutor(max_workers=min(n, 32)) as ex:
            links = [first] + list(ex.map(connect, fleet.uris[1:]))
        out["connect_all_cached_s"] = time.perf_counter() - t0
        counts = [0] * n
        lock = threading.Lock()

        def make_cb(i):
            def cb(_ts, _data, _conf):
                with lock:
                    counts[i] += 1
            return cb

        try:
            for i, cf in enumerate(link.cf for link in links):
                lc = LogConfig("st", period_in_ms=10)
                for v in ("stateEstimate.x", "stateEstimate.y", "stateEstimate.z",
                          "stateEstimate.vx", "stateEstimate.vy", "stateEstimate.vz"):
                    lc.add_variable(v, "float")
                lc.data_received_cb.add_callback(make_cb(i))
                cf.log.add_config(lc)
                lc.start()
                cf.high_level_commander.takeoff(0.6, 1.5)
            time.sleep(1.0)
            s0 = dict(fleet.loop.stats.as_dict())
            c0, sent0 = list(counts), sum(d.log_sent for d in fleet.drones)
            t0 = time.perf_counter()
            time.sleep(duration_s)
            wall = time.perf_counter() - t0
            rtts = []
            for k in range(20):  # reply latency while everything runs: param write -> echo
                t1 = time.perf_counter()
                links[-1].set_param("learn.thrustOff", 0.001 * (k % 2), 2.0)
                rtts.append(time.perf_counter() - t1)
            s1 = fleet.loop.stats.as_dict()
            sent1 = sum(d.log_sent for d in fleet.drones)
            received = sum(counts) - sum(c0)
            steps = s1["steps"] - s0["steps"]
            out.update(
                real_time_factor=(s1["sim_s"] - s0["sim_s"]) / wall,
                deadline_miss_fraction=(s1["deadline_misses"] - s0["deadline_misses"]) / max(1, steps),
                mean_step_ms=s1["mean_step_ms"], max_step_ms=s1["max_step_ms"],
                log_rate_hz_per_drone=received / wall / n,
                log_sent=sent1 - sent0, log_received=received,
                log_loss_fraction=max(0.0, 1 - received / max(1, sent1 - sent0)),
                hovering=int(np.sum(fleet.positions()[:, 2] > 0.4)),
                param_rtt_ms_median=1000 * float(np.median(rtts)), param_rtt_ms_max=1000 * max(rtts),
            )
        finally:
            for link in links:
                link.close()
    return out
