"""Dotted parameter paths ("plant.friction.static_forward", "controller.kp", "reference").

:func:`apply` sets values along such paths on copies of the (frozen) plant and controller
with :func:`dataclasses.replace`; every object on a path is rebuilt once with all its changes
together, so its validation sees the final combination (e.g. raising ``coulomb_forward`` and
``static_forward`` at once never trips ``T_s >= T_c`` half-way).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Iterable

from ..errors import InvalidParameter

__all__ = ["apply", "unit", "UNITS"]

#: Units of the varied fields, by the last component of the path (see the class docstrings).
UNITS: dict[str, str] = {
    "reference": "mm",
    "inertia": "N m s^2",
    "damping_forward": "N m s/rad",
    "damping_backward": "N m s/rad",
    "screw_ratio": "mm/rad",
    "amplifier_gain": "-",
    "back_emf_constant": "V s/rad",
    "torque_constant": "N m/A",
    "inductance": "H",
    "resistance": "ohm",
    "voltage_limit": "V",
    "resolution": "mm",
    "noise_std": "mm",
    "stiffness_forward": "N m/rad",
    "stiffness_backward": "N m/rad",
    "coulomb_forward": "N m",
    "coulomb_backward": "N m",
    "static_forward": "N m",
    "static_backward": "N m",
    "stribeck_velocity": "rad/s",
    "bristle_damping": "N m s/rad",
    "viscous": "N m s/rad",
    "breakaway_ratio": "-",
    "stribeck_shape": "-",
    "attraction": "N m/s",
    "spread": "-",
    "asperity_spread": "-",
    "static_amplitude": "-",
    "coulomb_amplitude": "-",
    "stiffness_amplitude": "-",
    "correlation_length": "mm",
    "start_position": "mm",
    "gain": "-",
    "time_constant": "s",
    "stuck_speed": "rad/s",
    "initial_dwell": "s",
    "kp": "V/mm",
    "ki": "V/(mm s)",
    "kd": "V s/mm",
    "stick_velocity": "mm/s",
    "pulse_error_limit": "mm",
    "target_tolerance": "mm",
    "pulse_level": "V",
    "ramp_slope": "V/sample",
    "pulse_start": "V",
    "pulse_growth": "V/sample",
    "switch_error": "mm",
    "tolerance": "mm",
    "pulse_height": "V",
    "model_gain": "mm/sample^2",
    "model_offset": "mm",
    "stop_time": "s",
    "integration_band": "mm",
    "integral_limit": "V",
    "observer_gain": "1/s",
    "velocity_time_constant": "s",
    "dither_amplitude": "V",
    "dither_frequency": "Hz",
}


def unit(path: str) -> str:
    """The unit of a path's field ("-" for dimensionless, "" if unknown)."""
    return UNITS.get(path.rsplit(".", 1)[-1], "")


def _coerce(old: Any, value: float) -> Any:
    """``value`` in the type of the field it replaces (ints stay ints)."""
    if isinstance(old, int) and not isinstance(old, bool) and float(value).is_integer():
        return int(value)
    return float(value)


def _replace(obj: Any, prefix: str, tree: dict[str, Any]) -> Any:
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise InvalidParameter(f"invalid parameter path {prefix}: {prefix} is not a parameter object",
                               prefix, repr(obj), "a path through the parameter objects")
    names = {f.name for f in dataclasses.fields(obj)}
    changes = {}
    for name, sub in tree.items():
        path = f"{prefix}.{name}"
        if name not in names:
            raise InvalidParameter(f"invalid parameter path {path}: {type(obj).__name__} has no field {name!r}",
                                   path, path, f"one of {sorted(names)}")
        old = getattr(obj, name)
        changes[name] = _replace(old, path, sub) if isinstance(sub, dict) else _coerce(old, sub)
    return dataclasses.replace(obj, **changes)


def apply(plant: Any, controller: Any, reference: float,
          values: Iterable[tuple[str, float]]) -> tuple[Any, Any, float]:
    """``(plant, controller, reference)`` with ``values`` set along their dotted paths.

    Raises
    ------
    InvalidParameter
        A path that leads nowhere, or a combination the parameter objects reject.
    """
    roots: dict[str, dict[str, Any]] = {"plant": {}, "controller": {}}
    for path, value in values:
        if path == "reference":
            reference = float(value)
            continue
        head, *rest = path.split(".")
        if head not in roots or not rest:
            raise InvalidParameter(f"invalid parameter path {path}: must be 'reference' or start "
                                   "with 'plant.' or 'controller.'", path, path,
                                   "reference, plant.* or controller.*")
        node = roots[head]
        for part in rest[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise InvalidParameter(f"invalid parameter path {path}: set twice", path, path, "")
        node[rest[-1]] = float(value)
    if roots["plant"]:
        plant = _replace(plant, "plant", roots["plant"])
    if roots["controller"]:
        controller = _replace(controller, "controller", roots["controller"])
    return plant, controller, reference
