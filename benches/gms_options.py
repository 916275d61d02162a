"""The GMS options of issue 22 on the searched Table 1 preset: what they do to the pulse
trains of Figs. 9-11 (claim C7), and what they cost.

    python benches/gms_options.py [--quick] [--repeats N] [--trials N] [--json OUT]

* **Pulses**: on ``presets.get("gms_keeps_table1")`` (Table 1 kept, its free GMS parameters
  searched), the pulse trains of :func:`ppr.fidelity.evidence.gather` (``needs=("pulses",)``:
  after 0.4 s at rest one conditioning pulse of 0.1 V, 4 ms, then two identical measured
  pulses 0.3 s apart, at four positions 0-0.9 mm, both directions), with a position field
  of growing amplitude: the screw's periodic part (4 mm) alone, the random texture alone
  (static and Coulomb amplitudes equal, correlation length 0.1 mm; several tables = seeds),
  and both. Printed per direction: the pulses' range (max - min, um; C7 asks >= 1 um, one
  sensor count) and their span (C7 asks all within 1-6 um).
* **Cost**: each option against the same model without it, in the same run: W1-like (one
  2 s PPR step of +0.1 mm, ``ppr.simulate``, best of ``--repeats``; and per attempted step,
  since a field changes the dynamics: on this preset a 5 % periodic part makes W1 end in a
  hunting cycle with ten times the steps) and a ``--trials`` sweep of steps drawn from
  +-(0.05..0.2) mm (``ppr.MonteCarlo``, all cores); target <= 1.5x.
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
from ppr.fidelity import evidence
from peers.common import fmt_time, machine, print_machine, timed

TARGET = 1.5
PRESET = "gms_keeps_table1"


def with_friction(plant: ppr.Plant, **change: Any) -> ppr.Plant:
    return dataclasses.replace(plant, friction=dataclasses.replace(plant.friction, **change))


def pulses(plant: ppr.Plant) -> dict[int, np.ndarray]:
    """The measured pulses (um, signed in their direction) per direction."""
    return {d: 1e3 * p for d, p in evidence.gather(plant, needs=("pulses",)).pulses.items()}


def pulse_row(label: str, plant: ppr.Plant) -> dict[str, Any]:
    p = pulses(plant)
    row = {"label": label}
    text = []
    for d, name in ((1, "fwd"), (-1, "bwd")):
        x = p[d]
        row[name] = {"pulses_um": x.tolist(), "range_um": float(x.max() - x.min()),
                     "min_um": float(x.min()), "max_um": float(x.max())}
        text.append(f"{name} {x.min():5.2f}..{x.max():5.2f} um (range {x.max() - x.min():5.2f})")
    print(f"  {label:44s} " + "   ".join(text))
    return row


def pulse_study(base: ppr.Plant, seeds: int) -> list[dict[str, Any]]:
    print(f"\npulse trains (C7: range >= 1 um and all within 1-6 um, each direction) on {PRESET!r}")
    rows = [pulse_row("no field", base)]
    for a in (0.02, 0.05, 0.1, 0.2, 0.3):
        v = ppr.FrictionVariation(periodic_amplitude=a)
        rows.append(pulse_row(f"periodic a_p={a:g} (4 mm)", with_friction(base, variation=v)))
    for a in (0.02, 0.05, 0.1, 0.2, 0.3):
        for seed in range(seeds):
            v = ppr.FrictionVariation(static_amplitude=a, coulomb_amplitude=a, seed=seed)
            rows.append(pulse_row(f"texture a={a:g} l=0.1 mm seed {seed}", with_friction(base, variation=v)))
    for a in (0.05, 0.1):
        for seed in range(seeds):
            v = ppr.FrictionVariation(static_amplitude=a, coulomb_amplitude=a, periodic_amplitude=a, seed=seed)
            rows.append(pulse_row(f"both a=a_p={a:g} seed {seed}", with_friction(base, variation=v)))
    return rows


def options(base: ppr.Plant) -> dict[str, ppr.Plant]:
    g = base.friction
    return {
        "none (preset)": base,
        "zero-amplitude variation": with_friction(base, variation=ppr.FrictionVariation()),
        "periodic 0.05": with_friction(base, variation=ppr.FrictionVariation(periodic_amplitude=0.05)),
        "texture 0.05 (32 modes)": with_friction(base, variation=ppr.FrictionVariation(
            static_amplitude=0.05, coulomb_amplitude=0.05)),
        "texture 0.05 + periodic 0.05": with_friction(base, variation=ppr.FrictionVariation(
            static_amplitude=0.05, coulomb_amplitude=0.05, periodic_amplitude=0.05)),
        "dwell gain 0.2": with_friction(base, dwell=ppr.DwellStiction(gain=0.2, time_constant=0.3)),
        "constant_rate 300/s": with_friction(base, lag_law="constant_rate", relaxation_rate=300.0),
        "lampaert (same attraction)": with_friction(base, attraction=g.attraction),
    }


def cost_study(base: ppr.Plant, repeats: int, trials: int) -> dict[str, Any]:
    controller = ppr.PPR.paper()
    print(f"\ncost on {PRESET!r}, best of {repeats}; sweep {trials} trials, all cores; "
          f"ratio to the preset without options in this run (target <= {TARGET:g}x)")
    out: dict[str, Any] = {}
    base_w1 = base_w2 = base_step = None
    for name, plant in options(base).items():
        w1_times, run = timed(lambda p=plant: ppr.simulate(p, controller, reference=0.1, duration=2.0), repeats)
        mc = ppr.MonteCarlo(plant=plant, controller=controller, vary={"reference": ppr.SignedUniform(0.05, 0.2)},
                            duration=2.0, seed=2005)
        w2_times, _ = timed(lambda m=mc: m.run(trials=trials, progress=False), repeats)
        w1, w2 = min(w1_times), min(w2_times) / trials
        base_w1 = w1 if base_w1 is None else base_w1
        base_w2 = w2 if base_w2 is None else base_w2
        attempts = int(run.steps + run.refinements)
        base_step = w1 / attempts if base_step is None else base_step
        out[name] = {"w1_s": w1, "w2_per_trial_s": w2, "w1_ratio": w1 / base_w1, "w2_ratio": w2 / base_w2,
                     "w1_steps": int(run.steps), "w1_rejected": int(run.refinements),
                     "w1_per_attempt_ratio": w1 / attempts / base_step}
        # a field can change the dynamics (a hunting end needs more steps): the cost per
        # attempted step separates the option's own cost from that
        print(f"  {name:30s} W1 {fmt_time(w1)} {w1 / base_w1:5.2f}x  ({run.steps} steps, "
              f"{run.refinements} rejected; per attempt {w1 / attempts / base_step:5.2f}x)   "
              f"sweep {fmt_time(w2)}/trial {w2 / base_w2:5.2f}x")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="2 repeats, 100 trials, 2 seeds")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--skip-pulses", action="store_true")
    parser.add_argument("--skip-cost", action="store_true")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.trials, args.seeds = 2, 100, 2
    record = machine()
    print_machine(record)
    base = presets.get(PRESET)
    report: dict[str, Any] = {"machine": record, "preset": PRESET}
    if not args.skip_pulses:
        report["pulses"] = pulse_study(base, args.seeds)
    if not args.skip_cost:
        report["cost"] = cost_study(base, args.repeats, args.trials)
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
