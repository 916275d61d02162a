"""The seven claims C1-C7 of the paper that together constrain its table's friction.

Each claim is decided on one :class:`~ppr.fidelity.evidence.Evidence` and gives three
things: its headline ``number`` (with ``unit``), whether it ``holds``, and a continuous
``margin`` >= 0 that is 0 when it holds and grows with the distance from holding (what the
calibration minimises; counts such as "at least 4 of 6" use the distance of the 4th-best
step, so the margin moves before the count does).

Thresholds (issue 6; the paper's figures in brackets):

* C1 PPR settles to ``|e| <= 1 um`` for good within 0.5 s on at least 4 of the six steps, and
  within 1.0 s on all six (Figs. 14-15). Issue 22 re-read C1 in the paper's own words, Sec. 4:
  "In contrast, the PPR controller demonstrates both fast and precise pointing performance,
  with most of the tasks accomplished within 0.5 s without overshoot." *Most* is read as at
  least 4 of 6, and no task may take 1.0 s: the best PID, which "did not finish the tasks
  until about 1.5-2 s" (Sec. 4), "took at least 2 times longer than the PPR controller"
  (Sec. 5). Before issue 22 C1 asked for 0.5 s on all six steps. Its margin is the distance
  of the 4th-best step from 0.5 s plus that of the worst from 1.0 s.
* C2 PPR overshoot <= 1.5 um on all six.
* C3 the best PID (1, 10, 0.003) overshoots 10-60 % on at least 4 of 6, and at least 5 % on
  the four larger steps (+-0.1, +-0.2 mm) (Figs. 14-15).
* C4 that PID's median settling time (1 um, of the six steps) is in 1.0-2.5 s and at least
  twice PPR's worst (the paper: "about 1.5-2 s" against PPR's 0.5 s).
* C5 that PID shows long-lasting 2-3 um errors: stuck periods (no count change, measured
  ``|e|`` in 1.5-4 um) of at least 0.3 s on at least 2 of 6 (Sec. 4).
* C6 presliding at the friction peak under Fig. 12's loading (about 0.065 N m/s) of 3.5-4.5 um
  forward and 4.5-6 um backward, the peak reaching at least 0.9 ``T_s`` on each side.
* C7 a single 0.1 V, 4 ms pulse from rest moves the table 1-6 um in each direction, and
  identical pulses at different positions give visibly different displacements: in each
  direction the 5th-95th percentile range of the measured pulses (empirical percentiles: on
  one table's 8 pulses the smallest and the largest) lies in 1-6 um and is at least 1 um wide
  (one count of the sensor) (Figs. 9-11).

C4 and C7 are *population claims*: the paper's PID runs and pulses come from one real table
whose friction is random along the travel, so they are decided on a population of tables
(:attr:`ClaimSpec.pooled`, over a sequence of evidence, one per table); deciding them on one
evidence (:attr:`ClaimSpec.decide`) is the same definition with a population of one table.
Over several tables, C4's number is the median over the tables of each table's median PID
settling time, compared with twice the median over the tables of PPR's worst; C7 pools the
pulses of every table and position, per direction. The other claims are decided per table.
A step that never settles counts as later than any time (in the decisions and margins as twice
its run's length; numbers and details say "never").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..experiments.identification import PRESLIDING_KP, PRESLIDING_RATE, PRESLIDING_SPEED
from ..errors import InvalidParameter
from ..experiments.pulses import SAMPLE_RATE
from ..formatting import fmt
from .evidence import (MEASURED_PULSES, PID_DURATION, PPR_DURATION, PULSE_DWELL, PULSE_LEVEL,
                          PULSE_POSITIONS, PULSE_REST, PULSE_WIDTH, Evidence)

__all__ = ["ClaimSpec", "ClaimValue", "CLAIMS", "evaluate", "evaluate_tables", "STEPS_PROTOCOL", "LOADING_PROTOCOL",
           "PULSE_PROTOCOL"]

UM = 1e3  # um per mm


@dataclass(frozen=True)
class ClaimValue:
    """One claim decided on one evidence: headline ``number``, ``holds``, ``margin`` >= 0
    (0 iff it holds), and ``detail`` (the numbers behind it, as text)."""

    number: float
    holds: bool
    margin: float
    detail: str


#: How the evidence of each claim is made (stated beside every verdict, report and fidelity).
STEPS_PROTOCOL = (
    f"steps +-0.05, +-0.1, +-0.2 mm from rest, 250 Hz, 10 us sub-step; PPR (Table 2) runs "
    f"{PPR_DURATION:g} s, PID (1, 10, 0.003) {PID_DURATION:g} s; settling: the first time from which "
    "the true position stays within 1 um of the target to the end of the run, 'never' if it "
    "does not")
LOADING_PROTOCOL = (
    f"Fig. 12's loading: a {PRESLIDING_SPEED * 1e3:g} um/s position ramp under P control "
    f"(Kp = {PRESLIDING_KP:g} V/mm) at {PRESLIDING_RATE:g} Hz, each direction; presliding read at "
    "the friction peak of the first breakaway")
PULSE_PROTOCOL = (
    f"at {', '.join(f'{x:g}' for x in PULSE_POSITIONS)} mm, each direction: a {PULSE_DWELL:g} s "
    f"dwell at rest, one conditioning pulse (not measured), then "
    f"{MEASURED_PULSES} measured pulses of {PULSE_LEVEL:g} V for "
    f"{PULSE_WIDTH * 1e3 / SAMPLE_RATE:g} ms, {PULSE_REST:g} s apart; displacement from one pulse "
    "start to the next")


@dataclass(frozen=True)
class ClaimSpec:
    """A claim: its id, what it says (with its thresholds), the unit of its number, the
    experiments it needs and how it is decided, the paper's own words and numbers
    (``paper``, the reference), how the evidence is made (``protocol``), and why it fails
    when it does (``failure``). The report's claims table and the fidelity section both
    use this one definition.

    ``decide`` decides the claim on the evidence of one table. A population claim (C4, C7)
    also has ``pooled``, its decision over a population of tables (one evidence each), and
    ``decide(ev)`` is ``pooled((ev,))``: one definition, with a population of one table.
    """

    id: str
    statement: str
    number_name: str
    unit: str
    needs: tuple[str, ...]
    decide: Callable[[Evidence], ClaimValue]
    paper: str = ""
    protocol: str = ""
    failure: str = ""
    pooled: Callable[[Sequence[Evidence]], ClaimValue] | None = None

    @property
    def unit_of_rate(self) -> str:
        """What a pass rate of the claim counts: ``"points"`` (populations of tables, one per
        neighbourhood point) for a population claim, ``"tables"`` for the others."""
        return "tables" if self.pooled is None else "points"

    def decide_tables(self, tables: Sequence[Evidence]) -> ClaimValue:
        """The claim over a population of tables: :attr:`pooled` for a population claim;
        a per-table claim is decided on one table only."""
        if self.pooled is not None:
            return self.pooled(tables)
        if len(tables) != 1:
            raise InvalidParameter(f"invalid parameter tables = {len(tables)} tables: {self.id} is decided per "
                                   "table, on one", "tables", str(len(tables)), "1 table")
        return self.decide(tables[0])


def _outside(x: float, low: float, high: float) -> float:
    """Distance of ``x`` from ``[low, high]`` (inf for NaN)."""
    if not math.isfinite(x):
        return math.inf
    return max(low - x, 0.0, x - high)


def _kth_smallest(values: Sequence[float], k: int) -> float:
    return float(sorted(values)[k - 1])


def _settle(t: float, duration: float) -> float:
    """A settling time for the *margin* only, with 'never' counted as twice the run length
    (finite margins); never shown: numbers and details say "never"."""
    return t if math.isfinite(t) else 2.0 * duration


def _worst(times: Sequence[float]) -> float:
    """The worst settling time, s: NaN ("never") when a step never settles."""
    return max(times) if all(math.isfinite(t) for t in times) else math.nan


def _times(times: Sequence[float], digits: int) -> str:
    return ", ".join(fmt(t, digits) for t in times) + " s"


#: C1 (Sec. 4, "most of the tasks accomplished within 0.5 s"): at least ``C1_MOST`` of the
#: six steps settle within ``C1_MOST_WITHIN`` s, and every step within ``C1_ALL_WITHIN`` s.
C1_MOST, C1_MOST_WITHIN, C1_ALL_WITHIN = 4, 0.5, 1.0


def _c1(ev: Evidence) -> ClaimValue:
    times = [r.settling_time for r in ev.ppr]
    settle = [_settle(t, PPR_DURATION) for t in times]
    kth, worst = _kth_smallest(settle, C1_MOST), max(settle)
    within = sum(t <= C1_MOST_WITHIN for t in times)
    holds = kth <= C1_MOST_WITHIN and worst <= C1_ALL_WITHIN
    # the 4th-best step's distance from 0.5 s moves before the count does
    margin = (max(kth - C1_MOST_WITHIN, 0.0) / C1_MOST_WITHIN
              + max(worst - C1_ALL_WITHIN, 0.0) / C1_ALL_WITHIN)
    return ClaimValue(_worst(times), holds, margin,
                      f"{within} of {len(times)} within {C1_MOST_WITHIN:g} s (at least {C1_MOST}), "
                      f"worst {fmt(_worst(times), 3)} s (at most {C1_ALL_WITHIN:g} s); settling "
                      + _times(times, 3))


def _c2(ev: Evidence) -> ClaimValue:
    worst = max(r.overshoot_abs for r in ev.ppr) * UM
    return ClaimValue(worst, worst <= 1.5, max(worst - 1.5, 0.0) / 1.5,
                      "overshoot " + ", ".join(f"{r.overshoot_abs * UM:.2f}" for r in ev.ppr) + " um")


def _c3(ev: Evidence) -> ClaimValue:
    o = [r.overshoot for r in ev.pid]
    in_band = sum(10.0 <= x <= 60.0 for x in o)
    larger = [r.overshoot for r in ev.pid if abs(r.step) > 0.075]
    low = min(larger)
    holds = in_band >= 4 and low >= 5.0
    margin = _kth_smallest([_outside(x, 10.0, 60.0) / 10.0 for x in o], 4) + max(5.0 - low, 0.0) / 5.0
    return ClaimValue(float(in_band), holds, margin,
                      f"{in_band} of 6 in 10-60 %, smallest on the larger steps {low:.1f} %; overshoot "
                      + ", ".join(f"{x:.1f}" for x in o) + " %")


def _median(values: Sequence[float]) -> float:
    return float(np.median(np.asarray(values, dtype=float)))


def _nan_never(t: float) -> float:
    """``t`` for a number: NaN ("never") for an infinite time."""
    return t if math.isfinite(t) else math.nan


def _c4_tables(tables: Sequence[Evidence]) -> ClaimValue:
    """C4 over a population of tables: the median over the tables of each table's median
    PID settling time (s) in 1.0-2.5 s and at least twice the median over the tables of
    PPR's worst settling time."""
    def later(times: Sequence[float], never: float) -> list[float]:
        return [t if math.isfinite(t) else never for t in times]

    def med(times: Sequence[float], never: float) -> float:
        return _median(later(times, never))

    # decided with "never" as twice the run (finite margins), shown with it later than any time
    pid = [med([r.settling_time for r in ev.pid], 2.0 * PID_DURATION) for ev in tables]
    ppr = [max(_settle(r.settling_time, PPR_DURATION) for r in ev.ppr) for ev in tables]
    median, ppr_worst = _median(pid), _median(ppr)
    margin = _outside(median, 1.0, 2.5) + max(2.0 * ppr_worst - median, 0.0)
    shown = [med([r.settling_time for r in ev.pid], math.inf) for ev in tables]
    number = _nan_never(_median(shown))
    ppr_number = _nan_never(_median([max(later([r.settling_time for r in ev.ppr], math.inf))
                                     for ev in tables]))
    if len(tables) == 1:
        times = [r.settling_time for r in tables[0].pid]
        detail = (f"median {fmt(number, 2)}, worst {fmt(_worst(times), 2)} vs 2 x PPR worst "
                  f"{fmt(2 * ppr_number, 2)} (s); settling " + _times(times, 2))
    else:
        low, high = (fmt(_nan_never(x), 2) for x in (min(shown), max(shown)))
        detail = (f"median over {len(tables)} tables of their median PID settling {fmt(number, 2)} s "
                  f"(tables {low}-{high} s) vs 2 x PPR worst (median over the tables) "
                  f"{fmt(2 * ppr_number, 2)} s")
    return ClaimValue(number, margin == 0.0, margin, detail)


