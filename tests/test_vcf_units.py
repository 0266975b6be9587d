"""Unit pieces of the virtual Crazyflie: TOC CRCs, log packing, battery model, crtp codec."""

from __future__ import annotations

import struct

import numpy as np

from learn_hil.vcf import crtp
from learn_hil.vcf.drone import VirtualDrone
from learn_hil.vcf.faults import BatteryModel
from learn_hil.vcf.logging import LogBlock
from learn_hil.vcf.logvars import LOG_ENTRIES
from learn_hil.vcf.toc import Toc, TocEntry


def test_toc_crc_is_content_derived_and_port_specific():
    d = VirtualDrone(0, 1, "cf01")
    assert d.log_toc.crc != d.params.toc.crc
    same = Toc(5, list(LOG_ENTRIES), log_limits=(16, 128))
    assert same.crc == d.log_toc.crc
    changed = list(LOG_ENTRIES)
    changed[3] = TocEntry(changed[3].group, changed[3].name, 8)  # same names, other type
    assert Toc(5, changed, log_limits=(16, 128)).crc != same.crc
    item = d.log_toc.handle(b"\x02\x00\x00")
    assert item == b"\x02\x00\x00\x07stateEstimate\x00x\x00"  # no padding after the name's NUL


def test_log_block_packs_in_op_order_with_conversions():
    snap = np.zeros(len(LOG_ENTRIES))
    snap[[0, 1, 2]] = [1.5, -2.25, 300.7]
    b = LogBlock(7, [(2, 1), (0, 7), (1, 5), (0, 8)])  # uint8 (clamped), float, int16, FP16
    data = b.pack(snap, 0x123456 + (1 << 24))
    assert data[:4] == bytes((7, 0x56, 0x34, 0x12))  # 24-bit timestamp wraps
    assert struct.unpack("<Bfhe", data[4:]) == (255, 1.5, -2, 1.5)


def test_battery_drains_and_sags_under_thrust():
    bat = BatteryModel()
    idle = bat.voltage()
    for _ in range(500):
        bat.step(0.01, 0.5)
    loaded = bat.voltage()
    assert 3.6 < loaded < idle - 0.1
    charge = bat.charge
    for _ in range(500):
        bat.step(0.01, 0.5)
    assert bat.charge < charge


def test_crtp_codec():
    assert crtp.encode(5, 1, b"\x05") == b"\x51\x05"
    assert crtp.decode(b"\x5d\x05") == crtp.Packet(5, 1, b"\x05")  # reserved bits ignored
    assert crtp.decode(b"") is None and crtp.decode(bytes(32)) is None
    assert crtp.is_null(b"\xff") and not crtp.is_null(b"\xf0")
