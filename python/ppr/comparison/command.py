"""``ppr compare`` on the command line: its arguments and its run (the parser is
:mod:`ppr.cli`'s)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..files import WriteError, check_writable
from .entries import (CONTROLLERS, FRICTION, FULL_TRIALS_PER_STEP, QUICK_TRIAL_BUDGET, STEP_SIZES,
                      quick_trials_per_step)
from .run import compare
from .comparison_folder import write

__all__ = ["add_parser", "run", "DESCRIPTION"]

CELLS = len(CONTROLLERS) * len(FRICTION)
QUICK = quick_trials_per_step(CELLS)
FULL = FULL_TRIALS_PER_STEP * 2 * len(STEP_SIZES)
DESCRIPTION = (
    "Run every built-in controller (" + ", ".join(CONTROLLERS) + ") on Table 1's "
    "plant with each friction model (" + ", ".join(FRICTION) + "; their paper() "
    f"presets), steps of 5 um to 0.5 mm ({len(STEP_SIZES)} sizes, both directions) "
    "and every friction level and stiffness drawn within +-10 %, through the sweeps engine. Per "
    "controller and model: the share of trials that reach and keep |e| <= 1 um within 2 s (2.5 s "
    "runs, every trial counted), median and 95th-percentile settling time, overshoot, final "
    "error and the longest stuck period. Writes compare.md, compare.html (self-contained), "
    "trials.csv (every trial, units in the header), summary.json and the figures "
    "settling_times.png and success_map.png into --out. The full run is "
    f"{FULL} trials per controller and model ({FULL * CELLS} in all), measured at 5 min 7 s "
    "on 2 cores under a load of 7-9 (2 min 18 s of CPU); --quick (about a tenth of the "
    "trials) 29 s under a load of 8, 20 s under a load of 5 (12 s of CPU). A progress bar "
    "shows on a terminal; a failed or interrupted run writes nothing. Controllers written in "
    "Python: ppr.compare(controllers={name: controller}).")


def add_parser(subcommands: Any) -> argparse.ArgumentParser:
    """Add ``compare`` to the subcommands of ``ppr`` (an ``add_subparsers`` result)."""
    cmp = subcommands.add_parser(
        "compare",
        help="which controller for which table: every built-in controller on every friction "
        "model (Monte Carlo); writes tables and figures",
        description=DESCRIPTION,
    )
    cmp.add_argument("--out", default="ppr-compare", metavar="DIR",
                     help="output folder (default: ppr-compare): new, empty, or written by ppr "
                     "before; a folder holding other files is refused before the run and left "
                     "untouched")
    cmp.add_argument("--quick", action="store_true",
                     help=f"the quick run: {QUICK_TRIAL_BUDGET} trials shared among "
                     f"the controllers and models ({QUICK} per signed step with the "
                     f"{CELLS} built-in cells), within a minute on 2 cores")
    cmp.add_argument("--trials-per-step", type=int, metavar="N",
                     help=f"trials per signed step, controller and model (default: "
                     f"{FULL_TRIALS_PER_STEP}; --quick: {QUICK}); for smaller or "
                     "larger runs")
    cmp.add_argument("--seed", type=int, default=0, help="seed of the trials (default: 0)")
    cmp.add_argument("--threads", type=int, metavar="N",
                     help="threads of the Rust engine (default: all cores; the results do not "
                     "depend on it)")
    return cmp


def run(args: argparse.Namespace) -> int:
    """Run ``ppr compare`` with the parsed ``args``; returns the exit code (2: bad arguments
    or output folder, before any work; 130: interrupted, nothing written)."""

    def fail(message: str, code: int = 2) -> int:
        print(f"ppr compare: error: {message}", file=sys.stderr)
        return code

    for option, value in (("--trials-per-step", args.trials_per_step), ("--threads", args.threads)):
        if value is not None and value < 1:
            return fail(f"{option} {value}: must be >= 1")
    if args.seed < 0:
        return fail(f"--seed {args.seed}: must be >= 0")
    try:
        check_writable(args.out, folder=True)
    except WriteError as exc:
        return fail(f"--out {exc}")
    per_step = args.trials_per_step
    if per_step is None:
        per_step = QUICK if args.quick else None
    options = {} if per_step is None else {"trials_per_step": per_step}
    try:
        result = compare(seed=args.seed, threads=args.threads, **options)
        print(f"{result.counts}; trials run in {result.seconds:.1f} s")
        print(result.table())
        folder = write(result, args.out)
    except KeyboardInterrupt:
        return fail("interrupted; nothing written", code=130)
    print(f"wrote {folder}/compare.md, compare.html, trials.csv, summary.json and 2 figures")
    return 0
