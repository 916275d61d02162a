"""W4, the Python boundary: ``ppr.simulate`` for W1 from Python against the same run from Rust.

    python benches/python_boundary.py [--quick] [--json OUT] [--repeats N] [--rounds N]
                                      [--max-load 1.5] [--no-long]

Both sides run in this one invocation on this machine: the Rust side is
``target/release/workloads`` (``ppr_core::simulate`` on ``ppr_benches::w1()``, built on demand
with ``cargo build --release``), the Python side ``ppr.simulate(ppr.Plant.table1(),
ppr.PPR.paper(), reference=0.1, duration=...)``. ``--rounds`` alternating rounds of
``--repeats`` timed calls each (default 3 x 10) average out drifts of the machine's load;
the medians are over all calls. Durations: 2 s (W1), 0.004 s (one sample interval: the fixed
per-call cost) and, unless ``--no-long``, 20 s, 21 s and 23 s, either side of the bindings'
2e6 sub-step threshold above which the run goes to a worker thread polled for Ctrl-C.

Then it splits the per-call cost: a trivial binding call, the conversion of the parameter
objects (``_core.validate_plant`` / ``validate_controller``: conversion plus the core's
checks), ``_core.simulate`` called directly (the binding without ``ppr.simulate``'s Python),
and the Python wrapper's own work (seed check, reference array, filling the frozen
``SimulationResult``).

The extension (``ppr/_core*.so``) and the Rust binary must be built from the same sources for
the comparison to mean anything: the script warns if core sources are newer than either.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from peers.common import (
    ROOT,
    WORKLOADS,
    fmt_time,
    machine,
    median,
    print_machine,
    rust_workloads,
    timed,
    wait_for_quiet,
)
from ppr import _core
from ppr.simulation import _reference_array

W1_DURATION = 2.0
SHORT = 0.004
LONG = (20.0, 21.0, 23.0)


def staleness() -> list[str]:
    """Warnings when a build is older than the Rust sources it is made from."""
    sources = [p for d in ("crates/ppr-core", "crates/ppr-py", "benches/src")
               for p in (ROOT / d).rglob("*.rs")] + [ROOT / "Cargo.lock"]
    newest = max(sources, key=lambda p: p.stat().st_mtime)
    warnings = []
    ext = Path(_core.__file__)
    core_sources = [p for p in sources if "ppr-py" not in str(p) and "benches" not in str(p)]
    newest_core = max(core_sources, key=lambda p: p.stat().st_mtime)
    if newest_core.stat().st_mtime > ext.stat().st_mtime:
        warnings.append(f"{newest_core.relative_to(ROOT)} is newer than the extension {ext.name}:"
                        " Python runs older core code than the Rust binary "
                        "(python -m pip install -e . rebuilds it)")
    if WORKLOADS.exists() and newest.stat().st_mtime > WORKLOADS.stat().st_mtime:
        warnings.append(f"{newest.relative_to(ROOT)} is newer than {WORKLOADS.name}")
    return warnings


def per_call(fn: Callable[[], Any], calls: int, repeats: int = 7) -> float:
    """Median over ``repeats`` of the mean time of ``calls`` calls of ``fn``, s."""
    fn()
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        out.append((time.perf_counter() - start) / calls)
    return median(out)


def breakdown(plant: ppr.Plant, controller: ppr.PPR) -> dict[str, float]:
    """Seconds per call of the pieces of ``ppr.simulate`` at the short duration."""
    r = np.ascontiguousarray(np.atleast_1d(np.asarray(0.1, dtype=float)))
    args = (plant, controller, r, SHORT, 250.0, 10e-6, 0, False, "fixed")
    return {
        "trivial binding call (_core.sample_times)": per_call(
            lambda: _core.sample_times(SHORT, 250.0, 10e-6), 5000),
        "parameter conversion + checks (validate_plant + validate_controller)": per_call(
            lambda: (_core.validate_plant(plant), _core.validate_controller(controller)), 5000),
        "  of which the plant": per_call(lambda: _core.validate_plant(plant), 5000),
        "_core.simulate, 0.004 s (binding + core run)": per_call(lambda: _core.simulate(*args),
                                                                2000),
        "reference array (_reference_array + ascontiguousarray)": per_call(
            lambda: np.ascontiguousarray(_reference_array(0.1, SHORT, 250.0, 10e-6)), 5000),
        "ppr.simulate, 0.004 s (all of it)": per_call(
            lambda: ppr.simulate(plant, controller, reference=0.1, duration=SHORT), 2000),
    }


def paired_wrapper_cost(plant: ppr.Plant, controller: ppr.PPR, duration: float,
                        pairs: int) -> float:
    """Median over alternating pairs of ``ppr.simulate - _core.simulate``, s: the Python
    wrapper's cost at ``duration``, immune to slow drifts of the machine."""
    reference = np.array([0.1])
    differences = []
    for _ in range(pairs):
        start = time.perf_counter()
        ppr.simulate(plant, controller, reference=0.1, duration=duration)
        middle = time.perf_counter()
        _core.simulate(plant, controller, reference, duration, 250.0, 10e-6, 0, False, "fixed")
        differences.append(2 * middle - start - time.perf_counter())
    return median(differences)


