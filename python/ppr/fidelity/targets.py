"""Calibration targets: a quantity the library simulates, the value (or band) wanted, a
tolerance and a weight.

Quantities (each names the experiments of :mod:`ppr.fidelity.evidence` it needs, so one
evaluation runs each experiment once for all targets):

* :class:`Presliding` - displacement at the friction peak under Fig. 12's loading, um;
* :class:`Breakaway` - the friction peak itself under that loading (0.0626 N m/s), N m;
* :class:`PulseDisplacement` - mean displacement of the measured 0.1 V, 4 ms pulses, um;
* :class:`StepMetric` - a metric of one of the six steps under PPR or the best PID;
* :class:`ClaimMargin` - the margin of one of the claims C1-C7 (0 when it holds).

:data:`CLAIM_TARGETS` is the built-in set: the seven claims, each wanted at margin 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence, Union

import numpy as np

from ..errors import InvalidParameter
from ..experiments.common import STEPS
from . import claims as _claims
from .evidence import EXPERIMENTS, Evidence

__all__ = ["Presliding", "Breakaway", "PulseDisplacement", "StepMetric", "ClaimMargin",
           "Quantity", "Target", "CLAIM_TARGETS", "residuals"]


@dataclass(frozen=True)
class _Directional:
    """A quantity measured in one direction, ``direction`` +1 (forward) or -1 (backward)."""

    direction: int = 1
    label = ""

    def __post_init__(self) -> None:
        if self.direction not in (1, -1):
            raise InvalidParameter(f"invalid parameter direction = {self.direction!r}: must be +1 or -1",
                                   "direction", repr(self.direction), "+1 (forward) or -1 (backward)")

    @property
    def name(self) -> str:
        return f"{self.label} {'forward' if self.direction > 0 else 'backward'}"

    def _loading(self, ev: Evidence) -> Any:
        return ev.loading[0 if self.direction > 0 else 1]


@dataclass(frozen=True)
class Presliding(_Directional):
    """Displacement at the friction peak under Fig. 12's loading in ``direction`` (+1/-1), um."""

    label = "presliding"
    unit = "um"
    needs = ("loading",)

    def value(self, ev: Evidence) -> float:
        return self._loading(ev).displacement * 1e3


@dataclass(frozen=True)
class Breakaway(_Directional):
    """Friction peak under Fig. 12's loading (0.0626 N m/s) in ``direction``, N m."""

    label = "breakaway"
    unit = "N m"
    needs = ("loading",)

    def value(self, ev: Evidence) -> float:
        return self._loading(ev).peak_torque


@dataclass(frozen=True)
class PulseDisplacement(_Directional):
    """Mean displacement of the measured single 0.1 V, 4 ms pulses in ``direction``, um."""

    label = "pulse"
    unit = "um"
    needs = ("pulses",)

    def value(self, ev: Evidence) -> float:
        return float(np.mean(ev.pulses[self.direction])) * 1e3


_STEP_METRICS = {"settling_time": "s", "overshoot": "%", "overshoot_abs": "mm", "longest_stuck": "s"}


@dataclass(frozen=True)
class StepMetric:
    """``metric`` (settling_time s, overshoot %, overshoot_abs mm, longest_stuck s) of the
    ``step`` (mm, one of the six) under ``controller`` ("ppr": Table 2, "pid": (1, 10, 0.003))."""

    controller: str
    step: float
    metric: str = "settling_time"

    def __post_init__(self) -> None:
        if self.controller not in ("ppr", "pid"):
            raise InvalidParameter(f"invalid parameter controller = {self.controller!r}: must be 'ppr' or 'pid'",
                                   "controller", repr(self.controller), "'ppr' or 'pid'")
        if self.step not in STEPS:
            raise InvalidParameter(f"invalid parameter step = {self.step!r}: must be one of {STEPS} (mm)",
                                   "step", repr(self.step), f"one of {STEPS} (mm)")
        if self.metric not in _STEP_METRICS:
            raise InvalidParameter(f"invalid parameter metric = {self.metric!r}: must be one of {list(_STEP_METRICS)}",
                                   "metric", repr(self.metric), f"one of {list(_STEP_METRICS)}")

    @property
    def unit(self) -> str:
        return _STEP_METRICS[self.metric]

    @property
    def needs(self) -> tuple[str, ...]:
        return (f"{self.controller}_steps",)

    @property
    def name(self) -> str:
        return f"{self.controller} {self.step:+g} mm {self.metric}"

    def value(self, ev: Evidence) -> float:
        rows = ev.ppr if self.controller == "ppr" else ev.pid
        return float(getattr(next(r for r in rows if r.step == self.step), self.metric))


