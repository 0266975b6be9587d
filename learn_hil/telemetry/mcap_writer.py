"""Crash-safe MCAP writer of a flight: protobuf messages in small zstd chunks, built in bulk.

A chunk is closed (compressed, written and the file flushed) as soon as it holds
`chunk_span_s` of flight time or `chunk_bytes` of messages, so a process killed at any moment
loses at most the chunk in memory (~`chunk_span_s`). Metadata and attachments are written
right after the header, before any data, so even a truncated file is self-describing.

The data path does not go through `mcap.writer.Writer.add_message` (~25 us a message): the
Message records of a whole batch are built at once with numpy (record layout: opcode 0x05,
u64 record length, u16 channel id, u32 sequence, u64 log time, u64 publish time, data), and
this module writes the Chunk, Message Index, Chunk Index, Statistics and summary records
itself (MCAP spec v0; the rare records are serialised with `mcap.records`), so the standard
readers (mcap seeking and stream readers, Rerun, Foxglove) read the files.
"""

from __future__ import annotations

import time
import zlib
from collections import OrderedDict
from pathlib import Path

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

from learn_hil.errors import TelemetryError
from learn_hil.telemetry import schema, topics
from learn_hil.telemetry.mcap_records import (
    MAGIC,
    MSG_HEAD_BYTES,
    MSG_HEAD_FIELDS,
    NS_PER_S,
    TF_GEO,
    TF_GEO_TEMPLATE,
    TF_HEAD,
    VARINT_MAX_BYTES,
    PendingChunk,
    box_edges,
    message_dtype,
    stamp,
    tf_tail,
    time_ns,
    times_ns,
    varints,
)


