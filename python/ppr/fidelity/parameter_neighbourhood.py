"""A plant's parameters along dotted paths, and the neighbourhood of draws around them.

* :func:`value_at` / :func:`with_values`: read and set values at dotted paths
  (``"plant.friction.static_forward"``, the paths of :meth:`ppr.MonteCarlo.paths`);
* :func:`neighbourhood`: ``points`` parameter sets around a plant, every friction parameter
  (:func:`friction_paths`) scaled by an independent factor uniform in ``1 +- spread``, drawn
  from the Monte Carlo engine's counter-based streams (the same on every machine).

Both the calibration (a robust fit's cost) and the robust scoring (:mod:`.robust`) draw from
it.
"""

from __future__ import annotations

from typing import Any, Mapping

from ..controllers import PID, PPR
from ..errors import InvalidParameter
from ..monte_carlo import paths as _paths
from ..monte_carlo.distributions import Uniform
from ..monte_carlo.sweep import MonteCarlo
from ..plant import Plant

__all__ = ["SEED", "value_at", "with_values", "friction_paths", "neighbourhood"]

#: The seed of the neighbourhood and tables drawn by default.
SEED = 2004
#: Friction fields that are not scaled (integers, seeds, places).
_FIXED = ("seed", "modes", "elements", "start_position")


def value_at(plant: Plant, path: str) -> float:
    """The value at the dotted path ``path`` (``"plant.friction.static_forward"``) of ``plant``."""
    obj: Any = plant
    for part in path.split(".")[1:]:
        obj = getattr(obj, part)
    return float(obj)


def with_values(plant: Plant, values: Mapping[str, float]) -> Plant:
    """``plant`` with ``values`` set along their dotted paths (``"plant.friction.static_forward"``)."""
    new, _, _ = _paths.apply(plant, PID.paper(), 0.0, list(values.items()))
    return new


def friction_paths(plant: Plant) -> list[str]:
    """The friction parameters the neighbourhood scales: every numeric friction path but
    integers, seeds and start positions, and those at 0."""
    paths = [p for p in MonteCarlo(plant, PPR.paper()).paths()
             if p.startswith("plant.friction.") and p.rsplit(".", 1)[1] not in _FIXED]
    return [p for p in paths if value_at(plant, p) != 0.0]


def neighbourhood(plant: Plant, points: int, spread: float = 0.05,
                  seed: int = SEED) -> list[tuple[dict[str, float], Plant | None]]:
    """``points`` parameter sets around ``plant`` (values, and the plant, or None when the
    parameter objects reject the combination, e.g. ``T_c`` drawn above ``T_s``)."""
    if not (0.0 <= spread < 1.0):
        raise InvalidParameter(f"invalid parameter spread = {spread!r}: must be in [0, 1)",
                               "spread", repr(spread), "[0, 1)")
    if points < 1:
        raise InvalidParameter(f"invalid parameter points = {points!r}: must be >= 1", "points",
                               repr(points), ">= 1")
    vary = {}
    for p in friction_paths(plant):
        v = value_at(plant, p)
        lo, hi = sorted((v * (1 - spread), v * (1 + spread)))
        vary[p] = Uniform(lo, hi)
    spec = MonteCarlo(plant, PPR.paper(), vary=vary, seed=seed)
    out: list[tuple[dict[str, float], Plant | None]] = []
    for i in range(points):
        values = dict(spec.trial_values(i))
        try:
            out.append((values, with_values(plant, values)))
        except InvalidParameter:
            out.append((values, None))
    return out
