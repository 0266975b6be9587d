"""FlightRecorder: every flight into one self-describing MCAP (+ an .rrd and a live viewer).

Cheap per call and thread-safe: `add_samples` copies the batch into a per-drone buffer under a
lock; buffers are encoded, written and closed as one MCAP chunk every `flush_span_s` of flight
time (default: `chunk_span_s`, 0.25 s) or `flush_wall_s` of wall time (by a background thread,
so a slow feed is not held back), so a killed process loses at most ~`flush_span_s` of flight.
Encoding ~25 samples of each drone at once is what makes the bulk MCAP writer fast.
"""

from __future__ import annotations

import atexit
import json
import threading
import time
import weakref
from datetime import UTC, datetime
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np

from learn_hil.errors import TelemetryError
from learn_hil.telemetry import payload, topics
from learn_hil.telemetry.mcap_writer import McapFlightWriter

PLAN_SAMPLE_HZ = 10.0


def default_log_path(mission_name: str, out_dir: str | Path = "logs") -> Path:
    """logs/<utc>_<mission>.mcap"""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in mission_name) or "flight"
    path = Path(out_dir) / f"{stamp}_{safe}.mcap"
    n = 1
    while path.exists():  # two flights in the same second never overwrite each other
        n += 1
        path = Path(out_dir) / f"{stamp}_{safe}_{n}.mcap"
    return path


def software_versions() -> dict[str, str]:
    out = {}
    for dist in ("learn-hil", "numpy", "mcap", "protobuf", "rerun-sdk", "torch", "cflib",
                 "foxglove-schemas-protobuf"):
        try:
            out[dist] = importlib_metadata.version(dist)
        except importlib_metadata.PackageNotFoundError:
            out[dist] = "absent"
    import platform

    out["python"] = platform.python_version()
    return out


def mission_frames(mission: Any) -> dict[int, str]:
    """{drone id: frame name} from the mission fleet."""
    frames = {}
    for d in getattr(mission, "fleet", ()) or ():
        frames[int(d.id)] = str(getattr(d, "name", None) or topics.drone_frame(int(d.id)))
    return frames


def mission_obstacles(mission: Any) -> np.ndarray:
    """(k, 3) x, y, radius of the mission's cylinders, the generated random field included."""
    from learn_hil.mission import mission_obstacles as all_obstacles

    cyl = list(all_obstacles(mission))
    return np.array([[c.x_m, c.y_m, c.radius_m] for c in cyl], np.float64).reshape(-1, 3)


