"""The friction registry: every friction model and every preset name ppr accepts, one entry each.

Presets (:mod:`ppr.presets`), the CLI (``--friction``, ``--preset``), TOML sweeps (``[base]
friction`` and ``plant``), ``ppr compare`` and the calibration (``ppr calibrate FAMILY``,
:mod:`ppr.fidelity.families`) all read these two tables and nothing else:

* :data:`MODELS` - friction model name -> :class:`Model`: its class, its ``paper()`` preset
  (Table 1's levels), the stepper ``ppr compare`` runs it on (or None: not compared) and what
  of Table 1 the preset keeps;
* :data:`PRESETS` - preset name -> :class:`Preset`: its friction model, how its plant is built
  (Table 1 as printed, calibrated to the claims C1-C7, or found by the Table 1 search), the
  friction its calibration starts from (and its recorded parameters replace), its
  calibration box, its packaged record and what of Table 1 it keeps.

A lookup is exhaustive: an unknown name raises :class:`~ppr.InvalidParameter` naming the
allowed names, a retired name (:data:`RETIRED`) names its new one; nothing falls back.

Adding a friction model in Python is one :class:`Model` entry (and, to calibrate it, one
:class:`Preset` entry with its box and its record in ``ppr/data/calibrated.json``).

>>> from ppr import friction_registry as registry
>>> registry.model("stiction_spring").compare_stepper
'exact'
>>> registry.preset("gms_keeps_table1").source
'searched'
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Literal, Mapping

from .errors import InvalidParameter
from .friction import _TABLE1_LEVELS, GMS, Coulomb, ElastoPlastic, FrictionModel, LuGre, StictionSpring

__all__ = ["Model", "Preset", "MODELS", "PRESETS", "RETIRED", "model", "model_of", "preset",
           "compared", "compared_presets", "calibration_families", "calibration_family"]

#: A calibration box: dotted path -> (low, high), in the unit of the field.
Box = Mapping[str, "tuple[float, float]"]


@dataclass(frozen=True)
class Model:
    """A friction model by name (CLI ``--friction``, TOML ``friction``, ``ppr compare``).

    Attributes
    ----------
    name : str
        Its name, e.g. ``"lugre"``; ``"none"`` switches friction off.
    kind : type or None
        The friction class (:class:`ppr.LuGre`, ...); None for ``"none"``.
    preset : callable
        Builds its ``paper()`` preset (None for ``"none"``).
    compare_stepper : str or None
        The stepper the trials of ``ppr compare`` run it on; None: ``ppr compare`` leaves it out.
    keeps : str
        What of Table 1 the preset keeps, in one line.
    """

    name: str
    kind: type | None
    preset: Callable[[], FrictionModel | None]
    compare_stepper: str | None
    keeps: str


@dataclass(frozen=True)
class Preset:
    """A named plant (``--preset``, TOML ``[base] plant``, ``ppr calibrate FAMILY``, ``ppr
    compare --friction``: :func:`compared_presets`).

    Attributes
    ----------
    name : str
        Its name, e.g. ``"gms_keeps_levels"``.
    model : str
        The name of its friction model in :data:`MODELS`.
    source : {"table1", "calibrated", "searched"}
        How :func:`ppr.presets.get` builds it: Table 1 as printed (:meth:`ppr.Plant.paper`);
        Table 1's plant with the friction ``start()`` and the parameters recorded in
        ``ppr/data/calibrated.json`` under ``name``; or Table 1's plant with the GMS friction
        the Table 1 search recorded in ``record`` (:func:`ppr.presets.searched`).
    start : callable
        The friction its recorded parameters replace: the start of its calibration (of the
        search, for ``"searched"``: :func:`ppr.presets.gms_keeps_table1` sets the free
        parameters of :meth:`ppr.GMS.paper`).
    box : mapping or None
        The calibration box (dotted path -> (low, high), units of the fields); empty: nothing
        is free (``ppr calibrate paper`` scores Table 1); None: not a calibration family.
    record : str
        The packaged data file it is read from (``""``: none).
    keeps : str
        What of Table 1 it keeps, in one line.
    """

    name: str
    model: str
    source: Literal["table1", "calibrated", "searched"]
    start: Callable[[], FrictionModel]
    box: Box | None
    record: str
    keeps: str


#: Friction model name -> its entry.
MODELS: Mapping[str, Model] = MappingProxyType({m.name: m for m in (
    Model("lugre", LuGre, LuGre.paper, "auto",
          "Table 1's levels and K_s, with v_s = 5e-3 rad/s and a critically damped sigma1 (not in Table 1)"),
    Model("elastoplastic", ElastoPlastic, ElastoPlastic.paper, "auto",
          "Table 1's levels and K_s, the LuGre preset's dynamics, elastic to 98 % of the breakaway"),
    Model("coulomb", Coulomb, Coulomb.paper, None, "Table 1's levels (no presliding stiffness)"),
    Model("stiction_spring", StictionSpring, StictionSpring.paper, "exact",
          "Table 1's levels and K_s, the LuGre preset's sigma1"),
    Model("gms", GMS, GMS.paper, "auto",
          "Table 1's levels and K_s (the elements' field stiffness), N = 4 elements, not calibrated"),
    Model("none", None, lambda: None, None, "no friction"),
)})

# Table 1's friction levels, N m, the centre of the calibration boxes.
_LEVELS = _TABLE1_LEVELS


def _levels(spread: float = 0.2) -> dict[str, tuple[float, float]]:
    return {f"plant.friction.{k}": (v * (1 - spread), v * (1 + spread)) for k, v in _LEVELS.items()}


def _stiffness(low: float = 20.0, high: float = 400.0) -> dict[str, tuple[float, float]]:
    return {f"plant.friction.stiffness_{s}": (low, high) for s in ("forward", "backward")}


def _bristle() -> dict[str, tuple[float, float]]:
    return {"plant.friction.stribeck_velocity": (2e-4, 5e-2), "plant.friction.bristle_damping": (0.05, 3.0)}


def _gms_keeps_levels_start() -> GMS:
    """GMS with Table 1's levels kept (not fitted), started where its virgin presliding curve
    meets C6: with ``N = 4``, ``p = 1`` the curve reaches ``T_s`` at ``delta_N = N T_s /
    (K_s sum_i (i/N)^p)`` = ``1.6 T_s / K_s``, so 4.0 / 5.25 um at the table (mid-band) need
    ``K_s`` = 112 / 129 N m/rad; ``v_s`` = 0.05 rad/s keeps the static level under the loading's
    presliding speeds."""
    g = GMS.paper()
    per_um = 1e-3 / (4.0 / (2.0 * math.pi))  # rad per um at the table
    k = [1.6 * t / (x * per_um) for t, x in ((g.static_forward, 4.0), (g.static_backward, 5.25))]
    return dataclasses.replace(g, stiffness_forward=round(k[0]), stiffness_backward=round(k[1]),
                               stribeck_velocity=0.05)


_CALIBRATED = "calibrated.json"
_MOVED = "{} friction calibrated to the claims C1-C7: levels (+-20 %) and K_s moved off Table 1"

#: Preset name -> its entry (``paper`` first).
PRESETS: Mapping[str, Preset] = MappingProxyType({p.name: p for p in (
    Preset("paper", "lugre", "table1", LuGre.paper, MappingProxyType({}), "",
           "every Table 1 value as printed, LuGre friction (ppr.Plant.paper())"),
    Preset("lugre", "lugre", "calibrated", LuGre.paper,
           MappingProxyType({**_stiffness(), **_levels(), **_bristle()}), _CALIBRATED,
           _MOVED.format("LuGre")),
    Preset("elastoplastic", "elastoplastic", "calibrated", ElastoPlastic.paper,
           MappingProxyType({**_stiffness(), **_levels(), **_bristle(),
                             "plant.friction.breakaway_ratio": (0.05, 0.99)}), _CALIBRATED,
           _MOVED.format("elasto-plastic")),
    Preset("stiction_spring", "stiction_spring", "calibrated", StictionSpring.paper,
           MappingProxyType({**_stiffness(), **_levels(), "plant.friction.bristle_damping": (0.05, 3.0)}),
           _CALIBRATED,
           _MOVED.format("stiction-spring")),
    Preset("gms", "gms", "calibrated", GMS.paper,
           MappingProxyType({**_stiffness(), **_levels(), **_bristle(),
                             "plant.friction.spread": (0.0, 3.0),
                             "plant.friction.attraction": (0.5, 200.0),
                             "plant.friction.asperity_spread": (0.0, 0.6)}), _CALIBRATED,
           _MOVED.format("GMS")),
    Preset("gms_keeps_levels", "gms", "calibrated", _gms_keeps_levels_start,
           MappingProxyType({**_stiffness(50.0, 250.0),
                             "plant.friction.stribeck_velocity": (5e-3, 0.2),
                             "plant.friction.bristle_damping": (0.05, 2.0),
                             "plant.friction.spread": (0.0, 4.0),
                             "plant.friction.attraction": (1.0, 500.0),
                             "plant.friction.asperity_spread": (0.0, 0.6)}), _CALIBRATED,
           "GMS friction calibrated to the claims C1-C7: Table 1's levels kept, K_s moved off Table 1"),
    Preset("gms_keeps_table1", "gms", "searched", GMS.paper, None, "search_table1.json",
           "GMS friction keeping every Table 1 value (levels and K_s); only what the paper did not "
           "measure found by the Table 1 search"),
    Preset("gms_measures_table1", "gms", "searched", GMS.paper, None, "search_round3_linear.json",
           "one-element GMS friction keeping every Table 1 value whose identification gives them "
           "back (linear presliding, no asperities, no position field); the rest found by the "
           "round-3 search"),
    Preset("gms_constant_lag", "gms", "searched", GMS.paper, None, "search_round3.json",
           "equal-force GMS friction keeping every Table 1 value (K_s at break-away) with the "
           "reference simulator's constant-rate friction lag and the screw's periodic part, found "
           "by the round-3 search; its identification reads K_s high (its initial stiffness)"),
)})

#: Retired preset names -> the name they now go by (refused, naming it).
RETIRED: Mapping[str, str] = MappingProxyType({"gms_table1": "gms_keeps_levels",
                                               "table1_gms": "gms_keeps_table1"})


def _refuse(parameter: str, name: object, allowed: tuple[str, ...]) -> InvalidParameter:
    text = ", ".join(allowed)
    new = RETIRED.get(name) if isinstance(name, str) else None
    renamed = "" if new is None else (f"renamed {new} ({PRESETS[new].keeps})"
                                      + ("; " if new in allowed else ", which is not accepted here; "))
    return InvalidParameter(f"invalid parameter {parameter} = {name!r}: {renamed}must be one of {text}",
                            parameter, repr(name), text)


def model(name: str, parameter: str = "friction") -> Model:
    """The friction model ``name``.

    Raises
    ------
    InvalidParameter
        ``name`` is not in :data:`MODELS` (the error names ``parameter`` and the allowed names).
    """
    if not isinstance(name, str) or name not in MODELS:
        raise _refuse(parameter, name, tuple(MODELS))
    return MODELS[name]


def model_of(friction: FrictionModel | None) -> Model:
    """The entry of the friction model ``friction`` is an instance of (``"none"`` for None)."""
    for m in MODELS.values():
        if (m.kind is None and friction is None) or (m.kind is not None and type(friction) is m.kind):
            return m
    raise InvalidParameter(f"invalid parameter plant.friction = {friction!r}: not a friction model of "
                           f"the registry ({', '.join(MODELS)})", "plant.friction", repr(friction),
                           ", ".join(MODELS))


def preset(name: str, parameter: str = "preset") -> Preset:
    """The preset ``name``.

    Raises
    ------
    InvalidParameter
        ``name`` is not in :data:`PRESETS`; a retired name (:data:`RETIRED`) is refused with
        the name it goes by now.
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise _refuse(parameter, name, tuple(PRESETS))
    return PRESETS[name]


