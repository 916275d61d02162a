"""The core's parameter descriptions, read once: each parameter type's fields, with unit,
allowed range, one-line doc and slot.

The Rust core describes every parameter type once (``ppr_core::parameters``); this module is
how Python reads that description, and the parameter classes, the sweep paths' units
(:mod:`ppr.monte_carlo.paths`) and the plant and controller files (:mod:`ppr.parameter_toml`)
take their units and kinds from it, never from a table of their own.

* :func:`fields` - a kind's fields (``"lugre"``, ``"ppr"``, ``"plant"``), flat: the fields of
  a part the core composes (LuGre's levels, a compensator's PID) are the type's own, as
  they are in Python.
* :func:`described` - the class decorator of every parameter dataclass: it checks that the
  class has exactly the described fields, and sets ``_kind`` and ``_units`` from the
  description.
* :func:`build` - a parameter object from a core dict (``_core.parameters_of``,
  ``_core.core_presets``): the conversion back from the core.

Units: positions mm, time s, voltage V, torque N m, angles rad; ``"1"`` is dimensionless.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Literal, Mapping, TypeVar

from ._core import parameter_description as _parameter_description

__all__ = ["FieldDescription", "DESCRIPTION", "UNITS_BY_NAME", "fields", "units", "unit", "described",
           "build", "numeric", "classes"]

Slot = Literal["real", "seed", "count", "choice", "sequence", "optional", "nested", "model"]


@dataclass(frozen=True)
class FieldDescription:
    """One described field.

    Attributes
    ----------
    name : str
        The field's name (in Rust, in Python and in files).
    slot : str
        What it holds: ``"real"``, ``"seed"`` (a 64-bit integer), ``"count"`` (an integer),
        ``"choice"`` (a name), ``"sequence"`` (reals), ``"optional"`` (a parameter object or
        None), ``"nested"`` (a parameter object), ``"model"`` (one of several kinds).
    doc : str
        One line: the paper's symbol and what it is.
    unit : str
        The unit of a real or sequence field ("1": dimensionless); "" otherwise.
    low, high : float
        The allowed range of a real or count field (NaN otherwise).
    low_closed, high_closed : bool
        Whether each end is allowed.
    allowed : str
        The range in words, as errors state it.
    choices : tuple of str
        The names a choice field accepts.
    kinds : tuple of str
        The kinds an optional, nested or model field accepts.
    """

    name: str
    slot: Slot
    doc: str
    unit: str = ""
    low: float = math.nan
    low_closed: bool = False
    high: float = math.nan
    high_closed: bool = False
    allowed: str = ""
    choices: tuple[str, ...] = ()
    kinds: tuple[str, ...] = ()

    @property
    def numeric(self) -> bool:
        """Whether a sweep can set it (a real, seed or count field)."""
        return self.slot in ("real", "seed", "count")


def _read() -> Mapping[str, tuple[FieldDescription, ...]]:
    out = {}
    for kind, items in _parameter_description().items():
        out[kind] = tuple(FieldDescription(**{k: tuple(v) if isinstance(v, list) else v
                                               for k, v in item.items()}) for item in items)
    return MappingProxyType(out)


#: Every described kind's fields, flat, in the core's order.
DESCRIPTION: Mapping[str, tuple[FieldDescription, ...]] = _read()


def fields(kind: str) -> tuple[FieldDescription, ...]:
    """The fields of ``kind`` (``KeyError`` for an undescribed kind)."""
    return DESCRIPTION[kind]


def numeric(kind: str) -> tuple[FieldDescription, ...]:
    """The fields of ``kind`` a sweep can set (reals, seeds, counts)."""
    return tuple(f for f in DESCRIPTION[kind] if f.numeric)


def units(kind: str) -> dict[str, str]:
    """The unit of each real and sequence field of ``kind``."""
    return {f.name: f.unit for f in DESCRIPTION[kind] if f.slot in ("real", "sequence")}


def _units_by_name() -> Mapping[str, str]:
    out: dict[str, str] = {}
    for kind, items in DESCRIPTION.items():
        for f in items:
            if f.slot == "real":
                if out.setdefault(f.name, f.unit) != f.unit:
                    raise TypeError(f"the field name {f.name!r} has two units: {out[f.name]!r} and "
                                    f"{f.unit!r} ({kind}); a path's unit must follow from its name")
    return MappingProxyType(out)


#: The unit of each real field by name; one name has one unit in every kind.
UNITS_BY_NAME: Mapping[str, str] = _units_by_name()


def unit(path: str) -> str:
    """The unit of the real field at the dotted ``path`` (by its last name; "" if it names
    no real field)."""
    return UNITS_BY_NAME.get(path.rsplit(".", 1)[-1], "")


_CLASSES: dict[str, type] = {}

T = TypeVar("T", bound=type)


def described(kind: str) -> Callable[[T], T]:
    """Decorate a parameter dataclass as the Python form of the core's ``kind``.

    Checks that the class's fields are exactly the described ones, and sets ``_kind`` and
    ``_units`` (the unit of each real field, from the description).

    Raises
    ------
    TypeError
        The class and the description name different fields (an extension module of another
        version, or a field added on one side only).
    """
    def decorate(cls: T) -> T:
        have = {f.name for f in dataclasses.fields(cls)}
        want = {f.name for f in DESCRIPTION[kind]}
        if have != want:
            raise TypeError(f"{cls.__name__} and the core's description of {kind!r} differ: "
                            f"only in the class {sorted(have - want)}, only in the core {sorted(want - have)}")
        cls._kind = kind  # type: ignore[attr-defined]
        cls._units = units(kind)  # type: ignore[attr-defined]
        _CLASSES[kind] = cls
        return cls
    return decorate


def classes() -> Mapping[str, type]:
    """The Python class of each described kind that has one (after ``import ppr``)."""
    return MappingProxyType(_CLASSES)


def build(values: Mapping[str, Any]) -> Any:
    """The parameter object a core dict describes (its ``_kind`` names the class; nested
    dicts are nested objects; infinity is None in a field that allows None)."""
    kind = values["_kind"]
    cls = _CLASSES[kind]
    hints = typing.get_type_hints(cls)
    args = {}
    for name, value in values.items():
        if name == "_kind":
            continue
        if isinstance(value, dict):
            value = build(value)
        elif isinstance(value, list):
            value = tuple(value)
        elif value == math.inf and type(None) in typing.get_args(hints[name]):
            value = None
        args[name] = value
    return cls(**args)


# --------------------------------------------------------------------------------------------
# the typed stubs of ppr._core: its parameter types, generated from the description

STUB_BEGIN = "# --- generated from the core's parameter descriptions: python -m ppr.parameter_description"
STUB_END = "# --- end of the generated parameter types"


def _protocol(kind: str) -> str:
    return "".join(part.capitalize() for part in kind.split("_")) + "Parameters"


def _hint(f: FieldDescription) -> str:
    if f.slot == "real":
        return "float | None" if f.high == math.inf and f.high_closed else "float"
    if f.slot in ("seed", "count"):
        return "int"
    if f.slot == "choice":
        return "Literal[" + ", ".join(repr(c) for c in f.choices) + "]"
    if f.slot == "sequence":
        return "Sequence[float]"
    kinds = [_protocol(k) for k in f.kinds if k != "none"]
    none = f.slot == "optional" or "none" in f.kinds
    hint = " | ".join(kinds)
    return f"{hint} | None" if none else hint


def stub_block() -> str:
    """The parameter types of ``ppr/_core.pyi``: one Protocol per described kind, its fields
    typed by their slots (a real field whose range admits infinity also takes None, which
    is infinity) and documented by their description (range, unit), and the unions
    ``FrictionParameters`` and ``ControllerParameters``. ``python -m ppr.parameter_description``
    writes it into the stub; a test holds the stub to it."""
    lines = [STUB_BEGIN, ""]
    for kind, items in DESCRIPTION.items():
        lines.append(f"class {_protocol(kind)}(Protocol):")
        lines.append(f'    """The fields of the core\'s {kind!r} parameters."""')
        for f in items:
            note = f.doc
            if f.allowed:
                note += f"; {f.allowed}"
            elif f.unit:
                note += f"; {f.unit}"
            lines.append(f"    {f.name}: {_hint(f)}  # {note}")
        lines.append("")
    plant = next(f for f in DESCRIPTION["plant"] if f.name == "friction")
    target = next(f for f in DESCRIPTION["target"] if f.name == "controller")
    for name, field in (("FrictionParameters", plant), ("ControllerParameters", target)):
        kinds = [k for k in field.kinds if k != "none"]
        lines.append(f"{name} = Union[" + ", ".join(_protocol(k) for k in kinds) + "]")
    lines += ["", STUB_END]
    return "\n".join(lines)


def _stub_path() -> str:
    import os
    return os.path.join(os.path.dirname(__file__), "_core.pyi")


def stub_is_current() -> bool:
    """Whether ``_core.pyi`` holds :func:`stub_block` as generated from this description."""
    with open(_stub_path(), encoding="utf-8") as f:
        text = f.read()
    start, end = text.find(STUB_BEGIN), text.find(STUB_END)
    return start >= 0 and end > start and text[start:end + len(STUB_END)] == stub_block()


def write_stub() -> None:
    """Write :func:`stub_block` into ``_core.pyi`` between its markers."""
    path = _stub_path()
    with open(path, encoding="utf-8") as f:
        text = f.read()
    start, end = text.find(STUB_BEGIN), text.find(STUB_END)
    if start < 0 or end < start:
        raise RuntimeError(f"{path} has no generated block ({STUB_BEGIN!r} ... {STUB_END!r})")
    text = text[:start] + stub_block() + text[end + len(STUB_END):]
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    write_stub()
