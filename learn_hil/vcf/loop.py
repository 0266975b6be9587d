"""The real-time onboard loop behind every server: one world, N drones, fixed 100 Hz rate.

Each control step (10 ms, also the log tick): queued HL commands are applied and every drone's
setpoint becomes its goal; the flight controller (C-core policy or SBC/tracking) turns state +
goal into rotor thrusts; the world advances; the log snapshot of each
drone is written from exactly what was consumed and produced, and due log blocks are packed.
Deadline misses are counted; after falling > 0.25 s behind the loop re-anchors to the wall
clock (counted as a slip) instead of racing. `speed` < 1 runs the world in slow motion (a step
every dt_s / speed of wall time), evenly, for machines that cannot keep up in real time.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass

import numpy as np

from learn_hil import wire
from learn_hil.trajectory import goal_from_derivatives
from learn_hil.vcf.drone import VirtualDrone, quat_yaw_rad, write_snapshots
from learn_hil.vcf.hlcommander import SetpointBatch

log = logging.getLogger(__name__)
MAX_LAG_S = 0.25


@dataclass
class LoopStats:
    steps: int = 0
    deadline_misses: int = 0
    slips: int = 0
    busy_s: float = 0.0
    wall_s: float = 0.0
    sim_s: float = 0.0
    max_step_s: float = 0.0
    failures: int = 0

    @property
    def real_time_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def miss_fraction(self) -> float:
        return self.deadline_misses / self.steps if self.steps else 0.0

    def as_dict(self) -> dict:
        return {"steps": self.steps, "deadline_misses": self.deadline_misses,
                "miss_fraction": self.miss_fraction, "slips": self.slips,
                "real_time_factor": self.real_time_factor,
                "mean_step_ms": 1000 * self.busy_s / max(1, self.steps),
                "max_step_ms": 1000 * self.max_step_s, "failures": self.failures, "sim_s": self.sim_s, "wall_s": self.wall_s}


class OnboardLoop:
    def __init__(self, drones: list[VirtualDrone], world, flight, *, dt_s: float = 0.01, speed: float = 1.0):
        self.drones, self.world, self.flight = drones, world, flight
        self.dt_s = dt_s
        self.speed = speed  # simulated seconds per wall second
        self.period_s = dt_s / speed  # wall time per step
        self.stats = LoopStats()
        self.tick = 0
        self.lock = threading.Lock()  # held during a step (for consistent external reads)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="vcf-world", daemon=True)
        n = len(drones)
        self.motors_on = np.zeros(n, dtype=bool)
        self.goals = np.zeros((n, 13))
        self.thrust = np.zeros((n, 4))
        self._deriv = np.zeros((n, 4, 4))
        self._setpoints = SetpointBatch()
        self.snap = np.stack([d.snapshot for d in drones])  # (N, V): each drone's snapshot is a row view
        for i, d in enumerate(drones):
            d.snapshot = self.snap[i]

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)

    def _run(self) -> None:
        start = time.perf_counter()
        anchor, anchor_step = start, 0
        while not self._stop.is_set():
            t0 = time.perf_counter()
            try:
                with self.lock:
                    self.step()
            except Exception:  # keep time running; report the first few failures in full
                self.stats.failures += 1
                if self.stats.failures <= 3:
                    log.exception("onboard loop step %d failed", self.tick)
                self.tick += 1
            t1 = time.perf_counter()
            st = self.stats
            st.steps += 1
            st.busy_s += t1 - t0
            st.max_step_s = max(st.max_step_s, t1 - t0)
            deadline = anchor + (self.tick - anchor_step) * self.period_s
            if t1 > deadline:
                st.deadline_misses += 1
                if t1 - deadline > MAX_LAG_S:
                    st.slips += 1
                    anchor, anchor_step = t1, self.tick
            else:
                self._stop.wait(deadline - t1)
            st.wall_s = time.perf_counter() - start
            st.sim_s = self.tick * self.dt_s

    def step(self) -> None:
        """One control step of every drone (call directly only when the thread is not running)."""
        t_s = self.tick * self.dt_s
        t_ms = int(round(t_s * 1000))
        est = self.world.estimate()  # (N, 13)
        yaw = quat_yaw_rad(est[:, 6:10]).tolist()
        hl_rows = []
        for i, d in enumerate(self.drones):
            on, deriv = d.begin_step(t_s, est[i, :3], yaw[i])
            self.motors_on[i] = on
            if deriv is None:
                hl_rows.append(i)
            else:
                self._deriv[i] = deriv
        if hl_rows:
            self._deriv[hl_rows] = self._setpoints.derivatives([self.drones[i].hlc for i in hl_rows], t_s)
        self.goals = goal_from_derivatives(self._deriv)
        out = self.flight.act(self, est, t_ms)
        self.thrust = np.where(self.motors_on[:, None], out.thrust, 0.0)
        self.world.step(self.thrust, self.motors_on, self.goals)
        mean = self.thrust.mean(axis=1)
        mode = np.where(self.motors_on, out.mode, wire.MODE_IDLE)
        for i, d in enumerate(self.drones):
            d.battery.step(self.dt_s, float(mean[i]))
            sup = d.supervisor
            sup.flying = bool(self.motors_on[i])
            sup.hl_active = d.hlc.active()
            sup.hl_finished = d.hlc.trajectory_running and d.hlc.finished(t_s)
            if sup.locked:
                mode[i] = wire.MODE_EMERGENCY
        write_snapshots(self.snap, self.drones, est=est, goals=self.goals, nbr=out.neighbor_obs,
                        tof_mm=out.tof_mm, thrust=self.thrust, attention=out.attention, step=self.tick,
                        tof_age_ms=out.tof_age_ms, nbr_count=out.nbr_count, mode=mode, t_ms=t_ms,
                        motors_on=self.motors_on)
        queued = 0
        for d in self.drones:
            queued += d.end_step(self.tick, t_ms)
        if queued:
            self.drones[0].notify()
        self.tick += 1
