"""Worker processes that end with the process that started them.

A pool's spawned workers outlive a parent killed by a signal (SIGTERM from a job scheduler, SIGKILL: no
cleanup runs): each holds the write end of its task queue, so it waits for work forever, and one killed
in the middle of a rollout batch keeps a core busy until the batch is done. `exit_with_parent`, the
initializer of every process pool here (training rollouts, experiment trials), ends a worker within
`PARENT_POLL_S` of its parent's death.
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
