"""Named plants: the paper's Table 1, and friction calibrated to the paper's claims.

``paper`` is :meth:`ppr.Plant.paper`: every value of Table 1 as printed, the 1 um sensor and
the :meth:`ppr.LuGre.paper` friction (the same plant as the Rust core's ``Plant::paper()``).
Every other name is a friction family calibrated to the claims C1-C7 of :mod:`ppr.fidelity`
(``ppr calibrate FAMILY``): Table 1's motor, amplifier, screw and sensor with that family's
friction at the calibrated parameters, which move the friction levels and stiffness away from
Table 1 (up to 2x). They are recorded, with the settings of the run that produced them, in
the packaged ``ppr/data/calibrated.json``.

The CLI (``ppr simulate --preset NAME``, ``ppr reproduce --preset NAME``), TOML sweeps
(``[base] plant = "NAME"``) and the report use these names.

This module is a leaf: it reads the packaged JSON and imports only the parameter types.

>>> from ppr import presets
>>> presets.names()[0]
'paper'
>>> presets.get("paper") == presets.paper()
True
"""

from __future__ import annotations

import dataclasses
import functools
import json
from importlib import resources
from typing import Any, Callable

from .errors import InvalidParameter
from .friction import GMS, Coulomb, ElastoPlastic, FrictionModel, LuGre, StictionSpring
from .plant import Plant

__all__ = ["FRICTION_MODELS", "PAPER", "calibrated", "get", "names", "paper", "record", "records"]

#: The name of the paper's preset, :meth:`ppr.Plant.paper`.
PAPER = "paper"

#: Calibrated family -> the friction model whose ``paper()`` preset the calibrated
#: parameters replace (every family's box sets the fields it moves; the rest stay Table 1's).
_MODELS: dict[str, Callable[[], FrictionModel]] = {
    "lugre": LuGre.paper,
    "elastoplastic": ElastoPlastic.paper,
    "stiction_spring": StictionSpring.paper,
    "gms": GMS.paper,
    "gms_table1": GMS.paper,
}

#: Friction model name (CLI ``--friction``, TOML ``friction``) -> its ``paper()`` preset, with
#: Table 1's levels; ``none`` switches friction off.
FRICTION_MODELS: dict[str, Callable[[], FrictionModel | None]] = {
    "lugre": LuGre.paper,
    "elastoplastic": ElastoPlastic.paper,
    "coulomb": Coulomb.paper,
    "stiction_spring": StictionSpring.paper,
    "gms": GMS.paper,
    "none": lambda: None,
}

_FRICTION_PREFIX = "plant.friction."


@functools.lru_cache(maxsize=1)
def _records() -> dict[str, dict[str, Any]]:
    text = resources.files("ppr").joinpath("data", "calibrated.json").read_text()
    data: dict[str, dict[str, Any]] = json.loads(text)
    return data


def records() -> dict[str, dict[str, Any]]:
    """Every calibration run shipped with ppr: family -> its record (``parameters``: dotted
    path -> value in the field's unit; ``settings``, ``cost``, ``residuals``, ...)."""
    return json.loads(json.dumps(_records()))  # a copy: the cache stays as shipped


def names() -> tuple[str, ...]:
    """Every preset name: ``"paper"`` first, then the calibrated families, sorted."""
    return (PAPER, *sorted(f for f in _records() if f in _MODELS))


def paper() -> Plant:
    """Table 1 with the LuGre friction preset and the 1 um sensor (:meth:`ppr.Plant.paper`)."""
    return Plant.paper()


def _unknown(name: str) -> InvalidParameter:
    allowed = ", ".join(names())
    return InvalidParameter(f"invalid parameter preset = {name!r}: must be one of {allowed}",
                            "preset", repr(name), allowed)


def record(name: str) -> dict[str, Any]:
    """The calibration record of the calibrated preset ``name`` (a copy)."""
    if name not in _MODELS or name not in _records():
        raise _unknown(name)
    return records()[name]


def calibrated(name: str) -> Plant:
    """Table 1's motor, amplifier, screw and sensor with the friction family ``name`` at the
    parameters calibrated to the claims C1-C7 (not Table 1's friction values).

    Raises
    ------
    InvalidParameter
        ``name`` is not a calibrated family (see :func:`names`).
    """
    parameters = record(name)["parameters"]
    fields: dict[str, float] = {}
    for path, value in parameters.items():
        if not path.startswith(_FRICTION_PREFIX) or "." in path[len(_FRICTION_PREFIX):]:
            raise ValueError(f"calibrated.json: {name} sets {path!r}, not a friction field")
        fields[path[len(_FRICTION_PREFIX):]] = float(value)
    friction = dataclasses.replace(_MODELS[name](), **fields)
    return dataclasses.replace(Plant.paper(), friction=friction)


def get(name: str) -> Plant:
    """The plant of preset ``name``: :func:`paper` for ``"paper"``, else :func:`calibrated`."""
    if name == PAPER:
        return paper()
    return calibrated(name)
