"""The numeric fields of ppr's parameter dataclasses, refused when they hold no number.

Every parameter dataclass (:class:`ppr.Plant`, :class:`ppr.Sensor`, the friction models, the
controllers and compensators) checks itself on construction with :func:`checked`, which
runs the Rust core's range check after one thing the core's conversion cannot see: a value
that is no number in a field annotated ``float`` or ``int``. A string (``"1"``), a bool
(``True``, which the conversion would read as 1.0), None where None is not allowed, a numpy
array of strings: each is an :class:`~ppr.InvalidParameter` naming the field, its value and
the allowed range. The range is the core's: it is asked for it (the field set to NaN, or to
-1 for an integer field), never written down a second time here.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import re
import types
import typing
from typing import Any, Callable

from .errors import InvalidParameter

__all__ = ["checked", "is_number"]

#: An integer field out of the range of its core type, as the conversion reports it.
_CONVERSION = re.compile(r"^(?P<name>[\w.]+) must be (?P<allowed>.+)$")


@dataclasses.dataclass(frozen=True)
class _Numeric:
    """A numeric field: its name, whether it holds integers, whether None is allowed."""

    name: str
    integer: bool
    optional: bool


@functools.cache
def _numeric_fields(cls: type) -> tuple[_Numeric, ...]:
    """The fields of the dataclass ``cls`` annotated ``float``, ``int``, or one of them
    ``| None``."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        hint = hints.get(f.name)
        members = typing.get_args(hint) if isinstance(hint, types.UnionType) or \
            typing.get_origin(hint) is typing.Union else (hint,)
        numbers = [m for m in members if m in (float, int)]
        if numbers and all(m in (float, int, type(None)) for m in members):
            out.append(_Numeric(f.name, integer=numbers == [int], optional=type(None) in members))
    return tuple(out)


def is_number(value: Any, integer: bool) -> bool:
    """Whether the core may read ``value`` as a number (an integer for ``integer``): not a bool,
    a string or bytes; a numpy value of an integer (or floating-point) dtype; otherwise
    anything with ``__index__`` (or ``__float__``)."""
    kind = type(value)
    if kind is float or kind is int:  # the common case, first
        return kind is int or not integer
    if isinstance(value, (bool, str, bytes)):
        return False
    dtype = getattr(value, "dtype", None)
    if dtype is not None:
        return getattr(dtype, "kind", None) in (("i", "u") if integer else ("i", "u", "f"))
    return hasattr(kind, "__index__") or (not integer and hasattr(kind, "__float__"))


def _allowed(obj: Any, field: _Numeric, validate: Callable[[Any], None]) -> tuple[str, str]:
    """The core's name and allowed range of ``field``: those of the error it raises for the
    field set to a value out of every range (NaN; -1 for an integer)."""
    probe = copy.copy(obj)  # no __init__: the probe is not checked on the way
    object.__setattr__(probe, field.name, -1 if field.integer else math.nan)
    try:
        validate(probe)
    except InvalidParameter as exc:
        if exc.name is not None and exc.name.rsplit(".", 1)[-1] == field.name:
            return exc.name, exc.allowed or ""
    except TypeError as exc:
        match = _CONVERSION.match(str(exc))
        if match and match["name"].rsplit(".", 1)[-1] == field.name:
            return match["name"], match["allowed"]
    return f"{type(obj).__name__}.{field.name}", "an integer" if field.integer else "a real number"


def checked(obj: Any, validate: Callable[[Any], None]) -> None:
    """Check the parameter dataclass ``obj`` with the core's ``validate``, after refusing
    a value that is no number in any of its numeric fields.

    Raises
    ------
    InvalidParameter
        A numeric field holds no number (a string, a bool, None where not allowed; naming
        the field, its value and the allowed range), an integer field holds an integer out
        of the core's type, or the core refuses a value.
    """
    numeric = _numeric_fields(type(obj))
    for field in numeric:
        value = getattr(obj, field.name)
        if value is None and field.optional:
            continue
        if not is_number(value, field.integer):
            name, allowed = _allowed(obj, field, validate)
            kind = "an integer" if field.integer else "a number"
            raise InvalidParameter(f"invalid parameter {name} = {value!r}: not {kind}; must be {allowed}",
                                   name, repr(value), allowed)
    try:
        validate(obj)
    except TypeError as exc:  # an integer field beyond its core type (a seed of 2**64)
        match = _CONVERSION.match(str(exc))
        if match is None:
            raise
        name, allowed = match["name"], match["allowed"]
        if not any(f.integer and name.rsplit(".", 1)[-1] == f.name for f in numeric):
            raise
        value = getattr(obj, name.rsplit(".", 1)[-1])
        raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be {allowed}",
                               name, repr(value), allowed) from None
