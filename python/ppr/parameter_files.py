"""Plant and controller files: TOML with every value's unit stated and checked.

A file written by :meth:`ppr.Plant.save` (or a controller's ``save``) looks like::

    # ppr plant file. Units: mm, s, V, N m, rad; each value's unit is in the comment beside
    # it and in [units], which ppr.Plant.load checks.
    [ppr]
    file = "plant"
    version = 1

    [plant]
    inertia = 0.00202  # J [N m s^2]
    ...
    [plant.friction]
    model = "lugre"
    stiffness_forward = 72.0  # K_s forward [N m/rad]
    ...
    [units]
    "plant.inertia" = "N m s^2"
    ...

Floats are written by ``repr``, so a save and load gives back the same bits. Loading refuses,
with an :class:`ppr.InvalidParameter` naming the key (e.g. ``plant.friction.static_forward``):
an unknown key or table, a missing value, a value of the wrong type, a unit missing from
``[units]`` or other than the one ppr reads, and a value out of its range (the same checks as
the constructors). A plant file may carry ``[assumed] keys = [...]``: the values that were not
measured but taken from a preset (:meth:`ppr.identify.Identification.save_plant` writes it);
:func:`read_plant` returns them.

The friction model is stored by name (``model``: lugre, elastoplastic, coulomb,
stiction_spring, gms, or none for no friction); a controller by ``kind`` (ppr, pid,
open_loop, variable_ppr, impulsive, anti_hunt_pid, lugre_observer_pid, dither_pid).
"""

from __future__ import annotations

import dataclasses
import json
import os
import textwrap
import tomllib
from dataclasses import dataclass
from typing import Any, Mapping, Sequence, Union

from .controllers import PID, PPR, OpenLoop
from .errors import InvalidParameter
from .files import atomic_write
from .friction import GMS, Coulomb, DwellStiction, ElastoPlastic, FrictionVariation, LuGre, StictionSpring
from .pid_compensators import AntiHuntPID, DitherPID, LuGreObserverPID
from .plant import Plant, Sensor
from .pulse_compensators import ImpulsiveControl, VariablePPR

__all__ = ["PlantFile", "save_plant", "read_plant", "load_plant", "save_controller", "load_controller",
           "UNITS", "FRICTION_CLASSES", "CONTROLLER_CLASSES"]

PathLike = Union[str, "os.PathLike[str]"]
VERSION = 1

_FRICTION_UNITS = {
    "stiffness_forward": "N m/rad", "stiffness_backward": "N m/rad",
    "coulomb_forward": "N m", "coulomb_backward": "N m",
    "static_forward": "N m", "static_backward": "N m",
    "stribeck_velocity": "rad/s", "bristle_damping": "N m s/rad", "viscous": "N m s/rad",
    "breakaway_ratio": "1", "attraction": "N m/s", "stribeck_shape": "1", "spread": "1",
    "asperity_spread": "1",
}
_PID_UNITS = {"kp": "V/mm", "ki": "V/(mm s)", "kd": "V s/mm"}
_PPR_UNITS = {"kp": "V/mm", "stick_velocity": "mm/s", "pulse_error_limit": "mm",
              "target_tolerance": "mm", "pulse_level": "V", "ramp_slope": "V/sample"}