@dataclass(frozen=True)
class ClaimMargin:
    """The margin of claim ``claim`` (C1-C7, :mod:`ppr.fidelity.claims`): 0 when it holds."""

    claim: str
    unit = "-"

    def __post_init__(self) -> None:
        try:
            _claims.by_id(self.claim)
        except InvalidParameter as exc:  # by_id's, under the name of this field
            raise InvalidParameter(f"invalid parameter claim = {exc.value}: must be one of {exc.allowed}",
                                   "claim", exc.value, exc.allowed) from None

    @property
    def needs(self) -> tuple[str, ...]:
        return _claims.by_id(self.claim).needs

    @property
    def name(self) -> str:
        return f"{self.claim} margin"

    def value(self, ev: Evidence) -> float:
        return _claims.by_id(self.claim).decide(ev).margin


Quantity = Union[Presliding, Breakaway, PulseDisplacement, StepMetric, ClaimMargin]


@dataclass(frozen=True)
class Target:
    """A wanted value of a quantity.

    Either ``value`` (the residual is ``(x - value) / tolerance``) or a band ``low``..``high``
    (the residual is the distance outside the band over ``tolerance``, 0 inside, positive
    above the band and negative below). A target is
    met when ``|residual| <= 1`` (``value``) or 0 (band). The cost is the weighted sum of the
    squared residuals; a quantity that cannot be computed (NaN) costs ``1e6`` times its weight.

    Parameters
    ----------
    quantity : Presliding, Breakaway, PulseDisplacement, StepMetric or ClaimMargin
    value : float, optional
    low, high : float, optional
    tolerance : float
        > 0, in the quantity's unit.
    weight : float
        >= 0.
    """

    quantity: Any
    value: float | None = None
    low: float | None = None
    high: float | None = None
    tolerance: float = 1.0
    weight: float = 1.0

    def __post_init__(self) -> None:
        band = self.low is not None or self.high is not None
        if (self.value is None) == (not band) or (band and (self.low is None or self.high is None)):
            raise InvalidParameter("a Target takes either value or both low and high",
                                   "value", repr((self.value, self.low, self.high)),
                                   "value=x, or low=a and high=b")
        if band and not self.low <= self.high:
            raise InvalidParameter(f"invalid parameter high = {self.high!r}: must be >= low = {self.low!r}",
                                   "high", repr(self.high), f">= low ({self.low})")
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise InvalidParameter(f"invalid parameter tolerance = {self.tolerance!r}: must be > 0",
                                   "tolerance", repr(self.tolerance), "> 0, in the quantity's unit")
        if not (math.isfinite(self.weight) and self.weight >= 0):
            raise InvalidParameter(f"invalid parameter weight = {self.weight!r}: must be >= 0",
                                   "weight", repr(self.weight), ">= 0")

    @property
    def name(self) -> str:
        return self.quantity.name

    def residual(self, x: float) -> float:
        """The residual of the simulated value ``x`` (NaN if ``x`` is NaN)."""
        if self.value is not None:
            return (x - self.value) / self.tolerance
        if not math.isfinite(x):
            return math.nan
        return (max(x - self.high, 0.0) - max(self.low - x, 0.0)) / self.tolerance

    def met(self, x: float) -> bool:
        r = self.residual(x)
        return math.isfinite(r) and (abs(r) <= 1.0 if self.value is not None else r == 0.0)

    def wanted(self) -> str:
        if self.value is not None:
            return f"{self.value:g} +- {self.tolerance:g} {self.quantity.unit}"
        return f"{self.low:g}..{self.high:g} {self.quantity.unit}"


#: The seven claims of the paper as targets: each claim's margin wanted at 0 (met only when
#: the claim holds; the residual is the margin).
CLAIM_TARGETS: tuple[Target, ...] = tuple(Target(ClaimMargin(c.id), low=0.0, high=0.0, tolerance=1.0)
                                          for c in _claims.CLAIMS)


def needs(targets: Sequence[Target]) -> tuple[str, ...]:
    """The experiments the targets need, in a fixed order."""
    wanted = {n for t in targets for n in t.quantity.needs}
    return tuple(n for n in EXPERIMENTS if n in wanted)


def residuals(targets: Sequence[Target], ev: Evidence) -> list[tuple[float, float]]:
    """``(value, residual)`` of every target on the evidence."""
    out = []
    for t in targets:
        x = float(t.quantity.value(ev))
        out.append((x, t.residual(x)))
    return out


def cost(targets: Sequence[Target], values: Sequence[tuple[float, float]]) -> float:
    """Weighted sum of squared residuals (NaN residuals cost 1e6 each, times the weight)."""
    return float(sum(t.weight * (r * r if math.isfinite(r) else 1e6) for t, (_, r) in zip(targets, values)))
