"""The virtual Crazyflie's CRTP server, against raw sockets and the real cflib (real simulator,
plain tracking controller, ToF off to keep it cheap)."""

from __future__ import annotations

import json
import os
import random
import socket
import struct
import time

import numpy as np
import pytest

from learn_hil.mission import Drone, Mission
from learn_hil.vcf import VirtualFleet
from learn_hil.vcf.logvars import LOG_INDEX


def open_link(uri: str, timeout_s: float = 10.0, cache_dir=None):
    """A fully connected link through the fleet's DroneLink (no TOC cache unless given)."""
    from learn_hil.fleet.connect import DroneLink

    link = DroneLink(uri, cache_dir=cache_dir)
    link.open(timeout_s)
    return link


def write_and_read_back(link, data: bytes, timeout_s: float = 5.0) -> bool:
    """Write `data` to the trajectory memory at 0 and compare what reads back."""
    mem = link.trajectory_memory()
    link.write_memory(mem, 0, data, timeout_s)
    return link.read_memory(mem, 0, len(data), timeout_s) == bytes(data)


def free_base_port(n: int) -> int:
    for _ in range(200):
        base = random.randint(22000, 40000)
        socks = []
        try:
            for i in range(n):
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                socks.append(s)
                s.bind(("127.0.0.1", base + i))
            return base
        except OSError:
            continue
        finally:
            for s in socks:
                s.close()
    raise RuntimeError("no free port range")


def mission(n: int = 2) -> Mission:
    return Mission(name="vcf-test", fleet=tuple(
        Drone(i, f"cf{i:02d}", None, (0.5 * i, 0.0, 0.0), 0.0, ((0.5 * i, 1.0, 1.0),)) for i in range(n)))


@pytest.fixture
def fleet():
    f = VirtualFleet(mission(2), base_port=free_base_port(2), controller="tracking", tof=False)
    yield f
    f.close()


class Raw:
    """A bare UDP CRTP client."""

    def __init__(self, uri_port: int):
        self.s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.s.connect(("127.0.0.1", uri_port))
        self.s.settimeout(0.5)

    def send(self, port: int, ch: int, data: bytes = b"") -> None:
        self.s.send(bytes(((port << 4) | 0x0C | ch,)) + data)

    def recv(self, port: int, ch: int, timeout_s: float = 0.5) -> bytes | None:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            try:
                d = self.s.recv(1024)
            except TimeoutError:
                return None
            if d and d[0] >> 4 == port and d[0] & 3 == ch:
                return d[1:]
        return None

    def rpc(self, port: int, ch: int, data: bytes, timeout_s: float = 0.5) -> bytes | None:
        self.send(port, ch, data)
        return self.recv(port, ch, timeout_s)

    def close(self) -> None:
        self.s.close()


def test_link_platform_and_scan(fleet):
    raw = Raw(fleet.ports[0])
    assert raw.rpc(15, 1, b"\x00")[:18] == b"Bitcraze Crazyflie"
    assert raw.rpc(15, 0, b"hello") == b"hello"
    assert raw.rpc(13, 1, b"\x00") == struct.pack("<Bi", 0, 12)
    assert raw.recv(13, 1, 0.1) is None  # the version is answered exactly once
    assert raw.rpc(13, 1, b"\x01").startswith(b"\x01")
    assert raw.rpc(13, 2, b"abc") == b"abc"  # app channel echo
    client = fleet.server.clients[0]
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.settimeout(0.5)
    probe.sendto(b"\xff", ("127.0.0.1", fleet.ports[0]))
    assert probe.recv(64) == b"\xff"
    assert fleet.server.clients[0] == client  # the prober did not become the client
    probe.close()
    raw.close()


