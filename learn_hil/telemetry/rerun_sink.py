"""Rerun sink of a flight: batched `send_columns` into an .rrd and optionally a live viewer.

Samples are buffered per drone and sent every `batch_s` of flight time (one `send_columns`
per entity and batch, never one `log` per sample). The `.rrd` gets the default blueprint.
Viewer: "none" (file only), "web" (gRPC + web viewer served on 127.0.0.1), "spawn" (native
viewer; needs a display).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.errors import TelemetryError
from learn_hil.onboard import layout
from learn_hil.telemetry import blueprint as bp

VIEWERS = ("none", "web", "spawn")
_BODY_HALF_M = (0.046, 0.046, 0.015)
_PALETTE = np.array([[230, 25, 75], [60, 180, 75], [0, 130, 200], [245, 130, 48], [145, 30, 180],
                     [70, 240, 240], [240, 50, 230], [210, 245, 60], [250, 190, 212], [0, 128, 128]], np.uint8)
_TOF_YAW = layout.tof_ray_yaw_body_rad()
_TOF_DIR = np.stack([np.cos(_TOF_YAW), np.sin(_TOF_YAW), np.zeros_like(_TOF_YAW)], axis=-1)  # (32, 3)


TRAIL_HZ = 20.0  # flown-path points per second (display only; the MCAP keeps every sample)


def _decimate(t: np.ndarray, rate_hz: float) -> np.ndarray:
    """Indices keeping about rate_hz samples per second of t (the first of each slot)."""
    slot = np.floor(np.asarray(t) * rate_hz).astype(np.int64)
    keep = np.ones(len(slot), bool)
    keep[1:] = slot[1:] != slot[:-1]
    return np.flatnonzero(keep)


def drone_color(index: int) -> np.ndarray:
    return _PALETTE[index % len(_PALETTE)]


class RerunSink:
    """One Rerun recording of a flight (.rrd and/or live viewer)."""

    def __init__(self, rrd_path: str | Path | None, frames: dict[int, str], *, viewer: str = "none",
                 app_id: str = "learn-hil", recording_id: str | None = None, batch_s: float = 0.5,
                 web_port: int | None = None, grpc_port: int | None = None, open_browser: bool = False):
        import rerun as rr

        if viewer not in VIEWERS:
            raise TelemetryError(f"--viewer {viewer!r}: expected one of {', '.join(VIEWERS)}")
        self.rr = rr
        self.frames = dict(frames)
        self.batch_s = float(batch_s)
        self.rec = rr.RecordingStream(app_id, recording_id=recording_id)
        self.blueprint = bp.default_blueprint(list(self.frames.values()))
        self.rrd_path = Path(rrd_path) if rrd_path is not None else None
        self.url: str | None = None
        sinks = []
        if self.rrd_path is not None:
            self.rrd_path.parent.mkdir(parents=True, exist_ok=True)
            sinks.append(rr.FileSink(str(self.rrd_path)))
        if viewer == "web":
            server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=grpc_port or 9876)
            sinks.append(server)
            self.url = server.uri
        elif viewer == "spawn":
            self.rec.spawn(port=grpc_port or 9876, connect=False)
            sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{grpc_port or 9876}/proxy"))
        if not sinks:
            raise TelemetryError("Rerun sink with neither an .rrd nor a viewer")
        self.rec.set_sinks(*sinks, default_blueprint=self.blueprint)
        if viewer == "web":
            rr.serve_web_viewer(web_port=web_port, open_browser=open_browser, connect_to=self.url)
        self._pending: dict[int, list[dict[str, np.ndarray]]] = {}
        self._span: tuple[float, float] | None = None
        self.rec.log(bp.WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for i, (_drone, frame) in enumerate(sorted(self.frames.items())):
            self._log_drone_static(i, frame)
        self.closed = False

    # --- static scene -----------------------------------------------------------------------
    def _log_drone_static(self, index: int, frame: str) -> None:
        rr, rec = self.rr, self.rec
        color = drone_color(index)
        rec.log(f"{bp.drone_path(frame)}/body", rr.Boxes3D(half_sizes=[_BODY_HALF_M], colors=[color],
                                                          labels=[frame]), static=True)
        rec.log(f"{bp.drone_path(frame)}/heading", rr.Arrows3D(origins=[[0, 0, 0]], vectors=[[0.15, 0, 0]],
                                                              colors=[color]), static=True)
        rec.log(bp.trail_path(frame), rr.Points3D.from_fields(radii=0.01, colors=color), static=True)
        rec.log(bp.tof_path(frame), rr.Points3D.from_fields(radii=0.02, colors=[255, 200, 0]), static=True)
        names = {"tof_m": [f"s{s}z{z}" for s in range(4) for z in range(8)],
                 "thrust": ["m1", "m2", "m3", "m4"],
                 "attention": [f"a{q}{k}" for q in ("s", "n", "o") for k in ("s", "n", "o")],
                 "tracking_error_m": ["|p - p_goal|"], "link_quality": ["link quality"]}
        for plot, labels in names.items():
            rec.log(bp.plot_path(frame, plot), rr.SeriesLines(names=labels), static=True)

    def log_world(self, obstacles: np.ndarray, room_size_m) -> None:
        """Room box and floor-to-ceiling cylinders (k, 3) of x, y, radius; static."""
        rr = self.rr
        sx, sy, sz = (float(v) for v in room_size_m)
        self.rec.log(bp.ROOM, rr.Boxes3D(centers=[[0, 0, sz / 2]], half_sizes=[[sx / 2, sy / 2, sz / 2]],
                                         colors=[[160, 160, 160]], fill_mode="majorwireframe"), static=True)
        obs = np.asarray(obstacles, np.float64).reshape(-1, 3)
        if len(obs):
            centers = np.column_stack([obs[:, 0], obs[:, 1], np.full(len(obs), sz / 2)])
            self.rec.log(bp.OBSTACLES, rr.Cylinders3D(centers=centers, radii=obs[:, 2],
                                                      lengths=np.full(len(obs), sz),
                                                      colors=[[140, 90, 50]], fill_mode="solid"), static=True)

    def log_plan(self, frame: str, positions_m: np.ndarray) -> None:
        """Planned path (m, 3) of one drone as a line strip (static)."""
        index = sorted(self.frames.values()).index(frame) if frame in self.frames.values() else 0
        self.rec.log(bp.plan_path(frame), self.rr.LineStrips3D([np.asarray(positions_m, np.float32)],
                                                               colors=[drone_color(index)], radii=0.005),
                     static=True)

    def log_event(self, t_s: float, level: str, text: str) -> None:
        rr = self.rr
        self.rec.set_time(bp.TIMELINE, duration=float(t_s))
        lvl = {"warning": "WARN", "warn": "WARN"}.get(level.lower(), level.upper())
        self.rec.log("/events", rr.TextLog(text, level=lvl))
        self.rec.reset_time()

    # --- samples ----------------------------------------------------------------------------
    def add_samples(self, drone_id: int, columns: dict[str, np.ndarray]) -> None:
        """Buffer a batch (columns sorted by t_s); sends when batch_s of flight time is buffered."""
        t = columns["t_s"]
        if len(t) == 0:
            return
        self._pending.setdefault(drone_id, []).append(columns)
        t0, t1 = float(t[0]), float(t[-1])
        self._span = (t0, t1) if self._span is None else (min(self._span[0], t0), max(self._span[1], t1))
        if self._span[1] - self._span[0] >= self.batch_s:
            self.send()

    def send(self) -> None:
        for drone_id, parts in self._pending.items():
            keys = set.intersection(*(set(p) for p in parts))
            cols = {k: np.concatenate([p[k] for p in parts]) for k in keys}
            frame = self.frames.get(drone_id) or f"cf{drone_id:02d}"
            self.send_columns(frame, cols)
        self._pending.clear()
        self._span = None

    def send_columns(self, frame: str, cols: dict[str, np.ndarray]) -> None:
        """One drone's columns (n samples) -> one send_columns per entity."""
        rr, rec = self.rr, self.rec
        t = np.asarray(cols["t_s"], np.float64)
        index = [rr.TimeColumn(bp.TIMELINE, duration=t)]
        if "pos_m" in cols:
            pos = np.asarray(cols["pos_m"], np.float32)
            quat = cols.get("quat_xyzw")
            tcols = (rr.Transform3D.columns(translation=pos, quaternion=np.asarray(quat, np.float32))
                     if quat is not None else rr.Transform3D.columns(translation=pos))
            rec.send_columns(bp.drone_path(frame), indexes=index, columns=tcols)
            keep = _decimate(t, TRAIL_HZ)
            rec.send_columns(bp.trail_path(frame), indexes=[rr.TimeColumn(bp.TIMELINE, duration=t[keep])],
                             columns=rr.Points3D.columns(positions=pos[keep]))
            if "goal" in cols:
                err = np.linalg.norm(pos - np.asarray(cols["goal"], np.float32)[:, :3], axis=1)
                self._scalars(frame, "tracking_error_m", index, err[:, None])
        if "tof_mm" in cols:
            tof = np.asarray(cols["tof_mm"])
            new = np.ones(len(t), bool)  # ToF frames come at 15 Hz: log each frame once
            new[1:] = np.any(tof[1:] != tof[:-1], axis=1)
            tof_m = tof[new].astype(np.float64) / 1000.0
            tof_index = [rr.TimeColumn(bp.TIMELINE, duration=t[new])]
            self._scalars(frame, "tof_m", tof_index, tof_m)
            hit = tof_m < layout.TOF_MAX_RANGE_M - 1e-6
            pts = (tof_m[:, :, None] * _TOF_DIR[None])[hit]  # body frame, under the drone transform
            rec.send_columns(bp.tof_path(frame), indexes=tof_index,
                             columns=rr.Points3D.columns(positions=pts).partition(hit.sum(axis=1)))
        for key, plot in (("thrust", "thrust"), ("attention", "attention"), ("link_quality", "link_quality")):
            if key in cols:
                values = np.asarray(cols[key], np.float64)
                self._scalars(frame, plot, index, values.reshape(len(t), -1))

    def _scalars(self, frame: str, plot: str, index, values: np.ndarray) -> None:
        self.rec.send_columns(bp.plot_path(frame, plot), indexes=index,
                              columns=self.rr.Scalars.columns(scalars=np.asarray(values, np.float64)))

    def close(self) -> None:
        if self.closed:
            return
        self.send()
        self.rec.flush()
        if self.rrd_path is not None:
            self.rec.disconnect()
        self.closed = True
