"""MCAP record encoding for the bulk writer: record layouts, varints, protobuf fragments, the
chunk being built. Pure byte/array helpers; `mcap_writer.McapFlightWriter` writes the file."""

from __future__ import annotations

import numpy as np

from learn_hil.telemetry import topics

NS_PER_S = 1_000_000_000
MAGIC = b"\x89MCAP0\r\n"
# Message record header: opcode, record length, channel id, sequence, log time, publish time.
MSG_HEAD_FIELDS = [("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("seq", "<u4"), ("log", "<u8"),
             ("pub", "<u8")]
MSG_HEAD_BYTES = 31
VARINT_MAX_BYTES = 5  # bytes: timestamps' seconds < 2**35 and nanos < 2**30 fit


def time_ns(t_s: float) -> int:
    """Flight time in seconds -> MCAP log time in ns (negative clamps to 0)."""
    return max(0, int(round(t_s * NS_PER_S)))


def times_ns(t_s: np.ndarray) -> np.ndarray:
    """Vectorised `time_ns`: (n,) seconds -> (n,) int64 ns."""
    return np.maximum(np.rint(np.asarray(t_s, np.float64) * NS_PER_S), 0).astype(np.int64)


def stamp(msg, t_s: float) -> None:
    ns = time_ns(t_s)
    msg.timestamp.seconds = ns // NS_PER_S
    msg.timestamp.nanos = ns % NS_PER_S


def varints(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Protobuf varints of (n,) non-negative ints < 2**35 -> bytes (n, 5) uint8 and lengths (n,)."""
    v = np.asarray(values, np.uint64)
    shifts = np.arange(VARINT_MAX_BYTES, dtype=np.uint64) * np.uint64(7)
    groups = ((v[:, None] >> shifts) & np.uint64(0x7F)).astype(np.uint8)
    length = 1 + (v[:, None] >= (np.uint64(1) << shifts[1:])).sum(axis=1)
    groups[np.arange(VARINT_MAX_BYTES) < (length[:, None] - 1)] |= 0x80
    return groups, length


class PendingChunk:
    """Message records of the chunk in progress, as byte blocks plus their index entries."""

    def __init__(self) -> None:
        self.blocks: list[bytes] = []
        self.size = 0
        self.index: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}  # channel -> [(log ns, offset)]
        self.count = 0
        self.t0_ns = -1
        self.t1_ns = 0

    def add(self, cid: int, log_ns: np.ndarray, sizes: np.ndarray, block: bytes) -> None:
        offsets = np.empty(len(sizes), np.int64)
        offsets[0] = self.size
        np.cumsum(sizes[:-1], out=offsets[1:])
        offsets[1:] += self.size
        self.index.setdefault(cid, []).append((log_ns, offsets))
        self.blocks.append(block)
        self.size += len(block)
        self.count += len(sizes)
        lo, hi = int(log_ns.min()), int(log_ns.max())
        self.t0_ns = lo if self.t0_ns < 0 else min(self.t0_ns, lo)
        self.t1_ns = max(self.t1_ns, hi)


TF_GEO = np.dtype([("h4", "u1", (2,)), ("t", [("tag", "u1"), ("v", "<f8")], (3,)),
                    ("h5", "u1", (2,)), ("q", [("tag", "u1"), ("v", "<f8")], (4,))])
TF_GEO_TEMPLATE = np.zeros(1, TF_GEO)[0]
TF_GEO_TEMPLATE["h4"] = (0x22, 27)
TF_GEO_TEMPLATE["t"]["tag"] = (0x09, 0x11, 0x19)
TF_GEO_TEMPLATE["h5"] = (0x2A, 36)
TF_GEO_TEMPLATE["q"]["tag"] = (0x09, 0x11, 0x19, 0x21)
TF_HEAD = np.dtype(MSG_HEAD_FIELDS + [("p", "u1", (4,))])
_MESSAGE_DTYPES: dict[int, np.dtype] = {}
_TF_TAILS: dict[str, bytes] = {}


def message_dtype(lay) -> np.dtype:
    """Message record = 31-byte header + one DroneSample of layout `lay` (packed)."""
    dt = _MESSAGE_DTYPES.get(lay.mask)
    if dt is None:
        dt = _MESSAGE_DTYPES[lay.mask] = np.dtype(MSG_HEAD_FIELDS + [("data", lay.dtype)])
    return dt


def tf_tail(frame: str) -> bytes:
    tail = _TF_TAILS.get(frame)
    if tail is None:
        tail = _TF_TAILS[frame] = pb_string(2, topics.WORLD_FRAME) + pb_string(3, frame)
    return tail


def varint(value: int) -> bytes:
    if value < 0x80:
        return bytes((value,))
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def pb_string(number: int, text: str) -> bytes:
    data = text.encode()
    return varint(number << 3 | 2) + varint(len(data)) + data


def box_edges(sx: float, sy: float, sz: float) -> list[tuple[tuple[float, float, float], ...]]:
    """The 12 edges of the room box [-sx/2, sx/2] x [-sy/2, sy/2] x [0, sz]."""
    xs, ys, zs = (-sx / 2, sx / 2), (-sy / 2, sy / 2), (0.0, sz)
    corners = [(x, y, z) for x in xs for y in ys for z in zs]
    edges = []
    for i, a in enumerate(corners):
        for b in corners[i + 1:]:
            if sum(u != v for u, v in zip(a, b, strict=True)) == 1:
                edges.append((a, b))
    return edges
