"""Live progress while flying: one line per drone (phase, position error, battery, link)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Prints at most every `interval_s`; redraws in place on a terminal, else appends lines."""

    def __init__(self, enabled: bool = True, *, stream: TextIO | None = None, interval_s: float = 0.5):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.interval_s = interval_s
        self._last = 0.0
        self._drawn = 0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def message(self, text: str) -> None:
        if self.enabled:
            self._drawn = 0
            print(text, file=self.stream, flush=True)

    def update(self, t_s: float, states, *, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < (self.interval_s if self._tty else 2.0):
            return
        self._last = now
        lines = [f"t={t_s:6.1f}s"]
        for s in states:
            err = "  -  " if s.track_err_m != s.track_err_m else f"{s.track_err_m:5.2f}"
            vbat = "  -  " if s.battery_v != s.battery_v else f"{s.battery_v:4.2f}V"
            age = now - s.link.last_rx_s if s.link.last_rx_s else float("inf")
            link = "LOST" if s.status == "lost" else ("ok" if age < 0.5 else f"{age:.1f}s")
            lines.append(f"  {s.name:>6} {s.phase:<10} err {err} m  bat {vbat}  link {link}")
        if self._tty:
            if self._drawn:
                self.stream.write(f"\x1b[{self._drawn}F\x1b[J")
            self.stream.write("\n".join(lines) + "\n")
            self._drawn = len(lines)
        else:
            self.stream.write(" | ".join(x.strip() for x in lines) + "\n")
        self.stream.flush()
