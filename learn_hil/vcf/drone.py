"""One virtual Crazyflie: protocol dispatch (protocol thread) and onboard state (world thread).

The protocol thread calls `handle(datagram)`; what the drone sends goes into two outboxes,
`replies` (high priority) and `log_out` (yields to replies), drained by the server. The world
thread calls `begin_step` (apply queued HL commands, evaluate the setpoint -> goal) and
`end_step` (write the log snapshot from what the policy consumed, schedule due log blocks).
"""

from __future__ import annotations

import logging
import math
import random
import struct
import time
from collections import deque
from collections.abc import Callable

import numpy as np

from learn_hil import wire
from learn_hil.vcf import crtp
from learn_hil.vcf.faults import BatteryModel, FaultState
from learn_hil.vcf.hlcommander import HighLevelCommander
from learn_hil.vcf.logging import LogBlocks
from learn_hil.vcf.logvars import LOG_ENTRIES, LOG_INDEX, N_LOG_VARS, group_slice
from learn_hil.vcf.memory import MemoryBank
from learn_hil.vcf.params import ParamSpec, ParamTable
from learn_hil.vcf.supervisor import Supervisor
from learn_hil.vcf.toc import Toc

log = logging.getLogger(__name__)

PROTOCOL_VERSION = 12
FIRMWARE_VERSION = "2026.08 learn-hil-vcf"
DEVICE_TYPE = "CF21"
MAGIC = b"Bitcraze Crazyflie".ljust(30, b"\0")
LINK_TIMEOUT_S = 1.0  # RADIO_ACTIVITY_TIMEOUT_MS: log blocks are dropped after this
SETPOINT_SHUTDOWN_S = 2.0  # low-level setpoint watchdog: motors off, back to the HL commander
LOW_VOLTAGE_V = 3.2
LOG_QUEUE_PACKETS = 1000  # log data waiting to be sent, per drone; beyond this the oldest is dropped
_RESERVED_LOG_VARS = {"learnInfo.hash"}


def param_specs(policy_hash: int, controller: int, index: int) -> list[ParamSpec]:
    defaults = {"learn.enable": 1, "learn.thrustOff": 0.0, "learn.ablateNbr": 0, "learn.ctrlHz": 100,
                "learn.nbrHz": 50, "learn.tofAlpha": 1.0, "learn.staleMs": 500, "learn.hash": policy_hash}
    specs = [ParamSpec(name, ctype, defaults.get(name, 0), read_only=(name == "learn.hash"))
             for name, ctype in wire.APP_PARAMS.items()]
    specs += [
        ParamSpec("stabilizer.controller", "uint8_t", controller),
        ParamSpec("stabilizer.estimator", "uint8_t", 2),
        ParamSpec("stabilizer.stop", "uint8_t", 0),
        ParamSpec("commander.enHighLevel", "uint8_t", 1),
        ParamSpec("kalman.resetEstimation", "uint8_t", 0),
        ParamSpec("pm.lowVoltage", "float", LOW_VOLTAGE_V),
        ParamSpec("vcf.index", "uint8_t", index, read_only=True),
        ParamSpec("vcf.latencyMs", "uint16_t", 0),
        ParamSpec("vcf.logLoss", "float", 0.0),
        ParamSpec("vcf.vbatDrop", "float", 0.0),
    ]
    return specs


