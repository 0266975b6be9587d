"""Reading recordings: a recovering stream reader and a seeking reader.

`scan_mcap` walks the file record by record; at the first incomplete or corrupt record (a
process killed mid-write leaves a partial chunk and no summary) it stops, keeping every
complete chunk before it, and reports how many bytes it could not use. `iter_messages` uses
the file's index (mcap's seeking reader) for complete files and falls back to the scan.
`read_recording` turns a file into a `Recording`.
"""

from __future__ import annotations

import io
import json
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.data_stream import ReadDataStream
from mcap.records import Attachment, Channel, Metadata, Schema

from learn_hil.errors import TelemetryError
from learn_hil.telemetry import payload, schema, topics

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 1, 2, 3, 4, 5, 6
OP_ATTACHMENT, OP_METADATA, OP_DATA_END = 9, 12, 15
_MSG_HEAD = struct.Struct("<HIQQ")
_CHUNK_HEAD = struct.Struct("<QQQI")


@dataclass
class RawMessage:
    topic: str
    schema_name: str
    log_time_ns: int
    data: bytes


@dataclass
class Scan:
    """Everything read from an MCAP file, in file order."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)  # (channel id, log ns, data)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, Attachment] = field(default_factory=dict)
    complete: bool = False  # a DataEnd and footer were found
    chunks: int = 0
    lost_bytes: int = 0  # bytes after the last complete record
    problem: str = ""


def _parse_records(buf: memoryview, scan: Scan, *, inside_chunk: bool) -> int:
    """Parse records in buf into scan; returns the offset after the last complete record."""
    pos, end = 0, len(buf)
    while pos + 9 <= end:
        opcode = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        body_start = pos + 9
        if body_start + length > end:
            scan.problem = f"record (opcode {opcode}) at byte {pos} cut short"
            return pos
        body = buf[body_start:body_start + length]
        if opcode == OP_MESSAGE:
            cid, _seq, log_ns, _pub = _MSG_HEAD.unpack_from(body, 0)
            scan.messages.append((cid, log_ns, bytes(body[_MSG_HEAD.size:])))
        elif opcode == OP_CHUNK:
            if not _parse_chunk(body, scan):
                return pos
            scan.chunks += 1
        elif opcode == OP_SCHEMA:
            rec = Schema.read(ReadDataStream(io.BytesIO(body)))
            scan.schemas[rec.id] = rec
        elif opcode == OP_CHANNEL:
            rec = Channel.read(ReadDataStream(io.BytesIO(body)))
            scan.channels[rec.id] = rec
        elif opcode == OP_METADATA and not inside_chunk:
            rec = Metadata.read(ReadDataStream(io.BytesIO(body)))
            scan.metadata[rec.name] = dict(rec.metadata)
        elif opcode == OP_ATTACHMENT and not inside_chunk:
            rec = Attachment.read(ReadDataStream(io.BytesIO(body)))
            scan.attachments[rec.name] = rec
        elif opcode == OP_DATA_END and not inside_chunk:
            scan.complete = True
            return body_start + length  # the summary follows; the scan is done
        pos = body_start + length
    return pos


def _parse_chunk(body: memoryview, scan: Scan) -> bool:
    try:
        _t0, _t1, usize, _crc = _CHUNK_HEAD.unpack_from(body, 0)
        off = _CHUNK_HEAD.size
        (clen,) = struct.unpack_from("<I", body, off)
        compression = bytes(body[off + 4:off + 4 + clen]).decode()
        off += 4 + clen
        (dlen,) = struct.unpack_from("<Q", body, off)
        data = body[off + 8:off + 8 + dlen]
        if len(data) != dlen:
            raise ValueError("chunk data cut short")
        if compression == "zstd":
            import zstandard

            raw = zstandard.ZstdDecompressor().decompress(bytes(data), max_output_size=usize)
        elif compression == "lz4":
            import lz4.frame

            raw = lz4.frame.decompress(bytes(data))
        elif compression == "":
            raw = bytes(data)
        else:
            raise ValueError(f"unknown chunk compression {compression!r}")
        if len(raw) != usize:
            raise ValueError("chunk decompressed to the wrong size")
    except Exception as exc:  # a corrupt chunk ends the usable data
        scan.problem = f"corrupt chunk: {exc}"
        return False
    inner = Scan(schemas=scan.schemas, channels=scan.channels, messages=scan.messages)
    used = _parse_records(memoryview(raw), inner, inside_chunk=True)
    if used != len(raw):
        scan.problem = "chunk with an incomplete record"
        return False
    return True


def scan_mcap(path: str | Path) -> Scan:
    """Read every complete record of an MCAP file (complete or truncated)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TelemetryError(f"{path}: cannot read recording: {exc}") from exc
    if not data.startswith(MAGIC):
        raise TelemetryError(f"{path}: not an MCAP file (expected magic {MAGIC!r})")
    scan = Scan()
    buf = memoryview(data)[len(MAGIC):]
    used = _parse_records(buf, scan, inside_chunk=False)
    if scan.complete:
        scan.complete = data.endswith(MAGIC) and len(data) >= 2 * len(MAGIC) + 9
        scan.lost_bytes = 0
    else:
        scan.lost_bytes = len(buf) - used
    return scan


