"""``ppr compare`` on the command line: its arguments and its run (the parser is
:mod:`ppr.cli`'s)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..files import WriteError, check_writable
from .entries import (CONTROLLERS, DEFAULT_FRICTION, DEFAULT_PRESET_FRICTION, FRICTION, FULL_TRIALS_PER_STEP,
                      PRESET_FRICTION, QUICK_TRIAL_BUDGET, STEP_SIZES, quick_trials_per_step)
from .run import compare
from .comparison_folder import write

__all__ = ["add_parser", "run", "DESCRIPTION"]

CELLS = len(CONTROLLERS) * len(DEFAULT_FRICTION)
QUICK = quick_trials_per_step(CELLS)
FULL = FULL_TRIALS_PER_STEP * 2 * len(STEP_SIZES)
#: Trials of ``--quick`` in all, with the built-in cells.
QUICK_TOTAL = QUICK * 2 * len(STEP_SIZES) * CELLS
DESCRIPTION = (
    "Run every built-in controller (" + ", ".join(CONTROLLERS) + ") on Table 1's "
    "plant with each friction model (" + ", ".join(FRICTION) + "; their paper() "
    "presets) and the preset " + ", ".join(DEFAULT_PRESET_FRICTION)
    + " (the one holding the most of the paper's claims C1-C7; --friction chooses the entries out of "
    "the models and the presets " + ", ".join(PRESET_FRICTION) + ", a random preset's tables drawn per "
    f"trial), steps of 5 um to 0.5 mm ({len(STEP_SIZES)} sizes, both directions) "
    "and every friction level and stiffness drawn within +-10 %, through the sweeps engine. Per "
    "controller and friction entry: the share of trials that reach and keep |e| <= 1 um within 2 s (2.5 s "
    "runs, every trial counted), median and 95th-percentile settling time, overshoot, final "
    "error and the longest stuck period. Writes compare.md, compare.html (self-contained), "
    "trials.csv (every trial, units in the header), summary.json and the figures "
    "settling_times.png and success_map.png into --out. The full run is "
    f"{FULL} trials per controller and friction entry ({FULL * CELLS} in all; minutes on 2 cores, the "
    "user guide's compare page has a measurement); "
    f"--quick {QUICK_TOTAL} ({100 * QUICK_TOTAL / (FULL * CELLS):.0f} % "
    "of them; seconds). A progress bar shows on a terminal, a line every few seconds on stderr "
    "otherwise; a failed or interrupted run writes nothing. Controllers written in "
    "Python: ppr.compare(controllers={name: controller}). With --plant FILE (a plant file: ppr "
    "identify, ppr.Plant.save) the cells run on that plant instead, its own friction model the one "
    "model, its levels and stiffness drawn within +-10 % of its values.")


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
                     help=f"the quick run: {QUICK_TOTAL} trials ({QUICK} per signed step with the "
                     f"{CELLS} built-in cells: a budget of {QUICK_TRIAL_BUDGET} trials shared among "
                     "the cells, at least 2 per signed step)")
    cmp.add_argument("--trials-per-step", type=int, metavar="N",
                     help=f"trials per signed step, controller and friction entry (default: "
                     f"{FULL_TRIALS_PER_STEP}; --quick: {QUICK}); for smaller or "
                     "larger runs")
    cmp.add_argument("--friction", nargs="+", metavar="NAME",
                     help="the friction entries to run, out of the models " + ", ".join(FRICTION)
                     + " and the presets " + ", ".join(PRESET_FRICTION) + " (default: "
                     + " ".join(DEFAULT_FRICTION) + "); --quick then shares its budget among these "
                     "cells")
    cmp.add_argument("--seed", type=int, default=0, help="seed of the trials (default: 0)")
    cmp.add_argument("--plant", metavar="FILE.toml",
                     help="compare on the plant of this file (TOML, units stated: ppr identify, "
                     "ppr.Plant.save) instead of Table 1's: its own friction model is the one model, "
                     "its levels and stiffness drawn within +-10 %%")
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
    plant = None
    if args.plant is not None:
        from ..parameter_files import load_plant

        plant = load_plant(args.plant)  # InvalidParameter: exit 2, named by ppr.cli
    per_step = args.trials_per_step
    if per_step is None and args.quick:
        entries = 1 if plant is not None else len(args.friction or DEFAULT_FRICTION)
        per_step = quick_trials_per_step(len(CONTROLLERS) * entries)
    options: dict[str, Any] = {} if per_step is None else {"trials_per_step": per_step}
    if plant is not None:
        options["plant"] = plant
    if args.friction is not None:
        options["friction"] = args.friction
    try:
        result = compare(seed=args.seed, threads=args.threads, **options)
        print(f"{result.counts}; trials run in {result.seconds:.1f} s")
        print(result.table())
        folder = write(result, args.out)
    except KeyboardInterrupt:
        return fail("interrupted; nothing written", code=130)
    print(f"wrote {folder}/compare.md, compare.html, trials.csv, summary.json and 2 figures")
    return 0
