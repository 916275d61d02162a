"""Dotted parameter paths ("plant.friction.static_forward", "controller.kp", "reference").

:func:`apply` sets values along such paths on copies of the (frozen) plant and controller
with :func:`dataclasses.replace`; every object on a path is rebuilt once with all its changes
together, so its validation sees the final combination (e.g. raising ``coulomb_forward`` and
``static_forward`` at once never trips ``T_s >= T_c`` half-way).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Iterable, Mapping

from ..errors import InvalidParameter
from ..parameter_description import UNITS_BY_NAME, unit as _unit

__all__ = ["apply", "unit", "UNITS"]

#: The unit of each real field a path can end in, by its last name ("1": dimensionless),
#: from the core's parameter descriptions (:mod:`ppr.parameter_description`), "reference"
#: included.
UNITS: Mapping[str, str] = UNITS_BY_NAME


def unit(path: str) -> str:
    """The unit of a path's field ("1" for dimensionless, "" if it names no real field)."""
    return _unit(path)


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
