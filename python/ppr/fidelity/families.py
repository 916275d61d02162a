"""The friction model families calibrated to the claims and their search boxes; the
calibrated parameter sets shipped with ppr are read by :mod:`ppr.presets`
(``ppr/data/calibrated.json``).

Every family starts from Table 1's plant with its ``paper()`` preset. The friction levels may
move +-20 % around Table 1 (the paper identified them, Sec. 2); the dynamic parameters
(stiffness, Stribeck velocity, damping, breakaway ratio) range widely: they are what the
claims constrain. ``gms_table1`` is the GMS model with Table 1's levels kept and fewer free
parameters (a smaller search), started from its analytic fit to C6. ``calibrated.json`` is
written by ``ppr calibrate FAMILY --out FILE`` and records, per family, the settings of the
run that produced it, so it can be re-made. ``paper`` is Table 1 itself (an empty box).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

from .. import friction as _friction
from .. import presets
from ..errors import InvalidParameter
from ..plant import Plant

__all__ = ["FAMILIES", "base_plant", "bounds"]

_LEVELS = {"coulomb_forward": 0.20, "coulomb_backward": 0.41, "static_forward": 0.44, "static_backward": 0.67}


def _levels(spread: float = 0.2) -> dict[str, tuple[float, float]]:
    return {f"plant.friction.{k}": (v * (1 - spread), v * (1 + spread)) for k, v in _LEVELS.items()}


def _stiffness(low: float = 20.0, high: float = 400.0) -> dict[str, tuple[float, float]]:
    return {f"plant.friction.stiffness_{s}": (low, high) for s in ("forward", "backward")}


def _bristle() -> dict[str, tuple[float, float]]:
    return {"plant.friction.stribeck_velocity": (2e-4, 5e-2), "plant.friction.bristle_damping": (0.05, 3.0)}


def _families() -> dict[str, tuple[Callable[[], Any], dict[str, tuple[float, float]]]]:
    out: dict[str, tuple[Callable[[], Any], dict[str, tuple[float, float]]]] = {
        "lugre": (_friction.LuGre.paper, {**_stiffness(), **_levels(), **_bristle()}),
        "elastoplastic": (_friction.ElastoPlastic.paper,
                          {**_stiffness(), **_levels(), **_bristle(),
                           "plant.friction.breakaway_ratio": (0.05, 0.99)}),
        "stiction_spring": (_friction.StictionSpring.paper,
                            {**_stiffness(), **_levels(), "plant.friction.bristle_damping": (0.05, 3.0)}),
    }
    gms = _friction.GMS
    out["gms"] = (gms.paper, {**_stiffness(), **_levels(), **_bristle(),
                              "plant.friction.spread": (0.0, 3.0),
                              "plant.friction.attraction": (0.5, 200.0),
                              "plant.friction.asperity_spread": (0.0, 0.6)})
    # the Table 1 preset itself, not calibrated (an empty box): ppr.Plant.paper()
    out[presets.PAPER] = (_friction.LuGre.paper, {})
    out["gms_table1"] = (_gms_table1, {**_stiffness(50.0, 250.0),
                                       "plant.friction.stribeck_velocity": (5e-3, 0.2),
                                       "plant.friction.bristle_damping": (0.05, 2.0),
                                       "plant.friction.spread": (0.0, 4.0),
                                       "plant.friction.attraction": (1.0, 500.0),
                                       "plant.friction.asperity_spread": (0.0, 0.6)})
    return out


def _gms_table1() -> Any:
    """GMS with Table 1's levels kept (not fitted), started where its virgin presliding curve
    meets C6: with ``N = 4``, ``p = 1`` the curve reaches ``T_s`` at ``delta_N = N T_s /
    (K_s sum_i (i/N)^p)`` = ``1.6 T_s / K_s``, so 4.0 / 5.25 um at the table (mid-band) need
    ``K_s`` = 112 / 129 N m/rad; ``v_s`` = 0.05 rad/s keeps the static level under the loading's
    presliding speeds."""
    g = _friction.GMS.paper()
    per_um = 1e-3 / (4.0 / (2.0 * 3.141592653589793))  # rad per um at the table
    k = [1.6 * t / (x * per_um) for t, x in ((g.static_forward, 4.0), (g.static_backward, 5.25))]
    return dataclasses.replace(g, stiffness_forward=round(k[0]), stiffness_backward=round(k[1]),
                               stribeck_velocity=0.05)


#: Family name -> (preset friction factory, search box of dotted paths).
FAMILIES = _families()


def _family(name: str) -> tuple[Callable[[], Any], dict[str, tuple[float, float]]]:
    if name not in FAMILIES:
        raise InvalidParameter(f"invalid parameter family = {name!r}: must be one of {sorted(FAMILIES)}",
                               "family", repr(name), ", ".join(sorted(FAMILIES)))
    return FAMILIES[name]


def base_plant(family: str) -> Plant:
    """Table 1's plant (:meth:`ppr.Plant.paper`) with the family's ``paper()`` friction."""
    return dataclasses.replace(Plant.paper(), friction=_family(family)[0]())


def bounds(family: str) -> dict[str, tuple[float, float]]:
    """The family's search box (path -> (low, high), units of the fields)."""
    return dict(_family(family)[1])