def _c4(ev: Evidence) -> ClaimValue:
    return _c4_tables((ev,))


def _c5(ev: Evidence) -> ClaimValue:
    stuck = sorted((r.longest_stuck for r in ev.pid), reverse=True)
    count = sum(x >= 0.3 for x in stuck)
    return ClaimValue(float(count), count >= 2, max(0.3 - stuck[1], 0.0) / 0.3,
                      f"{count} of 6 stuck >= 0.3 s; longest " + ", ".join(f"{x:.3f}" for x in stuck) + " s")


def _c6(ev: Evidence) -> ClaimValue:
    fwd, bwd = ev.loading
    d = (fwd.displacement * UM, bwd.displacement * UM)
    ratio = (fwd.peak_torque / fwd.static_level, bwd.peak_torque / bwd.static_level)
    holds = 3.5 <= d[0] <= 4.5 and 4.5 <= d[1] <= 6.0 and min(ratio) >= 0.9
    margin = (_outside(d[0], 3.5, 4.5) / 0.5 + _outside(d[1], 4.5, 6.0) / 0.75
              + sum(max(0.9 - r, 0.0) / 0.1 for r in ratio))
    return ClaimValue(d[0], holds, margin,
                      f"presliding {d[0]:.2f} / {d[1]:.2f} um at peaks {ratio[0]:.2f} / {ratio[1]:.2f} T_s")