def iter_messages(path: str | Path, topics_wanted: list[str] | None = None,
                  start_s: float | None = None, end_s: float | None = None) -> Iterator[RawMessage]:
    """Messages in log-time order, seeking with the file's index when it has one."""
    from mcap.reader import make_reader

    start_ns = None if start_s is None else int(start_s * 1e9)
    end_ns = None if end_s is None else int(end_s * 1e9)
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            if reader.get_summary() is None:
                raise ValueError("no summary")
            for sch, ch, msg in reader.iter_messages(topics=topics_wanted, start_time=start_ns,
                                                     end_time=end_ns, log_time_order=True):
                yield RawMessage(ch.topic, sch.name if sch else "", msg.log_time, msg.data)
            return
    except (ValueError, EOFError, struct.error, Exception) as exc:  # noqa: B014 - any failure: scan
        if isinstance(exc, GeneratorExit):
            raise
    scan = scan_mcap(path)
    rows = []
    for cid, ns, data in scan.messages:
        ch = scan.channels.get(cid)
        if ch is None or (topics_wanted and ch.topic not in topics_wanted):
            continue
        if (start_ns is not None and ns < start_ns) or (end_ns is not None and ns >= end_ns):
            continue
        sch = scan.schemas.get(ch.schema_id)
        rows.append(RawMessage(ch.topic, sch.name if sch else "", ns, data))
    rows.sort(key=lambda m: m.log_time_ns)
    yield from rows


# --- recordings ------------------------------------------------------------------------------

@dataclass
class Event:
    t_s: float
    level: str
    text: str
    name: str


@dataclass
class Recording:
    """A flight read back: everything replay and analysis need.

    drones: {drone id: {column key: array (n, ...) sorted by t_s}} with the keys and dtypes of
    `FlightRecorder.add_samples` (a column some samples lack is filled with NaN / 0 there).
    """

    path: Path
    mission: Any  # learn_hil.mission.Mission, or None if it could not be rebuilt
    mission_text: str | None
    trajectories: dict[int, Any]
    metadata: dict[str, dict[str, str]]
    events: list[Event]
    drones: dict[int, dict[str, np.ndarray]]
    frames: dict[int, str]
    recovered: bool  # the file was truncated (no summary): only complete chunks were read
    lost_bytes: int
    chunks: int
    problem: str = ""
    obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (k, 3) x, y, radius
    room_size_m: tuple[float, float, float] | None = None

    @property
    def info(self) -> dict[str, str]:
        return self.metadata.get(topics.METADATA_RECORDING, {})

    @property
    def duration_s(self) -> float:
        ends = [float(c["t_s"][-1]) for c in self.drones.values() if len(c.get("t_s", ()))]
        return max(ends, default=0.0)


