"""The cost of each plant option of issue 22 against the same plant without it, in one run.

``python benches/plant_options.py [--repeats N] [--w1-runs N] [--trials N] [--only NAME ...]``
times, for each option on (the motor's torque ripple, the D/A resolution of the command, the
amplifier's and the sensor's 1 kHz lags) and off:

* W1-like: ``ppr.simulate`` of ``Plant.paper()`` (or ``--preset NAME``'s plant) under
  ``PPR.paper()``, a +0.1 mm step over 2 s,
  ``--w1-runs`` times, on the default stepper ("auto", the adaptive one for LuGre) and on
  "fixed";
* a sweep: a ``--trials``-trial ``ppr.MonteCarlo`` on one thread (W2's draws: the forward
  static level, the forward stiffness and the step), default stepper and "fixed" (the
  SIMD-lane batch).

The lags run on the adaptive steppers only (the fixed step refuses them), so they are timed on
"auto" alone.

Off and on are timed alternately, ``--repeats`` pairs each; printed are the median of the
pairs' ratios (on / off) and their range, and the steps or sub-steps of the runs (an option
changes the dynamics, so an adaptive run may take other steps: that is part of its cost).
The target of issue 22 is a ratio <= 1.5. A benchmark, not a test: run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import ppr
from ppr.fidelity import option_claims

def _option(name: str):
    """The plant change of ``ppr.fidelity.option_claims``'s option ``name`` (its settings)."""
    return option_claims.option(name).change


#: The options measured: the plant with it on (the settings of the per-option claims table,
#: ``ppr.fidelity.option_claims``), and the steppers that run it.
OPTIONS = {
    "ripple 0.02 N m, 24 slots": (_option("ripple"), ("auto", "fixed")),
    "D/A 4.9 mV (12 bits over +-10 V)": (_option("d_a_12_bit"), ("auto", "fixed")),
    "amplifier lag 1 kHz": (_option("amplifier_1_khz"), ("auto",)),
    "sensor lag 1 kHz": (_option("sensor_1_khz"), ("auto",)),
}


def w1(plant: ppr.Plant, stepper: str, runs: int) -> int:
    steps = 0
    for _ in range(runs):
        r = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=2.0, stepper=stepper)
        steps = r.steps
    return steps


def sweep(plant: ppr.Plant, stepper: str, trials: int) -> int:
    # W2's draws on Table 1's values (T_s, K_s forward): the same ranges relative to another
    # preset's own
    table1 = ppr.Plant.paper().friction
    static = plant.friction.static_forward / table1.static_forward
    stiffness = plant.friction.stiffness_forward / table1.stiffness_forward
    mc = ppr.MonteCarlo(
        plant=plant, controller=ppr.PPR.paper(),
        vary={"plant.friction.static_forward": ppr.Uniform(0.35 * static, 0.55 * static),
              "plant.friction.stiffness_forward": ppr.Uniform(65.0 * stiffness, 80.0 * stiffness),
              "reference": ppr.SignedUniform(0.05, 0.2)},
        duration=2.0, seed=2005, stepper=stepper)
    data = mc.run(trials=trials, threads=1, progress=False).data
    return int((data["status"] == 0).sum())


def timed(work, *args) -> tuple[float, int]:
    start = time.perf_counter()
    out = work(*args)
    return time.perf_counter() - start, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--w1-runs", type=int, default=200)
    parser.add_argument("--trials", type=int, default=400)
    parser.add_argument("--only", nargs="+", choices=list(OPTIONS), metavar="NAME", default=list(OPTIONS),
                        help="the options to time (default: all)")
    parser.add_argument("--preset", default="paper",
                        help="the base plant, a name of ppr.presets (default: paper, Table 1 + LuGre)")
    args = parser.parse_args()
    base = ppr.presets.get(args.preset)
    print(f"{'option':34s} {'workload':22s} {'off s':>8s} {'on s':>8s} {'ratio':>6s} {'range':>12s}  "
          "steps or settled, off / on")
    for name in args.only:
        switch_on, steppers = OPTIONS[name]
        on = switch_on(base)
        for stepper in steppers:
            for label, work, size in (("W1 x%d" % args.w1_runs, w1, args.w1_runs),
                                      ("sweep %d, 1 thread" % args.trials, sweep, args.trials)):
                work(base, stepper, max(1, size // 20))  # warm
                offs, ons, ratios = [], [], []
                for _ in range(args.repeats):
                    t_off, n_off = timed(work, base, stepper, size)
                    t_on, n_on = timed(work, on, stepper, size)
                    offs.append(t_off)
                    ons.append(t_on)
                    ratios.append(t_on / t_off)
                print(f"{name:34s} {label + ' ' + stepper:22s} {statistics.median(offs):8.3f} "
                      f"{statistics.median(ons):8.3f} {statistics.median(ratios):6.2f} "
                      f"{min(ratios):5.2f}-{max(ratios):<5.2f}  {n_off} / {n_on}", flush=True)


if __name__ == "__main__":
    main()