def size_split(rounds_: int, repeats: int) -> dict[str, float]:
    """``_core.simulate - Rust`` on W1 at 10 us and at 100 us sub-steps (the same 501
    samples, 10x fewer sub-steps), us: what stays is per call or per sample, what goes is
    per sub-step (a difference between the two builds' machine code, not the boundary)."""
    plant, controller = ppr.Plant.table1(), ppr.PPR.paper()
    reference = np.array([0.1])
    out = {}
    for substep in (10e-6, 100e-6):
        rust: list[float] = []
        core: list[float] = []
        for _ in range(rounds_):
            got = rust_workloads(["--repeats", str(repeats), "--substep", str(substep)],
                                 build=False)
            assert got is not None
            rust += got["w1"][0]["times_s"]
            core += timed(lambda s=substep: _core.simulate(plant, controller, reference,
                                                           W1_DURATION, 250.0, s, 0, False,
                                                           "fixed"),
                          repeats)[0]
        out[f"{substep * 1e6:g} us"] = (median(core) - median(rust)) * 1e6
        out[f"{substep * 1e6:g} us, Rust median"] = median(rust) * 1e6
    return out


def rounds(args: argparse.Namespace, durations: list[float]) -> dict[str, Any]:
    """Alternating Rust and Python rounds; all the times per duration."""
    plant, controller = ppr.Plant.table1(), ppr.PPR.paper()
    rust: dict[float, list[float]] = {d: [] for d in durations}
    python: dict[float, list[float]] = {d: [] for d in durations}
    core: dict[float, list[float]] = {d: [] for d in durations}
    checks: dict[str, Any] = {}
    reference = np.array([0.1])
    for k in range(args.rounds):
        for d in durations:
            repeats = args.repeats if d < 10 else max(3, args.repeats // 2)
            out = rust_workloads(["--repeats", str(repeats), "--durations", str(d)],
                                 build=(k == 0 and d == durations[0]))
            if out is None:
                sys.exit("the Rust workloads binary is needed for W4")
            rust[d] += out["w1"][0]["times_s"]
            times, res = timed(lambda d=d: ppr.simulate(plant, controller, reference=0.1,
                                                        duration=d), repeats)
            python[d] += times
            times, _ = timed(lambda d=d: _core.simulate(plant, controller, reference, d, 250.0,
                                                        10e-6, 0, False, "fixed"), repeats)
            core[d] += times
            if d == W1_DURATION:
                m = res.step_metrics()
                checks = {"rust_settling_time": out["w1"][0]["settling_time"],
                          "python_settling_time": m.settling_time,
                          "rust_peak": out["w1"][0]["peak"], "python_peak": m.peak}
    return {"rust": rust, "python": python, "core": core, "checks": checks}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 round of 10, no long runs")
    parser.add_argument("--json", type=Path, help="write every figure to this file")
    parser.add_argument("--repeats", type=int, default=10, help="timed calls per round (10)")
    parser.add_argument("--rounds", type=int, help="alternating rounds (default 3; quick 1)")
    parser.add_argument("--max-load", type=float, help="wait for the 1-min load to drop below")
    parser.add_argument("--no-long", action="store_true", help="skip the 20 s runs")
    args = parser.parse_args()
    args.rounds = args.rounds or (1 if args.quick else 3)
    durations = [W1_DURATION, SHORT] + ([] if args.quick or args.no_long else list(LONG))
    wait_for_quiet(args.max_load)
    info = machine()
    print_machine(info)
    rust_workloads(["--repeats", "1", "--durations", str(SHORT)])  # builds it first
    warnings = staleness()
    for w in warnings:
        print("WARNING:", w)
    data = rounds(args, durations)
    report: dict[str, Any] = {"machine": info, "warnings": warnings, "checks": data["checks"],
                              "durations": {}}
    calls = args.rounds * args.repeats
    print(f"\nW4: ppr.simulate from Python vs ppr_core::simulate from Rust, paper presets, "
          f"+0.1 mm PPR step; medians of {calls} calls each ({args.rounds} alternating rounds)")
    print(f"  {'duration':>9s} {'Rust':>12s} {'_core.simulate':>15s} {'ppr.simulate':>13s}"
          f" {'overhead':>10s} {'per call':>10s}   {'(of the minima)':>20s}")
    for d in durations:
        rust, py, core = (median(data[k][d]) for k in ("rust", "python", "core"))
        rust_min, py_min = min(data["rust"][d]), min(data["python"][d])
        row = {"rust_median_s": rust, "core_simulate_median_s": core, "python_median_s": py,
               "overhead_percent": 100.0 * (py - rust) / rust, "overhead_us": (py - rust) * 1e6,
               "binding_overhead_us": (core - rust) * 1e6, "calls": len(data["python"][d]),
               "overhead_of_minima_us": (py_min - rust_min) * 1e6,
               "overhead_of_minima_percent": 100.0 * (py_min - rust_min) / rust_min,
               "rust_times_s": data["rust"][d], "python_times_s": data["python"][d],
               "core_times_s": data["core"][d]}
        report["durations"][str(d)] = row
        print(f"  {d:8g}s {fmt_time(rust)} {fmt_time(core):>15s} {fmt_time(py):>13s}"
              f" {row['overhead_percent']:9.2f}% {row['overhead_us']:8.1f}us"
              f"   {row['overhead_of_minima_percent']:8.2f}% {row['overhead_of_minima_us']:8.1f}us")
    w1 = report["durations"][str(W1_DURATION)]
    fixed = report["durations"][str(SHORT)]["overhead_us"]
    w1_us = report["durations"][str(W1_DURATION)]["overhead_us"]
    print(f"  fixed per-call cost (0.004 s run): {fixed:.1f} us; the rest of W1's overhead, "
          f"{w1_us - fixed:.1f} us, grows with the run (result arrays, ...)")
    report["fixed_overhead_us"] = fixed
    print(f"  targets: < 5 % and < 20 us per call on W1 -> measured {w1['overhead_percent']:.2f} %,"
          f" {w1['overhead_us']:.1f} us")
    print(f"  same run: settling {data['checks']['rust_settling_time']} s (Rust) vs "
          f"{data['checks']['python_settling_time']} s (Python)")
    parts = breakdown(ppr.Plant.table1(), ppr.PPR.paper())
    parts["Python wrapper at W1, paired ppr.simulate - _core.simulate"] = paired_wrapper_cost(
        ppr.Plant.table1(), ppr.PPR.paper(), W1_DURATION, 20 if args.quick else 60)
    print("\n  where a call's fixed cost goes (us per call, median of 7 x thousands of calls):")
    for name, t in parts.items():
        print(f"    {name:70s} {t * 1e6:8.2f}")
    rust_short = median(data["rust"][SHORT])
    print(f"    {'Rust ppr_core::simulate, 0.004 s (from the binary)':70s} {rust_short * 1e6:8.2f}")
    report["breakdown_us"] = {k: v * 1e6 for k, v in parts.items()}
    split = size_split(args.rounds, args.repeats)
    report["core_minus_rust_at_w1_us"] = split
    print("\n  _core.simulate - Rust on W1 (501 samples), by sub-step (us per call):")
    for name, value in split.items():
        print(f"    {name:30s} {value:10.1f}")
    report["load_1min_at_end"] = round(__import__("os").getloadavg()[0], 2)
    print(f"\nload average at the end: {report['load_1min_at_end']}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
