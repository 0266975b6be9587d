"""Safety of a flight: operator interrupts, link watchdog, geofence, tracking, battery, timeouts.

- Ctrl-C / SIGTERM (first): every drone lands (`abort`). A second one, or landing that takes
  longer than `land_duration_s + EMERGENCY_GRACE_S`, sends the emergency stop to every drone.
- A drone silent for `safety.link_lost_timeout_s` (cflib pings every 100 ms, so silence means
  the link is gone) is marked lost and recorded; the others land (`on_link_lost: land_all`) or
  carry on (`continue`).
- Outside the geofence, tracking error above `TRACKING_ABORT_M`, battery below
  `safety.min_battery_v` in flight, or flight time above `safety.max_flight_time_s`: land all.
"""

from __future__ import annotations

import signal
import threading

import numpy as np

TRACKING_WARN_M = 0.5
# Avoidance (the SBC, the policy) leaves the plan far behind at a crossing: in the bilateral swap the four drones
# meet at the centre, and over 7 passing flights each drone's largest error was 0.97-1.79 m; at 2.0 m one CI
# flight (a drone held at the centre 2.1 m from its goal) was aborted. A drone stuck there is at most about half
# the arena's diagonal off; 3 m still catches one left behind at its start or flying away (so does the geofence).
TRACKING_ABORT_M = 3.0
EMERGENCY_GRACE_S = 3.0
GEOFENCE_MARGIN_M = 0.0
COLLISION_DISTANCE_M = 0.092  # two Crazyflie arm radii (learn-reference-facts.md)


class SafetyGuard:
    """Context manager turning SIGINT/SIGTERM into flags the flight loop polls (main thread only)."""

    def __init__(self):
        self.abort = threading.Event()
        self.emergency = threading.Event()
        self.reason = ""
        self._previous: dict[int, object] = {}

    def request_abort(self, reason: str) -> None:
        if not self.abort.is_set():
            self.reason = reason
            self.abort.set()

    def _handler(self, signum, _frame) -> None:
        name = signal.Signals(signum).name
        if self.abort.is_set():
            self.emergency.set()
        self.request_abort(f"{name} from the operator")

    def __enter__(self) -> SafetyGuard:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for sig, prev in self._previous.items():
            signal.signal(sig, prev)
        self._previous.clear()


def geofence_of(mission) -> tuple[np.ndarray, np.ndarray]:
    """(min corner, max corner) in metres: the mission's geofence, or the room."""
    if mission.safety.geofence_m is not None:
        lo, hi = mission.safety.geofence_m
        return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    sx, sy, sz = mission.world.room_size_m
    return np.array([-sx / 2, -sy / 2, -0.5]), np.array([sx / 2, sy / 2, sz])


def outside_geofence(pos_m: np.ndarray, fence: tuple[np.ndarray, np.ndarray]) -> bool:
    lo, hi = fence
    return bool(np.any(pos_m < lo - GEOFENCE_MARGIN_M) or np.any(pos_m > hi + GEOFENCE_MARGIN_M))


def min_pairwise_distance(pos_m: np.ndarray) -> tuple[float, tuple[int, int] | None]:
    """Smallest distance between rows of `pos_m (n, 3)` (NaN rows ignored) and the pair."""
    ok = np.isfinite(pos_m).all(axis=1)
    idx = np.flatnonzero(ok)
    if len(idx) < 2:
        return float("inf"), None
    p = pos_m[idx]
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    k = int(np.argmin(d))
    i, j = divmod(k, len(idx))
    return float(d[i, j]), (int(idx[i]), int(idx[j]))
