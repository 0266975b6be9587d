"""Which log variables a flight records, packed into cflib log blocks, and reassembled.

Limits (crazyflie-platform-facts.md): 26 data bytes per block, at most 16 blocks and 128
variables per drone, and cflib starts blocks in 10 ms units (<= 100 Hz). On top of that the
radio has a packet budget shared by all drones on it (about 1000 packets/s per Crazyradio),
and the virtual fleet shares two CPU cores with cflib. So the rate is chosen from a budget:

    rate_hz = min(mission.telemetry.rate_hz, 100, budget_packets_s / (n_drones * n_blocks))

rounded down to a 10 ms period. Default budgets (total, all drones together):
`RADIO_BUDGET_PACKETS_S` = 800 per radio, `VIRTUAL_BUDGET_PACKETS_S` = 6000 on the loopback
(`learn-hil bench fleet`: 24 drones x 13 blocks at 16.7 Hz lost no log packet). All six groups
plus the monitor variables pack into 13 blocks (first-fit decreasing, <= 9 variables per block
because cflib's CREATE packet holds 9 ops): 100 Hz for up to 4 virtual drones, 50 Hz for 8,
16.7 Hz for 24; a mission that wants more asks for fewer groups.

Every block of one drone runs at the same period, so the drone stamps them with the same
millisecond: `SampleAssembler` joins the blocks of one timestamp into one row and hands rows to
the recorder as the column dict of `FlightRecorder.add_samples`.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from learn_hil.errors import FleetError
from learn_hil.wire import (
    APP_LOG_GROUPS,
    LOG_BLOCK_MAX_BYTES,
    LOG_MAX_BLOCKS,
    LOG_MAX_VARIABLES,
    TELEMETRY_GROUPS,
    LogVar,
)

RADIO_BUDGET_PACKETS_S = 800.0
VIRTUAL_BUDGET_PACKETS_S = 6000.0
MIN_RATE_HZ = 5.0

# Firmware variables the ground station always logs for monitoring (if the drone has them).
MONITOR_VARS = (LogVar("stateEstimate", "x", "float"), LogVar("stateEstimate", "y", "float"),
                LogVar("stateEstimate", "z", "float"), LogVar("pm", "vbat", "float"))

# Recorder column for each log variable: full name -> (column, index within the column).
_COLUMN_OF: dict[str, tuple[str, int]] = {}
for _i, _n in enumerate(("px", "py", "pz")):
    _COLUMN_OF[f"learnSt.{_n}"] = ("pos_m", _i)
for _i, _n in enumerate(("vx", "vy", "vz")):
    _COLUMN_OF[f"learnSt.{_n}"] = ("vel_mps", _i)
for _i, _n in enumerate(("qx", "qy", "qz", "qw")):
    _COLUMN_OF[f"learnSt.{_n}"] = ("quat_xyzw", _i)
for _i, _n in enumerate(("wx", "wy", "wz")):
    _COLUMN_OF[f"learnSt.{_n}"] = ("omega_radps", _i)
for _i, _v in enumerate(APP_LOG_GROUPS["learnGoal"]):
    _COLUMN_OF[_v.full_name] = ("goal", _i)
for _i, _v in enumerate(APP_LOG_GROUPS["learnNbr"]):
    _COLUMN_OF[_v.full_name] = ("neighbor_obs", _i)
for _i, _v in enumerate(APP_LOG_GROUPS["learnTof"]):
    _COLUMN_OF[_v.full_name] = ("tof_mm", _i)
for _i, _v in enumerate(APP_LOG_GROUPS["learnOut"][:4]):
    _COLUMN_OF[_v.full_name] = ("thrust", _i)
for _i, _v in enumerate(APP_LOG_GROUPS["learnOut"][4:]):
    _COLUMN_OF[_v.full_name] = ("attention", _i)
_COLUMN_OF["learnInfo.step"] = ("step", 0)
_COLUMN_OF["learnInfo.mode"] = ("mode", 0)
_COLUMN_OF["pm.vbat"] = ("battery_v", 0)
_COLUMN_OF["stateEstimate.x"] = ("est_pos_m", 0)
_COLUMN_OF["stateEstimate.y"] = ("est_pos_m", 1)
_COLUMN_OF["stateEstimate.z"] = ("est_pos_m", 2)

COLUMN_SHAPES = {"pos_m": (3, np.float64), "vel_mps": (3, np.float64), "quat_xyzw": (4, np.float64),
                 "omega_radps": (3, np.float64), "goal": (13, np.float64), "neighbor_obs": (12, np.float64),
                 "tof_mm": (32, np.int16), "thrust": (4, np.float64), "attention": (9, np.float64),
                 "step": (0, np.uint32), "mode": (0, np.uint8), "battery_v": (0, np.float64),
                 "est_pos_m": (3, np.float64)}
# Columns only used on the ground (not part of the recorder's column set).
GROUND_ONLY_COLUMNS = ("est_pos_m",)


@dataclass(frozen=True)
class LogBlock:
    name: str
    variables: tuple[LogVar, ...]

    @property
    def size(self) -> int:
        return sum(v.size for v in self.variables)


@dataclass(frozen=True)
class LogPlan:
    blocks: tuple[LogBlock, ...]
    period_ms: int
    notes: tuple[str, ...] = field(default=())

    @property
    def rate_hz(self) -> float:
        return 1000.0 / self.period_ms

    @property
    def n_variables(self) -> int:
        return sum(len(b.variables) for b in self.blocks)

    @property
    def packets_per_s(self) -> float:
        return len(self.blocks) * self.rate_hz


MAX_VARS_PER_BLOCK = 9  # cflib sends CREATE with <= 9 ops; a 10th leaves a dangling type byte


def pack_blocks(name: str, variables: tuple[LogVar, ...]) -> list[LogBlock]:
    """Pack variables into as few blocks as fit (<= 26 bytes, <= 9 variables each).

    First-fit decreasing by size over all variables (groups may share a block: the assembler
    joins blocks by timestamp anyway). Within a block the variables keep their given order.
    """
    order = {v: k for k, v in enumerate(variables)}
    bins: list[list[LogVar]] = []
    for v in sorted(variables, key=lambda v: (-v.size, order[v])):
        for b in bins:
            if sum(x.size for x in b) + v.size <= LOG_BLOCK_MAX_BYTES and len(b) < MAX_VARS_PER_BLOCK:
                b.append(v)
                break
        else:
            bins.append([v])
    return [LogBlock(f"{name}{k}", tuple(sorted(b, key=order.__getitem__))) for k, b in enumerate(bins)]


def plan_log_blocks(groups: tuple[str, ...], rate_hz: float, *, n_drones: int,
                    budget_packets_s: float, available: dict[str, str] | None = None) -> LogPlan:
    """Log blocks for the mission's telemetry groups plus the monitor block, and their rate.

    `available` (full name -> type from the drone's TOC) filters out variables the drone lacks;
    a requested group the drone does not have at all is an error.
    """
    notes: list[str] = []
    wanted: list[LogVar] = [v for v in MONITOR_VARS if available is None or v.full_name in available]
    for group in groups:
        if group not in TELEMETRY_GROUPS:
            raise FleetError(f"telemetry group {group!r} is unknown; expected one of {sorted(TELEMETRY_GROUPS)}")
        for log_group in TELEMETRY_GROUPS[group]:
            variables = APP_LOG_GROUPS[log_group]
            if available is not None:
                missing = [v.full_name for v in variables if v.full_name not in available]
                if len(missing) == len(variables):
                    raise FleetError(f"the drone has no log group {log_group} (telemetry group {group!r}): "
                                     "is the learn app in its firmware?")
                variables = tuple(v for v in variables if v.full_name in available)
            wanted += [v for v in variables if v not in wanted]
    blocks = pack_blocks("log", tuple(wanted))
    if len(blocks) > LOG_MAX_BLOCKS:
        raise FleetError(f"telemetry groups {list(groups)} need {len(blocks)} log blocks; a Crazyflie has "
                         f"{LOG_MAX_BLOCKS}")
    n_vars = sum(len(b.variables) for b in blocks)
    if n_vars > LOG_MAX_VARIABLES:
        raise FleetError(f"telemetry groups {list(groups)} need {n_vars} log variables; limit {LOG_MAX_VARIABLES}")
    want_hz = min(float(rate_hz), 100.0)
    fit_hz = budget_packets_s / max(1, n_drones * len(blocks))
    use_hz = min(want_hz, fit_hz)
    if use_hz < MIN_RATE_HZ:
        raise FleetError(f"{n_drones} drones x {len(blocks)} log blocks do not fit the packet budget of "
                         f"{budget_packets_s:g}/s at {MIN_RATE_HZ:g} Hz: log fewer telemetry groups")
    period_ms = int(np.ceil(1000.0 / use_hz / 10.0)) * 10
    if use_hz < want_hz:
        notes.append(f"log rate lowered from {want_hz:g} Hz to {1000.0 / period_ms:g} Hz: {n_drones} drones x "
                     f"{len(blocks)} blocks within {budget_packets_s:g} packets/s")
    return LogPlan(tuple(blocks), period_ms, tuple(notes))


def make_log_configs(plan: LogPlan):
    """cflib `LogConfig`s for a plan (every variable fetched as its stored type, in order)."""
    from cflib.crazyflie.log import LogConfig

    configs = []
    for block in plan.blocks:
        lc = LogConfig(name=block.name, period_in_ms=plan.period_ms)
        for v in block.variables:
            lc.add_variable(v.full_name, v.ctype)
        configs.append(lc)
    return configs


class SampleAssembler:
    """Joins one drone's log blocks by onboard timestamp into rows; thread safe.

    `add(block_name, onboard_ms, values)` is called from cflib's thread for each packet. A row is
    complete when every block has delivered that timestamp. A row still incomplete when the newest
    timestamp is `max_wait_ms` ahead of it (a lost packet, or blocks starting one after another)
    is dropped and counted in `incomplete_rows`, so one lost packet never stalls the stream and
    the recording holds only whole samples. `drain()` returns the complete rows as columns.
    """

    def __init__(self, plan: LogPlan, *, max_wait_ms: int = 200):
        self.block_names = [b.name for b in plan.blocks]
        self.columns = sorted({_COLUMN_OF[v.full_name][0] for b in plan.blocks for v in b.variables
                               if v.full_name in _COLUMN_OF})
        self.max_wait_ms = max_wait_ms
        self.packets = dict.fromkeys(self.block_names, 0)
        self.incomplete_rows = 0
        self._pending: dict[int, dict[str, dict]] = {}
        self._ready: list[tuple[int, dict[str, float]]] = []
        self._newest = -1
        self._wraps = 0
        self._last_raw = -1
        self._lock = threading.Lock()
        self.latest: dict[str, float] = {}

    def _unwrap(self, ts_ms: int) -> int:
        # 24-bit millisecond counter on the drone.
        if self._last_raw >= 0 and ts_ms + (1 << 23) < self._last_raw:
            self._wraps += 1
        self._last_raw = ts_ms
        return ts_ms + self._wraps * (1 << 24)

    @property
    def newest_ms(self) -> int:
        """The newest onboard timestamp seen (unwrapped ms; -1 before the first packet)."""
        return self._newest

    def add(self, block_name: str, onboard_ms: int, values: dict[str, float]) -> None:
        with self._lock:
            self.packets[block_name] = self.packets.get(block_name, 0) + 1
            ts = self._unwrap(int(onboard_ms))
            self.latest.update(values)
            row = self._pending.setdefault(ts, {})
            row[block_name] = values
            if len(row) == len(self.block_names):
                self._ready.append((ts, self._merge(self._pending.pop(ts))))
            self._newest = max(self._newest, ts)
            stale = [t for t in self._pending if t < self._newest - self.max_wait_ms]
            for t in stale:
                self.incomplete_rows += 1
                del self._pending[t]

    @staticmethod
    def _merge(row: dict[str, dict]) -> dict[str, float]:
        merged: dict[str, float] = {}
        for values in row.values():
            merged.update(values)
        return merged

    def drain(self, *, flush: bool = False) -> dict[str, np.ndarray] | None:
        """Complete rows so far as columns: `onboard_ms (n,)` plus the recorder columns."""
        with self._lock:
            if flush:
                self.incomplete_rows += len(self._pending)
                self._pending.clear()
            rows, self._ready = self._ready, []
        if not rows:
            return None
        rows.sort(key=lambda r: r[0])
        n = len(rows)
        out: dict[str, np.ndarray] = {"onboard_ms": np.array([r[0] for r in rows], dtype=np.int64)}
        for col in self.columns:
            width, dtype = COLUMN_SHAPES[col]
            fill = np.nan if np.issubdtype(dtype, np.floating) else 0
            arr = np.full((n, max(width, 1)), fill, dtype=np.float64)
            out[col] = arr
        for k, (_, values) in enumerate(rows):
            for name, value in values.items():
                where = _COLUMN_OF.get(name)
                if where is not None:
                    out[where[0]][k, where[1]] = value
        for col in self.columns:
            width, dtype = COLUMN_SHAPES[col]
            arr = out[col] if width else out[col][:, 0]
            if not np.issubdtype(dtype, np.floating):
                arr = np.nan_to_num(arr).astype(dtype)
            out[col] = arr
        return out
