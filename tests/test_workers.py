"""Pool workers end with their parent (learn_hil.workers), even when the parent is SIGKILLed."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

# Each script starts a pool of 2 workers, leaves both busy in a long task, prints "ready" and waits.
ROLLOUT_POOL = """
import time
from learn_hil.train.rollout import rollout_pool
pool = rollout_pool(2)
[f.result(timeout=60) for f in [pool.submit(time.sleep, 0.2) for _ in range(4)]]  # both workers up
busy = [pool.submit(time.sleep, 100.0) for _ in range(2)]
time.sleep(1.0)
print("ready", flush=True)
time.sleep(120)
"""
TRIAL_POOL = """
import multiprocessing as mp, time
from learn_hil.workers import exit_with_parent
pool = mp.get_context("spawn").Pool(2, initializer=exit_with_parent)
[r.get(timeout=60) for r in [pool.apply_async(time.sleep, (0.2,)) for _ in range(4)]]  # both workers up
busy = [pool.apply_async(time.sleep, (100.0,)) for _ in range(2)]
time.sleep(1.0)
print("ready", flush=True)
time.sleep(120)
"""
# the same pool as rollout_pool without the initializer
BARE_POOL = ROLLOUT_POOL.replace("from learn_hil.train.rollout import rollout_pool", """
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor""").replace(
    "rollout_pool(2)", 'ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"))')


def _alive(pid: int) -> bool:
    """pid exists and is not a zombie (an orphan nobody reaps)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def _children(pid: int) -> list[int]:
    """The live processes whose parent is pid (from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError):
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


def _orphans_after_parent_killed(script: str, wait_s: float) -> list[int]:
    """Run `script`, SIGKILL it once it is ready, return its child processes
    still alive after wait_s."""
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([parent.stdout], [], [], 60.0)
        assert ready, "the pool did not start within 60 s"
        line = parent.stdout.readline()
        assert line == "ready\n", f"the pool script failed: {line!r}"
        children = _children(parent.pid)
    finally:
        parent.kill()
        parent.wait(timeout=10)
    assert len(children) >= 2, children  # the two workers (and the resource tracker, if one runs)
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and any(_alive(p) for p in children):
        time.sleep(0.1)
    return [p for p in children if _alive(p)]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize("script", [ROLLOUT_POOL, TRIAL_POOL], ids=["rollout_pool", "trial_pool"])
def test_pool_workers_exit_when_their_parent_is_killed(script):
    assert _orphans_after_parent_killed(script, wait_s=10.0) == []


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_without_the_initializer_workers_outlive_a_killed_parent():
    """The premise: a bare spawn ProcessPoolExecutor's workers live on once their parent is gone."""
    orphans = _orphans_after_parent_killed(BARE_POOL, wait_s=2.0)
    for pid in orphans:
        os.kill(pid, signal.SIGKILL)
    assert orphans
