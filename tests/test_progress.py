"""ppr.progress: plain lines when not on a terminal, tqdm bars counting a section's sub-steps."""

from __future__ import annotations

import io
import re

import pytest

from ppr.progress import Sections, announce, make_progress, track


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_plain_lines_when_the_stream_is_not_a_terminal():
    stream = io.StringIO()
    sections = Sections(2, stream=stream)
    with sections.section("first"):
        assert list(track(range(3), 3)) == [0, 1, 2]
    with sections.section("second"):
        pass
    lines = stream.getvalue().splitlines()
    assert lines[0] == "[1/2] first ..." and lines[2] == "[2/2] second ..."
    assert re.fullmatch(r"\[1/2\] first: done in \d+\.\d s", lines[1]), lines[1]
    assert re.fullmatch(r"\[2/2\] second: done in \d+\.\d s", lines[3]), lines[3]
    assert len(lines) == 4  # no bar, no sub-step lines
    assert [title for title, _ in sections.seconds] == ["first", "second"]


def test_a_callable_receives_the_lines_and_a_failure_is_reported():
    seen: list[str] = []
    sections = Sections(1, seen.append, stream=Terminal())
    with pytest.raises(KeyError):
        with sections.section("broken"):
            raise KeyError("x")
    assert seen[0] == "[1/1] broken ..."
    assert seen[1].startswith("[1/1] broken: stopped after ")


def test_false_is_silent_even_on_a_terminal():
    stream = Terminal()
    with Sections(1, False, stream=stream).section("quiet"):
        list(track(range(5), 5))
    assert stream.getvalue() == ""


def test_a_terminal_gets_a_bar_with_the_name_and_the_announced_total():
    stream = Terminal()
    with Sections(1, stream=stream).section("scoring"):
        announce(10)
        for total in (4, 6):  # the announced sub-steps arrive in two loops
            list(track(range(total), total))
    text = stream.getvalue()
    assert "[1/1] scoring: " in text
    assert "/10 [" in text and "<" in text  # the count and tqdm's elapsed<remaining estimate
    assert "/14" not in text and "/20" not in text
    assert re.search(r"\[1/1\] scoring: done in \d+\.\d s \(10/10\)", text), text


def test_unannounced_loops_add_up_and_track_is_transparent_outside_a_section():
    assert list(track(iter("abc"), 3)) == ["a", "b", "c"]
    announce(5)  # no section: nothing to tell
    stream = Terminal()
    with Sections(1, stream=stream).section("steps"):
        list(track(range(2), 2))
        list(track(range(3), 3))
    assert re.search(r"steps: done in \d+\.\d s \(5/5\)", stream.getvalue())


def test_make_progress_passes_a_callable_through_and_false_turns_it_off():
    def f(done: int, total: int) -> None:
        pass

    assert make_progress(f, 10) is f
    assert make_progress(False, 10) is None


def test_a_terminal_of_zero_width_gets_plain_lines_not_blank_ones(monkeypatch):
    """COLUMNS=0 (issue 20: ``reproduce`` printed 12 blank lines there)."""
    monkeypatch.setenv("COLUMNS", "0")
    stream = Terminal()
    sections = Sections(1, stream=stream)
    with sections.section("steps"):
        list(track(range(3), 3))
    lines = stream.getvalue().splitlines()
    assert lines[0] == "[1/1] steps ..." and len(lines) == 2, lines
    assert all(line.strip() for line in lines)
    assert make_progress(None, 10, stream=stream) is None


def test_a_pseudo_terminal_of_zero_width_gets_plain_lines(monkeypatch):
    pty = pytest.importorskip("pty")
    monkeypatch.delenv("COLUMNS", raising=False)
    import fcntl
    import os
    import struct
    import termios

    from ppr.progress import is_terminal

    master, slave = pty.openpty()
    try:
        with os.fdopen(slave, "w") as stream:
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
            assert is_terminal(stream)
            fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 0, 0, 0, 0))
            assert not is_terminal(stream)
            with Sections(1, stream=stream).section("zero"):
                list(track(range(2), 2))
            stream.flush()
            os.set_blocking(master, False)
            text = os.read(master, 65536).decode()
        lines = text.splitlines()
        assert lines and all(line.strip() for line in lines), repr(text)
        assert lines[0] == "[1/1] zero ..."
    finally:
        os.close(master)


def test_lines_every_few_seconds_when_not_a_terminal():
    stream = io.StringIO()
    every_call = make_progress(None, 4, lines_every=0.0, label="job: ", stream=stream)
    for done in (1, 2, 4):
        every_call(done, 4)
    lines = stream.getvalue().splitlines()
    assert [line.split(" (")[0] for line in lines] == ["job: 1/4 trials", "job: 2/4 trials", "job: 4/4 trials"]
    assert re.fullmatch(r"job: 4/4 trials \(100 %\), \d+ s", lines[-1])
    for line in lines[:-1]:  # before the end: the time left at the rate so far
        assert re.fullmatch(r"job: \d/4 trials \(\d+ %\), \d+ s, about \d+ s left", line), line


def test_the_time_left_is_the_rate_so_far(monkeypatch):
    import types

    now = [100.0]
    monkeypatch.setattr("ppr.progress.time", types.SimpleNamespace(perf_counter=lambda: now[0]))
    stream = io.StringIO()
    lines = make_progress(None, 5, lines_every=0.0, stream=stream)
    now[0] = 110.0
    lines(1, 5)  # 1 of 5 in 10 s: 40 s for the 4 left
    assert stream.getvalue() == "1/5 trials (20 %), 10 s, about 40 s left\n"
    stream = io.StringIO()
    rare = make_progress(None, 4, lines_every=3600.0, stream=stream)
    for done in (1, 2, 3, 4, 4):
        rare(done, 4)
    assert stream.getvalue().splitlines() == [stream.getvalue().splitlines()[0]]  # the end only
    assert stream.getvalue().startswith("4/4 trials (100 %)")
    assert make_progress(None, 4, stream=io.StringIO()) is None  # no lines unless asked
