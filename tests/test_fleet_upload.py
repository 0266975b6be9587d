"""Params and trajectory upload with the real cflib against the real virtual-drone servers."""

import socket

import numpy as np
import pytest

from learn_hil.errors import FleetError
from learn_hil.fleet.connect import close_all, connect_all, run_parallel
from learn_hil.fleet.preflight import set_params
from learn_hil.fleet.state import DroneState
from learn_hil.fleet.upload import PackedTrajectory, UploadVerifyError, upload_trajectory


def _free_ports(n):
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


@pytest.fixture
def servers():
    from learn_hil.vcf.drone import VirtualDrone
    from learn_hil.vcf.server import CrtpServer

    drones = [VirtualDrone(i, i, f"cf{i:02d}", policy_hash=0x1234ABCD) for i in range(3)]
    ports = _free_ports(3)
    srv = CrtpServer(drones, ports)
    srv.start()
    yield drones, [f"udp://127.0.0.1:{p}" for p in ports]
    srv.close()


def _packed(seed=0, pieces=4):
    data = np.random.default_rng(seed).standard_normal(33 * pieces).astype("<f4").tobytes()
    return PackedTrajectory(data, pieces, 0, 4.0)


def test_connect_params_and_upload_with_read_back(servers, tmp_path):
    drones, uris = servers
    for attempt in ("cold", "cached"):
        links = connect_all(uris, timeout_s=5.0, cache_dir=tmp_path)
        try:
            assert all(link.connect_s is not None for link in links)
            assert int(links[0].get_param("learn.hash")) == 0x1234ABCD
            states = [DroneState(link, None) for link in links]
            got = run_parallel(states, lambda s: set_params(s, {"learn.enable": 1, "learn.thrustOff": 0.25}, 2.0),
                               timeout_s=5.0, what="params")
            assert float(got[0]["learn.thrustOff"]) == pytest.approx(0.25)
            assert drones[2].params["learn.thrustOff"] == pytest.approx(0.25)
            packed = _packed(seed=1 if attempt == "cold" else 2)
            run_parallel(states, lambda s, p=packed: upload_trajectory(s.link, p, timeout_s=3.0), timeout_s=5.0,
                         what="upload")
            assert drones[1].memory.snapshot(0, len(packed.data)) == packed.data
        finally:
            close_all(links)
    assert list(tmp_path.glob("*.json")), "the TOC cache was not written"


def test_upload_verify_catches_corrupted_read_back(servers, tmp_path):
    drones, uris = servers
    links = connect_all(uris[:1], timeout_s=5.0, cache_dir=tmp_path)
    try:
        def corrupt(_link):
            with drones[0].memory.lock:
                drones[0].memory.trajectory[40] ^= 0xFF

        with pytest.raises(UploadVerifyError, match="byte 40"):
            upload_trajectory(links[0], _packed(), timeout_s=3.0, after_write=corrupt)
    finally:
        close_all(links)


def test_unknown_param_is_an_error(servers, tmp_path):
    _drones, uris = servers
    links = connect_all(uris[:1], timeout_s=5.0, cache_dir=tmp_path)
    try:
        with pytest.raises(FleetError, match="learn.nope"):
            set_params(DroneState(links[0], None), {"learn.nope": 1}, 1.0)
    finally:
        close_all(links)
