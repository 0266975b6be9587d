"""The virtual fleet in a child process, so that the simulator and cflib do not share one GIL.

    with ChildFleet(mission, base_port=19850) as fleet:   # returns once every server listens
        fleet.uris; fleet.inject(1, "silent"); fleet.status(); fleet.positions()

The child (`python -m learn_hil.fleet.fleetproc FD`: a fresh interpreter, no copied cflib
threads, and unlike multiprocessing's "spawn" no re-import of the caller's __main__) receives the
mission over a socket pair (a `multiprocessing.connection.Connection`, pickled messages), builds
`learn_hil.vcf.VirtualFleet(mission, ...)` and reports ("ready", uris, ...): the readiness
handshake (`READY_TIMEOUT_S`). Requests from the parent (inject, status, positions,
collisions, close) travel over the same pipe, each answered once.

Shutdown on every exit path:
- `close()` (context exit, also on exceptions in the parent): "close" request, join, then
  terminate, then kill, each with a timeout;
- the parent dies (even SIGKILL): the child sees EOF on the pipe, or its parent pid change,
  within `WATCH_S`, closes the fleet and exits;
- the child ignores SIGINT (Ctrl-C reaches the whole process group: the parent must still be
  able to land the drones through the fleet) and treats SIGTERM as "close".
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from multiprocessing.connection import Connection

from learn_hil.errors import FleetError

READY_TIMEOUT_S = 60.0
REQUEST_TIMEOUT_S = 10.0
WATCH_S = 0.25
CLOSE_TIMEOUT_S = 5.0


def _child_main(conn, parent_pid: int) -> None:  # pragma: no cover - runs in the child
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if not conn.poll(READY_TIMEOUT_S):
        return
    mission, kwargs = conn.recv()
    stop = {"flag": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__("flag", True))
    fleet = None
    try:
        from learn_hil.vcf import VirtualFleet

        fleet = VirtualFleet(mission, **kwargs)
        conn.send(("ready", {"uris": list(fleet.uris), "policy_hash": fleet.policy_hash,
                             "controller": fleet.controller, "pid": os.getpid()}))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises
        with contextlib.suppress(Exception):
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        if fleet is not None:
            fleet.close()
        return
    try:
        while not stop["flag"] and os.getppid() == parent_pid:
            if not conn.poll(WATCH_S):
                continue
            try:
                op, args, kw = conn.recv()
            except (EOFError, OSError):
                break
            if op == "close":
                break
            try:
                if op == "inject":
                    result = fleet.inject(*args, **kw)
                elif op == "set_param":
                    result = fleet.set_param(*args, **kw)
                elif op == "status":
                    result = fleet.status()
                elif op == "positions":
                    result = fleet.positions()
                elif op == "collisions":
                    result = fleet.collisions()
                else:
                    raise FleetError(f"unknown request {op!r}")
                conn.send(("ok", result))
            except BaseException as exc:  # noqa: BLE001
                conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        fleet.close()
        with contextlib.suppress(Exception):
            conn.send(("closed", None))
        conn.close()


class ChildFleet:
    """`VirtualFleet` in a child process (same constructor keywords); see the module docstring."""

    def __init__(self, mission, *, ready_timeout_s: float = READY_TIMEOUT_S, **kwargs):
        parent_sock, child_sock = socket.socketpair()
        self._conn = Connection(parent_sock.detach())
        t0 = time.monotonic()
        fd = child_sock.fileno()
        self.process = subprocess.Popen([sys.executable, "-m", "learn_hil.fleet.fleetproc", str(fd), str(os.getpid())],
                                        pass_fds=(fd,), stdin=subprocess.DEVNULL)
        child_sock.close()
        self._closed = False
        try:
            self._conn.send((mission, kwargs))
            if not self._conn.poll(ready_timeout_s):
                raise FleetError(f"the virtual fleet process did not report ready within {ready_timeout_s:g} s")
            try:
                kind, info = self._conn.recv()
            except (EOFError, OSError):
                raise FleetError(f"the virtual fleet process exited during start-up "
                                 f"(exit code {self.process.poll()})") from None
            if kind != "ready":
                raise FleetError(f"the virtual fleet did not start: {info}")
        except BaseException:
            self.close()
            raise
        self.start_s = time.monotonic() - t0
        self.uris: list[str] = info["uris"]
        self.policy_hash = info["policy_hash"]
        self.controller = info["controller"]
        self.pid = info["pid"]

    def _request(self, op: str, *args, **kw):
        if self._closed:
            raise FleetError("the virtual fleet process is closed")
        try:
            self._conn.send((op, args, kw))
            if not self._conn.poll(REQUEST_TIMEOUT_S):
                raise FleetError(f"the virtual fleet process did not answer {op!r} within {REQUEST_TIMEOUT_S:g} s")
            kind, result = self._conn.recv()
        except (EOFError, OSError, BrokenPipeError) as exc:
            raise FleetError(f"the virtual fleet process is gone ({exc})") from None
        if kind != "ok":
            raise FleetError(f"virtual fleet: {op} failed: {result}")
        return result

    def inject(self, drone_index: int, fault: str, **kw: float) -> None:
        self._request("inject", drone_index, fault, **kw)

    def set_param(self, drone_index: int, name: str, value: float) -> None:
        self._request("set_param", drone_index, name, value)

    def status(self) -> dict:
        return self._request("status")

    def positions(self):
        return self._request("positions")

    def collisions(self) -> dict:
        return self._request("collisions")

    def close(self) -> None:
        """Stop the child: ask, then terminate, then kill (each bounded); never leaves it running."""
        if self._closed:
            return
        self._closed = True
        with contextlib.suppress(Exception):
            self._conn.send(("close", (), {}))
        for stop in (None, self.process.terminate, self.process.kill):
            if stop is not None:
                with contextlib.suppress(ProcessLookupError):
                    stop()
            try:
                self.process.wait(CLOSE_TIMEOUT_S)
                break
            except subprocess.TimeoutExpired:
                continue
        with contextlib.suppress(Exception):
            self._conn.close()

    def __enter__(self) -> ChildFleet:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _main(argv: list[str]) -> None:  # pragma: no cover - the child's entry point
    fd, parent_pid = int(argv[0]), int(argv[1])
    _child_main(Connection(fd), parent_pid)


if __name__ == "__main__":  # pragma: no cover
    _main(sys.argv[1:])
