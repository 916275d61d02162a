"""Robust scoring of the claims: pass rates over a neighbourhood of the parameters.

One run decides nothing: the PID responses are chaotic in the parameters and the sub-step
(a +0.1 mm PID step settling at 1.78 s with a 10 us sub-step may never settle with 5 us). So
every claim is decided at ``points`` parameter sets drawn around the nominal one, every
friction parameter scaled by an independent factor uniform in ``1 +- spread``, each simulated
with every sub-step of ``substeps``; the claim's pass rate is the fraction of these
``points x len(substeps)`` evaluations where it holds, and it *holds robustly* when that is at
least ``HOLD_RATE`` (90 %). The draws come from the Monte Carlo engine's counter-based
streams (:meth:`ppr.MonteCarlo.trial_values`), so the neighbourhood is the same on every
machine and thread count.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..controllers import PPR
from ..errors import InvalidParameter, SimulationDiverged
from ..monte_carlo.distributions import Uniform
from ..monte_carlo.spec import MonteCarlo
from ..plant import Plant
from ..progress import track
from .calibration import value_at, with_values
from .claims import CLAIMS, ClaimSpec, ClaimValue, evaluate
from .experiments import gather

__all__ = ["robust_claims", "RobustClaims", "ClaimScore", "neighbourhood", "HOLD_RATE"]

#: A claim holds when it holds in at least this fraction of the neighbourhood.
HOLD_RATE = 0.9
#: Friction fields that are not scaled (integers, seeds, places).
_FIXED = ("seed", "modes", "elements", "start_position")


def friction_paths(plant: Plant) -> list[str]:
    """The friction parameters the neighbourhood scales: every numeric friction path but
    integers, seeds and start positions, and those at 0."""
    paths = [p for p in MonteCarlo(plant, PPR.paper()).paths()
             if p.startswith("plant.friction.") and p.rsplit(".", 1)[1] not in _FIXED]
    return [p for p in paths if value_at(plant, p) != 0.0]


def neighbourhood(plant: Plant, points: int, spread: float = 0.05,
                  seed: int = 2004) -> list[tuple[dict[str, float], Plant | None]]:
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


@dataclass(frozen=True)
class ClaimScore:
    """One claim over the neighbourhood.

    ``nominal`` is the claim at the nominal parameters with the first sub-step; ``pass_rate``
    the fraction of the neighbourhood's evaluations where it holds (invalid draws count as
    failures); ``holds`` is ``pass_rate >= HOLD_RATE``; ``numbers`` the claim's number in every
    evaluation."""

    claim: ClaimSpec
    nominal: ClaimValue
    pass_rate: float
    holds: bool
    numbers: np.ndarray = field(repr=False)

    def to_json(self) -> dict[str, Any]:
        finite = self.numbers[np.isfinite(self.numbers)]
        return {"id": self.claim.id, "claim": self.claim.statement, "number_name": self.claim.number_name,
                "unit": self.claim.unit, "number": _finite(self.nominal.number),
                "nominal_holds": bool(self.nominal.holds), "detail": self.nominal.detail,
                "pass_rate": self.pass_rate, "holds": self.holds,
                "number_range": [_finite(finite.min()), _finite(finite.max())] if finite.size else None}


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class RobustClaims:
    """Every claim's score for one plant."""

    scores: tuple[ClaimScore, ...]
    points: int
    spread: float
    substeps: tuple[float, ...]
    invalid: int

    @property
    def holding(self) -> int:
        """Number of claims that hold robustly."""
        return sum(s.holds for s in self.scores)

    @property
    def mean_pass_rate(self) -> float:
        return float(np.mean([s.pass_rate for s in self.scores]))

    def score(self, claim_id: str) -> ClaimScore:
        return next(s for s in self.scores if s.claim.id == claim_id)

    def to_json(self) -> dict[str, Any]:
        return {"points": self.points, "spread": self.spread, "substeps_s": list(self.substeps),
                "invalid_draws": self.invalid, "hold_rate": HOLD_RATE, "claims_holding": self.holding,
                "claims": [s.to_json() for s in self.scores]}


def robust_claims(plant: Plant, *, points: int = 64, spread: float = 0.05,
                  substeps: Sequence[float] = (10e-6, 5e-6), seed: int = 2004,
                  threads: int | None = None, claims: Sequence[ClaimSpec] = CLAIMS) -> RobustClaims:
    """Score ``claims`` on ``plant`` over ``points`` neighbours x ``substeps`` (s).

    The runs of one evaluation are sequential; evaluations run ``threads`` at a time (default:
    all cores; the result does not depend on it). Each evaluation done is a sub-step of the
    running report section (:func:`ppr.progress.track`).
    """
    substeps = tuple(float(h) for h in substeps)
    if not substeps:
        raise InvalidParameter("invalid parameter substeps = (): name at least one sub-step",
                               "substeps", "()", "one or more sub-steps, s")
    needs = tuple(dict.fromkeys(n for c in claims for n in c.needs))
    hood = neighbourhood(plant, points, spread, seed)
    jobs = [(p, h) for _, p in hood for h in substeps]

    def run(job: tuple[Plant | None, float]) -> dict[str, ClaimValue] | None:
        p, h = job
        if p is None:
            return None
        try:
            return evaluate(gather(p, needs, h), claims)
        except SimulationDiverged:  # a point whose runs diverge fails every claim
            return None

    with ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1) as pool:
        nominal_future = pool.submit(lambda: evaluate(gather(plant, needs, substeps[0]), claims))
        results = list(track(pool.map(run, jobs), len(jobs)))
        nominal = nominal_future.result()
    scores = []
    for c in claims:
        holds = [r is not None and bool(r[c.id].holds) for r in results]
        numbers = np.array([r[c.id].number if r is not None else math.nan for r in results])
        rate = float(np.mean(holds))
        scores.append(ClaimScore(c, nominal[c.id], rate, rate >= HOLD_RATE, numbers))
    return RobustClaims(tuple(scores), points, spread, substeps, sum(p is None for _, p in hood))
