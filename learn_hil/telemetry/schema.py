"""Protobuf schemas of a recording and the vectorised codec of the per-drone sample message.

The project message `learn_hil.DroneSample` is built at run time from `topics.COLUMNS` with
`descriptor_pb2` (no generated `_pb2.py` needed); `proto/learn_hil_telemetry.proto` is the same
schema as text (a test checks they agree). The FileDescriptorSet written into MCAP holds the
file and, for Foxglove's schemas, every dependency, as Foxglove and Rerun expect.

Encoding: every sample carries a mask of the columns present; all fields are fixed width and
repeated fields are packed, so one layout per mask encodes n samples with one numpy structured
array (valid protobuf: any decoder reads it). Decoding uses the same layout when the bytes
match it and falls back to the protobuf runtime otherwise.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from learn_hil.errors import TelemetryError
from learn_hil.telemetry import topics
from learn_hil.telemetry.topics import COLUMNS, FIELD_DRONE_NUMBER, FIELD_MASK_NUMBER

_FDP = descriptor_pb2.FieldDescriptorProto
_PROTO_TYPES = {"double": _FDP.TYPE_DOUBLE, "float": _FDP.TYPE_FLOAT, "fixed32": _FDP.TYPE_FIXED32,
                "sfixed32": _FDP.TYPE_SFIXED32}
_WIRE_FIXED64, _WIRE_LEN, _WIRE_FIXED32 = 1, 2, 5


def _file_proto() -> descriptor_pb2.FileDescriptorProto:
    fp = descriptor_pb2.FileDescriptorProto(name=topics.PROTO_FILE_NAME, package=topics.PACKAGE,
                                            syntax="proto3")
    msg = fp.message_type.add(name=topics.SAMPLE_MESSAGE)
    msg.field.add(name="fields_mask", number=FIELD_MASK_NUMBER, type=_FDP.TYPE_FIXED32,
                  label=_FDP.LABEL_OPTIONAL, json_name="fieldsMask")
    msg.field.add(name="drone_id", number=FIELD_DRONE_NUMBER, type=_FDP.TYPE_FIXED32,
                  label=_FDP.LABEL_OPTIONAL, json_name="droneId")
    for c in COLUMNS:
        label = _FDP.LABEL_REPEATED if c.width else _FDP.LABEL_OPTIONAL
        parts = c.field.split("_")
        json_name = parts[0] + "".join(p.title() for p in parts[1:])
        msg.field.add(name=c.field, number=c.number, type=_PROTO_TYPES[c.proto_type], label=label,
                      json_name=json_name)
    return fp


@lru_cache(maxsize=1)
def sample_message_class():
    """The protobuf class of `learn_hil.DroneSample` (built once)."""
    pool = descriptor_pool.DescriptorPool()
    pool.Add(_file_proto())
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(topics.SAMPLE_SCHEMA))


@lru_cache(maxsize=1)
def sample_descriptor_set() -> bytes:
    """Serialized FileDescriptorSet of the sample message (the MCAP schema data)."""
    fds = descriptor_pb2.FileDescriptorSet()
    fds.file.append(_file_proto())
    return fds.SerializeToString()


def proto_source() -> str:
    """The sample schema as .proto text (what `proto/learn_hil_telemetry.proto` holds)."""
    lines = ['// Generated from learn_hil/telemetry/topics.py COLUMNS; do not edit by hand.',
             'syntax = "proto3";', "", f"package {topics.PACKAGE};", "",
             "// One sample of one drone, topic /cfNN/telemetry; log time = time_s.",
             f"message {topics.SAMPLE_MESSAGE} {{",
             f"  fixed32 fields_mask = {FIELD_MASK_NUMBER};  // bit i set: COLUMNS[i] present",
             f"  fixed32 drone_id = {FIELD_DRONE_NUMBER};"]
    for c in COLUMNS:
        rep = "repeated " if c.width else ""
        unit = f" [{c.unit}]" if c.unit else ""
        size = f" ({c.width})" if c.width else ""
        lines.append(f"  {rep}{c.proto_type} {c.field} = {c.number};  // {c.doc}{unit}{size}")
    lines += ["}", ""]
    return "\n".join(lines)


def foxglove_descriptor_set(schema_name: str) -> tuple[type, bytes]:
    """(message class, serialized FileDescriptorSet with dependencies) of a Foxglove schema."""
    from mcap_protobuf.schema import build_file_descriptor_set

    short = schema_name.removeprefix("foxglove.")
    import importlib

    module = importlib.import_module(f"foxglove_schemas_protobuf.{short}_pb2")
    cls = getattr(module, short)
    return cls, build_file_descriptor_set(cls).SerializeToString()


# --- vectorised codec -----------------------------------------------------------------------

def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _tag(number: int, wire: int) -> bytes:
    return _varint((number << 3) | wire)


class SampleLayout:
    """Fixed byte layout of a DroneSample carrying the columns of `mask`."""

    def __init__(self, mask: int):
        self.mask = mask
        self.keys = [c.key for i, c in enumerate(COLUMNS) if mask >> i & 1]
        fields: list[tuple[str, str, tuple[int, ...]]] = []
        headers: dict[str, bytes] = {}

        def header(name: str, data: bytes) -> None:
            fields.append((name, "u1", (len(data),)))
            headers[name] = data

        header("h_mask", _tag(FIELD_MASK_NUMBER, _WIRE_FIXED32))
        fields.append(("mask", "<u4", ()))
        header("h_drone", _tag(FIELD_DRONE_NUMBER, _WIRE_FIXED32))
        fields.append(("drone", "<u4", ()))
        for c in COLUMNS:
            if c.key not in self.keys:
                continue
            item = np.dtype(c.dtype).itemsize
            if c.width:
                header("h_" + c.key, _tag(c.number, _WIRE_LEN) + _varint(item * c.width))
                fields.append((c.key, c.dtype, (c.width,)))
            else:
                header("h_" + c.key, _tag(c.number, _WIRE_FIXED64 if item == 8 else _WIRE_FIXED32))
                fields.append((c.key, c.dtype, ()))
        self.dtype = np.dtype(fields)  # packed, no padding
        self.headers = headers
        self.size = self.dtype.itemsize
        template = np.zeros(1, self.dtype)
        for name, data in headers.items():
            template[name] = np.frombuffer(data, np.uint8)
        template["mask"] = mask
        self._template = template
        self.template_row = template[0]  # headers and mask filled; drone and columns zero

    def encode(self, drone_id: int, columns: dict[str, np.ndarray], n: int) -> bytes:
        """n samples -> n * self.size bytes (message i at [i*size, (i+1)*size))."""
        arr = np.repeat(self._template, n)
        arr["drone"] = drone_id
        for key in self.keys:
            arr[key] = columns[key]
        return arr.tobytes()

    def decode(self, data: bytes) -> np.ndarray | None:
        """Concatenated messages of this layout -> structured array, or None if they do not match."""
        if len(data) % self.size:
            return None
        arr = np.frombuffer(data, self.dtype)
        for name, head in self.headers.items():
            if not np.array_equal(arr[name], np.broadcast_to(np.frombuffer(head, np.uint8), arr[name].shape)):
                return None
        if not np.all(arr["mask"] == self.mask):
            return None
        return arr


@lru_cache(maxsize=256)
def layout_for_mask(mask: int) -> SampleLayout:
    return SampleLayout(mask)


def mask_of(keys) -> int:
    mask = 0
    for i, c in enumerate(COLUMNS):
        if c.key in keys:
            mask |= 1 << i
    return mask


def decode_with_protobuf(messages: list[bytes]) -> dict[str, np.ndarray]:
    """Slow path: decode DroneSample messages one by one with the protobuf runtime.

    Columns missing from some messages are dropped (only columns present in all are kept).
    """
    cls = sample_message_class()
    decoded = []
    for data in messages:
        msg = cls()
        try:
            msg.ParseFromString(data)
        except Exception as exc:  # protobuf's DecodeError
            raise TelemetryError(f"undecodable {topics.SAMPLE_SCHEMA} message: {exc}") from exc
        decoded.append(msg)
    out: dict[str, np.ndarray] = {}
    if not decoded:
        return out
    masks = np.array([m.fields_mask for m in decoded], np.uint64)
    common = int(np.bitwise_and.reduce(masks))
    for i, c in enumerate(COLUMNS):
        if not common >> i & 1:
            continue
        values = [getattr(m, c.field) for m in decoded]
        out[c.key] = np.asarray([list(v) for v in values] if c.width else values, dtype=c.dtype)
    return out