class VirtualDrone:
    def __init__(self, index: int, drone_id: int, name: str, *, policy_hash: int = 0,
                 controller: int = wire.CONTROLLER_PID, seed: int = 0,
                 notify: Callable[[], None] | None = None):
        self.index, self.id, self.name = index, drone_id, name
        self.params = ParamTable(crtp.PARAM, param_specs(policy_hash, controller, index))
        self.params.on_write = self._param_written
        self.log_toc = Toc(crtp.LOG, LOG_ENTRIES, log_limits=(16, 128))
        self.blocks = LogBlocks(N_LOG_VARS)
        self.memory = MemoryBank()
        self.hlc = HighLevelCommander(name)
        self.supervisor = Supervisor()
        self.faults = FaultState()
        self.battery = BatteryModel()
        self.snapshot = np.zeros(N_LOG_VARS)
        self.snapshot[LOG_INDEX["learnInfo.hash"]] = policy_hash
        self.pending_hl: deque[bytes] = deque()
        self.replies: deque[tuple[float, bytes]] = deque()
        self.log_out: deque[tuple[float, bytes]] = deque()
        self.notify = notify or (lambda: None)
        self.rng = random.Random(seed)
        self.last_rx_s = -math.inf
        self.rx_packets = 0
        self.log_sent = 0
        self.log_dropped = 0
        self.lowlevel: tuple[str, tuple[float, ...], float] | None = None  # kind, values, arrival
        self.extpos: tuple[float, float, float] | None = None
        self.app_handler: Callable[[bytes], bytes | None] = lambda data: data  # echo
        self.console_lines: list[str] = []
        self.version_answers = 0
        self.lowlevel_new = False  # a low-level setpoint arrived: stop the HL commander (firmware)

    # --- outboxes ------------------------------------------------------------------------------
    def _due(self) -> float:
        return time.monotonic() + self.faults.latency_ms / 1000.0

    def send(self, port: int, channel: int, data: bytes) -> None:
        """Queue a reply (or any drone-initiated non-log packet)."""
        if self.faults.silent:
            return
        self.replies.append((self._due(), crtp.encode(port, channel, data)))

    def console(self, text: str) -> None:
        """Print on the console port: ASCII, split in 30-byte packets."""
        raw = text.encode("ascii", "replace")
        self.console_lines.append(text)
        for i in range(0, len(raw), crtp.MAX_PAYLOAD):
            self.send(crtp.CONSOLE, 0, raw[i:i + crtp.MAX_PAYLOAD])
        self.notify()

    # --- protocol thread -----------------------------------------------------------------------
    def link_up(self, now_s: float | None = None) -> bool:
        now_s = time.monotonic() if now_s is None else now_s
        return now_s - self.last_rx_s < LINK_TIMEOUT_S

    def handle(self, pk: crtp.Packet) -> None:
        """Dispatch one received packet (never raises on malformed input)."""
        if self.faults.silent:
            return
        self.last_rx_s = time.monotonic()
        self.rx_packets += 1
        try:
            self._dispatch(pk.port, pk.channel, pk.data)
        except (struct.error, IndexError, ValueError, UnicodeError) as exc:
            log.warning("%s: malformed packet %d:%d %s: %s", self.name, pk.port, pk.channel, pk.data.hex(), exc)

    def _dispatch(self, port: int, ch: int, data: bytes) -> None:
        reply: bytes | None = None
        if port == crtp.LINK:
            if ch == 0:
                reply = data
            elif ch == 1:
                reply = MAGIC
            # ch 2 sink: no reply
        elif port == crtp.PLATFORM:
            reply = self._platform(ch, data)
        elif port == crtp.LOG:
            if ch == 0:
                reply = self.log_toc.handle(data)
            elif ch == 1:
                reply = self.blocks.handle(data)
                if reply is not None and len(reply) < 3:
                    reply = None
        elif port == crtp.PARAM:
            if ch == 0:
                reply = self.params.toc.handle(data)
            elif ch == 1:
                reply = self.params.read(data)
            elif ch == 2:
                reply = self.params.write(data)
            elif ch == 3:
                reply = self.params.misc(data)
        elif port == crtp.MEM:
            reply = (self.memory.info, self.memory.read, self.memory.write, lambda d: None)[ch](data)
        elif port == crtp.HIGH_LEVEL and ch == 0:
            if data:
                self.pending_hl.append(bytes(data))  # applied and answered on the next control step
        elif port == crtp.SUPERVISOR:
            if ch == 0:
                reply = self.supervisor.info(data)
            elif ch == 1:
                reply = self.supervisor.command(data, time.monotonic())
                if data[:1] == b"\x03":
                    self.console(f"{self.name}: EMERGENCY STOP\n")
        elif port == crtp.LOCALIZATION:
            reply = self._localization(ch, data)
        elif port == crtp.COMMANDER and ch == 0:
            roll, pitch, yawrate, thrust = struct.unpack_from("<fffH", data)
            self.lowlevel = ("rpyt", (roll, pitch, yawrate, float(thrust)), time.monotonic())
            self.lowlevel_new = True
        elif port == crtp.GENERIC_SETPOINT:
            self._generic_setpoint(ch, data)
        if reply is not None:
            self.send(port, ch, reply)
            self.notify()

    def _platform(self, ch: int, data: bytes) -> bytes | None:
        if not data:
            return None
        cmd = data[0]
        if ch == 0:
            if cmd == 0:
                return data
            if cmd == 1:
                if len(data) >= 2 and not self.supervisor.locked:
                    self.supervisor.armed = bool(data[1])
                return bytes((1, 1, int(self.supervisor.armed)))
            if cmd == 2:
                ok = not self.supervisor.locked
                return bytes((2, int(ok), int(ok)))
            if cmd == 3:
                return b""
            return None
        if ch == 1:
            if cmd == 0:
                self.version_answers += 1
                return struct.pack("<Bi", 0, PROTOCOL_VERSION)
            if cmd == 1:
                return b"\x01" + FIRMWARE_VERSION.encode("ascii")[:29]
            if cmd == 2:
                return b"\x02" + DEVICE_TYPE.encode("ascii")
            return None
        if ch == 2:
            out = self.app_handler(bytes(data))
            return out[: crtp.MAX_PAYLOAD] if out is not None else None
        return None

    def _localization(self, ch: int, data: bytes) -> bytes | None:
        if ch == 0:
            x, y, z = struct.unpack_from("<fff", data)
            self.extpos = (x, y, z)
            return None
        if ch == 2:
            for off in range(0, len(data) - 6, 7):
                ident, x, y, z = struct.unpack_from("<Bhhh", data, off)
                if ident == self.id:
                    self.extpos = (x / 1000.0, y / 1000.0, z / 1000.0)
            return None
        if ch == 1 and data:
            kind = data[0]
            if kind == 8:
                x, y, z = struct.unpack_from("<fff", data, 1)
                self.extpos = (x, y, z)
            elif kind == 3:
                self.supervisor.emergency_stop("emergency stop requested (localization port)")
                self.console(f"{self.name}: EMERGENCY STOP\n")
            elif kind == 4:
                self.supervisor.command(b"\x04", time.monotonic())
            elif kind == 2 and len(data) >= 2:
                return bytes((2, data[1], 1))
            elif kind == 0x0B:
                return bytes((0x0B, 1))
        return None

    def _generic_setpoint(self, ch: int, data: bytes) -> None:
        if ch == 1:
            if data[:1] == b"\x00":  # notify setpoint stop: back to the high-level commander
                self.lowlevel = None
            return
        if ch != 0 or not data:
            return
        kind, body = data[0], data[1:]
        now = time.monotonic()
        self.lowlevel_new = True
        if kind == 0:
            self.lowlevel = ("stop", (), now)
        elif kind == 7:
            self.lowlevel = ("position", struct.unpack_from("<ffff", body), now)
        elif kind == 8:
            self.lowlevel = ("velocity", struct.unpack_from("<ffff", body), now)
        elif kind == 10:
            self.lowlevel = ("hover", struct.unpack_from("<ffff", body), now)
        elif kind == 6:
            self.lowlevel = ("fullstate", struct.unpack_from("<hhhhhhhhhIhhh", body), now)
        elif kind in (1, 2, 5, 9, 11):
            self.lowlevel = ("unsupported", (float(kind),), now)

    def _param_written(self, name: str, value: float) -> None:
        if name == "vcf.latencyMs":
            self.faults.latency_ms = float(value)
        elif name == "vcf.logLoss":
            self.faults.log_loss = min(max(float(value), 0.0), 1.0)
        elif name == "vcf.vbatDrop":
            self.faults.vbat_drop_v = max(float(value), 0.0)
        elif name == "stabilizer.stop" and value:
            self.supervisor.emergency_stop("stabilizer.stop set")

    # --- world thread ----------------------------------------------------------------------------
    def begin_step(self, t_s: float, est_pos: np.ndarray, est_yaw: float) -> tuple[bool, np.ndarray | None]:
        """Apply queued HL commands at t, then the setpoint of this step.

        Returns (motors_on, derivatives (4, 4) of x, y, z, yaw: position, velocity, acceleration,
        jerk), from which the loop builds every drone's goal at once; derivatives None: the HL
        commander's trajectory (`hlc.setpoint(t_s)`, which the loop evaluates for all drones in
        one batch). A low-level setpoint takes
        priority over the HL commander (and stops it, like the firmware); zero thrust or a stop
        means motors off.
        """
        while self.pending_hl:
            data = self.pending_hl.popleft()
            err = self.hlc.apply(data, t_s, est_pos, est_yaw, self.memory.snapshot(0, len(self.memory.trajectory)))
            self.send(crtp.HIGH_LEVEL, 0, (data[:3] + bytes(3))[:3] + bytes((err,)))
            if err:
                self.console(f"{self.name}: HL command {data[0]} failed, errno {err}\n")
        now = time.monotonic()
        self.supervisor.check_watchdog(now)
        if not self.link_up(now) and self.blocks.blocks:
            self.blocks.reset()
        if self.supervisor.locked and self.hlc.active():
            self.hlc._stop(t_s)
        self.hlc.update(t_s)
        motors = self.supervisor.motors_allowed() and self.params["commander.enHighLevel"] != 0
        ll = self.lowlevel
        if self.lowlevel_new:
            self.lowlevel_new = False
            if self.hlc.active():
                self.hlc._stop(t_s)
        if ll is not None:
            if now - ll[2] > SETPOINT_SHUTDOWN_S:
                self.lowlevel = None
                return False, _hold(est_pos, est_yaw)
            return self._lowlevel_setpoint(ll, est_pos, est_yaw, motors)
        if not self.hlc.active():
            return False, _hold(est_pos, est_yaw)
        return motors, None

    def _lowlevel_setpoint(self, ll, est_pos, est_yaw, motors) -> tuple[bool, np.ndarray]:
        kind, v, _ = ll
        if kind == "rpyt" and v[3] == 0 or kind == "stop":
            return False, _hold(est_pos, est_yaw)
        d = _hold(est_pos, est_yaw)
        if kind == "position":
            d[0, :3], d[0, 3] = v[:3], math.radians(v[3])
        elif kind == "hover":
            d[0, 2], d[1, 0], d[1, 1] = v[3], v[0], v[1]
        elif kind == "velocity":
            d[1, :3] = v[:3]
        elif kind == "fullstate":
            d[0, :3] = np.array(v[0:3]) / 1000.0
            d[1, :3] = np.array(v[3:6]) / 1000.0
            d[2, :3] = np.array(v[6:9]) / 1000.0
        return motors, d

    def end_step(self, tick: int, t_ms: int) -> int:
        """Schedule the log blocks due at `tick` from the current snapshot; returns packets queued."""
        payloads = self.blocks.due_packets(tick, self.snapshot, t_ms)
        if not payloads or self.faults.silent:
            return 0
        due = self._due()
        n = 0
        for p in payloads:
            if self.faults.log_loss > 0 and self.rng.random() < self.faults.log_loss:
                self.log_dropped += 1
                continue
            if len(self.log_out) >= LOG_QUEUE_PACKETS:  # a full radio queue drops log data
                self.log_out.popleft()
                self.log_dropped += 1
            self.log_out.append((due, crtp.encode(crtp.LOG, 2, p)))
            n += 1
        return n

    def scalar_status(self) -> tuple[float, float, float, float, float, float, float]:
        """Per-drone log values that are not arrays: vbat, pm.state, batteryLevel, supervisor.info,
        radio.rssi, radio.isConnected, sys.armed."""
        vbat = self.battery.voltage() - self.faults.vbat_drop_v
        up = self.link_up()
        return (vbat, 3 if vbat < LOW_VOLTAGE_V else 0, self.battery.level_percent(vbat),
                self.supervisor.bitfield(), 40 if up else 0, int(up), int(self.supervisor.armed))