def compared() -> tuple[str, ...]:
    """The friction models ``ppr compare`` runs (those with a ``compare_stepper``), in order."""
    return tuple(n for n, m in MODELS.items() if m.compare_stepper is not None)


def compared_presets() -> tuple[str, ...]:
    """The presets ``ppr compare`` can run as friction entries beside the models of
    :func:`compared`, in order: those of a compared model whose name is not a model's (the
    calibrated ``lugre``, ..., ``gms`` would read as the models' ``paper()`` presets) and not
    Table 1's (``paper``: the ``lugre`` model's preset itself)."""
    models = compared()
    return tuple(n for n, p in PRESETS.items()
                 if p.model in models and n not in MODELS and p.source != "table1")


def calibration_families() -> tuple[str, ...]:
    """The presets ``ppr calibrate FAMILY`` accepts (those with a box), sorted."""
    return tuple(sorted(n for n, p in PRESETS.items() if p.box is not None))


def calibration_family(name: str) -> Preset:
    """The preset ``name`` as a calibration family (``ppr calibrate FAMILY``).

    Raises
    ------
    InvalidParameter
        ``name`` is not one of :func:`calibration_families` (a retired name names its new one).
    """
    families = calibration_families()
    if not isinstance(name, str) or name not in families:
        raise _refuse("family", name, families)
    return PRESETS[name]
