"""A dependency-free progress bar on stderr for the longer evaluation steps."""

from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress(total, "label") as bar: ... bar.advance()`` — redraws one line on a
    terminal, prints a line every ``every_s`` seconds otherwise (logs, CI)."""

    def __init__(self, total: int, label: str, stream=None, every_s: float = 5.0,
                 width: int = 30):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.every_s = every_s
        self.width = width
        self.done = 0
        self._start = time.monotonic()
        self._last = -float("inf")
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def advance(self, count: int = 1):
        self.done = min(self.done + count, self.total)
        now = time.monotonic()
        if self._tty or now - self._last >= self.every_s or self.done == self.total:
            self._last = now
            self._draw(now)

    def _draw(self, now: float):
        filled = int(self.width * self.done / self.total)
        bar = "#" * filled + "-" * (self.width - filled)
        line = (f"{self.label} [{bar}] {self.done}/{self.total} "
                f"{now - self._start:5.1f} s")
        end = "" if self._tty and self.done < self.total else "\n"
        self.stream.write(("\r" if self._tty else "") + line + end)
        self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._tty and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()
