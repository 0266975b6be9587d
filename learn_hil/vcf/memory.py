"""Memory port 4 of one virtual drone: exactly one memory, the 4096-byte trajectory memory."""

from __future__ import annotations

import struct
import threading

from learn_hil.trajectory.packing import TRAJECTORY_MEMORY_BYTES
from learn_hil.vcf.crtp import EIO

MEM_TYPE_TRAJECTORY = 0x12
CMD_GET_NBR = 1
CMD_GET_INFO = 2
MAX_CHUNK = 24


class MemoryBank:
    def __init__(self) -> None:
        self.trajectory = bytearray(TRAJECTORY_MEMORY_BYTES)
        self.lock = threading.Lock()
        self.writes = 0  # chunks written, for diagnostics

    def info(self, data: bytes) -> bytes | None:
        """Channel 0: count and info. An unknown id gets no answer (the firmware asserts)."""
        if not data:
            return None
        if data[0] == CMD_GET_NBR:
            return bytes((CMD_GET_NBR, 1))
        if data[0] == CMD_GET_INFO and len(data) >= 2 and data[1] == 0:
            return struct.pack("<BBBI", CMD_GET_INFO, 0, MEM_TYPE_TRAJECTORY, TRAJECTORY_MEMORY_BYTES) + bytes(8)
        return None

    def read(self, data: bytes) -> bytes | None:
        if len(data) < 6:
            return None
        mem_id, addr, n = struct.unpack_from("<BIB", data)
        head = data[:5]
        if mem_id != 0 or n > MAX_CHUNK or addr + n > TRAJECTORY_MEMORY_BYTES:
            return head + bytes((EIO,))
        with self.lock:
            return head + b"\0" + bytes(self.trajectory[addr:addr + n])

    def write(self, data: bytes) -> bytes | None:
        if len(data) < 5:
            return None
        mem_id, addr = struct.unpack_from("<BI", data)
        chunk = data[5:]
        head = data[:5]
        if mem_id != 0 or len(chunk) > MAX_CHUNK or addr + len(chunk) > TRAJECTORY_MEMORY_BYTES:
            return head + bytes((EIO,))
        with self.lock:
            self.trajectory[addr:addr + len(chunk)] = chunk
            self.writes += 1
        return head + b"\0"

    def snapshot(self, offset: int, n_bytes: int) -> bytes:
        with self.lock:
            return bytes(self.trajectory[offset:offset + n_bytes])