#: Class -> the unit of each of its float fields ("1": dimensionless). Fields of other types
#: (int, str, nested parameter objects) have no unit.
UNITS: dict[type, dict[str, str]] = {
    Plant: {"inertia": "N m s^2", "damping_forward": "N m/(rad/s)", "damping_backward": "N m/(rad/s)",
            "screw_ratio": "mm/rad", "amplifier_gain": "1", "back_emf_constant": "V/(rad/s)",
            "torque_constant": "N m/A", "inductance": "H", "resistance": "ohm", "voltage_limit": "V"},
    Sensor: {"resolution": "mm", "noise_std": "mm"},
    FrictionVariation: {"static_amplitude": "1", "coulomb_amplitude": "1", "stiffness_amplitude": "1",
                        "correlation_length": "mm", "start_position": "mm"},
    DwellStiction: {"gain": "1", "time_constant": "s", "stuck_speed": "rad/s", "initial_dwell": "s"},
    **{cls: {f.name: _FRICTION_UNITS[f.name] for f in dataclasses.fields(cls) if f.name in _FRICTION_UNITS}
       for cls in (LuGre, ElastoPlastic, Coulomb, StictionSpring, GMS)},
    PID: dict(_PID_UNITS),
    PPR: dict(_PPR_UNITS),
    VariablePPR: {**_PPR_UNITS, "pulse_start": "V", "pulse_growth": "V/sample"},
    ImpulsiveControl: {"kp": "V/mm", "kd": "V s/mm", "switch_error": "mm", "tolerance": "mm",
                       "pulse_height": "V", "model_gain": "mm/sample^2", "model_offset": "mm",
                       "stop_time": "s"},
    AntiHuntPID: {**_PID_UNITS, "integration_band": "mm", "integral_limit": "V"},
    LuGreObserverPID: {**_PID_UNITS, "observer_gain": "1/s", "velocity_time_constant": "s",
                       "screw_ratio": "mm/rad", "amplifier_gain": "1", "torque_constant": "N m/A",
                       "resistance": "ohm"},
    DitherPID: {**_PID_UNITS, "dither_amplitude": "V", "dither_frequency": "Hz"},
    OpenLoop: {"voltages": "V"},
}

#: The paper's symbols, for the comments.
_SYMBOLS = {
    "inertia": "J", "damping_forward": "D forward", "damping_backward": "D backward",
    "screw_ratio": "G_r", "amplifier_gain": "K_A", "back_emf_constant": "K_B",
    "torque_constant": "K_T", "inductance": "L", "resistance": "R", "voltage_limit": "|u| limit",
    "stiffness_forward": "K_s forward", "stiffness_backward": "K_s backward",
    "coulomb_forward": "T_c forward", "coulomb_backward": "T_c backward",
    "static_forward": "T_s forward", "static_backward": "T_s backward",
    "stribeck_velocity": "v_s", "bristle_damping": "sigma1", "viscous": "sigma2",
    "kp": "K_p", "ki": "K_i", "kd": "K_d", "stick_velocity": "V_s", "pulse_error_limit": "E_I",
    "target_tolerance": "E_II", "pulse_level": "u_PL", "ramp_slope": "S_r",
}

#: Friction model name (``model`` in a file) -> class.
FRICTION_CLASSES: dict[str, type] = {c._kind: c for c in (LuGre, ElastoPlastic, Coulomb, StictionSpring, GMS)}
#: Controller kind (``kind`` in a file) -> class.
CONTROLLER_CLASSES: dict[str, type] = {c._kind: c for c in (PPR, PID, OpenLoop, VariablePPR, ImpulsiveControl,
                                                           AntiHuntPID, LuGreObserverPID, DitherPID)}
_NESTED = {"variation": FrictionVariation, "dwell": DwellStiction}
_HEADER = {
    "plant": ["ppr plant file: the plant of Fig. 2(b) (amplifier, DC motor, ball screw, friction, sensor).",
              "Units: mm, s, V, N m, rad; each value's unit is in the comment beside it and in [units],",
              "which ppr.Plant.load checks. Read it with ppr.Plant.load(path) or --plant FILE."],
    "controller": ["ppr controller file. Units: mm, s, V; each value's unit is in the comment beside it",
                   "and in [units], which ppr.controllers.load checks. Run it with",
                   "ppr simulate --controller-file FILE or ppr.controllers.load(path)."],
}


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

    def table(self, key: str, obj: Any, tag: tuple[str, str] | None = None) -> None:
        """``[key]`` with the fields of ``obj`` (``tag``: a first entry such as model = "lugre")."""
        units = UNITS[type(obj)]
        later: list[tuple[str, Any]] = []
        self.lines += ["", f"[{key}]"]
        if tag is not None:
            self.lines.append(f"{tag[0]} = {json.dumps(tag[1])}")
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            path = f"{key}.{f.name}"
            if dataclasses.is_dataclass(value) or f.name == "friction":
                later.append((f.name, value))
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
        for name, value in later:
            path = f"{key}.{name}"
            if name == "friction":
                if value is None:
                    self.lines += ["", f"[{path}]", 'model = "none"  # no friction']
                else:
                    self.table(path, value, ("model", value._kind))
            elif value is not None:
                self.table(path, value)

    def text(self, kind: str, header: Sequence[str], extra: Sequence[str]) -> str:
        out = [f"# {part}" for line in (*_HEADER[kind], *header)
               for part in textwrap.wrap(line, 96, subsequent_indent="    ", break_long_words=False) or [""]]
        out += ["[ppr]", f'file = "{kind}"', f"version = {VERSION}"]
        out += self.lines
        out += list(extra)
        out += ["", "[units]"] + [f"{json.dumps(k)} = {json.dumps(u)}" for k, u in self.units.items()]
        return "\n".join(out) + "\n"


