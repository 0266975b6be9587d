"""Unit pieces of the virtual Crazyflie: TOC CRCs, log packing, battery model, crtp codec."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from learn_hil.errors import FirmwareError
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


def test_batched_neighbor_updates_equal_one_by_one():
    from learn_hil.onboard.ccore import CorePolicy

    one, batch = CorePolicy(3), CorePolicy(3)
    rng = np.random.default_rng(0)
    drones, ids = rng.integers(0, 3, 40), rng.integers(0, 20, 40)  # > 16 ids: table replacement too
    pos, vel = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    for k in range(40):
        one.neighbor_update(int(drones[k]), int(ids[k]), pos[k], vel[k], 1000)
    batch.neighbor_update_batch(drones, ids, pos, vel, 1000)  # the same packets in one call
    batch.neighbor_update_batch(drones[:0], ids[:0], pos[:0], vel[:0], 2000)  # nothing heard: no-op
    state, goal = np.zeros(13), np.zeros(13)
    state[9] = goal[9] = 1.0
    for d in range(3):
        assert one.neighbor_count(d) == batch.neighbor_count(d)
        assert np.array_equal(one.step(d, state, goal, 1050)[2], batch.step(d, state, goal, 1050)[2])
    rows = np.zeros(5, dtype=int)
    many = CorePolicy(1)
    many.neighbor_update_batch(rows, [1, 2, 3, 2, 1], pos[:5], vel[:5], 10)  # in order: the last wins
    single = CorePolicy(1)
    for k in range(5):
        single.neighbor_update(0, [1, 2, 3, 2, 1][k], pos[k], vel[k], 10)
    assert np.array_equal(many.step(0, state, goal, 20)[2], single.step(0, state, goal, 20)[2])
    with pytest.raises(FirmwareError, match="drone indices"):
        many.neighbor_update_batch([1], [2], pos[:1], vel[:1], 10)
