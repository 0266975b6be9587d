"""Links to drones through cflib, with a deadline around every wait.

cflib over UDP never resends and its sync helpers have no timeouts (one lost reply hangs
`SyncCrazyflie.open_link()` or `write_data_sync()` forever). So we never call them: every request
is sent through cflib's asynchronous API and completed by our own `threading.Event` with a
deadline. A link that misses one is closed and reported as `LinkTimeout` naming the drone, the
URI and the step.

`connect_all` opens every link in parallel and shares one persistent TOC cache folder, so a
second connect to drones with the same firmware skips the TOC download (cflib keys the cache by
the TOC's CRC). If any drone fails, every link is closed and the first error is raised (the
cflib swarm helpers' rule).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from learn_hil.errors import FleetError, LinkTimeout

DEFAULT_TOC_CACHE = Path(os.environ.get("LEARN_HIL_TOC_CACHE", Path.home() / ".cache" / "learn-hil" / "toc"))
TRAJECTORY_MEMORY_TYPE = 0x12

_drivers_lock = threading.Lock()
_drivers_ready = False


def init_drivers() -> None:
    """`cflib.crtp.init_drivers()` once per process (without it no URI matches a driver)."""
    global _drivers_ready
    with _drivers_lock:
        if not _drivers_ready:
            import cflib.crtp

            cflib.crtp.init_drivers()
            _drivers_ready = True


class DroneLink:
    """One drone's cflib `Crazyflie`, with deadline-bounded helpers.

    `last_rx_s` (time.monotonic of the latest packet from the drone) feeds the link watchdog:
    after `connected`, cflib pings every 100 ms, so a silent link is a lost drone.
    """

    def __init__(self, uri: str, *, name: str = "", drone_id: int = 0,
                 cache_dir: str | Path | None = DEFAULT_TOC_CACHE):
        from cflib.crazyflie import Crazyflie

        init_drivers()
        self.uri = uri
        self.name = name or uri
        self.drone_id = drone_id
        cache = None
        if cache_dir is not None:
            Path(cache_dir).mkdir(parents=True, exist_ok=True)
            cache = str(cache_dir)
        self.cf = Crazyflie(rw_cache=cache)
        self.last_rx_s = 0.0
        self.rx_packets = 0
        self.lost = threading.Event()
        self.lost_reason = ""
        self.connect_s: float | None = None
        self._connected = threading.Event()
        self._fully = threading.Event()
        self._failed = threading.Event()
        self._fail_msg = ""
        self._open = False
        cf = self.cf
        cf.packet_received.add_callback(self._on_packet)
        cf.connected.add_callback(lambda _uri: self._connected.set())
        cf.fully_connected.add_callback(lambda _uri: self._fully.set())
        cf.connection_failed.add_callback(self._on_failed)
        cf.connection_lost.add_callback(self._on_lost)

    # -- callbacks (cflib threads) ---------------------------------------------------------
    def _on_packet(self, _pk) -> None:
        self.last_rx_s = time.monotonic()
        self.rx_packets += 1

    def _on_failed(self, _uri, msg) -> None:
        self._fail_msg = str(msg).splitlines()[0] if msg else "link failed"
        self._failed.set()

    def _on_lost(self, _uri, msg) -> None:
        self.lost_reason = str(msg).splitlines()[0] if msg else "connection lost"
        self.lost.set()

    # -- connection --------------------------------------------------------------------------
    def _wait(self, event: threading.Event, deadline: float, step: str) -> None:
        while not event.wait(timeout=min(0.05, max(0.0, deadline - time.monotonic()))):
            if self._failed.is_set():
                raise FleetError(f"{self.name} ({self.uri}): connection failed during {step}: {self._fail_msg}")
            if time.monotonic() >= deadline:
                raise LinkTimeout(f"{self.name} ({self.uri}): no answer within the connect timeout "
                                  f"during {step}")

    def open(self, timeout_s: float) -> float:
        """Open the link and wait for the TOCs and the full param sweep; returns seconds taken."""
        t0 = time.monotonic()
        deadline = t0 + timeout_s
        self._open = True
        try:
            self.cf.open_link(self.uri)
            self._wait(self._connected, deadline, "the TOC download")
            self._wait(self._fully, deadline, "the parameter value sweep")
        except BaseException:
            self.close()
            raise
        self.last_rx_s = time.monotonic()
        self.connect_s = time.monotonic() - t0
        return self.connect_s

    def close(self) -> None:
        """Close the link (never raises, never blocks for long)."""
        if not self._open:
            return
        self._open = False
        try:
            self.cf.close_link()
        except Exception:  # noqa: BLE001 - closing a broken link must not mask the real error
            pass

    @property
    def is_open(self) -> bool:
        return self._open and self.cf.link is not None

    # -- params ------------------------------------------------------------------------------
    def has_param(self, name: str) -> bool:
        return self.cf.param.toc.get_element_by_complete_name(name) is not None

    def get_param(self, name: str) -> str:
        """The value cflib read during the connect sweep (or the latest echo)."""
        group, short = name.split(".", 1)
        try:
            return self.cf.param.values[group][short]
        except KeyError as exc:
            raise FleetError(f"{self.name}: parameter {name} does not exist on the drone") from exc

    def set_param(self, name: str, value: float | int, timeout_s: float) -> str:
        """Write a param and wait for the drone's echo; returns the echoed value as cflib keeps it."""
        if not self.has_param(name):
            raise FleetError(f"{self.name}: parameter {name} does not exist on the drone")
        group, short = name.split(".", 1)
        done = threading.Event()
        got: list[str] = []

        def on_update(_name, value_s):
            got.append(value_s)
            done.set()

        self.cf.param.add_update_callback(group=group, name=short, cb=on_update)
        try:
            self.cf.param.set_value(name, value)
            if not done.wait(timeout_s):
                raise LinkTimeout(f"{self.name} ({self.uri}): no echo for param {name} within {timeout_s:g} s")
        finally:
            self.cf.param.remove_update_callback(group=group, name=short, cb=on_update)
        return got[-1]

    # -- log TOC -----------------------------------------------------------------------------
    def log_toc_names(self) -> dict[str, str]:
        """Every log variable the drone offers: full name -> cflib type name."""
        toc = self.cf.log.toc.toc
        return {f"{g}.{n}": el.ctype for g, names in toc.items() for n, el in names.items()}

    # -- memory ------------------------------------------------------------------------------
    def trajectory_memory(self):
        mems = self.cf.mem.get_mems(TRAJECTORY_MEMORY_TYPE)
        if not mems:
            raise FleetError(f"{self.name}: the drone has no trajectory memory (type 0x12)")
        return mems[0]

    def _await_memory(self, done: threading.Event, failed: threading.Event, timeout_s: float, what: str) -> None:
        """Wait for a memory ack (`done`) or refusal (`failed`), at most `timeout_s` or until the link closes."""
        deadline = time.monotonic() + timeout_s
        while not done.wait(0.02):
            if failed.is_set():
                raise FleetError(f"{self.name}: the drone refused the trajectory memory {what}")
            if time.monotonic() > deadline or not self.is_open:
                raise LinkTimeout(f"{self.name} ({self.uri}): trajectory memory {what} not answered "
                                  f"within {timeout_s:g} s")

    def write_memory(self, mem, addr: int, data: bytes, timeout_s: float) -> None:
        done, failed = threading.Event(), threading.Event()

        def ok(m, a):
            if m.id == mem.id:
                done.set()

        def bad(m, a):
            if m.id == mem.id:
                failed.set()

        self.cf.mem.mem_write_cb.add_callback(ok)
        self.cf.mem.mem_write_failed_cb.add_callback(bad)
        try:
            self.cf.mem.write(mem, addr, bytes(data), flush_queue=True)
            self._await_memory(done, failed, timeout_s, f"write of {len(data)} B at {addr}")
        finally:
            self.cf.mem.mem_write_cb.remove_callback(ok)
            self.cf.mem.mem_write_failed_cb.remove_callback(bad)

    def read_memory(self, mem, addr: int, length: int, timeout_s: float) -> bytes:
        done, failed = threading.Event(), threading.Event()
        out: list[bytes] = []

        def ok(m, a, data):
            if m.id == mem.id:
                out.append(bytes(data))
                done.set()

        def bad(m, a, data):
            if m.id == mem.id:
                failed.set()

        self.cf.mem.mem_read_cb.add_callback(ok)
        self.cf.mem.mem_read_failed_cb.add_callback(bad)
        try:
            if not self.cf.mem.read(mem, addr, length):
                raise FleetError(f"{self.name}: a trajectory memory read is already in flight")
            self._await_memory(done, failed, timeout_s, f"read of {length} B at {addr}")
        finally:
            self.cf.mem.mem_read_cb.remove_callback(ok)
            self.cf.mem.mem_read_failed_cb.remove_callback(bad)
        return out[0]