def save_plant(plant: Plant, path: PathLike, *, assumed: Mapping[str, str] | None = None,
               notes: Mapping[str, str] | None = None, header: Sequence[str] = ()) -> None:
    """Write ``plant`` to the TOML file ``path`` (whole or not at all).

    Parameters
    ----------
    plant : Plant
    path : str or path-like
    assumed : mapping of str to str, optional
        Dotted keys (``plant.friction.bristle_damping``) of values that were not measured ->
        where they come from; listed under ``[assumed]`` and marked ASSUMED beside the value.
    notes : mapping of str to str, optional
        Dotted key -> a comment beside the value (e.g. "identified").
    header : sequence of str
        Comment lines for the top of the file.
    """
    if not isinstance(plant, Plant):
        raise _invalid("plant", type(plant).__name__, "a ppr.Plant")
    assumed = dict(assumed or {})
    writer = _Writer({**(notes or {}), **{k: f"ASSUMED: {v}" for k, v in assumed.items()}})
    writer.table("plant", plant)
    extra: list[str] = []
    if assumed:
        extra += ["", "# Not identified: taken from a preset, see the ASSUMED notes beside the values.",
                  "[assumed]", "keys = [" + ", ".join(json.dumps(k) for k in assumed) + "]"]
    atomic_write(path, writer.text("plant", header, extra).encode())


def save_controller(controller: Any, path: PathLike, *, notes: Mapping[str, str] | None = None,
                    header: Sequence[str] = ()) -> None:
    """Write a built-in controller (:data:`CONTROLLER_CLASSES`) to the TOML file ``path``.

    ``notes``: dotted key (``controller.pulse_level``) -> a comment written beside the value
    (:func:`ppr.design` writes the rule that gave it).
    """
    if type(controller) not in CONTROLLER_CLASSES.values():
        raise _invalid("controller", type(controller).__name__,
                       "one of ppr's controllers: " + ", ".join(c.__name__ for c in CONTROLLER_CLASSES.values()))
    writer = _Writer(dict(notes or {}))
    writer.table("controller", controller, ("kind", controller._kind))
    atomic_write(path, writer.text("controller", header, ()).encode())


# --------------------------------------------------------------------------------------
# reading