def read_recording(path: str | Path) -> Recording:
    """Read a recording written by FlightRecorder (recovers truncated files; see `recovered`)."""
    path = Path(path)
    scan = scan_mcap(path)
    per_drone: dict[int, list[bytes]] = {}
    frames: dict[int, str] = {}
    events: list[Event] = []
    log_cls = None
    sample_channels: dict[int, bool] = {}
    for cid, ch in scan.channels.items():
        sch = scan.schemas.get(ch.schema_id)
        sample_channels[cid] = sch is not None and sch.name == topics.SAMPLE_SCHEMA
    for cid, _ns, data in scan.messages:
        if sample_channels.get(cid):
            per_drone.setdefault(cid, []).append(data)
            frames.setdefault(cid, scan.channels[cid].topic.strip("/").split("/")[0])
        elif scan.channels.get(cid) is not None and scan.channels[cid].topic == topics.TOPIC_LOG:
            if log_cls is None:
                log_cls, _ = schema.foxglove_descriptor_set(topics.SCHEMA_LOG)
            msg = log_cls()
            msg.ParseFromString(data)
            events.append(Event(msg.timestamp.seconds + msg.timestamp.nanos * 1e-9,
                                topics.LOG_LEVEL_NAMES.get(msg.level, "unknown"), msg.message, msg.name))
    drones: dict[int, dict[str, np.ndarray]] = {}
    drone_frames: dict[int, str] = {}
    for cid, msgs in per_drone.items():
        cols = _decode_samples(msgs)
        ids = cols.pop("_drone")
        drone_id = int(ids[0]) if len(ids) else cid
        drones[drone_id] = cols
        drone_frames[drone_id] = frames[cid]
    events.sort(key=lambda e: e.t_s)

    mission_text = None
    if topics.ATTACH_MISSION_YAML in scan.attachments:
        mission_text = scan.attachments[topics.ATTACH_MISSION_YAML].data.decode()
    mission = _load_mission(mission_text, scan, f"{path}:{topics.ATTACH_MISSION_YAML}")
    trajectories = {}
    if topics.ATTACH_TRAJECTORIES in scan.attachments:
        trajectories = payload.trajectories_from_json(scan.attachments[topics.ATTACH_TRAJECTORIES].data)
    info = scan.metadata.get(topics.METADATA_RECORDING, {})
    obstacles = np.asarray(json.loads(info.get("obstacles", "[]")), np.float64).reshape(-1, 3)
    room = tuple(json.loads(info["room_size_m"])) if "room_size_m" in info else None
    return Recording(path=path, mission=mission, mission_text=mission_text, trajectories=trajectories,
                     metadata=scan.metadata, events=events, drones=drones, frames=drone_frames,
                     recovered=not scan.complete, lost_bytes=scan.lost_bytes, chunks=scan.chunks,
                     problem=scan.problem, obstacles=obstacles, room_size_m=room)


def _load_mission(text: str | None, scan: Scan, scan_source: str):
    if text:
        try:
            from learn_hil.mission import load_mission_text  # type: ignore[attr-defined]

            return load_mission_text(text, str(scan_source))
        except Exception:  # loader absent or stricter than the recorded text: use the JSON
            pass
    if topics.ATTACH_MISSION_JSON in scan.attachments:
        try:
            return payload.mission_from_json(scan.attachments[topics.ATTACH_MISSION_JSON].data)
        except Exception:
            return None
    return None


def _decode_samples(msgs: list[bytes]) -> dict[str, np.ndarray]:
    """DroneSample messages of one drone -> columns sorted by t_s (+ '_drone' ids)."""
    groups: dict[bytes, list[bytes]] = {}
    for m in msgs:
        groups.setdefault(m[:5], []).append(m)
    parts: list[dict[str, np.ndarray]] = []
    for head, group in groups.items():
        arr = None
        if len(head) == 5 and head[0] == 0x0D:
            lay = schema.layout_for_mask(int.from_bytes(head[1:5], "little"))
            arr = lay.decode(b"".join(group))
        if arr is not None:
            part = {k: np.array(arr[k]) for k in lay.keys}
            part["_drone"] = np.array(arr["drone"])
        else:
            part = schema.decode_with_protobuf(group)
            cls = schema.sample_message_class()
            part["_drone"] = np.array([cls.FromString(g).drone_id for g in group], np.uint32)
        parts.append(part)
    keys = [c.key for c in topics.COLUMNS if any(c.key in p for p in parts)]
    n_total = sum(len(p["_drone"]) for p in parts)
    out: dict[str, np.ndarray] = {}
    for key in keys + ["_drone"]:
        dt = np.uint32 if key == "_drone" else topics.output_dtype(key)
        chunks = []
        for p in parts:
            n = len(p["_drone"])
            if key in p:
                chunks.append(np.asarray(p[key]).astype(dt, copy=False))
            else:
                shape = (n,) if key == "_drone" else topics.column_shape(key, n)
                fill = np.nan if np.issubdtype(dt, np.floating) else 0
                chunks.append(np.full(shape, fill, dt))
        out[key] = np.concatenate(chunks) if chunks else np.zeros((0,), dt)
    if n_total and "t_s" in out:
        order = np.argsort(out["t_s"], kind="stable")
        out = {k: v[order] for k, v in out.items()}
    return out