class McapFlightWriter:
    """Low-level writer: schemas and channels of `topics`, samples, tf, scene, plans, events."""

    def __init__(self, path: str | Path, *, chunk_bytes: int = 256 * 1024, chunk_span_s: float = 0.25,
                 chunk_wall_s: float = 0.25, library: str = "learn-hil", zstd_level: int = 3):
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise TelemetryError(f"{self.path}: cannot create recording: {exc}") from exc
        self.chunk_bytes = int(chunk_bytes)
        self.chunk_span_s = float(chunk_span_s)
        self.chunk_wall_s = float(chunk_wall_s)
        self._zstd = zstandard.ZstdCompressor(level=zstd_level)
        self._rb = RecordBuilder()
        self._schema_records: OrderedDict[int, Schema] = OrderedDict()
        self._channel_records: OrderedDict[int, Channel] = OrderedDict()
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._n_chunks = 0
        self._t0_ns = -1
        self._t1_ns = 0
        self._schemas: dict[str, int] = {}
        self._classes: dict[str, type] = {}
        self._channels: dict[str, int] = {}
        self._seq: dict[int, int] = {}
        self._chunk = PendingChunk()
        self._pending_t0: float | None = None
        self._pending_t1 = 0.0
        self._pending_wall0 = 0.0
        self.messages_written = 0
        self.closed = False
        self._file.write(MAGIC)
        Header(profile="", library=library).write(self._rb)
        self._schemas[topics.SAMPLE_SCHEMA] = self._register_schema(
            topics.SAMPLE_SCHEMA, schema.sample_descriptor_set())
        for name in (topics.SCHEMA_FRAME_TRANSFORMS, topics.SCHEMA_SCENE_UPDATE,
                     topics.SCHEMA_POSES_IN_FRAME, topics.SCHEMA_LOG):
            cls, data = schema.foxglove_descriptor_set(name)
            self._classes[name] = cls
            self._schemas[name] = self._register_schema(name, data)
        self._write_records()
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

    # --- low-level records ------------------------------------------------------------------
    def _write_records(self) -> None:
        """Write what the record builder holds (top-level records) to the file."""
        data = self._rb.end()
        if data:
            self._file.write(data)

    def _register_schema(self, name: str, data: bytes) -> int:
        sid = len(self._schema_records) + 1
        rec = Schema(id=sid, data=data, encoding="protobuf", name=name)
        self._schema_records[sid] = rec
        rec.write(self._rb)
        return sid

    # --- channels ---------------------------------------------------------------------------
    def channel(self, topic: str, schema_name: str) -> int:
        """Channel id of topic (registered on first use: a Channel record before its messages)."""
        cid = self._channels.get(topic)
        if cid is None:
            cid = len(self._channel_records) + 1
            rec = Channel(id=cid, topic=topic, message_encoding="protobuf",
                          schema_id=self._schemas[schema_name], metadata={})
            self._channel_records[cid] = rec
            self._channels[topic] = cid
            self._seq[cid] = 0
            self._counts[cid] = 0
            # Written now, so it precedes the chunk that will hold this channel's messages.
            rec.write(self._rb)
            self._write_records()
        return cid

    def _add_block(self, cid: int, log_ns: np.ndarray, t_s: np.ndarray, payload_sizes: np.ndarray,
                   records: np.ndarray | bytes) -> None:
        n = len(log_ns)
        block = records if isinstance(records, bytes) else records.tobytes()
        self._chunk.add(cid, log_ns, payload_sizes + MSG_HEAD_BYTES, block)
        self._seq[cid] += n
        self._counts[cid] += n
        self.messages_written += n
        lo, hi = float(t_s.min()), float(t_s.max())
        if self._pending_t0 is None:
            self._pending_t0, self._pending_t1 = lo, hi
            self._pending_wall0 = time.monotonic()
        else:
            self._pending_t0 = min(self._pending_t0, lo)
            self._pending_t1 = max(self._pending_t1, hi)

    def _add(self, cid: int, t_ns: int, data: bytes, t_s: float) -> None:
        """One message (events, scene, plans)."""
        head = np.zeros(1, MSG_HEAD_FIELDS)
        head[0] = (Opcode.MESSAGE, len(data) + MSG_HEAD_BYTES - 9, cid, self._seq[cid], t_ns, t_ns)
        self._add_block(cid, np.array([t_ns], np.int64), np.array([t_s]), np.array([len(data)], np.int64),
                        head.tobytes() + data)

    def _headers(self, cid: int, log_ns: np.ndarray, payload_sizes, dtype) -> np.ndarray:
        n = len(log_ns)
        rec = np.zeros(n, dtype)
        rec["op"] = Opcode.MESSAGE
        rec["length"] = np.asarray(payload_sizes) + (MSG_HEAD_BYTES - 9)
        rec["channel"] = cid
        rec["seq"] = self._seq[cid] + np.arange(n)
        rec["log"] = log_ns
        rec["pub"] = log_ns
        return rec

    # --- records ----------------------------------------------------------------------------
    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self.flush()
        offset = self._file.tell()
        Metadata(name=name, metadata={str(k): str(v) for k, v in data.items()}).write(self._rb)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=self._rb.count, name=name))
        self._write_records()

    def add_attachment(self, name: str, media_type: str, data: bytes, t_s: float = 0.0) -> None:
        self.flush()
        offset = self._file.tell()
        att = Attachment(create_time=time.time_ns(), log_time=time_ns(t_s), name=name, media_type=media_type,
                         data=data)
        att.write(self._rb)
        self._attachment_indexes.append(AttachmentIndex(
            offset=offset, length=self._rb.count, create_time=att.create_time, log_time=att.log_time,
            data_size=len(data), name=name, media_type=media_type))
        self._write_records()

    def write_samples(self, drone_id: int, frame: str, columns: dict[str, np.ndarray], *,
                      tf: bool = True) -> None:
        """n samples of one drone (columns per topics.COLUMNS, `t_s` required, sorted by time)."""
        t = np.asarray(columns["t_s"], np.float64)
        n = len(t)
        if n == 0:
            return
        lay = schema.layout_for_mask(schema.mask_of(columns))
        cid = self.channel(topics.telemetry_topic(frame), topics.SAMPLE_SCHEMA)
        t_ns = times_ns(t)
        rec = self._headers(cid, t_ns, lay.size, message_dtype(lay))
        data = rec["data"]
        data[:] = lay.template_row
        data["drone"] = drone_id
        for key in lay.keys:
            data[key] = columns[key]
        self._add_block(cid, t_ns, t, np.full(n, lay.size, np.int64), rec)
        if tf and "pos_m" in columns:
            self._write_tf(frame, t_ns, t, columns)

    def _write_tf(self, frame: str, t_ns: np.ndarray, t: np.ndarray, columns) -> None:
        """One foxglove.FrameTransforms (world -> frame) per sample, encoded in bulk (fixed fields).

        FrameTransforms{transforms: [FrameTransform{timestamp (1), parent (2), child (3),
        translation (4: Vector3 x y z doubles), rotation (5: Quaternion x y z w doubles)}]}.
        Only the timestamp varints vary in length: each row is built padded, then compacted.
        """
        cid = self.channel(topics.TOPIC_TF, topics.SCHEMA_FRAME_TRANSFORMS)
        n = len(t_ns)
        pos = np.asarray(columns["pos_m"], np.float64)
        quat = (np.asarray(columns["quat_xyzw"], np.float64) if "quat_xyzw" in columns
                else np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
        tail = tf_tail(frame)
        geo = np.zeros(n, TF_GEO)
        geo[:] = TF_GEO_TEMPLATE
        geo["t"]["v"] = pos
        geo["q"]["v"] = quat
        sec, nanos = np.divmod(t_ns, NS_PER_S)
        sec_b, sec_len = varints(sec)
        ns_b, ns_len = varints(nanos)
        sec_len = np.where(sec > 0, sec_len + 1, 0)  # proto3: a zero field is omitted
        ns_len = np.where(nanos > 0, ns_len + 1, 0)
        stamp_len = sec_len + ns_len
        inner_len = 2 + stamp_len + len(tail) + TF_GEO.itemsize
        if int(inner_len.max()) >= 0x80:  # a long frame name: one-byte lengths do not fit
            raise TelemetryError(f"frame name {frame!r} too long for /tf")
        payload = 2 + inner_len
        width = MSG_HEAD_BYTES + 4 + 2 * (1 + VARINT_MAX_BYTES) + len(tail) + TF_GEO.itemsize
        rows = np.empty((n, width), np.uint8)
        head = self._headers(cid, t_ns, payload, TF_HEAD)
        head["p"] = np.column_stack([np.full(n, 0x0A), inner_len, np.full(n, 0x0A), stamp_len])
        rows[:, :MSG_HEAD_BYTES + 4] = head.view(np.uint8).reshape(n, -1)
        o = MSG_HEAD_BYTES + 4
        rows[:, o] = 0x08
        rows[:, o + 1:o + 1 + VARINT_MAX_BYTES] = sec_b
        o += 1 + VARINT_MAX_BYTES
        rows[:, o] = 0x10
        rows[:, o + 1:o + 1 + VARINT_MAX_BYTES] = ns_b
        o += 1 + VARINT_MAX_BYTES
        rows[:, o:o + len(tail)] = np.frombuffer(tail, np.uint8)
        rows[:, o + len(tail):] = geo.view(np.uint8).reshape(n, -1)
        keep = np.ones((n, width), bool)
        lane = np.arange(1 + VARINT_MAX_BYTES)
        keep[:, MSG_HEAD_BYTES + 4:o - 1 - VARINT_MAX_BYTES] = lane < sec_len[:, None]
        keep[:, o - 1 - VARINT_MAX_BYTES:o] = lane < ns_len[:, None]
        self._add_block(cid, t_ns, t, payload.astype(np.int64), rows[keep])

    def write_event(self, t_s: float, level: str, text: str, name: str = "learn-hil") -> None:
        cls = self._classes[topics.SCHEMA_LOG]
        lvl = topics.LOG_LEVELS.get(level.lower())
        if lvl is None:
            raise TelemetryError(f"event level {level!r}: expected one of {sorted(topics.LOG_LEVELS)}")
        msg = cls(level=lvl, message=text, name=name)
        stamp(msg, t_s)
        self._add(self.channel(topics.TOPIC_LOG, topics.SCHEMA_LOG), time_ns(t_s), msg.SerializeToString(), t_s)

    def write_scene(self, t_s: float, cylinders: np.ndarray, room_size_m, height_m: float | None = None) -> None:
        """Obstacles (k, 3) of x, y, radius (floor to ceiling) and the room box as a SceneUpdate."""
        cls = self._classes[topics.SCHEMA_SCENE_UPDATE]
        Pose, Vector3, Quaternion = self._pb["Pose"], self._pb["Vector3"], self._pb["Quaternion"]
        sx, sy, sz = (float(v) for v in room_size_m)
        h = sz if height_m is None else float(height_m)
        msg = cls()
        ent = msg.entities.add(frame_id=topics.WORLD_FRAME, id="obstacles", frame_locked=True)
        stamp(ent, t_s)
        for k, (x, y, r) in enumerate(np.asarray(cylinders, np.float64).reshape(-1, 3).tolist()):
            cyl = ent.cylinders.add(pose=Pose(position=Vector3(x=x, y=y, z=h / 2),
                                              orientation=Quaternion(x=0, y=0, z=0, w=1)),
                                    size=Vector3(x=2 * r, y=2 * r, z=h), bottom_scale=1.0, top_scale=1.0)
            cyl.color.r, cyl.color.g, cyl.color.b, cyl.color.a = 0.55, 0.35, 0.2, 0.9
            ent.metadata.add(key=f"cylinder{k}", value=f"x={x:.3f} y={y:.3f} r={r:.3f}")
        room = msg.entities.add(frame_id=topics.WORLD_FRAME, id="room", frame_locked=True)
        stamp(room, t_s)
        line = room.lines.add(type=2, thickness=0.02, scale_invariant=False)  # LINE_LIST
        line.pose.orientation.w = 1.0
        line.color.r = line.color.g = line.color.b = 0.6
        line.color.a = 1.0
        for a, b in box_edges(sx, sy, sz):
            line.points.add(x=a[0], y=a[1], z=a[2])
            line.points.add(x=b[0], y=b[1], z=b[2])
        self._add(self.channel(topics.TOPIC_OBSTACLES, topics.SCHEMA_SCENE_UPDATE), time_ns(t_s),
                  msg.SerializeToString(), t_s)

    def write_plan(self, frame: str, t_s: float, positions_m: np.ndarray, yaw_rad: np.ndarray) -> None:
        """Planned path of one drone: positions (m, 3) and yaws (m,) as PosesInFrame."""
        cls = self._classes[topics.SCHEMA_POSES_IN_FRAME]
        msg = cls(frame_id=topics.WORLD_FRAME)
        stamp(msg, t_s)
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
        if (self._chunk.size >= self.chunk_bytes
                or self._pending_t1 - self._pending_t0 >= self.chunk_span_s
                or time.monotonic() - self._pending_wall0 >= self.chunk_wall_s):
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Write the chunk in progress and flush the file (what a crash then keeps)."""
        if self.closed:
            return
        self._write_chunk()
        self._write_records()
        self._file.flush()
        self._pending_t0 = None

    def _write_chunk(self) -> None:
        """Chunk record (zstd) of the pending messages, then its Message Index records."""
        chunk = self._chunk
        if not chunk.count:
            return
        self._chunk = PendingChunk()
        raw = b"".join(chunk.blocks)
        data = self._zstd.compress(raw)
        comp = b"zstd"
        body = (np.array([chunk.t0_ns, chunk.t1_ns, len(raw)], "<u8").tobytes()
                + np.array([zlib.crc32(raw), len(comp)], "<u4").tobytes() + comp
                + np.array([len(data)], "<u8").tobytes())
        self._write_records()
        start = self._file.tell()
        self._file.write(bytes((Opcode.CHUNK,)) + np.array([len(body) + len(data)], "<u8").tobytes())
        self._file.write(body)
        self._file.write(data)
        chunk_length = 9 + len(body) + len(data)
        index_offsets: dict[int, int] = {}
        parts = []
        pos = start + chunk_length
        for cid in sorted(chunk.index):
            entries = chunk.index[cid]
            pairs = np.empty((sum(len(a) for a, _ in entries), 2), "<u8")
            pairs[:, 0] = np.concatenate([a for a, _ in entries])
            pairs[:, 1] = np.concatenate([b for _, b in entries])
            rec = (bytes((Opcode.MESSAGE_INDEX,)) + np.array([6 + pairs.nbytes], "<u8").tobytes()
                   + np.array([cid], "<u2").tobytes() + np.array([pairs.nbytes], "<u4").tobytes()
                   + pairs.tobytes())
            index_offsets[cid] = pos
            pos += len(rec)
            parts.append(rec)
        index_block = b"".join(parts)
        self._file.write(index_block)
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=chunk.t0_ns, message_end_time=chunk.t1_ns, chunk_start_offset=start,
            chunk_length=chunk_length, message_index_offsets=index_offsets,
            message_index_length=len(index_block), compression="zstd", compressed_size=len(data),
            uncompressed_size=len(raw)))
        self._n_chunks += 1
        self._t0_ns = chunk.t0_ns if self._t0_ns < 0 else min(self._t0_ns, chunk.t0_ns)
        self._t1_ns = max(self._t1_ns, chunk.t1_ns)

    def close(self) -> None:
        """Last chunk, Data End, the summary (schemas, channels, statistics, indexes), footer."""
        if self.closed:
            return
        self._write_chunk()
        DataEnd(0).write(self._rb)
        self._write_records()
        summary_start = self._file.tell()
        sb = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: int, records) -> None:
            begin = sb.count
            for rec in records:
                rec.write(sb)
            if sb.count > begin:
                offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                             group_length=sb.count - begin))

        stats = Statistics(
            message_count=sum(self._counts.values()), schema_count=len(self._schema_records),
            channel_count=len(self._channel_records), attachment_count=len(self._attachment_indexes),
            metadata_count=len(self._metadata_indexes), chunk_count=self._n_chunks,
            message_start_time=max(self._t0_ns, 0), message_end_time=self._t1_ns,
            channel_message_counts={cid: c for cid, c in self._counts.items() if c})
        group(Opcode.SCHEMA, self._schema_records.values())
        group(Opcode.CHANNEL, self._channel_records.values())
        group(Opcode.STATISTICS, [stats])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, self._attachment_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + sb.count
        for off in offsets:
            off.write(sb)
        summary = sb.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(bytes((Opcode.FOOTER,)) + np.array([20, summary_start, summary_offset_start], "<u8")
                         .tobytes(), crc)
        self._file.write(summary)
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
               summary_crc=crc).write(self._rb)
        self._write_records()
        self._file.write(MAGIC)
        self._file.close()
        self.closed = True
