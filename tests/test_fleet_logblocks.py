"""Log block planning (26 B / 16 blocks / 128 vars, packet budget) and sample assembly."""

import numpy as np
import pytest

from learn_hil.errors import FleetError
from learn_hil.fleet.logblocks import SampleAssembler, pack_blocks, plan_log_blocks
from learn_hil.wire import APP_LOG_GROUPS, LOG_BLOCK_MAX_BYTES

ALL = ("state", "tof", "goal", "neighbors", "output", "info")


def test_every_block_fits_26_bytes_and_limits_hold():
    plan = plan_log_blocks(ALL, 100.0, n_drones=1, budget_packets_s=1e9)
    assert all(b.size <= LOG_BLOCK_MAX_BYTES for b in plan.blocks)
    assert len(plan.blocks) <= 16 and plan.n_variables <= 128
    names = [v.full_name for b in plan.blocks for v in b.variables]
    assert len(names) == len(set(names))
    for group in APP_LOG_GROUPS.values():
        assert all(v.full_name in names for v in group)
    assert plan.period_ms == 10


def test_packing_respects_bytes_and_the_nine_ops_of_one_create_packet():
    blocks = pack_blocks("tof", APP_LOG_GROUPS["learnTof"])
    assert [len(b.variables) for b in blocks] == [9, 9, 9, 5]
    every = tuple(v for g in APP_LOG_GROUPS.values() for v in g)
    packed = pack_blocks("log", every)
    assert all(b.size <= 26 and len(b.variables) <= 9 for b in packed)
    assert sum(b.size for b in packed) == sum(v.size for v in every)
    assert len(packed) <= 16


def test_rate_follows_the_packet_budget():
    plan = plan_log_blocks(ALL, 100.0, n_drones=24, budget_packets_s=6000)
    assert plan.packets_per_s * 24 <= 6000
    assert plan.period_ms % 10 == 0 and plan.period_ms > 10
    assert plan.notes  # the reduction is reported


def test_budget_too_small_and_unknown_group_are_errors():
    with pytest.raises(FleetError, match="packet budget"):
        plan_log_blocks(ALL, 100.0, n_drones=100, budget_packets_s=100)
    with pytest.raises(FleetError, match="unknown"):
        plan_log_blocks(("bogus",), 100.0, n_drones=1, budget_packets_s=1e4)


def test_group_missing_on_the_drone_is_named():
    with pytest.raises(FleetError, match="learnTof"):
        plan_log_blocks(("tof",), 10.0, n_drones=1, budget_packets_s=1e4, available={"pm.vbat": "float"})


def test_assembler_joins_blocks_by_timestamp_and_drops_rows_with_a_lost_packet():
    plan = plan_log_blocks(("state",), 100.0, n_drones=1, budget_packets_s=1e9)
    asm = SampleAssembler(plan, max_wait_ms=50)
    for ts in (10, 20, 30):
        for b in plan.blocks:
            if ts == 20 and b.name == plan.blocks[-1].name:
                continue  # lost packet
            asm.add(b.name, ts, {v.full_name: float(ts) for v in b.variables})
    cols = asm.drain(flush=True)
    assert cols["onboard_ms"].tolist() == [10, 30]
    assert cols["pos_m"].shape == (2, 3) and np.all(cols["pos_m"][:, 0] == [10, 30])
    assert cols["quat_xyzw"].shape == (2, 4)
    assert np.isfinite(cols["pos_m"]).all()
    assert asm.incomplete_rows == 1