def test_log_limits_and_errnos(fleet):
    raw = Raw(fleet.ports[0])
    x = LOG_INDEX["stateEstimate.x"]
    op = struct.pack("<BH", 7, x)
    assert raw.rpc(5, 1, b"\x05") == b"\x05\x00\x00"
    assert raw.rpc(5, 1, b"\x06\x01" + op * 6) == b"\x06\x01\x00"  # 24 bytes
    assert raw.rpc(5, 1, b"\x06\x01" + op) == b"\x06\x01\x11"  # EEXIST
    assert raw.rpc(5, 1, b"\x07\x01" + op) == b"\x07\x01\x07"  # 28 bytes: E2BIG
    assert raw.rpc(5, 1, b"\x06\x02" + struct.pack("<BH", 7, 9999)) == b"\x06\x02\x02"  # ENOENT
    assert raw.rpc(5, 1, b"\x03\x09\x01") == b"\x03\x09\x02"  # start unknown: ENOENT
    assert raw.rpc(5, 1, b"\x09\x01") == b"\x09\x01\x08"  # unknown command: ENOEXEC
    for b in range(2, 17):
        assert raw.rpc(5, 1, bytes((6, b)) + op)[2] == 0
    assert raw.rpc(5, 1, b"\x06\x20" + op) == b"\x06\x20\x0c"  # 17th block: ENOMEM
    assert raw.rpc(5, 1, b"\x02\x10") == b"\x02\x10\x00"  # delete
    assert raw.rpc(5, 1, b"\x02\x10") == b"\x02\x10\x02"
    # ops limit: 128 in all (uint8 fetch: 26 ops fit one block)
    assert raw.rpc(5, 1, b"\x05")[2] == 0
    u8 = struct.pack("<BH", 1, x)
    for b in range(1, 5):
        assert raw.rpc(5, 1, bytes((6, b)) + u8 * 8)[2] == 0
        for k in (8, 8, 2):
            assert raw.rpc(5, 1, bytes((7, b)) + u8 * k)[2] == 0
    assert raw.rpc(5, 1, b"\x06\x05" + u8 * 8)[2] == 0
    assert raw.rpc(5, 1, b"\x07\x05" + u8 * 8)[2] == 0
    assert raw.rpc(5, 1, b"\x07\x05" + u8 * 8)[2] == 0  # 128 ops now
    assert raw.rpc(5, 1, b"\x07\x05" + u8) == b"\x07\x05\x0c"  # ENOMEM
    raw.close()


def test_log_block_data_period_and_timestamps(fleet):
    raw = Raw(fleet.ports[0])
    ids = [LOG_INDEX["stateEstimate.z"], LOG_INDEX["learnInfo.step"]]
    raw.rpc(5, 1, b"\x05")
    assert raw.rpc(5, 1, b"\x06\x01" + struct.pack("<BHBH", 7, ids[0], 3, ids[1]))[2] == 0
    assert raw.rpc(5, 1, b"\x06\x02" + struct.pack("<BH", 3, ids[1]))[2] == 0
    assert raw.rpc(5, 1, b"\x03\x01\x02")[2] == 0  # 20 ms
    assert raw.rpc(5, 1, b"\x03\x02\x02")[2] == 0
    got = {1: [], 2: []}
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        d = raw.recv(5, 2, 0.2)
        if d:
            ts = d[1] | d[2] << 8 | d[3] << 16
            got[d[0]].append((ts, d))
            raw.send(15, 0, b"\x00")  # keep the link alive
    assert 18 <= len(got[1]) <= 27
    gaps = {b - a for (a, _), (b, _) in zip(got[1], got[1][1:], strict=False)}
    assert gaps == {20}
    assert {t for t, _ in got[1]} & {t for t, _ in got[2]}  # same period, same tick
    ts, d = got[1][-1]
    z, step = struct.unpack("<fI", d[4:12])
    assert step * 10 == ts  # one snapshot: the step counter matches the timestamp
    # blocks are dropped after 1 s without traffic
    time.sleep(1.2)
    assert not fleet.drones[0].blocks.blocks
    raw.close()