class FlightRecorder:
    """Record one flight. Use as a context manager (closes cleanly on Ctrl-C and errors).

    add_samples columns (any subset, leading dimension n): t_s (n,) flight time; onboard_ms (n,);
    pos_m (n,3); vel_mps (n,3); quat_xyzw (n,4); omega_radps (n,3); tof_mm (n,32); goal (n,13);
    neighbor_obs (n,12); thrust (n,4); attention (n,9); battery_v (n,); link_quality (n,);
    mode (n,); step (n,). t_s is required.
    """

    def __init__(self, mcap_path: str | Path, mission: Any, *, trajectories: dict[int, Any] | None = None,
                 backend: str = "unknown", policy_hash: str | None = None, rrd: bool = True,
                 viewer: str = "none", flush_span_s: float | None = None, flush_wall_s: float = 0.2,
                 chunk_span_s: float = 0.25, chunk_bytes: int = 256 * 1024, rerun_batch_s: float = 1.0,
                 extra_metadata: dict[str, str] | None = None, web_port: int | None = None,
                 grpc_port: int | None = None):
        self.mcap_path = Path(mcap_path)
        self.rrd_path = self.mcap_path.with_suffix(".rrd") if rrd else None
        self.mission = mission
        self.trajectories = dict(trajectories or {})
        self.frames = mission_frames(mission)
        for drone_id in self.trajectories:
            self.frames.setdefault(int(drone_id), topics.drone_frame(int(drone_id)))
        self.flush_span_s = float(chunk_span_s if flush_span_s is None else flush_span_s)
        self.flush_wall_s = float(flush_wall_s)
        self._lock = threading.RLock()
        self._pending: dict[int, list[dict[str, np.ndarray]]] = {}
        self._pending_t: tuple[float, float] | None = None
        self._pending_wall = 0.0
        self.samples_written = 0
        self.closed = False
        self._writer = McapFlightWriter(self.mcap_path, chunk_bytes=chunk_bytes, chunk_span_s=chunk_span_s,
                                        chunk_wall_s=flush_wall_s, library=f"learn-hil {_version()}")
        self._sink = None
        try:
            self._write_header(mission, backend, policy_hash, extra_metadata or {})
            if self.rrd_path is not None or viewer != "none":
                from learn_hil.telemetry.rerun_sink import RerunSink

                self._sink = RerunSink(self.rrd_path, self.frames, viewer=viewer, batch_s=rerun_batch_s,
                                       app_id="learn-hil", recording_id=self.mcap_path.stem,
                                       web_port=web_port, grpc_port=grpc_port)
                self._sink.log_world(self._obstacles, self._room)
                for frame, pts in self._plan_points.items():
                    self._sink.log_plan(frame, pts)
        except BaseException:
            self._writer.close()
            raise
        self.viewer_url = getattr(self._sink, "url", None)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._flush_loop, name="flight-recorder", daemon=True)
        self._thread.start()
        ref = weakref.ref(self)
        self._atexit = lambda: (r := ref()) is not None and r.close()
        atexit.register(self._atexit)

    # --- header -----------------------------------------------------------------------------
    def _write_header(self, mission: Any, backend: str, policy_hash: str | None, extra: dict) -> None:
        w = self._writer
        world = getattr(mission, "world", None)
        self._room = tuple(float(v) for v in getattr(world, "room_size_m", (8.0, 8.0, 3.0)))
        self._obstacles = mission_obstacles(mission)
        info = {
            "schema_version": topics.SCHEMA_VERSION,
            "mission": str(getattr(mission, "name", "")),
            "mission_path": str(getattr(mission, "source_path", "") or ""),
            "backend": backend,
            "policy_hash": policy_hash or "",
            "controller": str(getattr(getattr(mission, "policy", None), "controller", "")),
            "start_utc": datetime.now(UTC).isoformat(),
            "drones": json.dumps({str(k): v for k, v in sorted(self.frames.items())}),
            "room_size_m": json.dumps(list(self._room)),
            "obstacles": json.dumps(self._obstacles.tolist()),
            "time": "log time = flight time in ns; timeline 'time' in the .rrd",
        }
        info.update({str(k): str(v) for k, v in extra.items()})
        w.add_metadata(topics.METADATA_RECORDING, info)
        w.add_metadata("learn_hil.versions", software_versions())
        if mission is not None:
            w.add_attachment(topics.ATTACH_MISSION_YAML, "application/yaml",
                             payload.mission_yaml_text(mission).encode())
            try:
                w.add_attachment(topics.ATTACH_MISSION_JSON, "application/json", payload.mission_to_json(mission))
            except TypeError:
                pass  # a mission object we cannot serialise: the YAML is still there
        w.add_attachment(topics.ATTACH_TRAJECTORIES, "application/json",
                         payload.trajectories_to_json(self.trajectories))
        w.write_scene(0.0, self._obstacles, self._room)
        self._plan_points: dict[str, np.ndarray] = {}
        for drone_id, traj in sorted(self.trajectories.items()):
            frame = self.frames[int(drone_id)]
            total = float(np.sum(traj.durations_s))
            t = np.linspace(0.0, total, max(2, int(total * PLAN_SAMPLE_HZ) + 1))
            xyzyaw = payload.evaluate_pieces(traj.coeffs, traj.durations_s, t)
            w.write_plan(frame, 0.0, xyzyaw[:, :3], xyzyaw[:, 3])
            self._plan_points[frame] = xyzyaw[:, :3]
        w.flush()

    # --- data -------------------------------------------------------------------------------
    def add_samples(self, drone_id: int, columns: dict[str, np.ndarray]) -> None:
        """Buffer n samples of one drone (see the class docstring for keys and shapes)."""
        if self.closed:
            raise TelemetryError(f"{self.mcap_path}: add_samples after close")
        if "t_s" not in columns:
            raise TelemetryError("add_samples: column 't_s' (flight time, s) is required")
        t = np.atleast_1d(np.asarray(columns["t_s"], np.float64))
        n = len(t)
        batch: dict[str, np.ndarray] = {"t_s": t.copy()}
        spec = topics.COLUMN_SPEC
        for key, value in columns.items():
            if key == "t_s":
                continue
            try:
                dt, width = spec[key]
            except KeyError:
                raise TelemetryError(f"add_samples: unknown column {key!r}; expected one of "
                                     f"{', '.join(topics.COLUMN_BY_KEY)}") from None
            # a copy: callers may reuse their buffers (astype is the cheaper copy of an array)
            arr = value.astype(dt) if type(value) is np.ndarray else np.array(value, dtype=dt)
            want = (n, width) if width else (n,)
            if arr.shape != want:
                if arr.size == n * max(width, 1):
                    arr = arr.reshape(want)
                else:
                    raise TelemetryError(f"add_samples: column {key!r} has shape {arr.shape}, expected {want}")
            batch[key] = arr
        if n == 0:
            return
        if n > 1 and np.any(np.diff(t) < 0):
            order = np.argsort(t, kind="stable")
            batch = {k: v[order] for k, v in batch.items()}
        drone_id = int(drone_id)
        with self._lock:
            if drone_id not in self.frames:
                self.frames[drone_id] = topics.drone_frame(drone_id)
            if not self._pending:
                self._pending_wall = time.monotonic()
            self._pending.setdefault(drone_id, []).append(batch)
            t0, t1 = float(batch["t_s"][0]), float(batch["t_s"][-1])
            span = self._pending_t
            self._pending_t = (t0, t1) if span is None else (min(span[0], t0), max(span[1], t1))
            if self._pending_t[1] - self._pending_t[0] >= self.flush_span_s:
                self._flush_locked()

    def add_event(self, t_s: float, level: str, text: str, drone_id: int | None = None) -> None:
        """An event on /log (foxglove.Log), e.g. add_event(3.2, "warning", "link lost", 4)."""
        with self._lock:
            if self.closed:
                return
            name = self.frames.get(drone_id, topics.drone_frame(drone_id)) if drone_id is not None else "learn-hil"
            self._writer.write_event(float(t_s), level, text, name)
            if self._sink is not None:
                self._sink.log_event(float(t_s), level, f"[{name}] {text}")

    def flush(self) -> None:
        """Write everything buffered and close the MCAP chunk (data then survives a crash)."""
        with self._lock:
            self._flush_locked()
            if not self.closed:
                self._writer.flush()

    def _flush_locked(self) -> None:
        if not self._pending or self.closed:
            return
        pending, self._pending, self._pending_t = self._pending, {}, None
        for drone_id, parts in pending.items():
            cols = _concat(parts)
            frame = self.frames[drone_id]
            self._writer.write_samples(drone_id, frame, cols)
            self.samples_written += len(cols["t_s"])
            if self._sink is not None:
                self._sink.add_samples(drone_id, cols)
        self._writer.flush()  # one chunk per flush: what was handed in is on disk now

    def _flush_loop(self) -> None:
        while not self._stop.wait(self.flush_wall_s / 2):
            with self._lock:
                if self.closed:
                    return
                if self._pending and time.monotonic() - self._pending_wall >= self.flush_wall_s:
                    self._flush_locked()
                self._writer.maybe_flush()

    def close(self) -> None:
        """Flush, write the MCAP summary and the .rrd footer. Idempotent."""
        with self._lock:
            if self.closed:
                return
            self._flush_locked()
            self._stop.set()
            self._writer.close()
            self.closed = True
            if self._sink is not None:
                self._sink.close()
        atexit.unregister(self._atexit)
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)

    def __enter__(self) -> FlightRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _concat(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Merge batches of one drone, sorted by t_s (a key some batch lacks is filled: NaN / 0)."""
    keys = set(parts[0])
    if all(set(p) == keys for p in parts):
        cols = {k: np.concatenate([p[k] for p in parts]) if len(parts) > 1 else parts[0][k] for k in keys}
    else:  # different key sets: fill the gaps (NaN for floats, 0 for integers)
        keys = set().union(*parts)
        cols = {}
        for k in keys:
            dt = topics.output_dtype(k)
            fill = np.nan if np.issubdtype(dt, np.floating) else 0
            cols[k] = np.concatenate([p[k] if k in p else np.full(topics.column_shape(k, len(p["t_s"])), fill, dt)
                                      for p in parts])
    t = cols["t_s"]
    if len(t) > 1 and np.any(np.diff(t) < 0):
        order = np.argsort(t, kind="stable")
        cols = {k: v[order] for k, v in cols.items()}
    return cols


def _version() -> str:
    try:
        return importlib_metadata.version("learn-hil")
    except importlib_metadata.PackageNotFoundError:
        return "dev"
