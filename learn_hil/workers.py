"""Spawned process pools whose workers end with the process that started them.

A pool's spawned workers outlive a parent killed by a signal (SIGTERM from a job scheduler, SIGKILL: no
cleanup runs): each holds the write end of its task queue, so it waits for work forever, and one killed
in the middle of a rollout batch keeps a core busy until the batch is done. Every process pool here is
made by `spawn_executor` (training rollouts) or `spawn_pool` (experiment trials), whose workers run
`exit_with_parent`: they end within `PARENT_POLL_S` of their parent's death.
"""

from __future__ import annotations

import os
import threading
import time

PARENT_POLL_S = 0.5


def exit_with_parent() -> None:
    """Pool initializer: a daemon thread that ends this worker (os._exit) once its parent is gone."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def spawn_executor(workers: int):
    """A `concurrent.futures.ProcessPoolExecutor` of `workers` spawned processes (no forked torch state)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=exit_with_parent)


def spawn_pool(workers: int):
    """A `multiprocessing.Pool` of `workers` spawned processes (its `with` block terminates them on exit)."""
    import multiprocessing as mp

    return mp.get_context("spawn").Pool(workers, initializer=exit_with_parent)
