"""Number and unit formatting shared by the experiments, the fidelity scores and the report.

A bottom-layer utility: standard library only, imports nothing from ``ppr``.
"""

from __future__ import annotations

import math
from typing import Iterable, Sequence

__all__ = ["NEVER", "fmt", "markdown_table", "settling_text", "with_unit"]

#: How a settling time is written when the run ends before the response settles.
NEVER = "never"


def fmt(value: float, digits: int = 3, scale: float = 1.0, nan: str = NEVER) -> str:
    """``value * scale`` with ``digits`` decimals; ``nan`` (default "never") for NaN.

    Parameters
    ----------
    value : float
        The number (NaN where there is none, e.g. a step that never settles).
    digits : int
        Decimals.
    scale : float
        Factor applied before printing (e.g. 1e3 for mm to um).
    nan : str
        Text for NaN.
    """
    if value != value:  # NaN
        return nan
    return f"{value * scale:.{digits}f}"


def settling_text(seconds: float, duration: float | None = None, digits: int = 3) -> str:
    """A settling time in s, or "never" (with the run length ``duration``, s, when given)
    when it is NaN or infinite: a step that never settles is never shown as a time."""
    if not math.isfinite(seconds):
        return NEVER if duration is None else f"{NEVER} (within the {duration:g} s run)"
    return f"{seconds:.{digits}f} s"


def with_unit(value: float | str, unit: str, digits: int = 4) -> str:
    """A value for a sentence: a number with ``unit`` appended; a text with ``unit`` appended
    only when it is bare numbers (a text with words carries its own units)."""
    if isinstance(value, str):
        if any(ch.isalpha() for ch in value) or unit in ("", "-"):
            return value
        return f"{value} {unit}"
    if value != value:  # NaN: no value to put a unit on
        return NEVER
    return f"{value:.{digits}g}" if unit in ("", "-") else f"{value:.{digits}g} {unit}"


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A GitHub-flavoured markdown table (a ``|`` inside a cell is escaped as ``\\|``)."""
    def cell(c: object) -> str:
        return str(c).replace("|", "\\|")

    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        lines.append("| " + " | ".join(cell(c) for c in row) + " |")
    return "\n".join(lines)
