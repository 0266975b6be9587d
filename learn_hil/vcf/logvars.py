"""The virtual drone's log variables: firmware-like names plus the app's groups (wire.py).

All variables live in one float64 snapshot vector per drone, written right after each control
step; log blocks are packed from that snapshot so every packet of one tick shows the same step.
Groups are contiguous in the vector so the drone fills them with slices (`group_slice`).
"""

from __future__ import annotations

from learn_hil import wire
from learn_hil.vcf.toc import LOG_TYPE_CODES, TocEntry

_FIRMWARE_GROUPS: list[tuple[str, list[tuple[str, str]]]] = [
    ("stateEstimate", [(n, "float") for n in ("x", "y", "z", "vx", "vy", "vz", "qx", "qy", "qz",
                                               "qw", "roll", "pitch", "yaw")]),  # m, m/s, deg
    ("gyro", [("x", "float"), ("y", "float"), ("z", "float")]),  # deg/s body
    ("pm", [("vbat", "float"), ("state", "int8_t"), ("batteryLevel", "uint8_t")]),
    ("supervisor", [("info", "uint16_t")]),
    ("radio", [("rssi", "uint8_t"), ("isConnected", "uint8_t")]),
    ("motor", [(f"m{i}", "uint16_t") for i in range(1, 5)]),  # 0..65535
    ("sys", [("armed", "uint8_t"), ("tick", "uint32_t")]),
]


def _build() -> list[TocEntry]:
    entries: list[TocEntry] = []
    for group, names in _FIRMWARE_GROUPS:
        entries += [TocEntry(group, n, LOG_TYPE_CODES[t]) for n, t in names]
    for group, variables in wire.APP_LOG_GROUPS.items():
        entries += [TocEntry(group, v.name, LOG_TYPE_CODES[v.ctype]) for v in variables]
    return entries


LOG_ENTRIES: list[TocEntry] = _build()
LOG_INDEX: dict[str, int] = {e.full_name: i for i, e in enumerate(LOG_ENTRIES)}
N_LOG_VARS = len(LOG_ENTRIES)


def group_slice(group: str) -> slice:
    """Slice of the snapshot vector holding every variable of `group`, in TOC order."""
    ids = [i for i, e in enumerate(LOG_ENTRIES) if e.group == group]
    if not ids:
        raise KeyError(group)
    return slice(ids[0], ids[-1] + 1)
