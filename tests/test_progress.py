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
