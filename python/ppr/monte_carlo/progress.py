"""A dependency-free progress bar on stderr (tqdm is not needed)."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable

__all__ = ["make_progress"]


class _Bar:
    def __init__(self, total: int, stream: Any) -> None:
        self.total, self.stream, self.start = total, stream, time.monotonic()
        self._last = -1.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        elapsed = now - self.start
        frac = done / total if total else 1.0
        width = 30
        filled = int(round(frac * width))
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("nan")
        tail = f"{rate:,.0f} trials/s, {elapsed:.0f} s" + (f", ~{eta:.0f} s left" if done < total and rate > 0 else "")
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done:,}/{total:,} trials ({tail})  ")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


def make_progress(progress: Any, total: int) -> Callable[[int, int], None] | None:
    """``progress``: None (a bar when stderr is a terminal), True / False, or a callable
    ``f(done, total)`` called after each chunk."""
    if callable(progress) and not isinstance(progress, bool):
        return progress
    if progress is None:
        progress = sys.stderr.isatty()
    return _Bar(total, sys.stderr) if progress else None
