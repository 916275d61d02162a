"""Named plants: the paper's Table 1, and friction calibrated to the paper's claims.

Every name is an entry of :data:`ppr.friction_registry.PRESETS`, which says what each keeps
of Table 1:

* ``paper`` is :meth:`ppr.Plant.paper`: every value of Table 1 as printed, the 1 um sensor and
  the :meth:`ppr.LuGre.paper` friction (the same plant as the Rust core's ``Plant::paper()``);
* ``lugre``, ``elastoplastic``, ``stiction_spring``, ``gms`` are friction families calibrated
  to the claims C1-C7 of :mod:`ppr.fidelity` (``ppr calibrate FAMILY``): Table 1's motor,
  amplifier, screw and sensor with that family's friction at the calibrated parameters, which
  move the friction levels and stiffness away from Table 1 (up to 2x);
  ``gms_keeps_levels`` is calibrated the same way with Table 1's friction levels kept and
  ``K_s`` moved. They are recorded, with the settings of the run that produced them, in the
  packaged ``ppr/data/calibrated.json``;
* ``gms_keeps_table1`` keeps every Table 1 value: a GMS friction with Table 1's levels and
  ``K_s`` (:func:`gms_keeps_table1`; which stiffness of the multi-element contact is Table 1's
  ``K_s`` is part of its parameters, ``stiffness_kept``) and only what the paper did not
  measure found by ``ppr.fidelity.search`` (``benches/search_table1.py``); its parameters are
  read from the search's record, ``ppr/data/search_table1.json`` (``"preset"``);
* ``gms_measures_table1`` keeps every Table 1 value and measures as Table 1: the paper's
  identification on it gives back J, D, T_s and K_s within 5 % (a one-element GMS: linear
  presliding, no asperities, no position field; issue 22), the rest found by the round-3
  search over such contacts (``benches/search_table1.py --space round3_linear``, record
  ``ppr/data/search_round3_linear.json``);
* ``gms_constant_lag`` keeps every Table 1 value (``K_s`` at break-away) with five
  equal-force elements, the reference simulator's constant-rate friction lag and a small
  screw-periodic level, found by the round-3 search (``--space round3``, record
  ``ppr/data/search_round3.json``): the preset holding the most claims, whose identification
  reads ``K_s`` high (the equal-force contact's initial stiffness).

The CLI (``ppr simulate --preset NAME``, ``ppr reproduce --preset NAME``), TOML sweeps
(``[base] plant = "NAME"``) and the report use these names. The retired names ``gms_table1``
and ``table1_gms`` are refused, naming the new ones.

This module is a leaf: it reads the packaged JSON and imports only the parameter types and
the registry.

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
import math
from importlib import resources
from typing import Any

from .errors import InvalidParameter
from .friction import GMS, FrictionModel, FrictionVariation
from .friction_registry import PRESETS, Preset
from .friction_registry import preset as _preset
from .plant import Plant

__all__ = ["PAPER", "GMS_KEEPS_TABLE1", "GMS_MEASURES_TABLE1", "GMS_CONSTANT_LAG", "calibrated", "get", "names", "paper", "record", "search_record",
           "records", "gms_keeps_table1", "keeps_table1", "initial_stiffness", "breakaway_stiffness",
           "searched"]

#: The name of the paper's preset, :meth:`ppr.Plant.paper`.
PAPER = "paper"
#: The preset found by the Table 1 search (every Table 1 value kept).
GMS_KEEPS_TABLE1 = "gms_keeps_table1"
#: The preset of the round-3 search holding the most claims (Table 1's values in it).
GMS_CONSTANT_LAG = "gms_constant_lag"
#: The preset found by the round-3 search that also measures as Table 1 (its identification
#: gives back J, D, T_s and K_s within 5 %).
GMS_MEASURES_TABLE1 = "gms_measures_table1"

_FRICTION_PREFIX = "plant.friction."

#: Table 1's friction levels (N m) and stiffness (N m/rad) fields.
LEVELS = ("coulomb_forward", "coulomb_backward", "static_forward", "static_backward")
STIFFNESS = ("stiffness_forward", "stiffness_backward")
#: What the paper did not measure: the GMS parameters a Table 1 GMS may set.
FREE = ("stribeck_velocity", "stribeck_shape", "attraction", "bristle_damping", "elements",
        "spread", "asperity_spread", "element_law", "stiffness_kept", "lag_law", "relaxation_rate",
        "texture", "correlation_length", "periodic_amplitude")
#: The free names that build the GMS's position field (:class:`ppr.FrictionVariation`):
#: ``texture`` is its static and Coulomb amplitudes (the random texture, relative),
#: ``correlation_length`` its ``l`` (mm), ``periodic_amplitude`` the screw's 4 mm part.
FIELD = ("texture", "correlation_length", "periodic_amplitude")
#: What "K_s kept" may mean for a multi-element contact (:func:`gms_keeps_table1`).
KEPT = ("breakaway", "initial")


def _harmonic(n: int) -> float:
    return float(sum(1.0 / i for i in range(1, n + 1)))


def _secant_share(g: GMS) -> float:
    """Break-away stiffness / initial stiffness of the virgin presliding curve."""
    if g.element_law == "equal_force":
        return 1.0 / _harmonic(g.elements)
    n = g.elements
    return float(sum((i / n) ** g.spread for i in range(1, n + 1)) / n)


def initial_stiffness(g: GMS) -> tuple[float, float]:
    """The initial stiffness (all elements stuck) of ``g`` forward / backward, N m/rad."""
    scale = _harmonic(g.elements) if g.element_law == "equal_force" else 1.0
    return g.stiffness_forward * scale, g.stiffness_backward * scale


def breakaway_stiffness(g: GMS) -> tuple[float, float]:
    """``T_s / delta_N``, the secant stiffness of ``g``'s virgin curve up to its last element's
    break-away, forward / backward, N m/rad (the ``K_s`` of Eq. 24's presliding range)."""
    k0 = initial_stiffness(g)
    return k0[0] * _secant_share(g), k0[1] * _secant_share(g)


def keeps_table1(friction: FrictionModel) -> bool:
    """True when ``friction`` has Table 1's levels exactly and its ``K_s`` (for a GMS: its
    initial or its break-away stiffness) is Table 1's on both sides (relative 1e-12)."""
    t1 = Plant.paper().friction
    if any(getattr(friction, k, None) != getattr(t1, k) for k in LEVELS):
        return False
    ks = tuple(getattr(t1, k) for k in STIFFNESS)
    if not isinstance(friction, GMS):
        return tuple(getattr(friction, k) for k in STIFFNESS) == ks
    return any(all(math.isclose(a, b, rel_tol=1e-12) for a, b in zip(f(friction), ks))
               for f in (initial_stiffness, breakaway_stiffness))


def gms_keeps_table1(**free: Any) -> GMS:
    """A GMS friction with Table 1's levels and ``K_s``, and the free parameters ``free``
    (names of :data:`FREE`; the rest from :meth:`ppr.GMS.paper`).

    A GMS contact has a concave virgin presliding curve: an initial stiffness (all elements
    stuck) and a smaller secant stiffness ``T_s / delta_N`` up to its last element's
    break-away. Table 1's ``K_s`` can be one of them, not both; ``stiffness_kept`` says which:

    * ``"breakaway"`` (default): the curve reaches ``T_s`` at Eq. 24's ``T_s / K_s`` = 3.9 /
      5.4 um at the table (equal-force law: the field ``stiffness_* = K_s``; equal-stiffness
      law: ``K_s N / sum_i (i/N)**p``); the initial stiffness is higher;
    * ``"initial"``: the initial stiffness is ``K_s`` (equal-stiffness law: the field is
      ``K_s``; equal-force law: ``K_s / H_N``); the break-away comes later than 3.9 / 5.4 um.

    The names of :data:`FIELD` give the contact a position field (seed 0; the search's tables
    replace it): ``texture`` (relative: the static and Coulomb amplitudes of the random
    texture), ``correlation_length`` (mm) and ``periodic_amplitude`` (relative: the screw's
    4 mm period). Table 1's levels stay the field's means.
    """
    bad = sorted(set(free) - set(FREE))
    if bad:
        raise InvalidParameter(f"invalid parameter {bad[0]}: Table 1's values are fixed; free are "
                               f"{', '.join(FREE)}", bad[0], repr(free[bad[0]]), ", ".join(FREE))
    kept = free.pop("stiffness_kept", "breakaway")
    if kept not in KEPT:
        raise InvalidParameter(f"invalid parameter stiffness_kept = {kept!r}: must be one of {list(KEPT)}",
                               "stiffness_kept", repr(kept), ", ".join(KEPT))
    position_field = {k: free.pop(k) for k in FIELD if k in free}
    t1 = Plant.paper().friction
    if "elements" in free:
        free["elements"] = int(free["elements"])
    g = dataclasses.replace(GMS.paper(), **{k: getattr(t1, k) for k in LEVELS + STIFFNESS}, **free)
    texture = float(position_field.get("texture", 0.0))
    periodic = float(position_field.get("periodic_amplitude", 0.0))
    if texture > 0.0 or periodic > 0.0:
        changes = {"static_amplitude": texture, "coulomb_amplitude": texture, "periodic_amplitude": periodic}
        if "correlation_length" in position_field:
            changes["correlation_length"] = float(position_field["correlation_length"])
        g = dataclasses.replace(g, variation=FrictionVariation(**changes))
    # the field that makes the chosen stiffness Table 1's K_s
    to_field = (1.0 / _secant_share(g) if kept == "breakaway" else 1.0) / (
        _harmonic(g.elements) if g.element_law == "equal_force" else 1.0)
    g = dataclasses.replace(g, stiffness_forward=t1.stiffness_forward * to_field,
                            stiffness_backward=t1.stiffness_backward * to_field)
    if not keeps_table1(g):  # pragma: no cover - a bug in the lines above
        raise AssertionError(f"gms_keeps_table1 lost a Table 1 value: {g}")
    return g


def _entry(name: str, source: str) -> Preset:
    """The registry entry of preset ``name``, which must be built from ``source``."""
    entry = _preset(name)
    if entry.source != source:
        allowed = ", ".join(n for n, p in PRESETS.items() if p.source == source)
        raise InvalidParameter(f"invalid parameter preset = {name!r}: not a {source} preset ({allowed})",
                               "preset", repr(name), allowed)
    return entry


@functools.lru_cache(maxsize=None)
def _search(record: str) -> dict[str, Any]:
    text = resources.files("ppr").joinpath("data", record).read_text()
    data: dict[str, Any] = json.loads(text)
    return data


def _searched_record(name: str) -> dict[str, Any]:
    preset: dict[str, Any] = _search(_entry(name, "searched").record)["preset"]
    return preset


def search_record(name: str = GMS_KEEPS_TABLE1) -> dict[str, Any]:
    """The record of the search behind the searched preset ``name`` (a copy): its budget,
    evaluations, wall time (``seconds``), executor, conflict tables, the robust scores of
    its best candidates and the ``preset`` chosen (``benches/search_table1.py``)."""
    return json.loads(json.dumps(_search(_entry(name, "searched").record)))


def searched(name: str = GMS_KEEPS_TABLE1) -> Plant:
    """Table 1's plant with the friction of the searched preset ``name``: every Table 1 value
    kept, the free GMS parameters recorded by its search."""
    parameters = dict(_searched_record(name)["parameters"])
    return dataclasses.replace(Plant.paper(), friction=gms_keeps_table1(**parameters))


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
    """Every preset name of the registry: ``"paper"`` first, then the calibrated and the
    searched presets, sorted."""
    return (PAPER, *sorted(n for n in PRESETS if n != PAPER))


def paper() -> Plant:
    """Table 1 with the LuGre friction preset and the 1 um sensor (:meth:`ppr.Plant.paper`)."""
    return Plant.paper()


def record(name: str) -> dict[str, Any]:
    """The calibration record of the calibrated preset ``name`` (a copy)."""
    _entry(name, "calibrated")
    return records()[name]


def calibrated(name: str) -> Plant:
    """Table 1's motor, amplifier, screw and sensor with the friction family ``name`` at the
    parameters calibrated to the claims C1-C7 (not Table 1's friction values): the registry's
    ``start()`` friction with the recorded parameters set.

    Raises
    ------
    InvalidParameter
        ``name`` is not a calibrated preset (see :func:`names`).
    """
    entry = _entry(name, "calibrated")
    parameters = records()[name]["parameters"]
    fields: dict[str, float] = {}
    for path, value in parameters.items():
        if not path.startswith(_FRICTION_PREFIX) or "." in path[len(_FRICTION_PREFIX):]:
            raise InvalidParameter(f"invalid parameter {path} in calibrated.json's {name}: not a friction field",
                                   path, repr(value), "plant.friction.<field>")
        fields[path[len(_FRICTION_PREFIX):]] = float(value)
    friction: FrictionModel = dataclasses.replace(entry.start(), **fields)
    return dataclasses.replace(Plant.paper(), friction=friction)


def get(name: str) -> Plant:
    """The plant of preset ``name``, built as its registry entry says (``source``):
    :func:`paper`, :func:`calibrated` or :func:`searched`.

    Raises
    ------
    InvalidParameter
        ``name`` is not a preset; a retired name is refused naming the new one.
    """
    source = _preset(name).source
    if source == "table1":
        return paper()
    if source == "calibrated":
        return calibrated(name)
    if source == "searched":
        return searched(name)
    raise AssertionError(f"preset {name!r}: unknown source {source!r}")  # pragma: no cover
