"""ppr.formatting: the one place of the number/unit helpers, importing nothing from ppr."""

from __future__ import annotations

import math

from ppr.formatting import fmt, markdown_table, settling_text, with_unit


def test_fmt_and_settling_never_show_a_time_for_nan():
    assert fmt(math.nan) == "never"
    assert fmt(0.0012, 2, 1e3) == "1.20"
    assert settling_text(math.nan, 3.5) == "never (within the 3.5 s run)"
    assert settling_text(0.3521) == "0.352 s"


def test_with_unit_never_appends_a_unit_to_a_text_that_carries_its_own():
    assert with_unit("worst settling 0.35 s, overshoot 1.13 um", "s, um") == \
        "worst settling 0.35 s, overshoot 1.13 um"
    assert with_unit("38.4 / 29.8", "N m/rad") == "38.4 / 29.8 N m/rad"
    assert with_unit(1.25, "um") == "1.25 um"
    assert with_unit(math.nan, "s") == "never"


def test_markdown_table_escapes_pipes():
    assert markdown_table(["a"], [("|e|",)]).splitlines()[-1] == "| \\|e\\| |"
