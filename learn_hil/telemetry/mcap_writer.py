"""Crash-safe MCAP writer of a flight: protobuf messages in small zstd chunks.

A chunk is closed (compressed, written and the file flushed) as soon as it holds
`chunk_span_s` of flight time or `chunk_bytes` of messages, so a process killed at any moment
loses at most the chunk in memory (~`chunk_span_s`). Metadata and attachments are written
right after the header, before any data, so even a truncated file is self-describing.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

from learn_hil.errors import TelemetryError
from learn_hil.telemetry import schema, topics

_NS = 1_000_000_000


def time_ns(t_s: float) -> int:
    """Flight time in seconds -> MCAP log time in ns (negative clamps to 0)."""
    return max(0, int(round(t_s * _NS)))


def _stamp(msg, t_s: float) -> None:
    ns = time_ns(t_s)
    msg.timestamp.seconds = ns // _NS
    msg.timestamp.nanos = ns % _NS


class McapFlightWriter:
    """Low-level writer: schemas and channels of `topics`, samples, tf, scene, plans, events."""

    def __init__(self, path: str | Path, *, chunk_bytes: int = 256 * 1024, chunk_span_s: float = 0.25,
                 chunk_wall_s: float = 0.25, library: str = "learn-hil"):
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise TelemetryError(f"{self.path}: cannot create recording: {exc}") from exc
        self.chunk_bytes = int(chunk_bytes)
        self.chunk_span_s = float(chunk_span_s)
        self.chunk_wall_s = float(chunk_wall_s)
        # The writer's own threshold is a backstop; we close chunks ourselves (maybe_flush).
        self._writer = Writer(self._file, chunk_size=4 * self.chunk_bytes, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=library)
        self._schemas: dict[str, int] = {}
        self._classes: dict[str, type] = {}
        self._channels: dict[str, int] = {}
        self._seq: dict[int, int] = {}
        self._pending_bytes = 0
        self._pending_t0: float | None = None
        self._pending_t1 = 0.0
        self._pending_wall0 = 0.0
        self.messages_written = 0
        self.closed = False
        self._schemas[topics.SAMPLE_SCHEMA] = self._writer.register_schema(
            topics.SAMPLE_SCHEMA, "protobuf", schema.sample_descriptor_set())
        for name in (topics.SCHEMA_FRAME_TRANSFORMS, topics.SCHEMA_SCENE_UPDATE,
                     topics.SCHEMA_POSES_IN_FRAME, topics.SCHEMA_LOG):
            cls, data = schema.foxglove_descriptor_set(name)
            self._classes[name] = cls
            self._schemas[name] = self._writer.register_schema(name, "protobuf", data)
        from foxglove_schemas_protobuf import (
            FrameTransform_pb2,
            Pose_pb2,
            Quaternion_pb2,
            SceneEntity_pb2,
            Vector3_pb2,
        )

        self._pb = {"FrameTransform": FrameTransform_pb2.FrameTransform, "Vector3": Vector3_pb2.Vector3,
                    "Quaternion": Quaternion_pb2.Quaternion, "Pose": Pose_pb2.Pose,
                    "SceneEntity": SceneEntity_pb2.SceneEntity}

    # --- channels ---------------------------------------------------------------------------
    def channel(self, topic: str, schema_name: str) -> int:
        cid = self._channels.get(topic)
        if cid is None:
            cid = self._writer.register_channel(topic, "protobuf", self._schemas[schema_name])
            self._channels[topic] = cid
            self._seq[cid] = 0
        return cid

    def _add(self, cid: int, t_ns: int, data: bytes, t_s: float) -> None:
        seq = self._seq[cid]
        self._seq[cid] = seq + 1
        self._writer.add_message(cid, t_ns, data, t_ns, seq)
        self.messages_written += 1
        self._pending_bytes += len(data) + 31
        if self._pending_t0 is None:
            self._pending_t0 = self._pending_t1 = t_s
            self._pending_wall0 = time.monotonic()
        else:
            self._pending_t0 = min(self._pending_t0, t_s)
            self._pending_t1 = max(self._pending_t1, t_s)

    # --- records ----------------------------------------------------------------------------
    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def add_attachment(self, name: str, media_type: str, data: bytes, t_s: float = 0.0) -> None:
        ns = time_ns(t_s)
        self._writer.add_attachment(create_time=time.time_ns(), log_time=ns, name=name,
                                    media_type=media_type, data=data)

    def write_samples(self, drone_id: int, frame: str, columns: dict[str, np.ndarray], *,
                      tf: bool = True) -> None:
        """n samples of one drone (columns per topics.COLUMNS, `t_s` required, sorted by time)."""
        t = np.asarray(columns["t_s"], np.float64)
        n = len(t)
        if n == 0:
            return
        lay = schema.layout_for_mask(schema.mask_of(columns))
        blob = lay.encode(drone_id, columns, n)
        size = lay.size
        cid = self.channel(topics.telemetry_topic(frame), topics.SAMPLE_SCHEMA)
        t_ns = np.maximum(np.rint(t * _NS), 0).astype(np.int64).tolist()
        t_list = t.tolist()
        for i in range(n):
            self._add(cid, t_ns[i], blob[i * size:(i + 1) * size], t_list[i])
        if tf and "pos_m" in columns:
            self._write_tf(frame, t_ns, t_list, columns)

    def _write_tf(self, frame: str, t_ns: list[int], t_list: list[float], columns) -> None:
        """One foxglove.FrameTransforms (world -> frame) per sample, encoded by hand (fixed fields)."""
        cid = self.channel(topics.TOPIC_TF, topics.SCHEMA_FRAME_TRANSFORMS)
        pos = np.asarray(columns["pos_m"], np.float64)
        quat = (np.asarray(columns["quat_xyzw"], np.float64) if "quat_xyzw" in columns
                else np.tile([0.0, 0.0, 0.0, 1.0], (len(pos), 1)))
        # translation (field 4, Vector3 x y z) and rotation (field 5, Quaternion x y z w), all doubles
        geo = np.zeros(len(pos), np.dtype([("h4", "u1", (2,)), ("t", [("tag", "u1"), ("v", "<f8")], (3,)),
                                           ("h5", "u1", (2,)), ("q", [("tag", "u1"), ("v", "<f8")], (4,))]))
        geo["h4"] = (0x22, 27)
        geo["t"]["tag"] = (0x09, 0x11, 0x19)
        geo["t"]["v"] = pos
        geo["h5"] = (0x2A, 36)
        geo["q"]["tag"] = (0x09, 0x11, 0x19, 0x21)
        geo["q"]["v"] = quat
        blob = geo.tobytes()
        size = geo.dtype.itemsize
        frames = _pb_string(2, topics.WORLD_FRAME) + _pb_string(3, frame)
        for i, ns in enumerate(t_ns):
            sec, nanos = divmod(ns, _NS)
            stamp = (b"\x08" + _varint(sec) if sec else b"") + (b"\x10" + _varint(nanos) if nanos else b"")
            inner = b"\x0a" + _varint(len(stamp)) + stamp + frames + blob[i * size:(i + 1) * size]
            self._add(cid, ns, b"\x0a" + _varint(len(inner)) + inner, t_list[i])

    def write_event(self, t_s: float, level: str, text: str, name: str = "learn-hil") -> None:
        cls = self._classes[topics.SCHEMA_LOG]
        lvl = topics.LOG_LEVELS.get(level.lower())
        if lvl is None:
            raise TelemetryError(f"event level {level!r}: expected one of {sorted(topics.LOG_LEVELS)}")
        msg = cls(level=lvl, message=text, name=name)
        _stamp(msg, t_s)
        self._add(self.channel(topics.TOPIC_LOG, topics.SCHEMA_LOG), time_ns(t_s), msg.SerializeToString(), t_s)

    def write_scene(self, t_s: float, cylinders: np.ndarray, room_size_m, height_m: float | None = None) -> None:
        """Obstacles (k, 3) of x, y, radius (floor to ceiling) and the room box as a SceneUpdate."""
        cls = self._classes[topics.SCHEMA_SCENE_UPDATE]
        Pose, Vector3, Quaternion = self._pb["Pose"], self._pb["Vector3"], self._pb["Quaternion"]
        sx, sy, sz = (float(v) for v in room_size_m)
        h = sz if height_m is None else float(height_m)
        msg = cls()
        ent = msg.entities.add(frame_id=topics.WORLD_FRAME, id="obstacles", frame_locked=True)
        _stamp(ent, t_s)
        for k, (x, y, r) in enumerate(np.asarray(cylinders, np.float64).reshape(-1, 3).tolist()):
            cyl = ent.cylinders.add(pose=Pose(position=Vector3(x=x, y=y, z=h / 2),
                                              orientation=Quaternion(x=0, y=0, z=0, w=1)),
                                    size=Vector3(x=2 * r, y=2 * r, z=h), bottom_scale=1.0, top_scale=1.0)
            cyl.color.r, cyl.color.g, cyl.color.b, cyl.color.a = 0.55, 0.35, 0.2, 0.9
            ent.metadata.add(key=f"cylinder{k}", value=f"x={x:.3f} y={y:.3f} r={r:.3f}")
        room = msg.entities.add(frame_id=topics.WORLD_FRAME, id="room", frame_locked=True)
        _stamp(room, t_s)
        line = room.lines.add(type=2, thickness=0.02, scale_invariant=False)  # LINE_LIST
        line.pose.orientation.w = 1.0
        line.color.r = line.color.g = line.color.b = 0.6
        line.color.a = 1.0
        for a, b in _box_edges(sx, sy, sz):
            line.points.add(x=a[0], y=a[1], z=a[2])
            line.points.add(x=b[0], y=b[1], z=b[2])
        self._add(self.channel(topics.TOPIC_OBSTACLES, topics.SCHEMA_SCENE_UPDATE), time_ns(t_s),
                  msg.SerializeToString(), t_s)

    def write_plan(self, frame: str, t_s: float, positions_m: np.ndarray, yaw_rad: np.ndarray) -> None:
        """Planned path of one drone: positions (m, 3) and yaws (m,) as PosesInFrame."""
        cls = self._classes[topics.SCHEMA_POSES_IN_FRAME]
        msg = cls(frame_id=topics.WORLD_FRAME)
        _stamp(msg, t_s)
        for p, yaw in zip(np.asarray(positions_m, np.float64).tolist(), np.asarray(yaw_rad).tolist(), strict=True):
            pose = msg.poses.add()
            pose.position.x, pose.position.y, pose.position.z = p
            pose.orientation.z, pose.orientation.w = float(np.sin(yaw / 2)), float(np.cos(yaw / 2))
        self._add(self.channel(topics.plan_topic(frame), topics.SCHEMA_POSES_IN_FRAME), time_ns(t_s),
                  msg.SerializeToString(), t_s)

    # --- chunks -----------------------------------------------------------------------------
    def maybe_flush(self) -> bool:
        """Close the chunk in progress if it spans chunk_span_s, chunk_wall_s or chunk_bytes."""
        if self._pending_t0 is None:
            return False
        if (self._pending_bytes >= self.chunk_bytes
                or self._pending_t1 - self._pending_t0 >= self.chunk_span_s
                or time.monotonic() - self._pending_wall0 >= self.chunk_wall_s):
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Write the chunk in progress and flush the file (what a crash then keeps)."""
        if self.closed:
            return
        self._writer.flush()
        self._pending_bytes = 0
        self._pending_t0 = None

    def close(self) -> None:
        if self.closed:
            return
        self._writer.finish()
        self._file.close()
        self.closed = True


def _varint(value: int) -> bytes:
    if value < 0x80:
        return bytes((value,))
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def _pb_string(number: int, text: str) -> bytes:
    data = text.encode()
    return _varint(number << 3 | 2) + _varint(len(data)) + data


def _box_edges(sx: float, sy: float, sz: float) -> list[tuple[tuple[float, float, float], ...]]:
    """The 12 edges of the room box [-sx/2, sx/2] x [-sy/2, sy/2] x [0, sz]."""
    xs, ys, zs = (-sx / 2, sx / 2), (-sy / 2, sy / 2), (0.0, sz)
    corners = [(x, y, z) for x in xs for y in ys for z in zs]
    edges = []
    for i, a in enumerate(corners):
        for b in corners[i + 1:]:
            if sum(u != v for u, v in zip(a, b, strict=True)) == 1:
                edges.append((a, b))
    return edges
