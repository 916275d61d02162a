"""The searches behind the defaults of ``ppr.pulse_compensators`` (issue 13, section 3).

    PYTHONPATH=python python benches/tune_pulse.py [variable] [impulsive]

All on Table 1 (``ppr.Plant.paper()``), 250 Hz, 2 s runs from rest, 1 um settling band on
the true position. STEPS are the paper's six (+-0.05, 0.1, 0.2 mm) and twelve it did not
test (+-5, 10, 20, 30, 300, 500 um).

``variable``: ``ppr.VariablePPR`` over a grid of ``pulse_start`` x ``pulse_growth`` (the
other fields Table 2's). Objective: the largest settling time over STEPS (NaN, never
settled, counts as infinite); ties broken by the largest overshoot. Prints the grid, the
choice and a per-step table against Table 2's PPR with the ramp unwinding on a sign change of
the error (``TABLE2``, Eq. 19: the rule the compensators were searched against, and
``ppr.VariablePPR``'s default; ``ppr.PPR.paper()`` restarts the ramp).

``impulsive``: ``ppr.ImpulsiveControl``. For each pulse height of HEIGHT_GRID the
pulse-displacement model is identified on the plant (``identify_pulse_model``, widths 1-5
samples); then a grid over the PD gains, the switch error and the stop time (tolerance
0.5 um). Objective: among the candidates that overshoot at most 1.5 um (the paper's C2
bound for PPR) on the paper's six steps, the smallest largest 1 um settling time over the
six (never settled = inf), then the largest over all 18, then overshoot. Prints the models,
the best candidates, the choice and its per-step table against Table 2's PPR and its own PD
law alone.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time

import ppr

PLANT = ppr.Plant.paper()
TABLE2 = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change="unwind")
DURATION = 2.0
PAPER_STEPS = [0.05, -0.05, 0.1, -0.1, 0.2, -0.2]
UNTESTED_STEPS = [0.005, -0.005, 0.01, -0.01, 0.02, -0.02, 0.03, -0.03, 0.3, -0.3, 0.5, -0.5]
STEPS = PAPER_STEPS + UNTESTED_STEPS

START_GRID = [0.02, 0.03, 0.035, 0.04, 0.045, 0.05, 0.06]
GROWTH_GRID = [0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04]


def step_metrics(controller, steps=STEPS) -> list[ppr.StepMetrics]:
    """The 1 um step metrics of ``controller`` on each of ``steps`` (mm)."""
    return [ppr.simulate(PLANT, controller, reference=s, duration=DURATION).step_metrics()
            for s in steps]


def worst(metrics: list[ppr.StepMetrics]) -> tuple[float, float]:
    """(largest settling time s, never settled = inf; largest overshoot mm)."""
    times = [m.settling_time if math.isfinite(m.settling_time) else math.inf for m in metrics]
    return max(times), max(m.overshoot_abs for m in metrics)


def table(rows: dict[str, list[ppr.StepMetrics]], steps=STEPS) -> None:
    """Per-step settling time (s) and overshoot (um) of each controller."""
    print("step um  " + "  ".join(f"{name:>22}" for name in rows))
    print("         " + "  ".join(f"{'settle s':>10} {'over um':>11}" for _ in rows))
    for i, s in enumerate(steps):
        cells = "  ".join(f"{m[i].settling_time:10.3f} {m[i].overshoot_abs * 1e3:11.2f}"
                          for m in rows.values())
        print(f"{s * 1e3:+7.0f}  {cells}")
    for label, part in (("paper six", slice(0, 6)), ("all", slice(None))):
        cells = "  ".join(f"{worst(m[part])[0]:10.3f} {worst(m[part])[1] * 1e3:11.2f}"
                          for m in rows.values())
        print(f"{'max ' + label:>9}{cells}")


def tune_variable() -> ppr.VariablePPR:
    """The grid search of ``VariablePPR``'s growing level; returns the choice."""
    print("== VariablePPR: pulse_start (V) x pulse_growth (V/sample), Table 2 otherwise ==")
    print("objective: largest 1 um settling time over the 18 steps (s); then overshoot (um)")
    results = {}
    print("start \\ growth " + "".join(f"{g:>15}" for g in GROWTH_GRID))
    for u0 in START_GRID:
        cells = []
        for g in GROWTH_GRID:
            c = ppr.VariablePPR(pulse_start=u0, pulse_growth=g)
            results[(u0, g)] = worst(step_metrics(c))
            t, over = results[(u0, g)]
            cells.append(f"{t:7.3f}/{over * 1e3:5.2f}um")
        print(f"{u0:14.3f} " + "".join(f"{c:>15}" for c in cells), flush=True)
    (u0, g), (t, over) = min(results.items(), key=lambda kv: kv[1])
    chosen = ppr.VariablePPR(pulse_start=u0, pulse_growth=g)
    print(f"chosen: pulse_start = {u0} V, pulse_growth = {g} V/sample "
          f"(largest settling {t:.3f} s, largest overshoot {over * 1e3:.2f} um)")
    table({"PPR Table 2": step_metrics(TABLE2), "VariablePPR chosen": step_metrics(chosen)})
    return chosen


