"""Small cflib client helpers with timeouts around every wait (cflib's have none over UDP).

Used by the vcf tests and handy for scripts: `connect(uri)` returns a fully connected
`cflib.crazyflie.Crazyflie` or raises `LinkTimeout`.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from learn_hil.errors import FleetError, LinkTimeout


def connect(uri: str, *, cache_dir: str | Path | None = None, timeout_s: float = 5.0,
            wait_params: bool = True):
    """Open a link and wait for `connected` (and `fully_connected`) with a timeout."""
    import cflib.crtp
    from cflib.crazyflie import Crazyflie

    cflib.crtp.init_drivers()
    cache = str(cache_dir) if cache_dir is not None else None
    cf = Crazyflie(ro_cache=None, rw_cache=cache)
    connected, fully, failed = threading.Event(), threading.Event(), []
    cf.connected.add_callback(lambda _u: connected.set())
    cf.fully_connected.add_callback(lambda _u: fully.set())
    cf.connection_failed.add_callback(lambda _u, msg: (failed.append(msg), connected.set(), fully.set()))
    t0 = time.perf_counter()
    cf.open_link(uri)
    ok = connected.wait(timeout_s)
    cf.connect_time_s = time.perf_counter() - t0
    if ok and wait_params:
        ok = fully.wait(max(0.0, timeout_s - cf.connect_time_s))
    cf.fully_connected_time_s = time.perf_counter() - t0
    if failed:
        close(cf)
        raise FleetError(f"{uri}: connection failed: {failed[0]}")
    if not ok:
        close(cf)
        raise LinkTimeout(f"{uri}: no connection within {timeout_s} s")
    return cf


def close(cf, timeout_s: float = 3.0) -> None:
    """close_link in a thread joined with a timeout."""
    t = threading.Thread(target=cf.close_link, daemon=True)
    t.start()
    t.join(timeout_s)


def set_param(cf, name: str, value, timeout_s: float = 2.0) -> str:
    """set_value and wait for the echoed value (the update callback)."""
    group, pname = name.split(".")
    got = threading.Event()
    holder: list[str] = []

    def cb(_name, val):
        holder.append(val)
        got.set()

    cf.param.add_update_callback(group=group, name=pname, cb=cb)
    try:
        cf.param.set_value(name, value)
        if not got.wait(timeout_s):
            raise LinkTimeout(f"param {name}: no echo within {timeout_s} s")
    finally:
        cf.param.remove_update_callback(group=group, name=pname, cb=cb)
    return holder[-1]


def upload_trajectory(cf, data: bytes, *, timeout_s: float = 5.0, verify: bool = True) -> bool:
    """Write `data` to trajectory memory at 0 (24-byte chunks) and read it back."""
    from cflib.crazyflie.mem import MemoryElement

    mems = cf.mem.get_mems(MemoryElement.TYPE_TRAJ)
    if not mems:
        raise FleetError("the drone has no trajectory memory")
    mem = mems[0]
    done, ok = threading.Event(), []
    cf.mem.mem_write_cb.add_callback(lambda m, a: (ok.append(True), done.set()))
    cf.mem.mem_write_failed_cb.add_callback(lambda m, a: (ok.append(False), done.set()))
    cf.mem.write(mem, 0, data, flush_queue=True)
    if not done.wait(timeout_s):
        raise LinkTimeout(f"trajectory upload of {len(data)} bytes did not finish in {timeout_s} s")
    if not ok[-1]:
        return False
    if not verify:
        return True
    return read_memory(cf, mem, 0, len(data), timeout_s=timeout_s) == bytes(data)


def read_memory(cf, mem, addr: int, n: int, *, timeout_s: float = 5.0) -> bytes | None:
    """Read `n` bytes (None when the read failed)."""
    got, out = threading.Event(), []
    cf.mem.mem_read_cb.add_callback(lambda m, a, d: (out.append(bytes(d)), got.set()))
    cf.mem.mem_read_failed_cb.add_callback(lambda m, a, d: (out.append(None), got.set()))
    cf.mem.read(mem, addr, n)
    if not got.wait(timeout_s):
        raise LinkTimeout(f"memory read of {n} bytes at {addr} did not finish in {timeout_s} s")
    return out[-1]
