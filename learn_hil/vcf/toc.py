"""Tables of contents for the log and param ports (TOC protocol v2, channel 0).

A TOC is a dense list of (group, name, type byte) entries; ids are positions. The CRC is a
content-derived cache key: CRC-32 chained over the port number and every (type, group, name),
so the log and param TOCs never share a key and any change of contents changes it.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

CMD_TOC_ITEM_V2 = 2
CMD_TOC_INFO_V2 = 3

# Log TOC type codes (crtp spec 7.1).
LOG_TYPE_CODES = {"uint8_t": 1, "uint16_t": 2, "uint32_t": 3, "int8_t": 4, "int16_t": 5,
                  "int32_t": 6, "float": 7, "FP16": 8}
LOG_CODE_FORMATS = {1: "B", 2: "H", 3: "I", 4: "b", 5: "h", 6: "i", 7: "f", 8: "e"}

# Param TOC type codes (crtp spec 8.1) and flags.
PARAM_TYPE_CODES = {"uint8_t": 0x08, "uint16_t": 0x09, "uint32_t": 0x0A, "uint64_t": 0x0B,
                    "int8_t": 0x00, "int16_t": 0x01, "int32_t": 0x02, "int64_t": 0x03,
                    "FP16": 0x05, "float": 0x06, "double": 0x07}
PARAM_CODE_FORMATS = {0x08: "B", 0x09: "H", 0x0A: "I", 0x0B: "Q", 0x00: "b", 0x01: "h",
                      0x02: "i", 0x03: "q", 0x05: "e", 0x06: "f", 0x07: "d"}
PARAM_READ_ONLY = 0x40
PARAM_CORE = 0x20


@dataclass(frozen=True)
class TocEntry:
    group: str
    name: str
    type_byte: int

    @property
    def full_name(self) -> str:
        return f"{self.group}.{self.name}"


class Toc:
    """An immutable TOC for one port; answers INFO_V2 and ITEM_V2 requests."""

    def __init__(self, port: int, entries: list[TocEntry], *, log_limits: tuple[int, int] | None):
        for e in entries:
            if len(e.group) + len(e.name) > 24 or "." in e.group or "." in e.name:
                raise ValueError(f"TOC entry {e.full_name!r}: group + name must be <= 24 chars, no dots")
        self.port = port
        self.entries = tuple(entries)
        self.ids = {e.full_name: i for i, e in enumerate(self.entries)}
        self.log_limits = log_limits
        crc = zlib.crc32(bytes((port,)))
        for e in self.entries:
            crc = zlib.crc32(bytes((e.type_byte,)) + e.group.encode() + b"\0" + e.name.encode() + b"\0", crc)
        self.crc = crc & 0xFFFFFFFF
        self._items = [struct.pack("<BHB", CMD_TOC_ITEM_V2, i, e.type_byte)
                       + e.group.encode("ascii") + b"\0" + e.name.encode("ascii") + b"\0"
                       for i, e in enumerate(self.entries)]

    def __len__(self) -> int:
        return len(self.entries)

    def handle(self, data: bytes) -> bytes | None:
        """Reply payload to a channel-0 TOC request, or None for commands this TOC ignores."""
        if not data:
            return None
        cmd = data[0]
        if cmd == CMD_TOC_INFO_V2:
            if self.log_limits is not None:
                return struct.pack("<BHIBB", CMD_TOC_INFO_V2, len(self.entries), self.crc, *self.log_limits)
            return struct.pack("<BHI", CMD_TOC_INFO_V2, len(self.entries), self.crc)
        if cmd == CMD_TOC_ITEM_V2:
            if len(data) < 3:
                return bytes((CMD_TOC_ITEM_V2,))
            ident = struct.unpack_from("<H", data, 1)[0]
            if ident >= len(self._items):
                return bytes((CMD_TOC_ITEM_V2,))
            return self._items[ident]
        return None
