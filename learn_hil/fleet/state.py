"""Per-drone ground state during a flight: its link, its log stream, its latest readings."""

from __future__ import annotations

import collections
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from learn_hil.errors import LinkTimeout
from learn_hil.fleet.connect import DroneLink
from learn_hil.fleet.logblocks import LogPlan, SampleAssembler, make_log_configs

PHASES = ("connect", "preflight", "upload", "armed", "takeoff", "hover", "trajectory", "hold",
          "landing", "landed", "lost", "stopped")


@dataclass
class DroneState:
    """What the ground knows about one drone. Written by cflib threads, read by the flight loop."""

    link: DroneLink
    drone: object  # learn_hil.mission.Drone
    plan: LogPlan | None = None
    assembler: SampleAssembler | None = None
    phase: str = "connect"
    pos_m: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    battery_v: float = float("nan")
    last_sample_s: float = 0.0  # time.monotonic of the newest log sample
    clock_offset_s: float = float("inf")  # min over samples of (host monotonic - onboard s)
    newest_onboard_ms: int = -1  # the newest onboard timestamp (unwrapped), -1 before the first
    history: collections.deque = field(default_factory=lambda: collections.deque(maxlen=200))
    track_err_m: float = float("nan")
    max_track_err_m: float = 0.0
    status: str = "ok"  # ok | lost | aborted | failed
    lost_at_s: float | None = None
    configs: list = field(default_factory=list)
    reported_hash: str | None = None
    _pos_keys: tuple[str, ...] = ()
    _lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def name(self) -> str:
        return self.link.name

    def start_logging(self, plan: LogPlan, timeout_s: float) -> None:
        """Add and start every block of `plan`; waits for each START reply within `timeout_s`."""
        self.plan = plan
        self.assembler = SampleAssembler(plan)
        names = {v.full_name for b in plan.blocks for v in b.variables}
        self._pos_keys = next((keys for keys in (("learnSt.px", "learnSt.py", "learnSt.pz"),
                                                 ("stateEstimate.x", "stateEstimate.y", "stateEstimate.z"))
                               if set(keys) <= names), ())
        configs = make_log_configs(plan)
        started = threading.Semaphore(0)
        for lc in configs:
            lc.data_received_cb.add_callback(self._on_data)
            lc.started_cb.add_callback(lambda _lc, ok: ok and started.release())
            self.link.cf.log.add_config(lc)
            lc.start()
        self.configs = configs
        deadline = time.monotonic() + timeout_s
        for _ in configs:
            if not started.acquire(timeout=max(0.0, deadline - time.monotonic())):
                raise LinkTimeout(f"{self.name} ({self.link.uri}): log blocks not started within {timeout_s:g} s")

    def _on_data(self, timestamp_ms, data: dict, logconf) -> None:
        now = time.monotonic()
        self.assembler.add(logconf.name, timestamp_ms, data)
        with self._lock:
            self.last_sample_s = now
            self.newest_onboard_ms = self.assembler.newest_ms
            self.clock_offset_s = min(self.clock_offset_s, now - timestamp_ms / 1000.0)
            latest = self.assembler.latest
            if any(k in data for k in self._pos_keys) and all(k in latest for k in self._pos_keys):
                self.pos_m = np.array([latest[k] for k in self._pos_keys])
                self.history.append((now, self.pos_m))
            if "pm.vbat" in data:
                self.battery_v = float(data["pm.vbat"])

    def timeline_s(self, t0: float) -> float | None:
        """Now on the recording's timeline (seconds since host monotonic `t0`) by this drone's
        clock: its newest sample's onboard time mapped as the recording maps samples, plus the
        host time since that sample arrived. None before the first sample."""
        with self._lock:
            if self.newest_onboard_ms < 0 or not np.isfinite(self.clock_offset_s):
                return None
            since_s = time.monotonic() - self.last_sample_s
            return self.newest_onboard_ms / 1000.0 + self.clock_offset_s - t0 + since_s

    def recent_positions(self, window_s: float) -> np.ndarray:
        """Positions received in the last `window_s` seconds, `(n, 3)`."""
        now = time.monotonic()
        with self._lock:
            pts = [p for t, p in self.history if now - t <= window_s]
        return np.array(pts).reshape(-1, 3)
