"""GMS against LuGre: the cost of one trial, single runs and sweeps, in one run.

    python benches/gms_cost.py [--quick] [--repeats N] [--trials N] [--json OUT]
                               [--max-load 1.5]

Issue 12: "GMS must cost at most 2x LuGre per trial". All plants keep Table 1's levels:
``ppr.Plant.paper()`` (LuGre, ``LuGre.paper()``) and the same plant with ``GMS.paper()``
(four elements, Table 1's levels, presliding range matched), the ``gms_keeps_levels`` preset
(Table 1's levels, its free parameters calibrated) and the calibrated ``gms`` preset. Legs:
LuGre on the default path and on the fixed 10 us step; each GMS plant on the adaptive
stepper (``stepper="adaptive"``, the default tolerance) and on the fixed 10 us step:

* **W1**: one 2 s PPR step of +0.1 mm (``ppr.simulate``), best of ``--repeats``;
* **W2**: ``--trials`` trials of W1 with the friction levels and ``K_s`` drawn within
  +-10 % and the step from +-(0.05..0.2) mm (``ppr.MonteCarlo(...).run``, all cores). LuGre
  sweeps run the SIMD lane kernel; GMS sweeps run one trial per task (the scalar stepper).

Prints each leg's time per trial and its ratios to LuGre's in the same run, on the default
path (``stepper="auto"``: error-controlled ROS2 for LuGre) and on the fixed 10 us step,
against the 2x bound, and which GMS leg ``stepper="auto"`` is. The machine record and the load are printed first; ``--max-load`` waits for a quiet
machine.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from ppr import presets
from peers.common import fmt_time, machine, median, print_machine, timed, wait_for_quiet

#: Issue 12's bound on GMS's cost per trial, as a multiple of LuGre's.
BOUND = 2.0
#: The friction fields drawn within +-10 % in W2 (every model here has them).
VARIED = ("coulomb_forward", "coulomb_backward", "static_forward", "static_backward",
          "stiffness_forward", "stiffness_backward")
DURATION = 2.0
SEED = 2005


def plants() -> dict[str, tuple[ppr.Plant, str]]:
    """The legs: (plant, stepper); LuGre on the default path first (the baseline), then LuGre
    on the fixed step, then each GMS plant adaptive and fixed."""
    table1 = ppr.Plant.paper()
    legs = {
        "LuGre (Plant.paper()), default": (table1, "auto"),
        "LuGre (Plant.paper()), fixed": (table1, "fixed"),
    }
    for name, plant in (
            ("GMS (GMS.paper())", dataclasses.replace(table1, friction=ppr.GMS.paper())),
            ("GMS ('gms_keeps_levels')", presets.get("gms_keeps_levels")),
            ("GMS ('gms')", presets.get("gms"))):
        for stepper in ("adaptive", "fixed"):
            legs[f"{name}, {stepper}"] = (plant, stepper)
    return legs


def sweep(plant: ppr.Plant, stepper: str) -> ppr.MonteCarlo:
    """W2 on ``plant``: levels and stiffness +-10 % of the plant's own, steps +-(0.05..0.2) mm."""
    vary: dict[str, Any] = {}
    for field in VARIED:
        nominal = getattr(plant.friction, field)
        vary[f"plant.friction.{field}"] = ppr.Uniform(0.9 * nominal, 1.1 * nominal)
    vary["reference"] = ppr.SignedUniform(0.05, 0.2)
    return ppr.MonteCarlo(plant=plant, controller=ppr.PPR.paper(), vary=vary,
                          duration=DURATION, seed=SEED, stepper=stepper)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="2 repeats, 100 trials")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--json", type=Path, help="write the figures here")
    parser.add_argument("--max-load", type=float, default=None,
                        help="wait until the 1-minute load is below this")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.trials = 2, 100
    record = machine()
    print_machine(record)
    if args.max_load is not None:
        wait_for_quiet(args.max_load)
    report: dict[str, Any] = {"machine": record, "bound": BOUND, "legs": {}}
    controller = ppr.PPR.paper()
    base_w1 = base_w2 = fixed_w1 = fixed_w2 = None
    print(f"\nper trial, best of {args.repeats} (median); W2 {args.trials} trials, all cores; "
          "ratios to LuGre on the default path (auto: adaptive) and on the fixed step")
    for name, (plant, stepper) in plants().items():
        w1_times, result = timed(lambda p=plant, s=stepper: ppr.simulate(
            p, controller, reference=0.1, duration=DURATION, stepper=s), args.repeats)
        auto = ppr.simulate(plant, controller, reference=0.1, duration=DURATION)
        mc = sweep(plant, stepper)
        w2_times, _ = timed(lambda m=mc: m.run(trials=args.trials), args.repeats)
        w1, w2 = min(w1_times), min(w2_times) / args.trials
        base_w1 = w1 if base_w1 is None else base_w1
        base_w2 = w2 if base_w2 is None else base_w2
        if stepper == "fixed" and fixed_w1 is None:
            fixed_w1, fixed_w2 = w1, w2
        leg = {"stepper": stepper, "w1_s": w1, "w1_median_s": median(w1_times),
               "w2_per_trial_s": w2, "w2_median_per_trial_s": median(w2_times) / args.trials,
               "w1_ratio_to_lugre": w1 / base_w1, "w2_ratio_to_lugre": w2 / base_w2,
               "w1_settling_time_s": result.step_metrics().settling_time,
               "w1_steps": int(result.steps), "w1_rejected": int(result.refinements),
               "is_auto": bool(np.array_equal(auto.position, result.position))}
        if fixed_w1 is not None:
            leg["w1_ratio_to_lugre_fixed"] = w1 / fixed_w1
            leg["w2_ratio_to_lugre_fixed"] = w2 / fixed_w2
        report["legs"][name] = leg
        against_fixed = (f"  | {leg['w1_ratio_to_lugre_fixed']:5.2f}x "
                         f"{leg['w2_ratio_to_lugre_fixed']:5.2f}x" if fixed_w1 is not None else "")
        print(f"  {name:36s}{' (auto)' if leg['is_auto'] else '       '} "
              f"W1 {fmt_time(w1)} ({fmt_time(leg['w1_median_s']).strip()}) "
              f"{w1 / base_w1:5.2f}x   W2 {fmt_time(w2)}/trial "
              f"({fmt_time(leg['w2_median_per_trial_s']).strip()}) {w2 / base_w2:5.2f}x"
              f"{against_fixed}")
    for name, leg in report["legs"].items():
        if leg["w1_steps"]:
            print(f"  {name}: W1 {leg['w1_steps']} steps, {leg['w1_rejected']} rejected")
    gms = [leg for name, leg in report["legs"].items() if name.startswith("GMS") and leg["is_auto"]]
    for key, what in (("", "LuGre on the default path"), ("_fixed", "LuGre on the fixed step")):
        worst = max(max(leg[f"w1_ratio_to_lugre{key}"], leg[f"w2_ratio_to_lugre{key}"])
                    for leg in gms)
        report[f"worst_ratio{key}"] = worst
        verdict = "met" if worst <= BOUND else "NOT met"
        print(f"worst GMS cost per trial (stepper=\"auto\") against {what}: {worst:.2f}x (bound {BOUND:g}x: "
              f"{verdict})")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
