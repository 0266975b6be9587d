"""Params of one virtual drone (port 2): TOC, read (ch 1), write (ch 2), misc (ch 3).

Values are kept as Python numbers in a dict; a write callback lets the drone react (for
example to `stabilizer.controller`). Drone-side changes are pushed with misc VALUE_UPDATED.
"""

from __future__ import annotations

import math
import struct
import threading
from collections.abc import Callable
from dataclasses import dataclass

from learn_hil.vcf.crtp import EACCES, EINVAL, ENOENT
from learn_hil.vcf.toc import PARAM_CODE_FORMATS, PARAM_READ_ONLY, PARAM_TYPE_CODES, Toc, TocEntry

MISC_SET_BY_NAME = 0
MISC_VALUE_UPDATED = 1
MISC_GET_EXTENDED_TYPE = 2
MISC_PERSISTENT_STORE = 3
MISC_PERSISTENT_GET_STATE = 4
MISC_PERSISTENT_CLEAR = 5
MISC_GET_DEFAULT_VALUE = 6
MISC_GET_EXTENDED_TYPE_V2 = 7
MISC_GET_DEFAULT_VALUE_V2 = 8


@dataclass
class ParamSpec:
    full_name: str
    ctype: str  # cflib type name, a key of PARAM_TYPE_CODES
    default: float
    read_only: bool = False


class ParamTable:
    def __init__(self, port: int, specs: list[ParamSpec]):
        entries = []
        for s in specs:
            group, name = s.full_name.split(".")
            code = PARAM_TYPE_CODES[s.ctype] | (PARAM_READ_ONLY if s.read_only else 0)
            entries.append(TocEntry(group, name, code))
        self.toc = Toc(port, entries, log_limits=None)
        self.specs = list(specs)
        self._structs = [struct.Struct("<" + PARAM_CODE_FORMATS[PARAM_TYPE_CODES[s.ctype]]) for s in specs]
        self.values: list[float] = [self._coerce(i, s.default) for i, s in enumerate(specs)]
        self.lock = threading.Lock()
        self.on_write: Callable[[str, float], None] | None = None

    def _coerce(self, i: int, value: float) -> float:
        fmt = self._structs[i].format[-1]
        if fmt in "fde":
            return float(value)
        return int(value)

    def __getitem__(self, full_name: str) -> float:
        return self.values[self.toc.ids[full_name]]

    def set_local(self, full_name: str, value: float) -> bytes:
        """Drone-side change: store and return the misc VALUE_UPDATED payload to push."""
        i = self.toc.ids[full_name]
        with self.lock:
            self.values[i] = self._coerce(i, value)
            return struct.pack("<BH", MISC_VALUE_UPDATED, i) + self._structs[i].pack(self.values[i])

    def read(self, data: bytes) -> bytes | None:
        if len(data) < 2:
            return None
        i = struct.unpack_from("<H", data)[0]
        if i >= len(self.values):
            return data[:2] + bytes((ENOENT,))
        return data[:2] + b"\0" + self._structs[i].pack(self.values[i])

    def write(self, data: bytes) -> bytes | None:
        """Echo of the request on success; nothing for a read-only param (like the firmware)."""
        if len(data) < 2:
            return None
        i = struct.unpack_from("<H", data)[0]
        if i >= len(self.values):
            return data[:2] + bytes((ENOENT,))
        if self.specs[i].read_only:
            return None
        st = self._structs[i]
        if len(data) < 2 + st.size:
            return None
        value = st.unpack_from(data, 2)[0]
        if isinstance(value, float) and not math.isfinite(value):
            return None
        self._store(i, value)
        return data[: 2 + st.size]

    def _store(self, i: int, value: float) -> None:
        with self.lock:
            self.values[i] = self._coerce(i, value)
        if self.on_write is not None:
            self.on_write(self.specs[i].full_name, self.values[i])

    def misc(self, data: bytes) -> bytes | None:
        if not data:
            return None
        cmd = data[0]
        if cmd == MISC_SET_BY_NAME:
            parts = data[1:].split(b"\0", 2)
            if len(parts) < 3 or len(parts[2]) < 1:
                return None
            group, name, rest = parts
            head = data[: 1 + len(group) + 1 + len(name) + 1]
            full = f"{group.decode('latin-1')}.{name.decode('latin-1')}"
            i = self.toc.ids.get(full)
            if i is None:
                return head + bytes((ENOENT,))
            if self.specs[i].read_only:
                return head + bytes((EACCES,))
            st = self._structs[i]
            type_byte, payload = rest[0], rest[1:]
            if (type_byte & 0x0F) != PARAM_TYPE_CODES[self.specs[i].ctype] or len(payload) < st.size:
                return head + bytes((EINVAL,))
            self._store(i, st.unpack_from(payload)[0])
            return head + b"\0"
        if len(data) < 3:
            return None
        i = struct.unpack_from("<H", data, 1)[0]
        known = i < len(self.values)
        if cmd == MISC_GET_EXTENDED_TYPE_V2:
            return data[:3] + bytes((ENOENT,))  # no param is extended
        if cmd == MISC_GET_EXTENDED_TYPE:
            return data[:3] + bytes((ENOENT,))
        if cmd == MISC_GET_DEFAULT_VALUE_V2:
            if not known:
                return data[:3] + bytes((ENOENT,))
            return data[:3] + b"\0" + self._structs[i].pack(self._coerce(i, self.specs[i].default))
        if cmd == MISC_GET_DEFAULT_VALUE:
            if not known:
                return data[:3] + bytes((ENOENT,))
            return data[:3] + self._structs[i].pack(self._coerce(i, self.specs[i].default))
        if cmd in (MISC_PERSISTENT_STORE, MISC_PERSISTENT_CLEAR, MISC_PERSISTENT_GET_STATE):
            return data[:3] + bytes((ENOENT,))  # no persistent storage in the virtual drone
        return None