def test_memory_and_hl_replies(fleet):
    raw = Raw(fleet.ports[0])
    assert raw.rpc(4, 0, b"\x01") == b"\x01\x01"
    info = raw.rpc(4, 0, b"\x02\x00")
    assert struct.unpack_from("<BBBI", info) == (2, 0, 0x12, 4096) and len(info) == 15
    assert raw.rpc(4, 2, struct.pack("<BI", 0, 4090) + bytes(8)) == struct.pack("<BIB", 0, 4090, 5)
    assert raw.rpc(4, 1, struct.pack("<BIB", 0, 4090, 8)) == struct.pack("<BIB", 0, 4090, 5)
    assert raw.rpc(4, 2, struct.pack("<BI", 0, 100) + b"abc") == struct.pack("<BIB", 0, 100, 0)
    assert raw.rpc(4, 1, struct.pack("<BIB", 0, 99, 5)) == struct.pack("<BIB", 0, 99, 0) + b"\0abc\0"
    # HL: 4-byte status replies; land while idle is EBUSY; unknown trajectory is ENOENT
    assert raw.rpc(8, 0, struct.pack("<BBff?f", 8, 0, 0.0, 0.0, False, 1.0)) == b"\x08\x00\x00\x10"
    assert raw.rpc(8, 0, struct.pack("<BBff?f", 7, 0, 1.0, 0.0, False, 1.0)) == b"\x07\x00\x00\x00"
    assert raw.rpc(8, 0, struct.pack("<BBBBBBf", 13, 0, 0, 0, 0, 5, 1.0)) == b"\x0d\x00\x00\x02"
    assert raw.rpc(8, 0, b"\x06") == b"\x06\x00\x00\x16"  # truncated: EINVAL
    assert fleet.drones[0].hlc.errors
    raw.close()


def test_garbage_never_crashes(fleet):
    rng = random.Random(1)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for _ in range(3000):
        n = rng.choice([0, 1, 2, 3, 5, 31, 40, 2000]) if rng.random() < 0.3 else rng.randint(1, 31)
        s.sendto(bytes(rng.getrandbits(8) for _ in range(n)), ("127.0.0.1", fleet.ports[1]))
    # truncated versions of every command type
    for port in (2, 3, 4, 5, 6, 7, 8, 9, 13, 15):
        for ch in range(4):
            for cmd in range(16):
                s.sendto(bytes(((port << 4) | ch, cmd)), ("127.0.0.1", fleet.ports[1]))
    s.close()
    time.sleep(0.3)
    raw = Raw(fleet.ports[1])
    raw.rpc(9, 1, b"\x01\x01")  # re-arm in case garbage disarmed it
    assert raw.rpc(15, 1, b"\x00")[:18] == b"Bitcraze Crazyflie"
    assert fleet.server.errors == 0
    assert fleet.loop._thread.is_alive() and fleet.server._thread.is_alive()
    raw.close()


def test_emergency_stop_both_paths(fleet):
    for i, (port, ch) in enumerate([(9, 1), (6, 1)]):
        raw = Raw(fleet.ports[i])
        raw.rpc(8, 0, struct.pack("<BBff?f", 7, 0, 0.5, 0.0, False, 0.8))
        time.sleep(1.2)
        assert fleet.positions()[i, 2] > 0.4
        raw.send(port, ch, b"\x03")
        time.sleep(0.8)
        bits = struct.unpack("<H", raw.rpc(9, 0, b"\x0c")[1:3])[0]
        assert bits & (1 << 6)  # locked
        assert fleet.positions()[i, 2] < 0.05 and not fleet.loop.motors_on[i]  # motors off: fell
        assert raw.rpc(9, 1, b"\x01\x01") == b"\x81\x00\x01"  # arming refused when locked
        raw.close()


def test_emergency_stop_watchdog(fleet):
    raw = Raw(fleet.ports[0])
    raw.send(9, 1, b"\x04")
    time.sleep(0.5)
    raw.send(9, 1, b"\x04")  # repeated in time: still fine
    time.sleep(0.7)
    assert not fleet.drones[0].supervisor.locked
    time.sleep(0.5)  # not repeated for > 1 s
    assert fleet.drones[0].supervisor.locked
    raw.close()


