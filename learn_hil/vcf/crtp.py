"""CRTP packet codec for the virtual Crazyflie (one UDP datagram = one CRTP packet).

Byte 0 is the header: port in bits 7..4, channel in bits 1..0; bits 3..2 are reserved (cflib sets
them, the firmware sends them as 0, so they are ignored on receive and sent as 0). Then 0..30
payload bytes. See `shared/docs/crtp-virtual-crazyflie.md` section 1.
"""

from __future__ import annotations

from typing import NamedTuple

MAX_PAYLOAD = 30

# Ports.
CONSOLE = 0
PARAM = 2
COMMANDER = 3
MEM = 4
LOG = 5
LOCALIZATION = 6
GENERIC_SETPOINT = 7
HIGH_LEVEL = 8
SUPERVISOR = 9
PLATFORM = 13
LINK = 15

NULL_HEADER = 0xFF

# Error codes in replies: the firmware's errno.h (newlib) values, the same on every host.
ENOENT, EIO, E2BIG, ENOEXEC, ENOMEM, EACCES, EBUSY, EEXIST, EINVAL = 2, 5, 7, 8, 12, 13, 16, 17, 22


class Packet(NamedTuple):
    port: int
    channel: int
    data: bytes

    def encode(self) -> bytes:
        return encode(self.port, self.channel, self.data)


def header(port: int, channel: int) -> int:
    return ((port & 0x0F) << 4) | (channel & 0x03)


def encode(port: int, channel: int, data: bytes = b"") -> bytes:
    """One datagram: the header byte then the payload (at most 30 bytes)."""
    if len(data) > MAX_PAYLOAD:
        raise ValueError(f"CRTP payload of {len(data)} bytes exceeds {MAX_PAYLOAD}")
    return bytes((header(port, channel),)) + bytes(data)


def decode(datagram: bytes) -> Packet | None:
    """The packet in a datagram, or None when it is empty or oversize (> 31 bytes)."""
    if not datagram or len(datagram) > MAX_PAYLOAD + 1:
        return None
    h = datagram[0]
    return Packet(h >> 4, h & 0x03, bytes(datagram[1:]))


def is_null(datagram: bytes) -> bool:
    """The null / scan probe packet (port 15 channel 3, what the firmware tests as h & 0xF3)."""
    return bool(datagram) and (datagram[0] & 0xF3) == 0xF3
