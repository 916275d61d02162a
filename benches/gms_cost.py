"""GMS against LuGre: the cost of one trial, single runs and sweeps, in one run.

    python benches/gms_cost.py [--quick] [--repeats N] [--trials N] [--json OUT]
                               [--max-load 1.5] [--default-only] [--six-steps] [--gms NAME ...]
                               [--clock wall|cpu]
                               [--against PYTHON_DIR ... --rounds N]

Issue 12: "GMS must cost at most 2x LuGre per trial". All plants keep Table 1's levels:
``ppr.Plant.paper()`` (LuGre, ``LuGre.paper()``) and the same plant with ``GMS.paper()``
(four elements, Table 1's levels, presliding range matched), the ``gms_keeps_table1`` preset
(every Table 1 value, the free parameters from the Table 1 search), the ``gms_keeps_levels``
preset (Table 1's levels, its free parameters calibrated), the calibrated ``gms`` preset and
``gms_constant_lag`` (the preset that behaves most like the paper's: equal-force law, the
screw's periodic part, the constant-rate lag). Legs:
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

* ``--default-only`` times only the default path (LuGre ``"auto"``, each GMS ``"adaptive"``);
* ``--clock cpu`` times by the process's CPU time (a sweep's: all its threads') instead of the
  wall clock, steadier when other jobs share the cores;
* ``--gms NAME ...`` times only these GMS plants (``paper``: ``GMS.paper()``; or preset names);
* ``--six-steps`` also times each plant's runs of the paper's six 2 s PPR steps
  (``ppr.experiments.common.STEPS``), the mean per run, best of ``--repeats`` (``w6``);
* ``--against PYTHON_DIR`` (repeatable; the ``python`` folder of another checkout with its
  extension built) runs the whole measurement ``--rounds`` times in child processes, this
  checkout's and each other's alternated in each round, and prints each build's median ratio
  to LuGre over the rounds (each ratio from the legs of one child run) with its range and
  the load average at the start of each round.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from ppr import presets
from ppr.experiments.common import STEPS
from peers.common import (fmt_time, load_average, machine, median, print_machine, timed,
                          wait_for_quiet)

#: Issue 12's bound on GMS's cost per trial, as a multiple of LuGre's.
BOUND = 2.0
#: The friction fields drawn within +-10 % in W2 (every model here has them).
VARIED = ("coulomb_forward", "coulomb_backward", "static_forward", "static_backward",
          "stiffness_forward", "stiffness_backward")
DURATION = 2.0
SEED = 2005


#: The GMS plants (``--gms``): ``paper`` is ``Plant.paper()`` with ``GMS.paper()``, the others
#: presets.
GMS_PLANTS = ("paper", "gms_keeps_table1", "gms_keeps_levels", "gms", "gms_constant_lag")


def plants(gms: tuple[str, ...] = GMS_PLANTS) -> dict[str, tuple[ppr.Plant, str]]:
    """The legs: (plant, stepper); LuGre on the default path first (the baseline), then LuGre
    on the fixed step, then each GMS plant of ``gms`` adaptive and fixed."""
    table1 = ppr.Plant.paper()
    legs = {
        "LuGre (Plant.paper()), default": (table1, "auto"),
        "LuGre (Plant.paper()), fixed": (table1, "fixed"),
    }
    for key in gms:
        name, plant = ((f"GMS ('{key}')", presets.get(key)) if key != "paper" else
                       ("GMS (GMS.paper())", dataclasses.replace(table1, friction=ppr.GMS.paper())))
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


#: The clocks of ``--clock``: wall time, or the process's CPU time (all its threads: a sweep's
#: CPU seconds), steadier on a shared machine.
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


#: The ratios ``--against`` summarises per leg.
RATIOS = ("w1_ratio_to_lugre", "w2_ratio_to_lugre", "w6_ratio_to_lugre")


def git_of(folder: Path) -> str:
    """The short commit of the checkout holding ``folder`` (empty if none)."""
    out = subprocess.run(["git", "-C", str(folder), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    return out.stdout.strip()


def against(args: argparse.Namespace, forwarded: list[str]) -> int:
    """``--against``: the measurement in child processes, builds alternated per round; each
    build's median ratio per leg over the rounds."""
    here = Path(__file__).resolve().parents[1] / "python"
    builds = {f"this ({git_of(here)})": here}
    for folder in args.against:
        builds[f"{folder} ({git_of(folder)})"] = folder.resolve()
    runs: dict[str, list[dict[str, Any]]] = {label: [] for label in builds}
    loads = []
    for r in range(args.rounds):
        loads.append(round(load_average(), 2))
        order = list(builds.items())
        order = order if r % 2 == 0 else order[::-1]
        for label, folder in order:
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "run.json"
                env = {**os.environ, "PYTHONPATH": str(folder)}
                subprocess.run([sys.executable, __file__, *forwarded, "--json", str(out)],
                               env=env, check=True, stdout=subprocess.DEVNULL)
                runs[label].append(json.loads(out.read_text()))
            print(f"  round {r + 1}: {label} done (load {load_average():.2f})", flush=True)
    summary: dict[str, Any] = {}
    print(f"\nmedian ratio to LuGre (Plant.paper(), default path) over {args.rounds} rounds "
          f"[range]; load at the rounds' starts {loads}")
    for label, reports in runs.items():
        summary[label] = {}
        print(f"  {label}")
        for leg in reports[0]["legs"]:
            figures = {}
            for key in RATIOS:
                values = [rep["legs"][leg][key] for rep in reports if key in rep["legs"][leg]]
                if values:
                    figures[key] = {"median": median(values), "min": min(values),
                                    "max": max(values)}
            steps = reports[0]["legs"][leg]["w1_steps"]
            summary[label][leg] = {**figures, "w1_steps": steps}
            text = "  ".join(f"{key.split('_')[0].upper()} {f['median']:5.2f}x "
                             f"[{f['min']:.2f}-{f['max']:.2f}]" for key, f in figures.items())
            print(f"    {leg:40s} {text}  (W1 {steps} steps)")
    if args.json:
        args.json.write_text(json.dumps({"machine": machine(), "loads": loads,
                                         "rounds": runs, "summary": summary}, indent=2))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="2 repeats, 100 trials")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--json", type=Path, help="write the figures here")
    parser.add_argument("--max-load", type=float, default=None,
                        help="wait until the 1-minute load is below this")
    parser.add_argument("--default-only", action="store_true",
                        help="only the default path (LuGre auto, GMS adaptive)")
    parser.add_argument("--six-steps", action="store_true",
                        help="also time the paper's six steps per plant (w6)")
    parser.add_argument("--against", type=Path, metavar="PYTHON_DIR", action="append",
                        default=[], help="another checkout's python folder, alternated with this one")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of --against")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="wall time (default) or the process's CPU time")
    parser.add_argument("--gms", nargs="+", choices=GMS_PLANTS, default=list(GMS_PLANTS),
                        help="the GMS plants timed (default all)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.trials = 2, 100
    if args.against:
        forwarded = [f"--repeats={args.repeats}", f"--trials={args.trials}"]
        forwarded += ["--default-only"] * args.default_only + ["--six-steps"] * args.six_steps
        forwarded += ["--gms", *args.gms, f"--clock={args.clock}"]
        return against(args, forwarded)
    record = machine()
    print_machine(record)
    if args.max_load is not None:
        wait_for_quiet(args.max_load)
    report: dict[str, Any] = {"machine": record, "bound": BOUND, "legs": {}}
    controller = ppr.PPR.paper()
    clock = CLOCKS[args.clock]
    report["clock"] = args.clock
    base_w1 = base_w2 = base_w6 = fixed_w1 = fixed_w2 = None
    print(f"\nper trial, best of {args.repeats} (median); W2 {args.trials} trials, all cores; "
          "ratios to LuGre on the default path (auto: adaptive) and on the fixed step")
    for name, (plant, stepper) in plants(tuple(args.gms)).items():
        if args.default_only and stepper == "fixed":
            continue
        w1_times, result = timed(lambda p=plant, s=stepper: ppr.simulate(
            p, controller, reference=0.1, duration=DURATION, stepper=s), args.repeats, clock=clock)
        auto = ppr.simulate(plant, controller, reference=0.1, duration=DURATION)
        mc = sweep(plant, stepper)
        w2_times, _ = timed(lambda m=mc: m.run(trials=args.trials), args.repeats, clock=clock)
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
        if args.six_steps:
            w6_times, _ = timed(lambda p=plant, s=stepper: [ppr.simulate(
                p, controller, reference=step, duration=DURATION, stepper=s) for step in STEPS],
                args.repeats, clock=clock)
            w6 = min(w6_times) / len(STEPS)
            base_w6 = w6 if base_w6 is None else base_w6
            leg.update(w6_s=w6, w6_ratio_to_lugre=w6 / base_w6)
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
              f"{against_fixed}"
              + (f"   six steps {fmt_time(leg['w6_s'])}/run {leg['w6_ratio_to_lugre']:5.2f}x"
                 if args.six_steps else ""))
    for name, leg in report["legs"].items():
        if leg["w1_steps"]:
            print(f"  {name}: W1 {leg['w1_steps']} steps, {leg['w1_rejected']} rejected")
    gms = [leg for name, leg in report["legs"].items() if name.startswith("GMS") and leg["is_auto"]]
    for key, what in (("", "LuGre on the default path"), ("_fixed", "LuGre on the fixed step")):
        if key and fixed_w1 is None:
            continue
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