def test_faults_latency_silent_battery(fleet):
    raw = Raw(fleet.ports[0])
    t0 = time.perf_counter()
    raw.rpc(15, 0, b"x")
    fast = time.perf_counter() - t0
    fleet.inject(0, "latency", ms=80)
    t0 = time.perf_counter()
    assert raw.rpc(15, 0, b"x") == b"x"
    assert time.perf_counter() - t0 >= 0.075 > fast
    fleet.inject(0, "low_battery", vbat=3.1)
    time.sleep(0.05)
    assert abs(fleet.drones[0].snapshot[LOG_INDEX["pm.vbat"]] - 3.1) < 0.05
    # half of the log data is lost, replies never are
    x = LOG_INDEX["stateEstimate.x"]
    assert raw.rpc(5, 1, b"\x06\x01" + struct.pack("<BH", 7, x))[2] == 0
    fleet.inject(0, "log_loss", p=0.5)
    assert raw.rpc(5, 1, b"\x03\x01\x01")[2] == 0
    n, end = 0, time.monotonic() + 0.6
    while time.monotonic() < end:
        if raw.recv(5, 2, 0.1):
            n += 1
    dropped = fleet.drones[0].log_dropped
    assert 15 <= n <= 45 and 15 <= dropped <= 45
    assert raw.rpc(5, 1, b"\x04\x01") == b"\x04\x01\x00"
    fleet.inject(0, "silent")
    assert raw.rpc(15, 1, b"\x00", 0.3) is None
    fleet.inject(0, "clear")
    assert raw.rpc(15, 1, b"\x00") is not None
    raw.close()


def test_cflib_connect_params_cached(tmp_path, fleet):
    link = open_link(fleet.uris[0], cache_dir=tmp_path)
    cf = link.cf
    try:
        assert cf.param.get_value("stabilizer.controller") == "1"
        assert int(cf.param.get_value("learn.hash")) == 0
        assert link.set_param("learn.thrustOff", 0.05, 2.0).startswith("0.05")
        assert abs(fleet.drones[0].params["learn.thrustOff"] - 0.05) < 1e-6
        with pytest.raises(AttributeError):
            cf.param.set_value("learn.hash", 1)
        assert "stateEstimate.x" in [f"{g}.{n}" for g in cf.log.toc.toc for n in cf.log.toc.toc[g]]
    finally:
        link.close()
    assert len(os.listdir(tmp_path)) == 2  # log and param TOCs cached under different CRCs
    link = open_link(fleet.uris[0], cache_dir=tmp_path)
    try:
        assert link.cf.param.get_value("learn.ctrlHz") == "100"
    finally:
        link.close()


def test_param_misc_and_push(fleet):
    raw = Raw(fleet.ports[0])
    toc = fleet.drones[0].params.toc
    i = toc.ids["learn.ablateNbr"]
    assert raw.rpc(2, 1, struct.pack("<H", i)) == struct.pack("<HBB", i, 0, 0)
    assert raw.rpc(2, 2, struct.pack("<HB", i, 1)) == struct.pack("<HB", i, 1)  # write echo
    assert raw.rpc(2, 1, struct.pack("<H", 999)) == struct.pack("<HB", 999, 2)
    ro = toc.ids["learn.hash"]
    assert raw.rpc(2, 2, struct.pack("<HI", ro, 5), 0.2) is None  # read-only: no echo (firmware)
    head = b"\x00learn\x00tofAlpha\x00"
    assert raw.rpc(2, 3, head + b"\x06" + struct.pack("<f", 0.5)) == head + b"\x00"
    assert fleet.drones[0].params["learn.tofAlpha"] == 0.5
    assert raw.rpc(2, 3, head + b"\x08\x01") == head + bytes((22,))  # type mismatch: EINVAL
    bad = b"\x00learn\x00nope\x00"
    assert raw.rpc(2, 3, bad + b"\x08\x01") == bad + b"\x02"
    assert raw.rpc(2, 3, struct.pack("<BH", 8, i)) == struct.pack("<BHBB", 8, i, 0, 0)  # default
    bits = raw.rpc(9, 0, b"\x02")  # single-bit request: armed
    assert bits == b"\x82\x01"
    raw.close()
    link = open_link(fleet.uris[0])
    cf = link.cf
    try:
        got = []
        cf.param.add_update_callback(group="learn", name="thrustOff", cb=lambda n, v: got.append(v))
        fleet.set_param(0, "learn.thrustOff", 0.25)
        end = time.monotonic() + 2
        while not got and time.monotonic() < end:
            time.sleep(0.01)
        assert got and float(got[-1]) == 0.25
        lines = []
        cf.console.receivedChar.add_callback(lines.append)
        fleet.drones[0].console("hello from the drone\n")
        end = time.monotonic() + 2
        while "".join(lines).count("\n") < 1 and time.monotonic() < end:
            time.sleep(0.01)
        assert "".join(lines) == "hello from the drone\n"
    finally:
        link.close()


