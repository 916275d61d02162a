"""Robust scoring of the claims: pass rates over a neighbourhood of the parameters and over
stochastic tables.

One run decides nothing: the PID responses are chaotic in the parameters and the sub-step,
and the paper's table is one draw of a friction that is random along the travel (identical
pulses give different displacements, Figs. 9-11). So every claim is decided on *draws*: a
draw is one neighbourhood point (every friction parameter scaled by an independent factor
uniform in ``1 +- spread``) and one *table* of it, its own seeds for the friction's random
parts: the GMS asperity stream (``seed``) and, when the friction has a ``variation``, the
friction field over position (``variation.seed``). There are ``points`` points with
``tables`` tables each, each simulated with every sub-step of ``substeps``.

* A per-table claim (C1, C2, C3, C5, C6) is decided on each draw; its pass rate is the share
  of the ``points x len(substeps) x tables`` draws where it holds.
* A population claim (C4, C7, :attr:`~ppr.fidelity.claims.ClaimSpec.pooled`) is decided per
  point and sub-step over its ``tables`` tables; its pass rate is the share of the
  ``points x len(substeps)`` points (per sub-step).

A claim *holds* for a plant when it holds at the plant's nominal point (its own table, the
first sub-step) and its pass rate is at least ``HOLD_SHARE`` (50 %): the paper's table is one
draw from a random table, so a claim must hold on at least half of its neighbourhood. It *holds
at the stretch* when, besides the nominal point, its pass rate is at least ``STRETCH_SHARE``
(90 %; before issue 22 this was the only rule, on the pass rate alone). The draws come
from the Monte Carlo engine's counter-based streams (:meth:`ppr.MonteCarlo.trial_values` for
the factors, :meth:`ppr.MonteCarlo.trial_seed` for the tables' seeds), so they are the same
on every machine and thread count. A deterministic friction (no random part: no
``variation``, ``asperity_spread`` 0) has identical tables: it is simulated once per point and
sub-step, and the result says ``stochastic=False``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..controllers import PPR
from ..errors import InvalidParameter, SimulationDiverged
from ..monte_carlo.sweep import MonteCarlo
from ..plant import Plant
from ..progress import track
from .claims import CLAIMS, ClaimSpec, ClaimValue, evaluate
from .evidence import Evidence, gather
from .parameter_neighbourhood import SEED, neighbourhood

__all__ = ["robust_claims", "RobustClaims", "ClaimScore", "neighbourhood", "HOLD_SHARE", "STRETCH_SHARE",
           "stochastic", "table_seeds", "with_table", "evaluations"]

#: A claim holds when it holds at the nominal point and on at least this share of the
#: neighbourhood (its draws, or its points for a population claim).
HOLD_SHARE = 0.5
#: The stretch, reported beside it: the nominal point and at least this share.
STRETCH_SHARE = 0.9


def stochastic(plant: Plant) -> bool:
    """Whether ``plant``'s friction has a random part that a table's seeds draw: GMS
    asperities (``asperity_spread`` > 0) or a friction field over position (a ``variation``
    with an amplitude > 0)."""
    f = plant.friction
    variation = getattr(f, "variation", None)
    return (getattr(f, "asperity_spread", 0.0) > 0.0
            or (variation is not None and max(variation.static_amplitude, variation.coulomb_amplitude,
                                              variation.stiffness_amplitude) > 0.0))


def table_seeds(point: int, tables: int, seed: int = SEED) -> list[tuple[int, int]]:
    """The seeds ``(asperity, variation)`` of the ``tables`` tables of neighbourhood point
    ``point``: table ``j`` takes trial ``2 j`` and ``2 j + 1`` of the counter-based stream
    keyed by the point's own seed (:meth:`ppr.MonteCarlo.trial_seed` of the neighbourhood's
    ``seed`` at ``point``), so every (point, table) has its own, on any machine."""
    key = MonteCarlo(Plant.paper(), PPR.paper(), seed=seed).trial_seed(point)
    stream = MonteCarlo(Plant.paper(), PPR.paper(), seed=key)
    return [(stream.trial_seed(2 * j), stream.trial_seed(2 * j + 1)) for j in range(tables)]


def with_table(plant: Plant, seeds: tuple[int, int]) -> Plant:
    """``plant`` on the table of ``seeds`` (:func:`table_seeds`): its GMS asperity ``seed``
    and its ``variation.seed`` (when it has them) replaced; other plants unchanged."""
    f = plant.friction
    asperity, field_seed = seeds
    changes: dict[str, Any] = {}
    if hasattr(f, "asperity_spread"):
        changes["seed"] = asperity
    if getattr(f, "variation", None) is not None:
        changes["variation"] = dataclasses.replace(f.variation, seed=field_seed)
    return dataclasses.replace(plant, friction=dataclasses.replace(f, **changes)) if changes else plant


@dataclass(frozen=True)
class ClaimScore:
    """One claim over the draws.

    ``nominal`` is the claim at the nominal parameters on the plant's own table (its own
    seeds) with the first sub-step, decided as on one table (the report's claims table uses
    the same definition); ``pass_rate`` the fraction of the draws (per-table claims) or of
    the points (population claims, over their tables; :attr:`unit_of_rate`) where it holds
    (invalid or diverged draws count as failures); ``numbers`` the claim's number in every
    draw or point (one per unit of the rate). :attr:`holds` and :attr:`holds_stretch` follow
    from ``nominal`` and ``pass_rate``."""

    claim: ClaimSpec
    nominal: ClaimValue
    pass_rate: float
    numbers: np.ndarray = field(repr=False)

    @property
    def holds(self) -> bool:
        """The claim holds: at the nominal point and on at least ``HOLD_SHARE`` (50 %)."""
        return bool(self.nominal.holds) and self.pass_rate >= HOLD_SHARE

    @property
    def holds_stretch(self) -> bool:
        """The claim holds at the stretch: at the nominal point and on at least
        ``STRETCH_SHARE`` (90 %)."""
        return bool(self.nominal.holds) and self.pass_rate >= STRETCH_SHARE

    @property
    def unit_of_rate(self) -> str:
        """``"tables"`` (the rate is a share of draws) or ``"points"`` (of points)."""
        return self.claim.unit_of_rate

    def to_json(self) -> dict[str, Any]:
        finite = self.numbers[np.isfinite(self.numbers)]
        return {"id": self.claim.id, "claim": self.claim.statement, "number_name": self.claim.number_name,
                "unit": self.claim.unit, "number": _finite(self.nominal.number),
                "nominal_holds": bool(self.nominal.holds), "detail": self.nominal.detail,
                "pass_rate": self.pass_rate, "holds": self.holds, "holds_stretch": self.holds_stretch,
                "unit_of_rate": self.unit_of_rate,
                "rate_over": len(self.numbers),
                "number_range": [_finite(finite.min()), _finite(finite.max())] if finite.size else None}


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class RobustClaims:
    """Every claim's score for one plant: ``points`` neighbourhood points x ``substeps`` (s)
    x ``tables`` tables; ``invalid`` points the parameter objects rejected, ``diverged``
    draws whose runs diverged, ``stochastic`` whether the tables differ (:func:`stochastic`;
    when not, each point and sub-step was simulated once)."""

    scores: tuple[ClaimScore, ...]
    points: int
    spread: float
    substeps: tuple[float, ...]
    invalid: int
    tables: int = 1
    stochastic: bool = False
    diverged: int = 0

    @property
    def holding(self) -> int:
        """Number of claims that hold (nominal point and ``HOLD_SHARE``, :attr:`ClaimScore.holds`)."""
        return sum(s.holds for s in self.scores)

    @property
    def holding_stretch(self) -> int:
        """Number of claims that hold at the stretch (nominal point and ``STRETCH_SHARE``)."""
        return sum(s.holds_stretch for s in self.scores)

    @property
    def mean_pass_rate(self) -> float:
        return float(np.mean([s.pass_rate for s in self.scores]))

    def score(self, claim_id: str) -> ClaimScore:
        return next(s for s in self.scores if s.claim.id == claim_id)

    def to_json(self) -> dict[str, Any]:
        return {"points": self.points, "tables": self.tables, "stochastic": self.stochastic,
                "spread": self.spread, "substeps_s": list(self.substeps),
                "invalid_draws": self.invalid, "diverged_draws": self.diverged, "hold_share": HOLD_SHARE,
                "stretch_share": STRETCH_SHARE, "claims_holding": self.holding,
                "claims_holding_stretch": self.holding_stretch, "claims": [s.to_json() for s in self.scores]}


def evaluations(plant: Plant, points: int, tables: int, substeps: Sequence[float]) -> int:
    """How many evidences :func:`robust_claims` simulates for these settings (the nominal one
    not counted): one per draw, one per point and sub-step for a deterministic plant."""
    return points * len(substeps) * (tables if stochastic(plant) else 1)


def robust_claims(plant: Plant, *, points: int = 16, tables: int = 8, spread: float = 0.05,
                  substeps: Sequence[float] = (10e-6,), seed: int = SEED,
                  threads: int | None = None, claims: Sequence[ClaimSpec] = CLAIMS,
                  ppr: PPR | None = None, computation_delay: bool = False) -> RobustClaims:
    """Score ``claims`` on ``plant`` over ``points`` neighbours x ``substeps`` (s) x
    ``tables`` tables (the module's description); the PPR steps run ``ppr`` (default Table 2,
    :meth:`ppr.PPR.paper`), and the closed-loop steps with ``computation_delay`` apply each
    ``u(k)`` one sample late (:func:`ppr.fidelity.evidence.gather`).

    The runs of one draw are sequential; draws run ``threads`` at a time (default: all
    cores; the result does not depend on it). Each draw simulated is a sub-step of the
    running report section (:func:`ppr.progress.track`).
    """
    substeps = tuple(float(h) for h in substeps)
    if not substeps:
        raise InvalidParameter("invalid parameter substeps = (): name at least one sub-step",
                               "substeps", "()", "one or more sub-steps, s")
    if tables < 1:
        raise InvalidParameter(f"invalid parameter tables = {tables!r}: must be >= 1", "tables",
                               repr(tables), ">= 1")
    needs = tuple(dict.fromkeys(n for c in claims for n in c.needs))
    hood = neighbourhood(plant, points, spread, seed)
    random = stochastic(plant)
    simulated = tables if random else 1
    jobs = [(i, h, j, None if p is None else with_table(p, s))
            for i, (_, p) in enumerate(hood) for h in substeps
            for j, s in enumerate(table_seeds(i, simulated, seed))]

    def run(job: tuple[int, float, int, Plant | None]) -> Evidence | None:
        p, h = job[3], job[1]
        if p is None:
            return None
        try:
            return gather(p, needs, h, ppr=ppr, computation_delay=computation_delay)
        except SimulationDiverged:  # a draw whose runs diverge fails every claim
            return None

    with ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1) as pool:
        nominal_future = pool.submit(lambda: evaluate(gather(plant, needs, substeps[0], ppr=ppr,
                                                             computation_delay=computation_delay), claims))
        done = list(track(pool.map(run, jobs), len(jobs)))
        nominal = nominal_future.result()
    # group the draws of each (point, sub-step): its tables, in order (identical when not random)
    groups = [[ev for _ in range(tables // simulated) for ev in done[k:k + simulated]]
              for k in range(0, len(done), simulated)]
    scores = []
    for c in claims:
        if c.pooled is None:
            values = [None if ev is None else c.decide(ev) for g in groups for ev in g]
        else:
            values = [None if any(ev is None for ev in g) else c.pooled(g) for g in groups]
        holds = [v is not None and bool(v.holds) for v in values]
        numbers = np.array([v.number if v is not None else math.nan for v in values])
        rate = float(np.mean(holds))
        scores.append(ClaimScore(c, nominal[c.id], rate, numbers))
    invalid = sum(p is None for _, p in hood)
    diverged = sum(ev is None for (_, _, _, p), ev in zip(jobs, done) if p is not None) * (tables // simulated)
    return RobustClaims(tuple(scores), points, spread, substeps, invalid, tables, random, diverged)