@dataclass(frozen=True)
class PlantFile:
    """A plant file as read: the plant, and the keys its ``[assumed]`` list names."""

    plant: Plant
    assumed: tuple[str, ...]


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
        units = UNITS[cls]
        kwargs: dict[str, Any] = {}
        for name, f in fields.items():
            path = f"{key}.{name}"
            self.paths.add(path)
            if name not in table:
                required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
                if required or (cls is Plant and name == "friction"):
                    what = f"a [{path}] table" if name in ("friction", "sensor") else "given"
                    raise self.fail(path, "missing", what)
                continue
            kwargs[name] = self.field(cls, f, path, table[name], units.get(name))
        try:
            return cls(**kwargs)
        except InvalidParameter as exc:
            raise InvalidParameter(f"{self.where}: {exc}", exc.name, exc.value, exc.allowed) from None

    def field(self, cls: type, f: dataclasses.Field, path: str, value: Any, unit: str | None) -> Any:
        name = f.name
        if name == "friction":
            return self.friction(path, value, lugre_only=cls is LuGreObserverPID)
        if name == "sensor":
            return self.object(Sensor, path, value)
        if name in _NESTED and cls in FRICTION_CLASSES.values():
            return self.object(_NESTED[name], path, value)
        if unit is not None:
            self.unit(path, unit)
            if name == "voltages":
                if not isinstance(value, list) or not all(_is_number(v) for v in value):
                    raise self.fail(path, repr(value)[:60], "a list of numbers [V]")
                return [float(v) for v in value]
            if not _is_number(value):
                raise self.fail(path, repr(value), f"a number [{unit}]")
            return float(value)
        kind = str(f.type)
        if kind == "int":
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

    def friction(self, path: str, table: Any, lugre_only: bool) -> Any:
        if not isinstance(table, dict):
            raise self.fail(path, repr(table), "a table with model = ...")
        model = table.get("model")
        allowed = ["lugre"] if lugre_only else [*FRICTION_CLASSES, "none"]
        if model not in allowed:
            raise self.fail(f"{path}.model", repr(model), "one of " + ", ".join(allowed))
        if model == "none":
            extra = sorted(set(table) - {"model"})
            if extra:
                raise self.fail(f"{path}.{extra[0]}", repr(table[extra[0]]), 'absent with model = "none"')
            return None
        return self.object(FRICTION_CLASSES[model], path, table, skip=("model",))

    def finish(self) -> None:
        for key in sorted(set(self.units) - self.used):
            why = "for a value of this file" if key in self.paths else "the unit of a key of this file"
            raise self.fail(f"units.{key}", repr(self.units[key]), why + " (unknown or absent key)")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _document(path: PathLike, kind: str, sections: Sequence[str]) -> dict[str, Any]:
    where = os.fspath(path)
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


def read_plant(path: PathLike) -> PlantFile:
    """The plant in the TOML file ``path`` and its ``[assumed]`` keys (module notes).

    Raises
    ------
    InvalidParameter
        The file cannot be read, or a key is unknown, missing, of the wrong type or unit, or
        out of range; the error names the key and the file.
    """
    doc = _document(path, "plant", ("ppr", "plant", "units", "assumed"))
    reader = _Reader(path, doc)
    plant = reader.object(Plant, "plant", doc["plant"])
    reader.finish()
    assumed_doc = doc.get("assumed", {})
    if not isinstance(assumed_doc, dict) or set(assumed_doc) - {"keys"}:
        raise reader.fail("assumed", repr(assumed_doc)[:60], "a table with keys = [...] only")
    keys = assumed_doc.get("keys", [])
    if not isinstance(keys, list):
        raise reader.fail("assumed.keys", repr(keys), "a list of dotted keys")
    for k in keys:
        if k not in reader.paths:
            raise reader.fail("assumed.keys", repr(k), "a list of keys of this file's plant")
    return PlantFile(plant=plant, assumed=tuple(keys))


def load_plant(path: PathLike) -> Plant:
    """The plant in the TOML file ``path`` (:func:`read_plant`)."""
    return read_plant(path).plant


def load_controller(path: PathLike, cls: type | None = None) -> Any:
    """The controller in the TOML file ``path``; ``cls``: the class it must be (else any of
    :data:`CONTROLLER_CLASSES`).

    Raises
    ------
    InvalidParameter
        As :func:`read_plant`, naming the key; or a controller of another class than ``cls``.
    """
    doc = _document(path, "controller", ("ppr", "controller", "units"))
    reader = _Reader(path, doc)
    table = doc["controller"]
    kind = table.get("kind") if isinstance(table, dict) else None
    if kind not in CONTROLLER_CLASSES:
        raise reader.fail("controller.kind", repr(kind), "one of " + ", ".join(CONTROLLER_CLASSES))
    found = CONTROLLER_CLASSES[kind]
    if cls is not None and found is not cls:
        raise reader.fail("controller.kind", repr(kind), f"{cls._kind!r} (a {cls.__name__} file)")
    controller = reader.object(found, "controller", table, skip=("kind",))
    reader.finish()
    return controller

