"""The three readings of PPR's ramp on a change of the error's sign, side by side on presets
(issue 22, "The ramp of PPR as the paper defines it").

Eqs. 17-18 write the ramp as ``u_r = sign(e) S_r t``, Eq. 19 as the accumulation
``u_r(k) = sign(e(k)) S_r + u_r(k-1)``; :attr:`ppr.PPR.ramp_on_sign_change` names the three
readings (``unwind``, ``restart``, ``flip``). For each reading, Table 2's PPR with that reading
is run on a preset and gives:

* the headline: its 1 um settling time on the paper's six steps (the claims' evidence,
  :func:`ppr.fidelity.evidence.gather`), the worst and how many within 0.5 s, and its worst
  overshoot, beside the best PID's median settling time (which the reading does not change);
* the claims C1-C7 that hold at the preset's nominal point (:func:`ppr.fidelity.claims.evaluate`);
* Sec. 4's second ramp: the slips of the six steps (:mod:`ppr.experiments.slips`) and the
  slowest correction (the paper: "drove the system back to the target within 0.2 s");
* the hidden steps, twelve the paper did not test (:data:`HIDDEN_STEPS`, 2 s runs): the worst
  settling time, how many never settle, the worst overshoot.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Sequence

import numpy as np

from .. import presets
from ..controllers import PPR
from ..experiments.common import step_runs
from ..experiments.slips import slip_study
from ..formatting import fmt, markdown_table
from ..simulation import simulate
from .claims import evaluate
from .evidence import gather

__all__ = ["RULES", "PRESETS", "HIDDEN_STEPS", "reading", "measure", "table"]

#: The readings, in the order of :attr:`ppr.PPR.ramp_on_sign_change`'s documentation.
RULES = ("unwind", "restart", "flip")
#: The presets compared by default.
PRESETS = ("paper", "gms_keeps_table1", "gms", "elastoplastic")
#: Steps the paper did not test, mm (+-5, 10, 20, 30, 300, 500 um).
HIDDEN_STEPS = (0.005, -0.005, 0.01, -0.01, 0.02, -0.02, 0.03, -0.03, 0.3, -0.3, 0.5, -0.5)
#: Length of a hidden-step run, s.
HIDDEN_DURATION = 2.0


def reading(rule: str) -> PPR:
    """Table 2's PPR (:meth:`ppr.PPR.paper`) with ``ramp_on_sign_change = rule``."""
    return dataclasses.replace(PPR.paper(), ramp_on_sign_change=rule)


def _time(t: float) -> float | None:
    return float(t) if math.isfinite(t) else None


def measure(name: str, rule: str) -> dict[str, Any]:
    """Every figure of the module's description for preset ``name`` under reading ``rule``
    (times in s, None for never; overshoots and overruns in um)."""
    plant = presets.get(name)
    controller = reading(rule)
    evidence = gather(plant, ppr=controller)
    nominal = evaluate(evidence)
    slips = slip_study(plant, step_runs(plant, controller), controller)
    corrections = [s.correction_time if math.isfinite(s.correction_time) else math.inf for s in slips.slips]
    hidden = [simulate(plant, controller, reference=s, duration=HIDDEN_DURATION).step_metrics()
              for s in HIDDEN_STEPS]
    return {
        "ppr_settling_s": [_time(r.settling_time) for r in evidence.ppr],
        "ppr_overshoot_um": [1e3 * r.overshoot_abs for r in evidence.ppr],
        "pid_settling_s": [_time(r.settling_time) for r in evidence.pid],
        "nominal": {k: bool(v.holds) for k, v in nominal.items()},
        "slips": len(corrections),
        "slip_worst_correction_s": _time(max(corrections)) if corrections else None,
        "hidden_settling_s": [_time(m.settling_time) for m in hidden],
        "hidden_overshoot_um": [1e3 * m.overshoot_abs for m in hidden],
    }


def _worst(times: Sequence[float | None]) -> float:
    return max(math.inf if t is None else t for t in times)


def _seconds(t: float) -> str:
    return fmt(t) if math.isfinite(t) else "never"


def table(figures: dict[str, dict[str, dict[str, Any]]]) -> str:
    """Markdown table of ``figures`` (``{preset: {rule: measure(preset, rule)}}``)."""
    rows = []
    for name, by_rule in figures.items():
        for rule, m in by_rule.items():
            ppr_t = [math.inf if t is None else t for t in m["ppr_settling_s"]]
            pid_t = [math.inf if t is None else t for t in m["pid_settling_s"]]
            held = [k for k, v in m["nominal"].items() if v]
            never = sum(t is None for t in m["hidden_settling_s"])
            slip = (f"{m['slips']}, {_seconds(math.inf if m['slip_worst_correction_s'] is None else m['slip_worst_correction_s'])}"
                    if m["slips"] else "none")
            rows.append((f"`{name}`", rule, _seconds(max(ppr_t)), f"{sum(t <= 0.5 for t in ppr_t)}/6",
                         f"{max(m['ppr_overshoot_um']):.2f}", _seconds(float(np.median(pid_t))),
                         f"{len(held)}: {', '.join(held) or '-'}", slip,
                         _seconds(_worst(m["hidden_settling_s"])) + (f" ({never} never)" if never else ""),
                         f"{max(m['hidden_overshoot_um']):.2f}"))
    return markdown_table(["preset", "reading", "PPR worst settling [s]", "PPR within 0.5 s",
                           "PPR worst overshoot [um]", "PID median settling [s]", "claims at nominal",
                           "slips, slowest correction [s]", "hidden steps: worst settling [s]",
                           "hidden steps: worst overshoot [um]"], rows)
