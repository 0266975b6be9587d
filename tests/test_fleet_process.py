"""The virtual fleet in a child process: readiness handshake, requests, and no orphan on any exit."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from test_fleet_safety import assert_port_free

from learn_hil.errors import FleetError


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by its parent) counts as gone
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_child_fleet_serves_and_closes(tmp_path):
    from learn_hil.fleet.bench import grid_mission
    from learn_hil.fleet.connect import close_all, connect_all
    from learn_hil.fleet.fleetproc import ChildFleet

    with ChildFleet(grid_mission(2), base_port=19680) as fleet:
        assert fleet.uris == ["udp://127.0.0.1:19680", "udp://127.0.0.1:19681"]
        links = connect_all(fleet.uris, names=["a", "b"], timeout_s=20.0, cache_dir=tmp_path / "toc")
        try:
            assert links[0].has_param("learn.hash")
        finally:
            close_all(links)
        fleet.inject(1, "low_battery", vbat=3.0)
        assert fleet.status()["world"] in ("sim", "kinematic")
        with pytest.raises(FleetError, match="unknown fault"):
            fleet.inject(0, "gremlins")
        pid = fleet.pid
    assert fleet.process.poll() is not None and not _alive(pid)
    assert_port_free(19680)


def test_bad_fleet_start_is_reported(tmp_path):
    from learn_hil.fleet.bench import grid_mission
    from learn_hil.fleet.fleetproc import ChildFleet

    with pytest.raises(FleetError, match="did not start"):
        ChildFleet(grid_mission(1), base_port=19690, controller="warp-drive")


def test_no_orphan_when_the_parent_is_killed(tmp_path):
    """SIGKILL of the flying process (no cleanup at all): the fleet process notices and exits."""
    code = ("import sys, time\n"
            "from learn_hil.fleet.bench import grid_mission\n"
            "from learn_hil.fleet.fleetproc import ChildFleet\n"
            "f = ChildFleet(grid_mission(1), base_port=19695)\n"
            "print(f.pid, flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        child = int(parent.stdout.readline())
        assert _alive(child)
        parent.send_signal(signal.SIGKILL)
        parent.wait(5.0)
        deadline = time.monotonic() + 10.0
        while _alive(child) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(child), "the virtual fleet process outlived its parent"
    finally:
        if parent.poll() is None:
            parent.kill()
    assert_port_free(19695)
