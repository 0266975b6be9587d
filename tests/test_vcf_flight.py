"""The virtual fleet with the real simulator, flown through the real cflib over UDP."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from test_vcf_protocol import free_base_port, open_link, write_and_read_back  # noqa: E402

from learn_hil.mission import Drone, Mission, Takeoff, TrajectorySettings
from learn_hil.vcf import VirtualFleet


def small_mission() -> Mission:
    fleet = (Drone(1, "cf01", None, (0.0, 0.0, 0.0), 0.0, ((0.6, 0.0, 0.5),)),
             Drone(2, "cf02", None, (0.0, 1.0, 0.0), 0.0, ((0.6, 1.0, 0.5),)))
    return Mission(name="vcf-flight", fleet=fleet, takeoff=Takeoff(height_m=0.5, duration_s=1.0),
                   trajectory=TrajectorySettings(speed_mps=0.6, hover_before_s=0.0, hover_after_s=0.0))


@pytest.fixture(scope="module")
def flown():
    """Upload, take off, fly the trajectory, land: everything the tests below look at."""
    from cflib.crazyflie.log import LogConfig

    from learn_hil.trajectory import pack_poly4d, plan_mission

    m = small_mission()
    trajs = plan_mission(m)
    out: dict = {"log": [], "readback": []}
    with VirtualFleet(m, base_port=free_base_port(2), controller="sbc") as fleet:
        links = [open_link(u) for u in fleet.uris]
        cfs = [link.cf for link in links]
        try:
            lc = LogConfig("fast", period_in_ms=10)
            for v in ("stateEstimate.x", "stateEstimate.z", "learnInfo.step", "pm.vbat"):
                lc.add_variable(v)
            lc.data_received_cb.add_callback(lambda ts, data, _c: out["log"].append((ts, data)))
            cfs[0].log.add_config(lc)
            lc.start()
            for d, link in zip(m.fleet, links, strict=True):
                cf = link.cf
                data = pack_poly4d(trajs[d.id])
                out["readback"].append(write_and_read_back(link, data))
                cf.high_level_commander.define_trajectory(1, 0, len(data) // 132)
            for cf in cfs:
                cf.high_level_commander.takeoff(0.5, 1.0)
            time.sleep(1.3)
            out["after_takeoff"] = fleet.positions()
            for cf in cfs:
                cf.high_level_commander.start_trajectory(1, 1.0, relative_position=False)
            time.sleep(max(t.total_duration_s for t in trajs.values()) + 0.4)
            out["after_trajectory"] = fleet.positions()
            for cf in cfs:
                cf.high_level_commander.land(0.0, 1.0)
            time.sleep(1.4)
            lc.stop()
            out["landed"] = fleet.positions()
            out["collisions"] = fleet.world.collisions()
            out["status"] = fleet.status()
            out["errors"] = [d.hlc.errors for d in fleet.drones]
        finally:
            for link in links:
                link.close()
    out["goals"] = np.array([d.goal_m for d in m.fleet])
    return out


def test_upload_read_back(flown):
    assert flown["readback"] == [True, True]


def test_takeoff_trajectory_land_ends_at_goal(flown):
    assert np.all(np.abs(flown["after_takeoff"][:, 2] - 0.5) < 0.1)
    err = np.linalg.norm(flown["after_trajectory"] - flown["goals"], axis=1)
    assert np.all(err < 0.1), err
    landed = flown["landed"]
    assert np.all(landed[:, 2] < 0.03)
    assert np.all(np.linalg.norm(landed[:, :2] - flown["goals"][:, :2], axis=1) < 0.1)
    assert flown["collisions"]["crashed"] == [0, 0] and flown["collisions"]["quad_quad"] == [0, 0]
    assert flown["errors"] == [[], []]


def test_log_100hz_through_cflib(flown):
    log = flown["log"]
    ts = np.array([t for t, _ in log])
    assert len(log) > 300
    gaps = np.diff(ts)
    assert np.median(gaps) == 10 and np.mean(gaps == 10) > 0.97  # every tick, nothing lost
    steps = np.array([d["learnInfo.step"] for _, d in log])
    assert np.all(steps * 10 == ts)  # one snapshot per packet
    span_s = (ts[-1] - ts[0]) / 1000
    assert abs(len(log) / span_s - 100) < 5


def test_silent_drone_stops_answering():
    m = small_mission()
    with VirtualFleet(m, base_port=free_base_port(2), controller="tracking") as fleet:
        link = open_link(fleet.uris[1])
        cf = link.cf
        lost = threading.Event()
        cf.connection_lost.add_callback(lambda *_: lost.set())
        cf.high_level_commander.takeoff(0.5, 1.0)
        time.sleep(0.2)
        fleet.inject(1, "silent")
        time.sleep(1.5)
        # the link is dead to cflib (no ICMP either), the drone keeps its plan (firmware behaviour)
        assert fleet.drones[1].rx_packets > 0 and not fleet.drones[1].blocks.blocks
        assert fleet.positions()[1, 2] > 0.4
        assert fleet.drones[1].supervisor.bitfield() & (1 << 4)  # still flying
        link.close()


def test_learn_controller_runs_the_c_core():
    """The C core flies when stabilizer.controller = 6: its hash is learn.hash, its neighbor table
    is filled by P2P packets, and stabilizer.controller = 1 hands over to the SBC/tracking."""
    from learn_hil import wire
    from learn_hil.vcf.logvars import LOG_INDEX, group_slice

    m = small_mission()
    with VirtualFleet(m, base_port=free_base_port(2), controller="learn") as fleet:
        link = open_link(fleet.uris[0], timeout_s=15)
        cf = link.cf
        try:
            assert int(cf.param.get_value("learn.hash")) == int(fleet.flight.policy_hash, 16)
            assert cf.param.get_value("stabilizer.controller") == str(wire.CONTROLLER_LEARN)
            cf.high_level_commander.takeoff(0.5, 2.0)
            time.sleep(0.4)
            snap = fleet.drones[0].snapshot.copy()
            assert snap[LOG_INDEX["learnInfo.mode"]] == wire.MODE_LEARN
            assert snap[LOG_INDEX["learnInfo.nbrCount"]] == 1  # heard the other drone over P2P
            att = snap[group_slice("learnOut")][4:].reshape(3, 3)
            assert np.allclose(att.sum(axis=1), 1.0, atol=1e-4)
            assert link.set_param("stabilizer.controller", wire.CONTROLLER_PID, 2.0) == "1"
            time.sleep(0.1)
            assert fleet.drones[0].snapshot[LOG_INDEX["learnInfo.mode"]] == wire.MODE_CLASSIC
        finally:
            link.close()


def _stepped_fleet(controller: str) -> VirtualFleet:
    """Two drones taking off, stepped by hand (no threads, no sockets in use)."""
    import struct

    fleet = VirtualFleet(small_mission(), base_port=free_base_port(2), controller=controller, start=False)
    for d in fleet.drones:
        d.pending_hl.append(struct.pack("<BBff?f", 7, 0, 0.5, 0.0, False, 1.0))
    return fleet


def test_ctrl_hz_holds_policy_thrusts_between_policy_steps():
    fleet = _stepped_fleet("learn")
    try:
        fleet.drones[0].params.set_local("learn.ctrlHz", 25)  # every 4th 100 Hz step
        thrusts = []
        for _ in range(40):
            fleet.loop.step()
            thrusts.append(fleet.loop.thrust.copy())
        t = np.array(thrusts[1:])  # (39, 2, 4), from tick 1
        changed = np.any(np.diff(t, axis=0) != 0, axis=2)  # (38, 2): thrust changed at tick k + 2
        ticks = np.arange(2, 40)
        assert not changed[ticks % 4 != 0, 0].any(), "a 25 Hz policy changed its thrust between its steps"
        assert changed[ticks % 4 == 0, 0].all()
        assert changed[:, 1].mean() > 0.9  # the 100 Hz drone acts at every step
    finally:
        fleet.close()


def test_nbr_hz_sets_each_senders_broadcast_rate():
    fleet = _stepped_fleet("tracking")
    try:
        fleet.drones[0].params.set_local("learn.nbrHz", 20)
        fleet.drones[1].params.set_local("learn.nbrHz", 100)
        fleet.loop.step()  # the params reach the world at this step
        before = fleet.world.delivered.copy()
        for _ in range(200):  # 2 s
            fleet.loop.step()
        heard = fleet.world.delivered - before  # each sender's packets at its one receiver
        assert abs(heard[0] - 40) <= 1 and abs(heard[1] - 200) <= 1, heard
    finally:
        fleet.close()
