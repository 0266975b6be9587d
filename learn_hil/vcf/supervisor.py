"""Supervisor of one virtual drone: arming, emergency stop (both paths), state bitfield (port 9).

A Crazyflie 2.1 is auto-armed. An emergency stop (9:1 [03], or the legacy 6:1 [03]) locks the
drone: motors off until reboot, like the firmware. The e-stop watchdog ([04]) stops the drone
when it is not repeated within 1 s.
"""

from __future__ import annotations

import struct

CMD_ARM_SYSTEM = 0x01
CMD_RECOVER_SYSTEM = 0x02
CMD_EMERGENCY_STOP = 0x03
CMD_EMERGENCY_STOP_WATCHDOG = 0x04
CMD_GET_STATE_BITFIELD = 0x0C
WATCHDOG_TIMEOUT_S = 1.0

BIT_CAN_BE_ARMED, BIT_IS_ARMED, BIT_IS_AUTO_ARMED, BIT_CAN_FLY, BIT_IS_FLYING = 0, 1, 2, 3, 4
BIT_IS_TUMBLED, BIT_IS_LOCKED, BIT_IS_CRASHED = 5, 6, 7
BIT_HL_ACTIVE, BIT_HL_TRAJ_FINISHED, BIT_HL_DISABLED = 8, 9, 10


class Supervisor:
    def __init__(self) -> None:
        self.armed = True
        self.auto_armed = True
        self.locked = False
        self.tumbled = False
        self.crashed = False
        self.flying = False
        self.hl_active = False
        self.hl_finished = False
        self.hl_disabled = False
        self.watchdog_deadline_s: float | None = None
        self.stop_reason: str | None = None

    def motors_allowed(self) -> bool:
        return self.armed and not self.locked and not self.crashed

    def emergency_stop(self, reason: str) -> None:
        self.locked = True
        self.stop_reason = self.stop_reason or reason

    def check_watchdog(self, now_s: float) -> None:
        if self.watchdog_deadline_s is not None and now_s > self.watchdog_deadline_s:
            self.watchdog_deadline_s = None
            self.emergency_stop("emergency-stop watchdog expired")

    def bitfield(self) -> int:
        bits = {
            BIT_CAN_BE_ARMED: not self.locked and not self.armed,
            BIT_IS_ARMED: self.armed,
            BIT_IS_AUTO_ARMED: self.auto_armed,
            BIT_CAN_FLY: self.motors_allowed() and not self.tumbled,
            BIT_IS_FLYING: self.flying,
            BIT_IS_TUMBLED: self.tumbled,
            BIT_IS_LOCKED: self.locked,
            BIT_IS_CRASHED: self.crashed,
            BIT_HL_ACTIVE: self.hl_active,
            BIT_HL_TRAJ_FINISHED: self.hl_finished,
            BIT_HL_DISABLED: self.hl_disabled,
        }
        return sum(1 << b for b, on in bits.items() if on)

    def info(self, data: bytes) -> bytes | None:
        """Channel 0 requests: bitfield, or a single bit for commands 0x01..0x0B."""
        if not data:
            return None
        cmd = data[0]
        if cmd == CMD_GET_STATE_BITFIELD:
            return struct.pack("<BH", 0x80 | cmd, self.bitfield())
        if 1 <= cmd <= 0x0B:
            return bytes((0x80 | cmd, (self.bitfield() >> (cmd - 1)) & 1))
        return None

    def command(self, data: bytes, now_s: float) -> bytes | None:
        """Channel 1 commands; replies only for arming and crash recovery."""
        if not data:
            return None
        cmd = data[0]
        if cmd == CMD_EMERGENCY_STOP:
            self.emergency_stop("emergency stop requested")
            return None
        if cmd == CMD_EMERGENCY_STOP_WATCHDOG:
            self.watchdog_deadline_s = now_s + WATCHDOG_TIMEOUT_S
            return None
        if cmd == CMD_ARM_SYSTEM and len(data) >= 2:
            ok = not self.locked and not self.flying
            if ok:
                self.armed = bool(data[1])
            return bytes((0x80 | cmd, int(ok), int(self.armed)))
        if cmd == CMD_RECOVER_SYSTEM:
            ok = not self.locked
            if ok:
                self.crashed = self.tumbled = False
            return bytes((0x80 | cmd, int(ok), int(ok)))
        return None
