"""Operator interrupts: `learn-hil fly` as a real subprocess, Ctrl-C (SIGINT) or SIGTERM mid-flight.

Both signals go through the same handler (`learn_hil.fleet.safety.SafetyGuard`); each is tested
once on a hover flight: the process exits (status 1: aborted), every drone is on the floor with
the motors stopped, and the recording is closed, readable and says why it landed.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

MISSIONS = Path(__file__).resolve().parents[1] / "missions"


def _fly_and_interrupt(tmp_path: Path, sig: int, port: int) -> tuple[int, str, str]:
    env = dict(os.environ, LEARN_HIL_VCF_BASE_PORT=str(port), LEARN_HIL_TOC_CACHE=str(tmp_path / "toc"),
               PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "learn_hil", "fly", str(MISSIONS / "hover.yaml"), "--backend", "virtual",
           "--out", str(tmp_path)]
    # own session: SIGINT goes to the whole process group, as Ctrl-C in a terminal does (the
    # virtual fleet's child process gets it too, and must keep serving until the drones landed)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    err_lines: list[str] = []
    airborne = threading.Event()

    def read_err() -> None:
        for line in proc.stderr:
            err_lines.append(line)
            if " takeoff " in line or " hover " in line or " trajectory " in line:
                airborne.set()

    reader = threading.Thread(target=read_err, daemon=True)
    reader.start()
    try:
        assert airborne.wait(60.0), "the flight never took off:\n" + "".join(err_lines)
        time.sleep(1.0)  # well off the ground
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        out, _ = proc.communicate(timeout=30.0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5.0)
    reader.join(5.0)
    return proc.returncode, out, "".join(err_lines)


@pytest.mark.parametrize("sig, port", [(signal.SIGINT, 19660), (signal.SIGTERM, 19670)])
def test_operator_signal_lands_everyone_and_closes_the_log(tmp_path, sig, port):
    from learn_hil import wire
    from learn_hil.telemetry import read_recording

    code, out, err = _fly_and_interrupt(tmp_path, sig, port)
    name = signal.Signals(sig).name
    assert code == 1, f"exit {code}\n{out}\n{err}"  # aborted flights exit 1, and they do exit
    assert f"aborted: {name} from the operator" in out, out
    assert " landed " in out and "airborne" not in out
    logs = list(tmp_path.glob("*_hover.mcap"))
    assert len(logs) == 1
    rec = read_recording(logs[0])
    assert not rec.recovered  # closed cleanly: summary and footer written
    texts = [e.text for e in rec.events]
    assert any(f"{name} from the operator" in t and t.startswith("landing all drones") for t in texts), texts
    assert any(t.startswith("flight aborted") for t in texts), texts
    cols = rec.drones[1]
    assert cols["pos_m"][:, 2].max() > 0.3  # it was flying when interrupted ...
    assert cols["pos_m"][-1, 2] < 0.1  # ... and is on the floor now
    t_land = min(e.t_s for e in rec.events if e.text.startswith("landing all drones"))
    assert t_land < cols["t_s"][-1] - 0.5
    # the motors are off at the end: the last samples are no longer flown by any controller
    assert cols["mode"][-1] in (wire.MODE_IDLE,), np.unique(cols["mode"][-20:])
    assert np.abs(cols["thrust"][-1]).max() < 1e-6
    assert_port_free(port)  # the virtual fleet's child process is gone too (no orphan)


def assert_port_free(port: int, timeout_s: float = 5.0) -> None:
    import socket

    deadline = time.monotonic() + timeout_s
    while True:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind(("127.0.0.1", port))
            return
        except OSError:
            if time.monotonic() > deadline:
                raise AssertionError(f"udp port {port} still bound: a virtual fleet process outlived its flight") from None
            time.sleep(0.1)
        finally:
            s.close()