def write_snapshots(snap: np.ndarray, drones: list[VirtualDrone], *, est: np.ndarray, goals: np.ndarray,
                    nbr: np.ndarray, tof_mm: np.ndarray, thrust: np.ndarray, attention: np.ndarray,
                    step: int, tof_age_ms: np.ndarray, nbr_count: np.ndarray, mode: np.ndarray,
                    t_ms: int, motors_on: np.ndarray) -> None:
    """Fill every drone's log snapshot (rows of snap (N, V)) from one control step's inputs/outputs."""
    q = est[:, 6:10]
    snap[:, 0:6] = est[:, 0:6]
    snap[:, 6:10] = q
    snap[:, 10:13] = _euler_deg(q)
    snap[:, 13:16] = np.degrees(est[:, 10:13])
    snap[:, _SCALARS] = [d.scalar_status() for d in drones]
    snap[:, _MOTORS] = np.clip(thrust, 0, 1) * 65535 * motors_on[:, None]
    snap[:, LOG_INDEX["sys.tick"]] = t_ms
    snap[:, _SL_ST] = est
    snap[:, _SL_GOAL] = goals
    snap[:, _SL_NBR] = nbr
    snap[:, _SL_TOF] = tof_mm
    snap[:, _SL_OUT.start:_SL_OUT.start + 4] = thrust
    snap[:, _SL_OUT.start + 4:_SL_OUT.stop] = attention
    i0 = _SL_INFO.start
    snap[:, i0] = step
    snap[:, i0 + 2] = tof_age_ms
    snap[:, i0 + 3] = nbr_count
    snap[:, i0 + 4] = mode


_SL_ST, _SL_GOAL, _SL_NBR = group_slice("learnSt"), group_slice("learnGoal"), group_slice("learnNbr")
_SL_TOF, _SL_OUT, _SL_INFO = group_slice("learnTof"), group_slice("learnOut"), group_slice("learnInfo")
_SCALARS = [LOG_INDEX[k] for k in ("pm.vbat", "pm.state", "pm.batteryLevel", "supervisor.info", "radio.rssi",
                                   "radio.isConnected", "sys.armed")]
_MOTORS = [LOG_INDEX[f"motor.m{i}"] for i in range(1, 5)]


def _hold(pos: np.ndarray, yaw: float) -> np.ndarray:
    d = np.zeros((4, 4))
    d[0, :3], d[0, 3] = pos, yaw
    return d


def _euler_deg(q: np.ndarray) -> np.ndarray:
    """(N, 3) roll, pitch, yaw in degrees from quaternions (N, 4) x, y, z, w (ZYX convention)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    return np.degrees(np.stack([roll, pitch, quat_yaw_rad(q)], axis=1))


def quat_yaw_rad(q: np.ndarray) -> np.ndarray:
    """(N,) yaw (ZYX) in radians from quaternions (N, 4) x, y, z, w."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
