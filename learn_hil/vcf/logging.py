"""Log blocks of one virtual drone (port 5 channel 1) and their 10 ms scheduler.

Limits and error codes follow the firmware: 16 blocks, 128 ops in total, 26 data bytes per
block; ENOENT / E2BIG / ENOEXEC / ENOMEM / EEXIST only (cflib looks these up in a fixed table).
Blocks fire when `tick % period == 0` (ticks of 10 ms since boot), so blocks with the same period
fire on the same tick and are packed from the same snapshot.
"""

from __future__ import annotations

import math
import struct
import threading
from dataclasses import dataclass, field

import numpy as np

from learn_hil.vcf.crtp import E2BIG, EEXIST, ENOENT, ENOEXEC, ENOMEM
from learn_hil.vcf.toc import LOG_CODE_FORMATS

CMD_CREATE_BLOCK = 0
CMD_APPEND_BLOCK = 1
CMD_DELETE_BLOCK = 2
CMD_START_BLOCK = 3
CMD_STOP_BLOCK = 4
CMD_RESET = 5
CMD_CREATE_BLOCK_V2 = 6
CMD_APPEND_BLOCK_V2 = 7
CMD_START_BLOCK_V2 = 8

MAX_BLOCKS = 16
MAX_OPS = 128
MAX_BLOCK_BYTES = 26
PERIOD_UNIT_MS = 10

_INT_RANGES = {"B": (0, 255), "H": (0, 65535), "I": (0, 2**32 - 1), "b": (-128, 127),
               "h": (-32768, 32767), "i": (-2**31, 2**31 - 1)}


@dataclass
class LogBlock:
    block_id: int
    ops: list[tuple[int, int]] = field(default_factory=list)  # (var id, fetch type code)
    period_ticks: int = 0  # 0 while stopped
    once: bool = False  # started with period 0: send one packet on the next tick
    _fmt: struct.Struct | None = None
    _idx: np.ndarray | None = None
    _ints: tuple[tuple[int, int, int], ...] = ()

    @property
    def n_bytes(self) -> int:
        return sum(struct.calcsize(LOG_CODE_FORMATS[c]) for _, c in self.ops)

    def compile(self) -> None:
        fmts = [LOG_CODE_FORMATS[c] for _, c in self.ops]
        self._fmt = struct.Struct("<" + "".join(fmts))
        self._idx = np.array([v for v, _ in self.ops], dtype=np.intp)
        self._ints = tuple((i, *_INT_RANGES[f]) for i, f in enumerate(fmts) if f in _INT_RANGES)

    def pack(self, snapshot: np.ndarray, timestamp_ms: int) -> bytes:
        """Log data payload `[id, ts 24-bit LE, values...]` from one snapshot (float64 vector)."""
        if self._fmt is None:
            self.compile()
        values = snapshot[self._idx].tolist()
        for i, lo, hi in self._ints:
            v = values[i]
            values[i] = 0 if not math.isfinite(v) else min(max(int(v), lo), hi)
        ts = timestamp_ms & 0xFFFFFF
        return bytes((self.block_id, ts & 0xFF, (ts >> 8) & 0xFF, ts >> 16)) + self._fmt.pack(*values)


class LogBlocks:
    """The block table; `handle` runs on the protocol thread, `due`/`pack` on the world thread."""

    def __init__(self, n_vars: int):
        self.n_vars = n_vars
        self.lock = threading.Lock()
        self.blocks: dict[int, LogBlock] = {}

    def n_ops(self) -> int:
        return sum(len(b.ops) for b in self.blocks.values())

    def reset(self) -> None:
        with self.lock:
            self.blocks.clear()

    def handle(self, data: bytes) -> bytes | None:
        """Reply `[cmd, id, errno]` to a control request (None for an empty packet)."""
        if not data:
            return None
        cmd = data[0]
        block_id = data[1] if len(data) > 1 else 0
        with self.lock:
            err = self._command(cmd, block_id, data[2:])
        return bytes((cmd, block_id, err))

    def _command(self, cmd: int, block_id: int, args: bytes) -> int:
        if cmd == CMD_RESET:
            self.blocks.clear()
            return 0
        if cmd in (CMD_CREATE_BLOCK_V2, CMD_APPEND_BLOCK_V2):
            if len(args) % 3 != 0:
                return E2BIG if len(args) > 27 else ENOENT
            ops = [(args[i + 1] | (args[i + 2] << 8), args[i] & 0x0F) for i in range(0, len(args), 3)]
            if cmd == CMD_CREATE_BLOCK_V2:
                if block_id in self.blocks:
                    return EEXIST
                if len(self.blocks) >= MAX_BLOCKS:
                    return ENOMEM
                block = LogBlock(block_id)
                err = self._append(block, ops)
                if err == 0:
                    self.blocks[block_id] = block
                return err
            block = self.blocks.get(block_id)
            if block is None:
                return ENOENT
            return self._append(block, ops)
        if cmd == CMD_START_BLOCK or cmd == CMD_START_BLOCK_V2:
            block = self.blocks.get(block_id)
            if block is None:
                return ENOENT
            if cmd == CMD_START_BLOCK:
                if len(args) < 1:
                    return ENOENT
                period_ms = args[0] * PERIOD_UNIT_MS
            else:
                if len(args) < 2:
                    return ENOENT
                period_ms = args[0] | (args[1] << 8)
            ticks = max(1, round(period_ms / PERIOD_UNIT_MS)) if period_ms > 0 else 0
            block.period_ticks = ticks
            block.once = ticks == 0
            return 0
        if cmd == CMD_STOP_BLOCK:
            block = self.blocks.get(block_id)
            if block is None:
                return ENOENT
            block.period_ticks, block.once = 0, False
            return 0
        if cmd == CMD_DELETE_BLOCK:
            return 0 if self.blocks.pop(block_id, None) is not None else ENOENT
        return ENOEXEC

    def _append(self, block: LogBlock, ops: list[tuple[int, int]]) -> int:
        for var, fetch in ops:
            if var >= self.n_vars or fetch not in LOG_CODE_FORMATS:
                return ENOENT
        if self.n_ops() + len(ops) > MAX_OPS:
            return ENOMEM
        new_ops = block.ops + ops
        size = sum(struct.calcsize(LOG_CODE_FORMATS[c]) for _, c in new_ops)
        if size > MAX_BLOCK_BYTES:
            return E2BIG
        block.ops = new_ops
        block.compile()
        return 0

    def due_packets(self, tick: int, snapshot: np.ndarray, timestamp_ms: int) -> list[bytes]:
        """Payloads of every block due at `tick` (10 ms units since boot), packed from `snapshot`."""
        out: list[bytes] = []
        with self.lock:
            if not self.blocks:
                return out
            for block in self.blocks.values():
                if block.once:
                    block.once = False
                    out.append(block.pack(snapshot, timestamp_ms))
                elif block.period_ticks and tick % block.period_ticks == 0 and block.ops:
                    out.append(block.pack(snapshot, timestamp_ms))
        return out
