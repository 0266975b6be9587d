"""Connect timeouts with the real cflib over real UDP sockets (no virtual fleet needed)."""

import socket
import time

import pytest

from learn_hil.errors import FleetError, LinkTimeout
from learn_hil.fleet.connect import connect_all


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    return s


def test_connect_times_out_when_the_drone_is_silent(tmp_path):
    silent = _free_udp_port()  # bound, receives, never answers: a dead drone without ICMP
    try:
        uri = f"udp://127.0.0.1:{silent.getsockname()[1]}"
        t0 = time.monotonic()
        with pytest.raises(LinkTimeout, match="cf01"):
            connect_all([uri], names=["cf01"], timeout_s=0.8, cache_dir=tmp_path)
        assert time.monotonic() - t0 < 5.0
    finally:
        silent.close()


def test_connect_fails_fast_when_nothing_listens(tmp_path):
    s = _free_udp_port()
    port = s.getsockname()[1]
    s.close()  # nothing bound: ICMP port unreachable -> cflib's connection_failed
    with pytest.raises(FleetError, match="cf02"):
        connect_all([f"udp://127.0.0.1:{port}"], names=["cf02"], timeout_s=5.0, cache_dir=tmp_path)
