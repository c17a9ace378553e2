"""A one-line progress bar on stderr: matches done, failures, elapsed time and an ETA.

Drawn only when the stream is a terminal (``isatty()``), so logs and pipes stay clean. The ETA
is the mean wall time per finished match so far times the matches left (s); the line is
redrawn in place with a carriage return and ended with a newline by :meth:`Progress.close`.
When the stream is not a terminal and ``every`` is set, one plain line is written per ``every``
matches done (and at the last), so a CI log shows life; ``status`` adds a remark to each line
or redraw (``compare --sprt`` gives its current log-likelihood ratio).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

#: Characters of the bar itself.
BAR_WIDTH = 28


def _clock(seconds: float) -> str:
    s = max(0, round(seconds))
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """Progress of ``total`` matches; :meth:`update` after each finished one."""

    def __init__(
        self,
        total: int,
        stream: TextIO | None = None,
        *,
        enabled: bool | None = None,
        clock: Callable[[], float] = time.monotonic,
        every: int | None = None,
        status: Callable[[], str] | None = None,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = enabled if enabled is not None else bool(isatty and isatty())
        self.total = total
        self.done = 0
        self.failed = 0
        self._clock = clock
        self._t0 = clock()
        self._width = 0
        self.every = every if not self.enabled else None
        self.status = status
        if self.enabled and total:
            self._draw()

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += int(failed)
        if self.enabled:
            self._draw()
        elif self.every and (self.done % self.every == 0 or self.done == self.total):
            self.stream.write(f"progress: {self.plain()}\n")
            self.stream.flush()

    def plain(self) -> str:
        """The figures without the bar: matches done, failed, elapsed, and the status."""
        elapsed = _clock(self._clock() - self._t0)
        extra = f", {self.status()}" if self.status is not None else ""
        return f"{self.done}/{self.total} matches, {self.failed} failed, {elapsed} elapsed{extra}"

    def line(self) -> str:
        """The text of the bar now."""
        frac = self.done / self.total if self.total else 1.0
        filled = round(BAR_WIDTH * frac)
        bar = "#" * filled + "." * (BAR_WIDTH - filled)
        elapsed = self._clock() - self._t0
        if self.done == 0:
            eta = "ETA --:--"
        elif self.done >= self.total:
            eta = f"took {_clock(elapsed)}"
        else:
            eta = f"ETA {_clock(elapsed / self.done * (self.total - self.done))}"
        extra = f", {self.status()}" if self.status is not None else ""
        return (
            f"[{bar}] {self.done}/{self.total} matches, {self.failed} failed, "
            f"{_clock(elapsed)} elapsed, {eta}{extra}"
        )

    def _draw(self) -> None:
        text = self.line()
        pad = " " * max(0, self._width - len(text))
        self._width = len(text)
        self.stream.write("\r" + text + pad)
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._width:
            self.stream.write("\n")
            self.stream.flush()
            self._width = 0