def run_parallel(links: Sequence[DroneLink], fn, *, timeout_s: float, what: str) -> list:
    """Run `fn(link)` for every link in its own thread; the first error is re-raised.

    Every thread is joined against one deadline (`timeout_s` plus a small grace), so a wait
    inside `fn` that forgot its own deadline still cannot hang the caller.
    """
    results: list = [None] * len(links)
    errors: list[tuple[int, BaseException]] = []

    def worker(i: int, link: DroneLink) -> None:
        try:
            results[i] = fn(link)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the caller
            errors.append((i, exc))

    threads = [threading.Thread(target=worker, args=(i, link), daemon=True, name=f"{what}-{link.name}")
               for i, link in enumerate(links)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + timeout_s + 1.0
    for i, t in enumerate(threads):
        t.join(max(0.0, deadline - time.monotonic()))
        if t.is_alive():
            errors.append((i, LinkTimeout(f"{links[i].name} ({links[i].uri}): {what} did not finish "
                                          f"within {timeout_s:g} s")))
    if errors:
        errors.sort(key=lambda e: e[0])
        raise errors[0][1]
    return results


def connect_all(uris: Sequence[str], *, names: Sequence[str] | None = None,
                ids: Sequence[int] | None = None, timeout_s: float = 10.0,
                cache_dir: str | Path | None = DEFAULT_TOC_CACHE) -> list[DroneLink]:
    """Open every link in parallel; on any failure close them all and raise the first error."""
    names = list(names) if names is not None else list(uris)
    ids = list(ids) if ids is not None else list(range(len(uris)))
    links = [DroneLink(u, name=n, drone_id=i, cache_dir=cache_dir) for u, n, i in zip(uris, names, ids, strict=True)]
    try:
        run_parallel(links, lambda link: link.open(timeout_s), timeout_s=timeout_s, what="connect")
    except BaseException:
        close_all(links)
        raise
    return links


def close_all(links: Sequence[DroneLink]) -> None:
    """Close every link in parallel (cflib's close joins a thread for up to 1 s each)."""
    threads = [threading.Thread(target=link.close, daemon=True) for link in links]
    for t in threads:
        t.start()
    for t in threads:
        t.join(3.0)