def test_fleet_up_cli(tmp_path):
    import typer
    from typer.testing import CliRunner

    from learn_hil.cli import fleet as fleet_cli

    app, bench = typer.Typer(), typer.Typer()
    fleet_cli.register(app, bench)
    mission = os.path.join(os.path.dirname(__file__), "..", "missions", "hover.yaml")
    res = CliRunner().invoke(app, ["fleet", "up", mission, "--base-port", str(free_base_port(8)),
                                   "--duration", "0.5", "--controller", "tracking", "--json"])
    assert res.exit_code == 0, res.output
    assert '"steps"' in res.output
    # in slow motion the world runs at most half as fast as the wall clock (a busy machine only slows it more)
    res = CliRunner().invoke(app, ["fleet", "up", mission, "--base-port", str(free_base_port(8)),
                                   "--duration", "1.0", "--controller", "tracking", "--sim-speed", "0.5", "--json"])
    assert res.exit_code == 0, res.output
    status = json.loads(res.output)
    assert status["speed"] == 0.5 and status["steps"] > 10 and status["sim_s"] < 0.55 * status["wall_s"], status


def test_every_request_answered_once_under_log_load(fleet):
    raw = Raw(fleet.ports[1])
    raw.s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 * 1024 * 1024)
    x = LOG_INDEX["stateEstimate.x"]
    op = struct.pack("<BH", 7, x)
    raw.rpc(5, 1, b"\x05")
    for b in range(16):
        assert raw.rpc(5, 1, bytes((6, b)) + op * 6)[2] == 0
        assert raw.rpc(5, 1, bytes((3, b, 1)))[2] == 0  # 16 blocks at 100 Hz
    n = len(fleet.drones[1].params.toc)
    for k in range(300):  # back to back, not waiting
        raw.send(2, 1, struct.pack("<H", k % n))
    replies, logs = [], 0
    end = time.monotonic() + 1.5
    while time.monotonic() < end and len(replies) < 300:
        try:
            d = raw.s.recv(64)
        except TimeoutError:
            break
        if d[0] >> 4 == 2:
            replies.append(struct.unpack_from("<H", d, 1)[0])
        elif d[0] >> 4 == 5:
            logs += 1
    assert replies == [k % n for k in range(300)]  # all, once, in order
    while logs < 20:  # the log data was still flowing
        d = raw.s.recv(64)
        logs += d[0] >> 4 == 5
    assert raw.recv(2, 1, 0.2) is None  # nothing answered twice
    raw.rpc(5, 1, b"\x05")
    raw.close()


def test_low_level_setpoints_take_priority(fleet):
    raw = Raw(fleet.ports[0])
    raw.rpc(8, 0, struct.pack("<BBff?f", 7, 0, 0.6, 0.0, False, 0.8))  # HL takeoff
    time.sleep(1.2)
    assert fleet.positions()[0, 2] > 0.5
    for _ in range(3):  # a position setpoint overrides (and stops) the HL commander
        raw.send(7, 0, b"\x07" + struct.pack("<ffff", 0.1, 0.1, 0.5, 0.0))
        time.sleep(0.05)
    time.sleep(0.05)
    with fleet.loop.lock:  # the setpoint is the goal the controller flies to
        assert np.allclose(fleet.loop.goals[0, :3], [0.1, 0.1, 0.5], atol=1e-6)
    assert not fleet.drones[0].hlc.active()
    time.sleep(0.5)
    assert np.allclose(fleet.positions()[0], [0.1, 0.1, 0.5], atol=0.1)
    raw.send(3, 0, struct.pack("<fffH", 0.0, 0.0, 0.0, 0))  # cflib's zero setpoint on close
    time.sleep(0.6)
    assert fleet.positions()[0, 2] < 0.05 and not fleet.loop.motors_on[0]  # motors off: fell to the floor
    raw.send(7, 1, b"\x00" + struct.pack("<I", 0))  # notify stop: back to the (idle) HL commander
    time.sleep(0.05)
    assert fleet.drones[0].lowlevel is None
    assert raw.rpc(8, 0, struct.pack("<BBff?f", 7, 0, 0.5, 0.0, False, 0.8)) == b"\x07\x00\x00\x00"
    time.sleep(1.2)
    assert fleet.positions()[0, 2] > 0.4
    raw.close()
