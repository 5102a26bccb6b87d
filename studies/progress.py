"""A small text progress bar for long runs (stderr, no dependency).

Library code reports progress through a plain callback ``progress(done, total)``; the command line
hands it one of these, so no library module prints.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["ProgressBar"]


class ProgressBar:
    """``ProgressBar("build")(done, total)`` draws ``build [#####.....] 512/1024 40.1/s ETA 12s``.

    Redraws at most every ``interval`` seconds (and always at the end); on a stream that is not a
    terminal it writes a plain line every ``interval * 20`` seconds instead of redrawing.
    """

    def __init__(self, label: str, stream: TextIO | None = None, width: int = 30, interval: float = 0.2) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.interval = interval
        self.t0 = time.perf_counter()
        self._last = -1.0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._done0: int | None = None

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if self._done0 is None:
            self._done0 = done  # work resumed from a journal does not count towards the rate
        finished = done >= total
        gap = self.interval if self._tty else self.interval * 20
        if not finished and now - self._last < gap:
            return
        self._last = now
        elapsed = now - self.t0
        rate = (done - self._done0) / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("inf")
        frac = done / total if total else 1.0
        fill = int(round(frac * self.width))
        bar = "#" * fill + "." * (self.width - fill)
        eta_s = "--" if eta == float("inf") else f"{eta:.0f}s"
        line = f"{self.label} [{bar}] {done}/{total} {rate:.1f}/s ETA {eta_s} ({elapsed:.0f}s)"
        if self._tty:
            self.stream.write("\r" + line + ("\n" if finished else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
