"""The fixed cost of one ``ppr.simulate`` call (issue 23): one-sample runs of the paper plant
against baselines timed in the same run.

    python benches/simulate_fixed_cost.py [--calls N] [--rounds N] [--max-load 1.5]
                                          [--clock wall|cpu] [--json OUT] [--no-rust] [--quick]
                                          [--against PYTHON_DIR ...]

Every leg is a batch of ``--calls`` back-to-back calls (the per-call time is the batch's
mean); ``--rounds`` rounds time every leg once each, in an order rotated from round to round,
so a drift of the machine's load reaches all legs alike. The figures are the minimum and the
median over the rounds, us per call. ``--clock cpu`` times the batches by this process's CPU
time (``time.process_time``) instead of the wall clock: on a machine shared with other jobs it
leaves out the time the process waits for a core (the Rust leg stays wall time, per call).

The legs (``Plant.paper()``, 250 Hz, the default stepper; a one-sample run is
``duration = 1 / 250`` s, the two samples ``t = 0`` and ``t = T``):

* **fixed cost**: ``ppr.simulate`` of a one-sample run at rest (``reference=0.0``), with
  ``PPR.paper()`` and with ``PID.paper()``. The axis does not move, the core takes 7
  adaptive steps (about 1 us): the call is nearly all fixed cost, and counts all of it.
* a one-sample step (``reference=0.1``, PPR): the same call with a first sample's
  integration of a step (79 adaptive steps), the work a real run starts with.
* ``_core.simulate`` on the at-rest run with its arguments made as ``ppr.simulate`` makes
  them: the binding and the core, without the Python wrapper.
* the pieces of the binding: ``_core.validate_plant`` / ``validate_controller`` (the
  conversion of the parameter objects, ``crates/ppr-py/src/convert.rs``, plus the core's
  checks of them, under 1 us).
* the baselines: ``_core.sample_times`` (a trivial call into the extension: three numbers
  converted, a 2-element array returned) and W1 (``ppr.simulate`` of the 2 s step of
  +0.1 mm with PPR), against which the fixed cost is a ratio.
* unless ``--no-rust``: ``ppr_core::simulate`` of the one-sample step from Rust
  (``target/release/workloads --durations 0.004``, W1's plant, controller and reference;
  built on demand), timed call by call in its own process between the rounds: the step leg
  minus this is what Python and the binding add to it.
* with ``--against PYTHON_DIR`` (the ``python`` folder of another checkout with its extension
  built, e.g. an older commit's worktree; repeatable): the legs of ``COMPARED`` (the ``ppr.simulate``
  ones, the trivial call and the conversion) of that checkout's ``ppr``, timed in a child process once per round between
  the rounds, so both checkouts meet the same load; the ratios then include this checkout's
  fixed cost over that one's.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from peers.common import machine, median, print_machine, rust_workloads, wait_for_quiet
from ppr import _core

SAMPLE_RATE = 250.0
ONE_SAMPLE = 1.0 / SAMPLE_RATE
SUBSTEP = 10e-6
W1_DURATION = 2.0
#: Issue 23's target for the fixed cost of a call, us.
TARGET_US = 15.0


#: The legs timed in another checkout by ``--against``: the public API's, the trivial
#: binding call and the conversion (calls whose signatures have not changed since before
#: issue 21).
COMPARED = (
    "ppr.simulate, one sample at rest, PPR (fixed cost)",
    "ppr.simulate, one sample at rest, PID (fixed cost)",
    "ppr.simulate, one-sample step of 0.1 mm, PPR",
    "_core.sample_times (a trivial binding call)",
    "W1: ppr.simulate, 2 s step of 0.1 mm, PPR",
    "_core.validate_plant (conversion + checks)",
    "_core.validate_controller, PPR",
    "_core.validate_controller, PID",
)


def legs() -> dict[str, tuple[Callable[[], Any], int]]:
    """The timed calls by name, with the factor by which a leg's batch is shorter than
    ``--calls`` (W1 is 40x longer than a one-sample call)."""
    plant, pprc, pid = ppr.Plant.paper(), ppr.PPR.paper(), ppr.PID.paper()
    simulate, core = ppr.simulate, _core.simulate
    at_rest = np.array([0.0])
    return {
        "ppr.simulate, one sample at rest, PPR (fixed cost)": (
            lambda: simulate(plant, pprc, reference=0.0, duration=ONE_SAMPLE), 1),
        "ppr.simulate, one sample at rest, PID (fixed cost)": (
            lambda: simulate(plant, pid, reference=0.0, duration=ONE_SAMPLE), 1),
        "ppr.simulate, one-sample step of 0.1 mm, PPR": (
            lambda: simulate(plant, pprc, reference=0.1, duration=ONE_SAMPLE), 1),
        "_core.simulate, one sample at rest, PPR (no Python wrapper)": (
            lambda: core(plant, pprc, at_rest, ONE_SAMPLE, SAMPLE_RATE, SUBSTEP, 0, False,
                         "auto"), 1),
        "_core.validate_plant (conversion + checks)": (
            lambda: _core.validate_plant(plant), 1),
        "_core.validate_controller, PPR": (lambda: _core.validate_controller(pprc), 1),
        "_core.validate_controller, PID": (lambda: _core.validate_controller(pid), 1),
        "_core.sample_times (a trivial binding call)": (
            lambda: _core.sample_times(ONE_SAMPLE, SAMPLE_RATE, SUBSTEP), 1),
        "W1: ppr.simulate, 2 s step of 0.1 mm, PPR": (
            lambda: simulate(plant, pprc, reference=0.1, duration=W1_DURATION), 40),
    }


def batch(fn: Callable[[], Any], calls: int, clock: Callable[[], float]) -> float:
    """Mean seconds per call of ``calls`` back-to-back calls of ``fn`` by ``clock``."""
    start = clock()
    for _ in range(calls):
        fn()
    return (clock() - start) / calls


def other_round(python_dir: Path, calls: int, clock: str) -> dict[str, float]:
    """One round of the compared legs in another checkout's ``ppr`` (``python_dir``), in a
    child process: seconds per call by leg."""
    env = dict(os.environ, PYTHONPATH=str(python_dir))
    out = subprocess.run([sys.executable, __file__, "--child", "--calls", str(calls), "--clock",
                          clock], env=env, capture_output=True, text=True, check=True).stdout
    return {name: float(t) for name, t in json.loads(out).items()}


def child(calls: int, clock: Callable[[], float]) -> None:
    """``--child``: times each compared leg once (after a warm call) and prints the seconds per
    call by leg as JSON."""
    timed = {name: leg for name, leg in legs().items() if name in COMPARED}
    for fn, _ in timed.values():
        fn()
    print(json.dumps({name: batch(fn, max(1, calls // shorter), clock)
                      for name, (fn, shorter) in timed.items()}))


def rust_one_sample(repeats: int, build: bool) -> list[float]:
    """Seconds of each of ``repeats`` Rust runs of the one-sample step, or [] without Rust."""
    out = rust_workloads(["--repeats", str(repeats), "--durations", str(ONE_SAMPLE),
                          "--w2-trials", "0"], build=build)
    return [] if out is None else list(out["w1"][0]["times_s"])


def git_of(folder: Path) -> str:
    """The short commit of the git checkout holding ``folder`` ("" if none)."""
    out = subprocess.run(["git", "-C", str(folder), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    return out.stdout.strip() if out.returncode == 0 else ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, help="calls per batch (default 2000; quick 400)")
    parser.add_argument("--rounds", type=int, help="rounds over all legs (default 15; quick 5)")
    parser.add_argument("--max-load", type=float, help="wait for the 1-min load to drop below")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="time the batches by the wall clock (default) or by CPU time")
    parser.add_argument("--json", type=Path, help="write every figure to this file")
    parser.add_argument("--no-rust", action="store_true", help="skip the Rust leg")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 5 rounds of 400")
    parser.add_argument("--against", type=Path, metavar="PYTHON_DIR", action="append",
                        default=[],
                        help="also time the compared legs of the ppr in this folder (another "
                             "checkout's python/, its extension built)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    calls = args.calls or (400 if args.quick else 2000)
    rounds = args.rounds or (5 if args.quick else 15)
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    if args.child:
        child(calls, clock)
        return
    wait_for_quiet(args.max_load)
    info = machine()
    print_machine(info)
    # each other checkout by its commit, else (not a git checkout) by its folder's name
    against = {git_of(d) or d.resolve().parent.name: d.resolve() for d in args.against}
    if len(against) < len(args.against):
        against = {str(d.resolve()): d.resolve() for d in args.against}
    info["against"] = {label: str(d) for label, d in against.items()}
    for label, folder in against.items():
        print(f"  against {label}: {folder}")
    timed = legs()
    names = list(timed)
    for fn, _ in timed.values():  # warm: imports, caches, first-call paths
        fn()
    times: dict[str, list[float]] = {name: [] for name in names}
    other = {label: {name: [] for name in COMPARED} for label in against}
    rust: list[float] = []
    for k in range(rounds):
        for name in names[k % len(names):] + names[:k % len(names)]:
            fn, shorter = timed[name]
            times[name].append(batch(fn, max(1, calls // shorter), clock))
        for label, folder in against.items():
            for name, t in other_round(folder, calls, args.clock).items():
                other[label][name].append(t)
        if not args.no_rust:
            rust += rust_one_sample(max(1, calls // 10), build=(k == 0))
    summary = {name: {"min_us": min(t) * 1e6, "median_us": median(t) * 1e6}
               for name, t in times.items()}
    if rust:
        summary["Rust ppr_core::simulate, one-sample step of 0.1 mm, PPR"] = {
            "min_us": min(rust) * 1e6, "median_us": median(rust) * 1e6}
    for label, legs_s in other.items():
        for name, t in legs_s.items():
            summary[f"{label}: {name}"] = {"min_us": min(t) * 1e6, "median_us": median(t) * 1e6}
    print(f"\nus per call ({args.clock} clock); {rounds} rounds of {calls} calls per leg "
          f"(W1: {calls // 40}), legs rotated each round")
    print(f"  {'leg':66s} {'min':>9s} {'median':>9s}")
    for name, row in summary.items():
        print(f"  {name:66s} {row['min_us']:9.2f} {row['median_us']:9.2f}")
    fixed = summary["ppr.simulate, one sample at rest, PPR (fixed cost)"]
    trivial = summary["_core.sample_times (a trivial binding call)"]
    w1 = summary["W1: ppr.simulate, 2 s step of 0.1 mm, PPR"]
    core = summary["_core.simulate, one sample at rest, PPR (no Python wrapper)"]
    ratios = {
        "fixed cost / trivial binding call": fixed["median_us"] / trivial["median_us"],
        "fixed cost / W1": fixed["median_us"] / w1["median_us"],
        "ppr.simulate / _core.simulate (one sample at rest)": (
            fixed["median_us"] / core["median_us"]),
    }
    if rust:
        step = summary["ppr.simulate, one-sample step of 0.1 mm, PPR"]["median_us"]
        ratios["one-sample step: Python + binding over Rust, us"] = step - median(rust) * 1e6
    for label in against:
        old = summary[f"{label}: {COMPARED[0]}"]
        ratios[f"{label}: fixed cost / trivial binding call"] = (
            old["median_us"] / summary[f"{label}: {COMPARED[3]}"]["median_us"])
        ratios[f"{label}: fixed cost / W1"] = (
            old["median_us"] / summary[f"{label}: {COMPARED[4]}"]["median_us"])
        ratios[f"fixed cost, this checkout / {label}'s"] = fixed["median_us"] / old["median_us"]
        plant_leg = "_core.validate_plant (conversion + checks)"
        ratios[f"validate_plant, this checkout / {label}'s"] = (
            summary[plant_leg]["median_us"] / summary[f"{label}: {plant_leg}"]["median_us"])
    print("\n  ratios of the medians:")
    for name, value in ratios.items():
        print(f"    {name:64s} {value:10.4g}")
    met = "met" if fixed["median_us"] < TARGET_US else "not met"
    print(f"\n  fixed cost of a call: {fixed['median_us']:.2f} us (median; min "
          f"{fixed['min_us']:.2f}); target under {TARGET_US:g} us: {met}")
    load_end = round(os.getloadavg()[0], 2)
    print(f"load average at the end: {load_end}")
    if args.json:
        report = {"machine": info, "clock": args.clock, "calls": calls, "rounds": rounds,
                  "legs_us": summary, "ratios": ratios, "times_s": times, "rust_times_s": rust,
                  "against_times_s": other,
                  "load_1min_at_end": load_end}
        args.json.write_text(json.dumps(report, indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