def _c7_tables(tables: Sequence[Evidence]) -> ClaimValue:
    """C7 over a population of tables: every measured pulse of every table and position,
    per direction; its 5th-95th percentile range (um) in 1-6 um and at least 1 um wide.

    The percentiles are those of the empirical distribution (``method="inverted_cdf"``: the
    smallest pulse with at least 5 % / 95 % of the pulses at or below it), so copies of one
    table decide as that table, and on fewer than 20 pulses (one table: 4 positions x 2) they are the
    smallest and the largest pulse."""
    margin, holds, parts, lows = 0.0, True, [], []
    for d, name in ((1, "forward"), (-1, "backward")):
        x = np.concatenate([ev.pulses[d] for ev in tables]) * UM
        lo, hi = (float(v) for v in np.percentile(x, [5.0, 95.0], method="inverted_cdf"))
        miss = _outside(lo, 1.0, 6.0) + _outside(hi, 1.0, 6.0) + max(1.0 - (hi - lo), 0.0)
        holds = holds and miss == 0.0
        margin += miss
        lows.append(lo)
        every = "" if len(tables) == 1 else f" (all {float(x.min()):.2f}-{float(x.max()):.2f})"
        parts.append(f"{name} {lo:.2f}-{hi:.2f} um{every}")
    where = "" if len(tables) == 1 else f" over {len(tables)} tables, 5th-95th percentile:"
    return ClaimValue(min(lows), holds, margin, f"pulses{where} " + ", ".join(parts))


