"""Progress of long jobs on stderr: a tqdm bar on a terminal, plain lines when not.

Two kinds of job report here:

* a sweep, over its trials: :func:`make_progress` (when stderr is not a terminal, a line
  every few seconds if asked, for jobs of minutes such as ``ppr compare``);
* a job made of named sections, such as ``ppr reproduce``: :class:`Sections`. On a terminal
  each section gets a bar with its name; the loops inside it report their sub-steps through
  :func:`track` (and may :func:`announce` them up front), which gives the bar its count and
  its time estimate. When stderr is not a terminal, a section writes one line when it starts
  and one, with its seconds, when it ends.

A terminal of zero width (a pseudo-terminal whose size was never set, or ``COLUMNS=0``)
counts as no terminal (:func:`is_terminal`): a bar there draws only blank lines.

:func:`track` and :func:`announce` do nothing outside a section, so library code may call
them freely.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import sys
import threading
import time
from typing import IO, Any, Callable, Iterable, Iterator, TypeVar

from tqdm import tqdm

__all__ = ["make_progress", "is_terminal", "Sections", "track", "announce"]

T = TypeVar("T")

#: Bar of a section with sub-steps, and of one without (name and elapsed time only).
_COUNTED = "{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}]"
_UNCOUNTED = "{desc}: {elapsed}"


def is_terminal(stream: IO[str]) -> bool:
    """Whether ``stream`` is a terminal a bar can be drawn on: ``isatty()``, and neither its
    width nor ``COLUMNS`` (when set) is 0."""
    try:
        if not stream.isatty():
            return False
    except (AttributeError, ValueError):  # no isatty, or closed
        return False
    if os.environ.get("COLUMNS", "").strip() == "0":
        return False
    try:
        return os.get_terminal_size(stream.fileno()).columns > 0
    except (AttributeError, ValueError, OSError):  # a terminal-like stream of unknown size
        return True


class _TrialLines:
    """``f(done, total)`` writing a plain line at most every ``every`` seconds, and at the end."""

    def __init__(self, unit: str, stream: IO[str], every: float, label: str) -> None:
        self.unit, self.stream, self.every, self.label = unit, stream, every, label
        self.start = self.last = time.perf_counter()
        self.finished = False

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        end = done >= total
        if self.finished or (not end and now - self.last < self.every):
            return
        self.last, self.finished = now, end
        share = 100.0 * done / total if total else 100.0
        elapsed = now - self.start
        # the time left at the rate so far, once there is a rate (none at the end)
        eta = f", about {elapsed * (total - done) / done:.0f} s left" if 0 < done < total else ""
        print(f"{self.label}{done}/{total} {self.unit} ({share:.0f} %), {elapsed:.0f} s{eta}",
              file=self.stream, flush=True)


class _TrialBar:
    """``f(done, total)`` drawing a tqdm bar."""

    def __init__(self, total: int, unit: str, stream: IO[str]) -> None:
        self.bar = tqdm(total=total, unit=f" {unit}", file=stream, unit_scale=True)

    def __call__(self, done: int, total: int) -> None:
        self.bar.update(done - self.bar.n)
        if done >= total:
            self.bar.close()

    def close(self) -> None:
        self.bar.close()


def make_progress(progress: Any, total: int, unit: str = "trials", *, lines_every: float | None = None,
                  label: str = "", stream: IO[str] | None = None) -> Callable[[int, int], None] | None:
    """``progress``: None (a bar when stderr is a terminal; else, with ``lines_every``, a line
    ``label done/total unit (share %), seconds, about N s left`` at most every ``lines_every``
    s, and one without the time left at the end, else nothing), True / False, or a callable ``f(done, total)`` called after each
    chunk. ``stream``: where bars and lines go, default ``sys.stderr``."""
    if callable(progress) and not isinstance(progress, bool):
        return progress
    stream = sys.stderr if stream is None else stream
    if progress is None:
        if is_terminal(stream):
            progress = True
        elif lines_every is not None:
            return _TrialLines(unit, stream, lines_every, label)
    return _TrialBar(total, unit, stream) if progress else None


class _SectionBar:
    """The bar of the running section; sub-steps may be reported from any thread."""

    def __init__(self, desc: str, stream: IO[str]) -> None:
        self.bar = tqdm(desc=desc, total=None, file=stream, bar_format=_UNCOUNTED, dynamic_ncols=True)
        self.announced = 0
        self.lock = threading.Lock()

    def add(self, total: int, announcing: bool = False) -> None:
        with self.lock:
            if announcing:
                self.announced += total
                new = total
            else:  # the announced sub-steps arriving
                covered = min(total, self.announced)
                self.announced -= covered
                new = total - covered
            if new:
                self.bar.total = (self.bar.total or 0) + new
                self.bar.bar_format = _COUNTED
                self.bar.refresh()

    def advance(self) -> None:
        with self.lock:
            self.bar.update(1)

    def close(self, seconds: float, outcome: str) -> None:
        counted = f" ({self.bar.n}/{self.bar.total})" if self.bar.total else ""
        self.bar.bar_format = f"{{desc}}: {outcome} {seconds:.1f} s{counted}"
        self.bar.close()


_ACTIVE: contextvars.ContextVar[_SectionBar | None] = contextvars.ContextVar("ppr_section", default=None)


def announce(total: int) -> None:
    """Tell the running section that ``total`` sub-steps will follow (reported by later
    :func:`track` calls), so that its estimate covers them from the start."""
    bar = _ACTIVE.get()
    if bar is not None:
        bar.add(total, announcing=True)


def track(items: Iterable[T], total: int) -> Iterator[T]:
    """Yield ``items`` (``total`` of them), counting each as a sub-step of the running
    section."""
    bar = _ACTIVE.get()
    if bar is None:
        yield from items
        return
    bar.add(total)
    for item in items:
        bar.advance()
        yield item


class Sections:
    """Progress of a job of ``count`` named sections, run one after the other.

    Parameters
    ----------
    count : int
        Number of sections.
    progress : None, bool or callable
        None: a bar per section when ``stream`` is a terminal, else plain lines; True: bars;
        False: nothing; a callable receives the plain lines instead of ``stream``.
    stream : file, optional
        Where bars and lines go; default ``sys.stderr``.
    """

    def __init__(self, count: int, progress: bool | Callable[[str], None] | None = None,
                 stream: IO[str] | None = None) -> None:
        self.count, self.done = count, 0
        #: (title, seconds) of every section finished.
        self.seconds: list[tuple[str, float]] = []
        self.stream = sys.stderr if stream is None else stream
        self.say: Callable[[str], None] | None = None
        self.bars = False
        if callable(progress) and not isinstance(progress, bool):
            self.say = progress
        elif progress is None and not is_terminal(self.stream):
            self.say = self._line
        else:
            self.bars = progress is not False

    def _line(self, line: str) -> None:
        print(line, file=self.stream, flush=True)

    @contextlib.contextmanager
    def section(self, title: str) -> Iterator[None]:
        """Run the body as the next section, titled ``title``."""
        self.done += 1
        name = f"[{self.done}/{self.count}] {title}"
        start = time.perf_counter()
        bar = _SectionBar(name, self.stream) if self.bars else None
        token = _ACTIVE.set(bar)
        if self.say is not None:
            self.say(f"{name} ...")
        outcome = "stopped after"
        try:
            yield
            outcome = "done in"
        finally:
            _ACTIVE.reset(token)
            seconds = time.perf_counter() - start
            self.seconds.append((title, seconds))
            if bar is not None:
                bar.close(seconds, outcome)
            if self.say is not None:
                self.say(f"{name}: {outcome} {seconds:.1f} s")
