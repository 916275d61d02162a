"""Argument checks shared by the identification modules."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidParameter


def _invalid(name: str, value: str, allowed: str, detail: str = "") -> InvalidParameter:
    extra = f" ({detail})" if detail else ""
    return InvalidParameter(
        f"invalid parameter {name} = {value}: must be {allowed}{extra}", name, value, allowed
    )


def _positive(name: str, value: float, allow_zero: bool = False) -> float:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    ok = ok and math.isfinite(float(value)) and (float(value) >= 0 if allow_zero else float(value) > 0)
    if not ok:
        raise _invalid(name, repr(value), "a finite number >= 0" if allow_zero else "a finite number > 0")
    return float(value)
