"""The three readings of PPR's ramp on a change of the error's sign, measured on the presets
(issue 22, "The ramp of PPR as the paper defines it").

    PYTHONPATH=python python benches/ramp_readings.py [--robust] [--presets NAME ...] [--json FILE]

For each reading of ``ppr.PPR.ramp_on_sign_change`` (``unwind``, Eq. 19; ``restart`` and
``flip``, Eqs. 17-18) the script makes it ``ppr.PPR.paper()``'s rule for the whole
measurement (so every experiment that runs Table 2's PPR, the claims' evidence among them,
runs that reading) and prints, per preset:

* the headline: PPR's 1 um settling time on each of the paper's six steps against the best
  PID's (the claims' evidence, :func:`ppr.fidelity.evidence.gather`), PPR's worst and how many
  settle within 0.5 s, the PID's median;
* the claims C1-C7 held at the nominal point (:func:`ppr.fidelity.claims.evaluate`) and, with
  ``--robust``, by the rule of :mod:`ppr.fidelity.robust` (nominal and >= 50 % of the
  16 points x 8 tables neighbourhood; a few minutes per reading);
* Sec. 4's second ramp: the slowest correction of a slip on the six steps
  (:mod:`ppr.experiments.slips`; the paper: "within 0.2 s");
* the hidden steps, the twelve the paper did not test (+-5, 10, 20, 30, 300, 500 um, 2 s runs):
  the worst settling time, how many never settle, the worst overshoot.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import sys
from typing import Any, Iterator

import numpy as np

import ppr
from ppr import presets
from ppr.experiments.common import step_runs
from ppr.experiments.slips import slip_study
from ppr.fidelity import claims as fidelity_claims
from ppr.fidelity.evidence import gather
from ppr.fidelity.recording import POINTS, SPREAD, TABLES
from ppr.fidelity.robust import robust_claims

RULES = ("unwind", "restart", "flip")
PRESETS = ("paper", "gms_keeps_table1", "gms", "elastoplastic")
HIDDEN_STEPS = (0.005, -0.005, 0.01, -0.01, 0.02, -0.02, 0.03, -0.03, 0.3, -0.3, 0.5, -0.5)


@contextlib.contextmanager
def paper_rule(rule: str) -> Iterator[None]:
    """``ppr.PPR.paper()`` with ``ramp_on_sign_change = rule`` inside the block."""
    original = ppr.PPR.__dict__["paper"]
    table2 = original.__func__

    def paper(cls: type) -> ppr.PPR:
        return dataclasses.replace(table2(cls), ramp_on_sign_change=rule)

    ppr.PPR.paper = classmethod(paper)  # type: ignore[method-assign]
    try:
        yield
    finally:
        ppr.PPR.paper = original  # type: ignore[method-assign]


def _time(t: float) -> float | None:
    return float(t) if math.isfinite(t) else None


def measure(name: str, robust: bool) -> dict[str, Any]:
    """Every figure of the module's description for preset ``name`` under the current rule."""
    plant = presets.get(name)
    controller = ppr.PPR.paper()
    evidence = gather(plant)
    nominal = fidelity_claims.evaluate(evidence)
    ppr_times = [r.settling_time for r in evidence.ppr]
    pid_times = [r.settling_time for r in evidence.pid]
    out: dict[str, Any] = {
        "ppr_settling_s": [_time(t) for t in ppr_times],
        "pid_settling_s": [_time(t) for t in pid_times],
        "ppr_overshoot_um": [1e3 * r.overshoot_abs for r in evidence.ppr],
        "nominal": {k: bool(v.holds) for k, v in nominal.items()},
    }
    if robust:
        scores = robust_claims(plant, points=POINTS, tables=TABLES, spread=SPREAD)
        out["pass_rate"] = {s.claim.id: s.pass_rate for s in scores.scores}
        out["holds"] = {s.claim.id: s.holds for s in scores.scores}
    slips = slip_study(plant, step_runs(plant, controller), controller)
    corrections = [s.correction_time for s in slips.slips]
    out["slips"] = len(corrections)
    out["slip_worst_correction_s"] = (_time(max(corrections, key=lambda t: t if math.isfinite(t) else math.inf))
                                      if corrections else None)
    out["slip_worst_overrun_um"] = max((1e3 * s.overrun for s in slips.slips), default=None)
    hidden = [ppr.simulate(plant, controller, reference=s, duration=2.0).step_metrics() for s in HIDDEN_STEPS]
    times = [m.settling_time for m in hidden]
    out["hidden_settling_s"] = [_time(t) for t in times]
    out["hidden_never"] = sum(not math.isfinite(t) for t in times)
    out["hidden_overshoot_um"] = [1e3 * m.overshoot_abs for m in hidden]
    return out


def _fmt(t: float | None) -> str:
    return "never" if t is None else f"{t:.3f}"


def row(rule: str, name: str, m: dict[str, Any]) -> str:
    ppr_t = [math.inf if t is None else t for t in m["ppr_settling_s"]]
    pid_t = [math.inf if t is None else t for t in m["pid_settling_s"]]
    held = [k for k, v in m["nominal"].items() if v]
    robust = ""
    if "holds" in m:
        robust = (f" | {sum(m['holds'].values())} ("
                  + ", ".join(f"{k} {100 * r:.0f}%" for k, r in m["pass_rate"].items()) + ")")
    hidden = [math.inf if t is None else t for t in m["hidden_settling_s"]]
    finite = [t for t in hidden if math.isfinite(t)]
    return (f"| {name} | {rule} | {_fmt(_time(max(ppr_t)))} | {sum(t <= 0.5 for t in ppr_t)}/6 | "
            f"{max(m['ppr_overshoot_um']):.2f} | {_fmt(_time(float(np.median(pid_t))))} | "
            f"{len(held)} ({', '.join(held) or '-'}){robust} | "
            f"{m['slips']} / {_fmt(m['slip_worst_correction_s'])} | "
            f"{_fmt(max(finite) if finite else None)}, {m['hidden_never']} never | "
            f"{max(m['hidden_overshoot_um']):.2f} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", nargs="+", default=list(PRESETS), choices=presets.names())
    parser.add_argument("--rules", nargs="+", default=list(RULES), choices=RULES)
    parser.add_argument("--robust", action="store_true", help="also the neighbourhood's pass rates")
    parser.add_argument("--json", help="write every figure to this file")
    args = parser.parse_args(argv)
    header = ("| preset | reading | PPR worst settling [s] | PPR <= 0.5 s | PPR worst overshoot [um] | "
              "PID median settling [s] | claims at nominal" + (" | claims held (pass rates)" if args.robust else "")
              + " | slips / slowest correction [s] | hidden: worst settling [s] | hidden: worst overshoot [um] |")
    print(header)
    print("|" + "---|" * header.count(" | ") + "---|")
    record: dict[str, Any] = {}
    for rule in args.rules:
        with paper_rule(rule):
            for name in args.presets:
                m = measure(name, args.robust)
                record.setdefault(name, {})[rule] = m
                print(row(rule, name, m), flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(record, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