def _c7(ev: Evidence) -> ClaimValue:
    return _c7_tables((ev,))


CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec("C1", "PPR settles to |e| <= 1 um for good within 0.5 s on >= 4 of 6 steps and "
                    "within 1.0 s on all six",
              "worst PPR settling time", "s", ("ppr_steps",), _c1,
              paper="\"In contrast, the PPR controller demonstrates both fast and precise pointing "
                    "performance, with most of the tasks accomplished within 0.5 s without "
                    "overshoot.\" (Sec. 4, Figs. 14-15); \"most\" read as at least 4 of 6, and "
                    "all within 1.0 s since the PID, at about 1.5-2 s, \"took at least 2 times "
                    "longer\" (Sec. 5); re-read in issue 22 (before: 0.5 s on all six)",
              protocol=STEPS_PROTOCOL,
              failure="PPR settles to 1 um within 0.5 s on fewer than 4 of the six steps, or "
                      "takes longer than 1.0 s (or never settles) on one"),
    ClaimSpec("C2", "PPR overshoot <= 1.5 um on all six steps", "worst PPR overshoot", "um",
              ("ppr_steps",), _c2,
              paper="\"without overshoot\" (Sec. 4); 1.5 um: one sensor count plus the "
                    "round-off of the true position",
              protocol=STEPS_PROTOCOL,
              failure="PPR overshoots more than 1.5 um on some step"),
    ClaimSpec("C3", "best PID overshoots 10-60 % on >= 4 of 6 and >= 5 % on the four larger steps",
              "PID steps with overshoot in 10-60 %", "of 6", ("pid_steps",), _c3,
              paper="\"conspicuous overshoots (10%-60% in Fig. 14)\" (Sec. 4)",
              protocol=STEPS_PROTOCOL,
              failure="the best PID's overshoot is outside 10-60 % on more than two steps, or "
                      "below 5 % on one of the four larger steps"),
    ClaimSpec("C4", "best PID's median settling time in 1.0-2.5 s and >= 2x PPR's worst",
              "median PID settling time", "s", ("pid_steps", "ppr_steps"), _c4,
              paper="\"did not finish the tasks until about 1.5-2 s\" (Sec. 4), \"at least 2 "
                    "times longer than the PPR controller\" (Sec. 5); C4 widens 1.5-2 s to 1.0-2.5 s",
              protocol=STEPS_PROTOCOL + "; the median of the six steps; over several tables, the "
                       "median of the tables' medians against the median of their PPR worsts",
              failure="the best PID's median settling time is outside 1.0-2.5 s (or never), or "
                      "not twice PPR's worst",
              pooled=_c4_tables),
    ClaimSpec("C5", "best PID stuck at 2-3 um errors for >= 0.3 s on >= 2 of 6",
              "PID steps stuck >= 0.3 s", "of 6", ("pid_steps",), _c5,
              paper="\"long-lasting errors of two or three micrometers\" (Sec. 4)",
              protocol=STEPS_PROTOCOL + "; stuck: no count change with the measured |e| in 1.5-4 um",
              failure="the best PID is stuck at a 1.5-4 um error for 0.3 s on fewer than two steps"),
    ClaimSpec("C6", "presliding at the peak 3.5-4.5 um forward, 4.5-6 um backward, peak >= 0.9 T_s",
              "forward presliding at the peak", "um", ("loading",), _c6,
              paper="\"about 4 um in the forward direction and 5 um, backward\" (Fig. 12)",
              protocol=LOADING_PROTOCOL,
              failure="the presliding at the friction peak under Fig. 12's loading is outside "
                      "3.5-4.5 um forward or 4.5-6 um backward, or the contact breaks away before "
                      "the friction reaches 0.9 T_s"),
    ClaimSpec("C7", "a 0.1 V, 4 ms pulse moves the table 1-6 um each way (5th-95th percentile), "
                    "identical pulses differ by >= 1 um",
              "5th percentile of the pulse displacements, smaller direction", "um", ("pulses",), _c7,
              paper="identical pulses at four positions: \"the deviation in pulse responses is "
                    "large\" (Figs. 9-11, Sec. 3.4); 1-6 um read from Figs. 9-11",
              protocol=PULSE_PROTOCOL + "; per direction, the pulses of every position (over "
                       "several tables, of every table) pooled",
              failure="the 5th-95th percentile range of the pulse displacements leaves 1-6 um, "
                      "or is narrower than one sensor count (1 um)",
              pooled=_c7_tables),
)


def by_id(claim_id: str) -> ClaimSpec:
    """The claim ``claim_id`` ("C1" .. "C7")."""
    for c in CLAIMS:
        if c.id == claim_id:
            return c
    known = ", ".join(c.id for c in CLAIMS)
    raise InvalidParameter(f"invalid parameter claim_id = {claim_id!r}: must be one of {known}", "claim_id",
                           repr(claim_id), known)


def evaluate(evidence: Evidence, claims: Sequence[ClaimSpec] = CLAIMS) -> dict[str, ClaimValue]:
    """Decide ``claims`` on ``evidence`` (which must hold what they need)."""
    return {c.id: c.decide(evidence) for c in claims}


def evaluate_tables(tables: Sequence[Evidence],
                    claims: Sequence[ClaimSpec] = CLAIMS) -> dict[str, ClaimValue]:
    """Decide the population claims among ``claims`` (those with ``pooled``) on a population
    of tables, one evidence each; with one table the same as :func:`evaluate`."""
    return {c.id: c.pooled(tables) for c in claims if c.pooled is not None}
