"""Where a flight's data goes: `learn_hil.telemetry.FlightRecorder` (MCAP + .rrd).

The flight loop only talks to the small `Recorder` protocol below (the FlightRecorder API of
TEAM.md). While the telemetry package is not importable, `FallbackRecorder` keeps the flight's
data anyway (raw columns in an `.npz` next to where the MCAP would be, plus the events and the
mission YAML), so no flight is ever lost; it is not a second MCAP writer.
"""

from __future__ import annotations

import json
import threading
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Protocol

import numpy as np


class Recorder(Protocol):
    path: Path

    def add_samples(self, drone_id: int, columns: dict[str, np.ndarray]) -> None: ...
    def add_event(self, t_s: float, level: str, text: str, drone_id: int | None = None) -> None: ...
    def close(self) -> None: ...


def log_path(out_dir: str | Path, mission_name: str, *, now: datetime | None = None) -> Path:
    """`<out_dir>/<utc>_<mission-name>.mcap` (UTC like 20260101T120000Z)."""
    now = now or datetime.now(UTC)
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in mission_name)
    return Path(out_dir) / f"{now.strftime('%Y%m%dT%H%M%S')}{now.microsecond // 1000:03d}Z_{safe}.mcap"


class FallbackRecorder:
    """Keeps every sample and event; `close()` writes `<path>.npz` and `<path>.json`."""

    def __init__(self, mcap_path: Path, mission, *, trajectories, backend: str, policy_hash: str | None):
        self.path = Path(mcap_path).with_suffix(".npz")
        self._meta = {"mission": mission.name, "mission_yaml": mission.source_text, "backend": backend,
                      "policy_hash": policy_hash, "created_utc": datetime.now(UTC).isoformat(),
                      "trajectories": {str(k): {"coeffs": np.asarray(v.coeffs).tolist(),
                                                "durations_s": np.asarray(v.durations_s).tolist()}
                                       for k, v in trajectories.items()},
                      "events": []}
        self._chunks: dict[int, list[dict[str, np.ndarray]]] = {}
        self._lock = threading.Lock()
        self._closed = False

    def add_samples(self, drone_id: int, columns: dict[str, np.ndarray]) -> None:
        with self._lock:
            self._chunks.setdefault(drone_id, []).append(columns)

    def add_event(self, t_s: float, level: str, text: str, drone_id: int | None = None) -> None:
        with self._lock:
            self._meta["events"].append({"t_s": t_s, "level": level, "text": text, "drone_id": drone_id})

    def close(self) -> None:
        with self._lock:
            if self._closed:
                return
            self._closed = True
            arrays = {}
            for drone_id, chunks in self._chunks.items():
                for key in chunks[0]:
                    parts = [c[key] for c in chunks if key in c]
                    arrays[f"cf{drone_id}/{key}"] = np.concatenate(parts)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            np.savez(self.path, **arrays)
            self.path.with_suffix(".json").write_text(json.dumps(self._meta, indent=1))


def open_recorder(out_dir: str | Path, mission, *, trajectories, backend: str, policy_hash: str | None,
                  viewer: str = "none") -> Recorder:
    """A FlightRecorder when the telemetry package is importable, else the fallback."""
    path = log_path(out_dir, mission.name)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        from learn_hil.telemetry import FlightRecorder
    except ImportError:
        return FallbackRecorder(path, mission, trajectories=trajectories, backend=backend, policy_hash=policy_hash)
    rec = FlightRecorder(path, mission, trajectories=trajectories, backend=backend, policy_hash=policy_hash,
                         rrd=bool(mission.telemetry.rerun), viewer=viewer)
    if not hasattr(rec, "path"):
        rec.path = path
    return rec


class Clock:
    """Flight time: seconds since the flight loop started (monotonic)."""

    def __init__(self):
        self.t0 = time.monotonic()

    def __call__(self) -> float:
        return time.monotonic() - self.t0
