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

# A script that starts a pool of 2 workers ({pool}), leaves both busy in a long task, prints "ready" and waits;
# pool.{run} submits a task, whose handle has the method {result}(timeout).
SCRIPT = """
import time
{imports}
pool = {pool}
[r.{result}(timeout=60) for r in [pool.{run}(time.sleep, {sleep_short}) for _ in range(4)]]  # both up
busy = [pool.{run}(time.sleep, {sleep_long}) for _ in range(2)]
time.sleep(1.0)
print("ready", flush=True)
time.sleep(120)
"""
EXECUTOR = dict(run="submit", result="result", sleep_short="0.2", sleep_long="100.0")
MP_POOL = dict(run="apply_async", result="get", sleep_short="(0.2,)", sleep_long="(100.0,)")
ROLLOUT_POOL = SCRIPT.format(imports="from learn_hil.train.rollout import rollout_pool", pool="rollout_pool(2)",
                             **EXECUTOR)
TRIAL_POOL = SCRIPT.format(imports="from learn_hil.workers import spawn_pool", pool="spawn_pool(2)", **MP_POOL)
BARE_EXECUTOR = SCRIPT.format(  # spawn_executor without the initializer
    imports="import multiprocessing as mp\nfrom concurrent.futures import ProcessPoolExecutor",
    pool='ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"))', **EXECUTOR)


def _stat(pid_dir: Path) -> list[str] | None:
    """/proc/PID/stat after the command name (state, ppid, ...), or None once the process is gone."""
    try:
        return (pid_dir / "stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return None


def _alive(pid: int) -> bool:
    """pid exists and is not a zombie (an orphan nobody reaps)."""
    fields = _stat(Path(f"/proc/{pid}"))
    return fields is not None and fields[0] != "Z"


def _children(pid: int) -> list[int]:
    """The live processes whose parent is pid."""
    return [int(d.name) for d in Path("/proc").glob("[0-9]*")
            if (f := _stat(d)) is not None and int(f[1]) == pid and f[0] != "Z"]


def _orphans_after_parent_killed(script: str, wait_s: float) -> list[int]:
    """Run `script`, SIGKILL it once it is ready, return its child processes still alive after wait_s."""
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
@pytest.mark.parametrize("script", [ROLLOUT_POOL, TRIAL_POOL], ids=["rollout_pool", "spawn_pool"])
def test_pool_workers_exit_when_their_parent_is_killed(script):
    assert _orphans_after_parent_killed(script, wait_s=10.0) == []


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_without_the_initializer_workers_outlive_a_killed_parent():
    """The premise: a bare spawn ProcessPoolExecutor's workers live on once their parent is gone."""
    orphans = _orphans_after_parent_killed(BARE_EXECUTOR, wait_s=2.0)
    for pid in orphans:
        os.kill(pid, signal.SIGKILL)
    assert orphans
