"""The TOML form of a tree of parameter dataclasses: what the plant and controller files are.

Generic: this module imports no parameter class. What it needs to know about a class it
reads from the class itself:

* its fields, and their type hints (:func:`typing.get_type_hints`): a field whose hint is a
  parameter dataclass, or a union of them (``FrictionModel | None``), is a nested table built
  from that class; an ``int`` field is an integer, a float field a number, a
  ``tuple[float, ...]`` a list of numbers, any other a string;
* ``_units``: the unit of each float field ("1": dimensionless), stated beside the value and
  in ``[units]``, and checked on reading;
* ``_kind`` and ``_kind_key``: a class with a ``_kind_key`` (the controllers' ``"kind"``, the
  friction models' ``"model"``) is named in its table by ``<_kind_key> = "<_kind>"``; of a
  union, the member whose ``_kind`` the file names is built, and an optional one is written
  ``<_kind_key> = "none"`` when absent.

:mod:`ppr.parameter_files` documents the files and names the classes; ``ppr.Plant.save`` /
``load`` and the controllers' ``save`` / ``load`` call :func:`write_file` and
:func:`read_file` directly.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import textwrap
import tomllib
import types
import typing
from dataclasses import dataclass
from typing import Any, Mapping, Sequence, Union

from .errors import InvalidParameter
from .files import atomic_write

__all__ = ["write_file", "read_file", "units_of", "VERSION"]

PathLike = Union[str, "os.PathLike[str]"]
VERSION = 1


@dataclass(frozen=True)
class _FileKind:
    """A kind of file: the comment it opens with, and whether it may carry ``[assumed]``."""

    intro: tuple[str, ...]
    assumed: bool


_KINDS = {
    "plant": _FileKind(
        ("ppr plant file: the plant of Fig. 2(b) (amplifier, DC motor, ball screw, friction, sensor).",
         "Units: mm, s, V, N m, rad; each value's unit is in the comment beside it and in [units],",
         "which ppr.Plant.load checks. Read it with ppr.Plant.load(path) or --plant FILE."),
        assumed=True),
    "controller": _FileKind(
        ("ppr controller file. Units: mm, s, V; each value's unit is in the comment beside it",
         "and in [units], which ppr.load_controller checks. Run it with",
         "ppr simulate --controller-file FILE or ppr.load_controller(path)."),
        assumed=False),
}

#: The paper's symbols, for the comments (by field name).
_SYMBOLS = {
    "inertia": "J", "damping_forward": "D forward", "damping_backward": "D backward",
    "screw_ratio": "G_r", "amplifier_gain": "K_A", "back_emf_constant": "K_B",
    "torque_constant": "K_T", "inductance": "L", "resistance": "R", "voltage_limit": "|u| limit",
    "command_resolution": "D/A step", "ripple_amplitude": "A ripple", "ripple_period": "p ripple",
    "ripple_phase": "phi ripple", "amplifier_time_constant": "tau_a", "time_constant": "tau_s",
    "stiffness_forward": "K_s forward", "stiffness_backward": "K_s backward",
    "coulomb_forward": "T_c forward", "coulomb_backward": "T_c backward",
    "static_forward": "T_s forward", "static_backward": "T_s backward",
    "stribeck_velocity": "v_s", "bristle_damping": "sigma1", "viscous": "sigma2",
    "kp": "K_p", "ki": "K_i", "kd": "K_d", "stick_velocity": "V_s", "pulse_error_limit": "E_I",
    "target_tolerance": "E_II", "pulse_level": "u_PL", "ramp_slope": "S_r",
}


def units_of(cls: type) -> dict[str, str]:
    """The unit of each float field of the parameter class ``cls`` (its ``_units``)."""
    return dict(getattr(cls, "_units", {}))


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


@functools.cache
def _nested(cls: type, name: str) -> tuple[tuple[type, ...], bool] | None:
    """The parameter classes field ``name`` of ``cls`` is built from and whether it may be
    None; None for a plain value."""
    hint = _hints(cls)[name]
    union = typing.get_origin(hint) in (Union, types.UnionType)
    members = typing.get_args(hint) if union else (hint,)
    classes = tuple(m for m in members if isinstance(m, type) and dataclasses.is_dataclass(m))
    if not classes:
        return None
    if len(classes) > 1 and _kind_key(classes) is None:
        raise TypeError(f"{cls.__name__}.{name}: a union of parameter classes without a _kind_key")
    return classes, type(None) in members


def _kind_key(classes: Sequence[type]) -> str | None:
    keys = {getattr(c, "_kind_key", None) for c in classes}
    if len(keys) != 1:
        raise TypeError(f"{[c.__name__ for c in classes]}: not one _kind_key")
    return keys.pop()


def _invalid(key: str, value: str, allowed: str, where: str = "") -> InvalidParameter:
    prefix = f"{where}: " if where else ""
    return InvalidParameter(f"{prefix}invalid parameter {key} = {value}: must be {allowed}", key, value, allowed)


# --------------------------------------------------------------------------------------
# writing


def _float(value: float) -> str:
    """A TOML float that reads back as the same bits."""
    text = repr(float(value))
    return text if any(c in text for c in ".eEn") else text + ".0"  # 'inf', 'nan' contain 'n'


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_float(v) for v in value) + "]"
    return _float(value)


class _Writer:
    def __init__(self, notes: Mapping[str, str]) -> None:
        self.lines: list[str] = []
        self.units: dict[str, str] = {}
        self.notes = notes

    def table(self, key: str, obj: Any) -> None:
        """``[key]`` with the fields of ``obj``, its nested tables after it."""
        cls = type(obj)
        units = units_of(cls)
        later: list[tuple[str, Any, tuple[type, ...]]] = []
        self.lines += ["", f"[{key}]"]
        if getattr(cls, "_kind_key", None) is not None:
            self.lines.append(f"{cls._kind_key} = {json.dumps(cls._kind)}")
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            path = f"{key}.{f.name}"
            nested = _nested(cls, f.name)
            if nested is not None and (value is not None or _kind_key(nested[0]) is not None):
                later.append((f.name, value, nested[0]))
                continue
            note = self.notes.get(path, "")
            if value is None:
                self.lines.append(f"# {f.name}: not set (none){'; ' + note if note else ''}")
                continue
            comment = " ".join(p for p in (_SYMBOLS.get(f.name, ""), f"[{units[f.name]}]" if f.name in units else "") if p)
            comment = "; ".join(p for p in (comment, note) if p)
            self.lines.append(f"{f.name} = {_value(value)}" + (f"  # {comment}" if comment else ""))
            if f.name in units:
                self.units[path] = units[f.name]
        for name, value, classes in later:
            path = f"{key}.{name}"
            if value is None:  # a tagged table that may be absent says so
                self.lines += ["", f"[{path}]", f'{_kind_key(classes)} = "none"  # no {name}']
            else:
                self.table(path, value)

    def text(self, kind: str, header: Sequence[str], extra: Sequence[str]) -> str:
        out = [f"# {part}" for line in (*_KINDS[kind].intro, *header)
               for part in textwrap.wrap(line, 96, subsequent_indent="    ", break_long_words=False) or [""]]
        out += ["[ppr]", f'file = "{kind}"', f"version = {VERSION}"]
        out += self.lines
        out += list(extra)
        out += ["", "[units]"] + [f"{json.dumps(k)} = {json.dumps(u)}" for k, u in self.units.items()]
        return "\n".join(out) + "\n"


def write_file(kind: str, obj: Any, path: PathLike, *, assumed: Mapping[str, str] | None = None,
               notes: Mapping[str, str] | None = None, header: Sequence[str] = ()) -> None:
    """Write the parameter object ``obj`` as the ``kind`` file ("plant" or "controller",
    the table ``[kind]``) ``path`` (whole or not at all).

    Parameters
    ----------
    kind : {"plant", "controller"}
    obj : a parameter dataclass
    path : str or path-like
    assumed : mapping of str to str, optional
        Plant files: dotted keys (``plant.friction.bristle_damping``) of values that were not
        measured -> where they come from; listed under ``[assumed]`` and marked ASSUMED beside
        the value.
    notes : mapping of str to str, optional
        Dotted key -> a comment beside the value (e.g. "identified").
    header : sequence of str
        Comment lines for the top of the file.
    """
    assumed = dict(assumed or {})
    if assumed and not _KINDS[kind].assumed:
        raise _invalid("assumed", repr(sorted(assumed)), f"empty for a {kind} file")
    writer = _Writer({**(notes or {}), **{k: f"ASSUMED: {v}" for k, v in assumed.items()}})
    writer.table(kind, obj)
    extra: list[str] = []
    if assumed:
        extra += ["", "# Not identified: taken from a preset, see the ASSUMED notes beside the values.",
                  "[assumed]", "keys = [" + ", ".join(json.dumps(k) for k in assumed) + "]"]
    atomic_write(path, writer.text(kind, header, extra).encode())


# --------------------------------------------------------------------------------------
# reading


class _Reader:
    def __init__(self, path: PathLike, doc: dict[str, Any]) -> None:
        self.where = os.fspath(path)
        units = doc.get("units", {})
        if not isinstance(units, dict):
            raise _invalid("units", repr(units), 'a table of "dotted.key" = "unit"', self.where)
        self.units: dict[str, Any] = dict(units)
        self.used: set[str] = set()
        self.paths: set[str] = set()

    def fail(self, key: str, value: str, allowed: str) -> InvalidParameter:
        return _invalid(key, value, allowed, self.where)

    def object(self, cls: type, key: str, table: Any, skip: Sequence[str] = ()) -> Any:
        if not isinstance(table, dict):
            raise self.fail(key, repr(table), "a table")
        fields = {f.name: f for f in dataclasses.fields(cls)}
        for name in table:
            if name not in fields and name not in skip:
                raise self.fail(f"{key}.{name}", repr(table[name]),
                                f"a key of {cls.__name__}: unknown key (allowed: {', '.join(fields)})")
        units = units_of(cls)
        kwargs: dict[str, Any] = {}
        for name, f in fields.items():
            path = f"{key}.{name}"
            self.paths.add(path)
            nested = _nested(cls, name)
            if name not in table:
                required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
                # a tagged table that may be absent says so (model = "none"): never left out
                if required or (nested is not None and nested[1] and _kind_key(nested[0]) is not None):
                    raise self.fail(path, "missing", f"a [{path}] table" if nested is not None else "given")
                continue
            if nested is not None:
                kwargs[name] = self.nested(path, table[name], *nested)
            else:
                kwargs[name] = self.value(_hints(cls)[name], path, table[name], units.get(name))
        try:
            return cls(**kwargs)
        except InvalidParameter as exc:
            raise InvalidParameter(f"{self.where}: {exc}", exc.name, exc.value, exc.allowed) from None

    def nested(self, path: str, table: Any, classes: tuple[type, ...], optional: bool) -> Any:
        key = _kind_key(classes)
        if key is None:
            return self.object(classes[0], path, table)
        if not isinstance(table, dict):
            raise self.fail(path, repr(table), f"a table with {key} = ...")
        by_kind = {c._kind: c for c in classes}
        allowed = [*by_kind, *(["none"] if optional else [])]
        kind = table.get(key)
        if kind not in allowed:
            raise self.fail(f"{path}.{key}", repr(kind), "one of " + ", ".join(allowed))
        if kind == "none":
            extra = sorted(set(table) - {key})
            if extra:
                raise self.fail(f"{path}.{extra[0]}", repr(table[extra[0]]), f'absent with {key} = "none"')
            return None
        return self.object(by_kind[kind], path, table, skip=(key,))

    def value(self, hint: Any, path: str, value: Any, unit: str | None) -> Any:
        if unit is not None:
            self.unit(path, unit)
            if typing.get_origin(hint) in (tuple, list):
                if not isinstance(value, list) or not all(_is_number(v) for v in value):
                    raise self.fail(path, repr(value)[:60], f"a list of numbers [{unit}]")
                return [float(v) for v in value]
            if not _is_number(value):
                raise self.fail(path, repr(value), f"a number [{unit}]")
            return float(value)
        if hint is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise self.fail(path, repr(value), "an integer")
            return value
        if not isinstance(value, str):
            raise self.fail(path, repr(value), "a string")
        return value

    def unit(self, path: str, unit: str) -> None:
        stated = self.units.get(path)
        self.used.add(path)
        if stated is None:
            raise self.fail(path, "a value without a unit",
                            f'stated in [units] as "{path}" = "{unit}"')
        if stated != unit:
            raise self.fail(f"units.{path}", repr(stated), f'"{unit}", the unit ppr reads {path} in')

    def finish(self) -> None:
        for key in sorted(set(self.units) - self.used):
            why = "for a value of this file" if key in self.paths else "the unit of a key of this file"
            raise self.fail(f"units.{key}", repr(self.units[key]), why + " (unknown or absent key)")

    def assumed(self, doc: dict[str, Any]) -> tuple[str, ...]:
        assumed_doc = doc.get("assumed", {})
        if not isinstance(assumed_doc, dict) or set(assumed_doc) - {"keys"}:
            raise self.fail("assumed", repr(assumed_doc)[:60], "a table with keys = [...] only")
        keys = assumed_doc.get("keys", [])
        if not isinstance(keys, list):
            raise self.fail("assumed.keys", repr(keys), "a list of dotted keys")
        for k in keys:
            if k not in self.paths:
                raise self.fail("assumed.keys", repr(k), "a list of keys of this file's plant")
        return tuple(keys)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _document(path: PathLike, kind: str) -> dict[str, Any]:
    where = os.fspath(path)
    sections = ("ppr", kind, "units", *(("assumed",) if _KINDS[kind].assumed else ()))
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as exc:
        raise _invalid("path", repr(where), f"a readable {kind} file ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise _invalid("path", repr(where), f"a valid TOML {kind} file ({exc})") from None
    head = doc.get("ppr")
    if not isinstance(head, dict) or head.get("file") != kind:
        got = head.get("file") if isinstance(head, dict) else head
        raise _invalid("ppr.file", repr(got), f'"{kind}" (a [ppr] table with file = "{kind}")', where)
    if head.get("version") != VERSION:
        raise _invalid("ppr.version", repr(head.get("version")), f"{VERSION}", where)
    extra = sorted(set(head) - {"file", "version"})
    if extra:
        raise _invalid(f"ppr.{extra[0]}", repr(head[extra[0]]), "absent (allowed: file, version)", where)
    for key in doc:
        if key not in sections:
            raise _invalid(key, repr(doc[key])[:60], f"one of the tables {', '.join(sections)} (unknown table)", where)
    if kind not in doc:
        raise _invalid(kind, "missing", f"a [{kind}] table", where)
    return doc


def read_file(kind: str, path: PathLike, classes: Sequence[type]) -> tuple[Any, tuple[str, ...]]:
    """The parameter object in the ``kind`` file ``path``, built from one of ``classes`` (with
    a ``_kind_key``: the one the file names), and the keys its ``[assumed]`` list names.

    Raises
    ------
    InvalidParameter
        The file cannot be read, or a key is unknown, missing, of the wrong type or unit, or
        out of range, or names a class not among ``classes``; the error names the key and the
        file.
    """
    doc = _document(path, kind)
    reader = _Reader(path, doc)
    table = doc[kind]
    key = _kind_key(classes)
    if key is None:
        found = classes[0]
    else:
        by_kind = {c._kind: c for c in classes}
        named = table.get(key) if isinstance(table, dict) else None
        if named not in by_kind:
            allowed = (f"{classes[0]._kind!r} (a {classes[0].__name__} file)" if len(classes) == 1
                       else "one of " + ", ".join(by_kind))
            raise reader.fail(f"{kind}.{key}", repr(named), allowed)
        found = by_kind[named]
    obj = reader.object(found, kind, table, skip=(key,) if key else ())
    reader.finish()
    return obj, reader.assumed(doc)