HEIGHT_GRID = [0.05, 0.06, 0.07, 0.08]
KP_GRID = [1.0, 2.0, 3.0]
KD_GRID = [0.01, 0.02, 0.04]
SWITCH_GRID = [0.02, 0.04, 0.07]
STOP_GRID = [0.008, 0.02]
#: The overshoot bound of the objective, mm: the paper's claim for PPR (C2, 1.5 um).
OVERSHOOT_BOUND = 1.5e-3


def tune_impulsive() -> ppr.ImpulsiveControl:
    """The grid search of ``ImpulsiveControl``; returns the choice."""
    from ppr.pulse_compensators import identify_pulse_model

    print("== ImpulsiveControl: pulse height (V) -> identified model d(w) = a w^2 + b ==")
    models = {}
    for h in HEIGHT_GRID:
        m = identify_pulse_model(PLANT, h)
        models[h] = m
        travel = ", ".join(f"{d * 1e3:.2f}" for d in m.displacements)
        print(f"h {h:.3f} V: travel (um) for widths {m.widths}: {travel}; "
              f"a = {m.gain * 1e3:.4f} um/sample^2, b = {m.offset * 1e3:+.4f} um, "
              f"worst misfit {m.residual * 1e3:.2f} um")
    print(f"grid: height {HEIGHT_GRID} x kp (V/mm) {KP_GRID} x kd (V s/mm) {KD_GRID} x "
          f"switch_error (mm) {SWITCH_GRID} x stop_time (s) {STOP_GRID}; tolerance 0.5 um")
    print(f"objective: among candidates overshooting at most {OVERSHOOT_BOUND * 1e3} um on the "
          "paper's six steps, the smallest largest settling time over the six (s); then over all 18")
    scored = []
    for h, m in models.items():
        for kp in KP_GRID:
            for kd in KD_GRID:
                for switch in SWITCH_GRID:
                    for stop in STOP_GRID:
                        c = ppr.ImpulsiveControl.from_model(m, kp=kp, kd=kd, switch_error=switch,
                                                            tolerance=0.5e-3, stop_time=stop)
                        try:
                            six = step_metrics(c, PAPER_STEPS)
                        except ppr.SimulationDiverged:
                            continue
                        paper_t, paper_over = worst(six)
                        if paper_over > OVERSHOOT_BOUND:
                            continue
                        all_t, over = worst(six + step_metrics(c, UNTESTED_STEPS))
                        scored.append(((paper_t, all_t, over), c))
    scored.sort(key=lambda sc: sc[0])
    print(f"{len(scored)} candidates within the bound; the best ten:")
    print(f"{'height':>7} {'kp':>4} {'kd':>6} {'switch mm':>9} {'stop s':>7}  {'six s':>7} "
          f"{'all s':>7} {'over um':>8}")
    for (paper_t, all_t, over), c in scored[:10]:
        print(f"{c.pulse_height:7.3f} {c.kp:4.1f} {c.kd:6.3f} {c.switch_error:9.3f} "
              f"{c.stop_time:7.3f}  {paper_t:7.3f} {all_t:7.3f} {over * 1e3:8.2f}")
    (paper_t, all_t, over), chosen = scored[0]
    print(f"chosen: {chosen!r}")
    print(f"  largest settling: paper six {paper_t:.3f} s, all 18 {all_t:.3f} s; "
          f"largest overshoot of all 18 {over * 1e3:.2f} um")
    pd = ppr.PID(kp=chosen.kp, kd=chosen.kd)
    table({"PPR Table 2": step_metrics(TABLE2), "Impulsive chosen": step_metrics(chosen),
           "its PD alone": step_metrics(pd)})
    return chosen


def main(argv: list[str]) -> None:
    which = argv or ["variable"]
    print(f"load: {open('/proc/loadavg').read().split()[:3]}")
    start = time.perf_counter()
    if "variable" in which:
        tune_variable()
    if "impulsive" in which:
        tune_impulsive()
    print(f"took {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
