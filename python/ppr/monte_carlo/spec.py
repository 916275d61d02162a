"""The specification of a sweep, :class:`SweepSpec`: what :class:`ppr.MonteCarlo` runs."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from .._core import (
    sweep_paths as _sweep_paths,
    sweep_trial_seed as _sweep_trial_seed,
    sweep_trial_values as _sweep_trial_values,
    sweep_validate as _sweep_validate,
    DEFAULT_STEP_TOLERANCE,
)
from ..controllers import PID, PPR, AnyController, OpenLoop, is_builtin, python_controller
from ..errors import InvalidParameter
from ..plant import Plant
from ..simulation import STEPPERS
from .distributions import Choice, Fixed, Grid, LogNormal, Normal, SignedUniform, Truncated, Uniform

__all__ = ["SweepSpec"]

#: What the core validates and draws with in place of a controller written in Python (it
#: has no parameter paths; the trials run through ``ppr.simulate`` with the real one).
_STAND_IN = OpenLoop([0.0])

_DISTRIBUTIONS = (Fixed, Uniform, SignedUniform, Normal, LogNormal, Truncated, Choice, Grid)


def _number(name: str, value: Any, allowed: str, ok) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be {allowed}",
                               name, repr(value), allowed)
    v = float(value)
    if not (math.isfinite(v) and ok(v)):
        raise InvalidParameter(f"invalid parameter {name} = {value!r}: must be {allowed}",
                               name, repr(value), allowed)
    return v


@dataclass(frozen=True)
class SweepSpec:
    """The fields, checks and draws of a sweep: :class:`ppr.MonteCarlo` without the verb that
    runs it (its parameters are documented there).

    The layers that run a sweep and hold its rows (:mod:`~ppr.monte_carlo.run`,
    :mod:`~ppr.monte_carlo.python_trials`, :mod:`~ppr.monte_carlo.result`) read a sweep
    through this class, below :class:`~ppr.MonteCarlo`, so that none of them imports the
    class that calls them.
    """

    plant: Plant
    controller: PID | PPR | AnyController
    vary: Mapping[str, Any] = field(default_factory=dict)
    reference: float = 0.1
    duration: float = 2.0
    sample_rate: float = 250.0
    substep: float = 10e-6
    seed: int = 0
    tolerance: float = 1e-3
    stuck_band: tuple[float, float] = (1.5e-3, 4e-3)
    stepper: str = "auto"
    step_tolerance: float = DEFAULT_STEP_TOLERANCE
    computation_delay: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.vary, Mapping):
            raise InvalidParameter(f"invalid parameter vary = {self.vary!r}: must be a mapping of "
                                   "paths to distributions", "vary", repr(self.vary),
                                   "a mapping of dotted paths to distributions")
        vary = dict(self.vary)
        for path, dist in vary.items():
            if not isinstance(path, str):
                raise InvalidParameter(f"invalid parameter vary key {path!r}: must be a dotted path",
                                       "vary", repr(path), "a dotted path (str)")
            if not isinstance(dist, _DISTRIBUTIONS):
                raise InvalidParameter(
                    f"invalid parameter vary[{path!r}] = {dist!r}: must be ppr.Fixed, Uniform, "
                    "SignedUniform, Normal, LogNormal, Truncated, Choice or Grid", path, repr(dist),
                    "Fixed, Uniform, SignedUniform, Normal, LogNormal, Truncated, Choice or Grid")
        object.__setattr__(self, "vary", vary)
        if not is_builtin(self.controller):
            python_controller(self.controller)  # raises InvalidParameter unless it is one
            for path in vary:
                if path == "controller" or path.startswith("controller."):
                    raise InvalidParameter(
                        f"invalid parameter vary[{path!r}]: a controller written in Python has no "
                        "parameter paths", f"vary[{path!r}]", repr(path),
                        "a path of plant.* or reference (a Python controller has none)")
        s = self.seed
        if isinstance(s, bool) or not hasattr(s, "__index__") or not 0 <= int(s) < 2**64:
            raise InvalidParameter(f"invalid parameter seed = {s!r}: must be an integer in [0, 2**64)",
                                   "seed", repr(s), "an integer in [0, 2**64)")
        object.__setattr__(self, "seed", int(s))
        object.__setattr__(self, "reference", _number("reference", self.reference, "a finite number (mm)", lambda v: True))
        for name, allowed in (("duration", "> 0 (s)"), ("sample_rate", "> 0 (Hz)"),
                              ("substep", "> 0 (s)"), ("tolerance", "> 0 (mm)"),
                              ("step_tolerance", "> 0 (mm)")):
            object.__setattr__(self, name, _number(name, getattr(self, name), allowed, lambda v: v > 0))
        band = self.stuck_band
        if isinstance(band, (str, bytes)) or not hasattr(band, "__len__") or len(band) != 2:
            raise InvalidParameter(f"invalid parameter stuck_band = {band!r}: must be a pair (low, high) in mm",
                                   "stuck_band", repr(band), "a pair (low, high), mm")
        object.__setattr__(self, "stuck_band", (
            _number("stuck_band.low", band[0], "a finite number >= 0 (mm)", lambda v: v >= 0),
            _number("stuck_band.high", band[1], "a finite number >= stuck_band.low (mm)", lambda v: True)))
        if not isinstance(self.stepper, str):  # its value and friction model: the core's check
            allowed = ", ".join(f'"{s}"' for s in STEPPERS[:-1]) + f' or "{STEPPERS[-1]}"'
            raise InvalidParameter(f"invalid parameter stepper = {self.stepper!r}: must be {allowed}",
                                   "stepper", repr(self.stepper), allowed)
        if not isinstance(self.computation_delay, (bool, np.bool_)):
            raise InvalidParameter(
                f"invalid parameter computation_delay = {self.computation_delay!r}: must be True or False",
                "computation_delay", repr(self.computation_delay), "True or False")
        object.__setattr__(self, "computation_delay", bool(self.computation_delay))
        _sweep_validate(self)

    def __hash__(self) -> int:
        return hash((self.plant, self.controller, tuple(self.vary.items()), self.reference,
                     self.duration, self.sample_rate, self.substep, self.seed, self.tolerance,
                     self.stuck_band, self.stepper, self.step_tolerance, self.computation_delay))

    # -- what the core takes -------------------------------------------------------------

    @property
    def grid(self) -> list[tuple[str, list[float]]]:
        """The grid axes ``(path, values)``, in ``vary`` order (last fastest)."""
        return [(p, list(d.values)) for p, d in self.vary.items() if isinstance(d, Grid)]

    @property
    def varied(self) -> list[tuple[str, tuple]]:
        """The drawn parameters ``(path, distribution tuple)``, in ``vary`` order."""
        return [(p, d.to_core()) for p, d in self.vary.items() if not isinstance(d, Grid)]

    @property
    def grid_size(self) -> int:
        """``G``, the number of grid points (1 without a grid)."""
        return math.prod(len(d) for d in self.vary.values() if isinstance(d, Grid))

    @property
    def columns(self) -> list[str]:
        """The varied paths in the order of the result's columns: grid first, then drawn."""
        return [p for p, _ in self.grid] + [p for p, _ in self.varied]

    @property
    def core_controller(self) -> Any:
        """The controller the core sees: a Python controller has no paths, so the core sees a
        stand-in without any."""
        return self.controller if is_builtin(self.controller) else _STAND_IN

    @property
    def python_controller(self) -> bool:
        """Whether the controller is written in Python (its trials run in processes)."""
        return not is_builtin(self.controller)

    def paths(self) -> list[str]:
        """Every path this plant and controller allow in ``vary`` (incl. ``"reference"``)."""
        return list(_sweep_paths(self.plant, self.controller))

    def trial_values(self, trial: int) -> list[tuple[str, float]]:
        """The values trial ``trial`` uses, ``(path, value)``, as the core draws them."""
        return list(_sweep_trial_values(self, int(trial)))

    def trial_seed(self, trial: int) -> int:
        """The sensor-noise seed of trial ``trial`` (``seed`` of :func:`ppr.simulate` to replay it)."""
        return int(_sweep_trial_seed(self.seed, int(trial)))
