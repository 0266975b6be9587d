"""CRTP-over-UDP endpoints for a set of virtual drones, served by ONE protocol thread.

Each drone has its own bound UDP socket (cflib connects its socket to it, so replies must come
from that address). The thread reads every pending datagram of every socket first, answers
them, and only then drains log data, so replies always go out before log traffic (log data
yields). Scan probes (the null packet `FF`) are answered to the prober only and never make
the prober the session client. Socket buffers are large so bursts are not dropped.
"""

from __future__ import annotations

import logging
import selectors
import socket
import threading
import time

from learn_hil.errors import FleetError
from learn_hil.vcf import crtp
from learn_hil.vcf.drone import VirtualDrone

log = logging.getLogger(__name__)
SOCKET_BUFFER_BYTES = 4 * 1024 * 1024
_LOG_BURST = 64  # log packets sent per drone before the thread looks at input again


class CrtpServer:
    def __init__(self, drones: list[VirtualDrone], ports: list[int], host: str = "127.0.0.1"):
        self.drones = drones
        self.host = host
        self.sockets: list[socket.socket] = []
        self.clients: list[tuple[str, int] | None] = [None] * len(drones)
        self.errors = 0
        self.rx_datagrams = 0
        self._sel = selectors.DefaultSelector()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._wake_pending = False
        self._stop = threading.Event()
        try:
            for i, port in enumerate(ports):
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                for opt in (socket.SO_RCVBUF, socket.SO_SNDBUF):
                    s.setsockopt(socket.SOL_SOCKET, opt, SOCKET_BUFFER_BYTES)
                s.bind((host, port))
                s.setblocking(False)
                self.sockets.append(s)
                self._sel.register(s, selectors.EVENT_READ, i)
        except OSError as exc:
            self.close()
            raise FleetError(f"cannot bind UDP {host}:{port} for drone {i}: {exc} "
                             "(another fleet running? choose --base-port)") from exc
        self._sel.register(self._wake_r, selectors.EVENT_READ, -1)
        for d in drones:
            d.notify = self.wake
        self._thread = threading.Thread(target=self._run, name="vcf-crtp", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def wake(self) -> None:
        """Called from any thread after queueing output."""
        if not self._wake_pending:
            self._wake_pending = True
            try:
                self._wake_w.send(b"x")
            except (BlockingIOError, OSError):
                pass

    def close(self) -> None:
        self._stop.set()
        self.wake()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        for s in self.sockets:
            s.close()
        self._wake_r.close()
        self._wake_w.close()
        self._sel.close()

    # --- the protocol thread -------------------------------------------------------------------
    def _run(self) -> None:
        timeout: float | None = 0.05
        while not self._stop.is_set():
            try:
                events = self._sel.select(timeout)
            except (OSError, ValueError):
                break
            for key, _ in events:
                i = key.data
                if i < 0:
                    try:
                        while self._wake_r.recv(4096):
                            pass
                    except (BlockingIOError, OSError):
                        pass
                    self._wake_pending = False  # after draining: a later wake sends a new byte
                    continue
                self._read_all(i)
            timeout = self._flush()

    def _read_all(self, i: int) -> None:
        s, drone = self.sockets[i], self.drones[i]
        for _ in range(256):
            try:
                data, addr = s.recvfrom(2048)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # e.g. ICMP errors surfacing as ECONNREFUSED on a UDP socket
                continue
            self.rx_datagrams += 1
            try:
                if crtp.is_null(data) and len(data) == 1:
                    if not drone.faults.silent:
                        s.sendto(b"\xff", addr)  # scan probe: answer the prober only
                    continue
                pk = crtp.decode(data)
                if pk is None:
                    continue
                self.clients[i] = addr
                drone.handle(pk)
                self._send_replies(i)
            except Exception:  # never let one datagram kill the server
                self.errors += 1
                log.exception("%s: error handling datagram %s", drone.name, data[:32].hex())

    def _send_replies(self, i: int) -> float | None:
        drone, addr = self.drones[i], self.clients[i]
        q = drone.replies
        now = time.monotonic()
        while q:
            due, data = q[0]
            if due > now:
                return due
            q.popleft()
            if addr is not None:
                try:
                    self.sockets[i].sendto(data, addr)
                except OSError:
                    pass
        return None

    def _flush(self) -> float:
        """Send due replies, then due log data; returns the select timeout until the next due item."""
        next_due: float | None = None
        for i in range(len(self.drones)):
            d = self._send_replies(i)
            if d is not None:
                next_due = d if next_due is None else min(next_due, d)
        now = time.monotonic()
        for i, drone in enumerate(self.drones):
            q, addr = drone.log_out, self.clients[i]
            for _ in range(_LOG_BURST):
                if not q:
                    break
                due, data = q[0]
                if due > now:
                    next_due = due if next_due is None else min(next_due, due)
                    break
                q.popleft()
                if addr is not None:
                    try:
                        self.sockets[i].sendto(data, addr)
                        drone.log_sent += 1
                    except OSError:
                        drone.log_dropped += 1
            else:
                if q:
                    next_due = now
        if next_due is None:
            return 0.05
        return max(0.0, min(0.05, next_due - time.monotonic()))
