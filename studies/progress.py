"""Progress bars for long runs: tqdm on stderr, behind the library's plain ``progress(done, total)`` callback.

Library code reports progress through a callback ``progress(done, total)``; the command line hands
it a :class:`ProgressBar`, so no library module prints or imports tqdm.
"""

from __future__ import annotations

import sys
from typing import TextIO

from tqdm import tqdm

__all__ = ["ProgressBar"]


class ProgressBar:
    """``ProgressBar("build")(done, total)`` draws a tqdm bar ``build:  40%|####      | 512/1024 [00:12<00:18, 40.1it/s]``.

    The bar opens at the first call (work resumed from a journal counts as its initial count, not
    towards the rate) and closes when ``done`` reaches ``total``. ``disable=None`` (the default)
    draws only on a terminal, so logs, pipes and tests stay quiet; ``True``/``False`` force it.
    """

    def __init__(
        self, label: str, stream: TextIO | None = None, disable: bool | None = None, interval: float = 0.2
    ) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.disable = disable
        self.interval = interval
        self._bar: tqdm | None = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = tqdm(
                total=total,
                initial=done,
                desc=self.label,
                file=self.stream,
                disable=self.disable,
                mininterval=self.interval,
                dynamic_ncols=True,
                leave=True,
            )
        bar = self._bar
        if bar.total != total:
            bar.total = total
        if done > bar.n:
            bar.update(done - bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        """Close the bar (it stays on the terminal); the next call opens a new one."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
