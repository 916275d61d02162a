"""Issue 12's accuracy bar: ppr's closed-loop voltage, replayed open loop into a tight reference.

    python benches/accuracy_replay.py [--stepper NAME] [--substep S] [--step-tolerance MM]
                                      [--rtol R] [--peers]
                                      [--peer-substep S] [--json OUT]

For each of the six paper steps (``ppr.experiments.common.STEPS``: +-0.05, +-0.1, +-0.2 mm,
2 s, Table 1 + ``LuGre.paper()`` with the 1.1 mH armature, PPR of Table 2) this runs
``ppr.simulate`` (with ``--stepper`` / ``--substep`` / ``--step-tolerance`` when given,
otherwise ppr's defaults; the run's step count is printed for ``--stepper adaptive``),
replays its voltage sequence open loop into ``scipy.integrate.solve_ivp`` (LSODA, restarted
at every sample, ``peers/scipy_loop.py``) at ``--rtol`` (absolute tolerances scaled with it)
and at half of both tolerances, and prints:

* ppr's max |y - y_ref| over the 501 samples (nm) and where it is;
* the reference's own error, max |y_ref(tol) - y_ref(tol/2)| (nm): it must be far below the
  bar for the verdict to mean anything;
* whether ppr's sensor readings equal the reference's (``quantise(y_ref)``), and how close
  the reference came to a count boundary (the margin a reading has);
* with ``--peers`` (needs numba) the same figures for the split-step and ROS2 numba peers
  driven by the same voltages, at ``--peer-substep``.

The bar (issue 12): every step within ``BAR_NM`` and every reading identical.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from ppr.experiments.common import PPR_DURATION, STEPS
from peers import model, scipy_loop
from peers.common import machine, print_machine

#: Issue 12's bar on the max true-position error against the reference, nm.
BAR_NM = 0.2
NM_PER_MM = 1e6


def count_margin(position: np.ndarray, resolution: float) -> np.ndarray:
    """Distance (mm) of each position to the nearest rounding boundary of the quantiser."""
    q = position / resolution
    return np.abs(np.abs(q - np.trunc(q)) - 0.5) * resolution


def compare(y: np.ndarray, m: np.ndarray, y_ref: np.ndarray, m_ref: np.ndarray) -> dict[str, Any]:
    """Max error (nm) and its sample, and the readings' agreement, of ``y``/``m`` vs the
    reference."""
    err = np.abs(y - y_ref)
    k = int(np.argmax(err))
    differ = np.flatnonzero(m != m_ref)
    return {"max_error_nm": float(err[k] * NM_PER_MM), "at_sample": k,
            "readings_identical": len(differ) == 0, "readings_differing": len(differ),
            "first_differing_sample": int(differ[0]) if len(differ) else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stepper", help="passed to ppr.simulate (default: ppr's default)")
    parser.add_argument("--substep", type=float, help="passed to ppr.simulate (s)")
    parser.add_argument("--step-tolerance", type=float,
                        help="passed to ppr.simulate (mm; stepper=\"adaptive\")")
    parser.add_argument("--rtol", type=float, default=1e-11,
                        help="reference LSODA rtol (default 1e-11); atol scaled with it")
    parser.add_argument("--method", default="LSODA", help="solve_ivp method of the reference")
    parser.add_argument("--peers", action="store_true", help="also the numba peers (numba)")
    parser.add_argument("--peer-substep", type=float, default=model.SUBSTEP,
                        help="the peers' sub-step, s (default 10e-6)")
    parser.add_argument("--json", type=Path, help="write every figure to this file")
    args = parser.parse_args()
    problems = model.check_against_ppr(ppr)
    if problems:
        sys.exit("the reference's parameters differ from ppr's presets:\n  "
                 + "\n  ".join(problems))
    intervals, substeps, h, period = model.loop_size(duration=PPR_DURATION,
                                                     substep=args.peer_substep)
    peers: dict[str, Any] = {}
    if args.peers:
        from peers import numba_loop, split_step
        peers = {"split-step peer": lambda p, c: split_step.closed_loop(
                     p, intervals, substeps, h, period, c),
                 "ROS2 numba peer": lambda p, c: numba_loop.closed_loop(
                     p, intervals, substeps, h, period, c, False)}
    options: dict[str, Any] = {}
    if args.stepper is not None:
        options["stepper"] = args.stepper
    if args.substep is not None:
        options["substep"] = args.substep
    if args.step_tolerance is not None:
        options["step_tolerance"] = args.step_tolerance
    atol_scale = args.rtol / scipy_loop.RTOL
    report: dict[str, Any] = {"machine": machine(), "options": {
        k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
        "bar_nm": BAR_NM, "steps": []}
    print_machine(report["machine"])
    plant, controller = ppr.Plant.paper(), ppr.PPR.paper()
    resolution = plant.sensor.resolution
    print(f"ppr.simulate options: {options or 'defaults'}; reference: {args.method} rtol "
          f"{args.rtol:g} (atol x {atol_scale:g}), checked at half of both; bar {BAR_NM} nm")
    print(f"{'step mm':>8s} {'ppr nm':>8s} {'at s':>6s} {'ref self nm':>11s} "
          f"{'readings':>10s} {'margin nm':>9s} {'ppr s':>7s} {'ref s':>6s} {'steps':>7s}"
          + "".join(f" {name + ' nm':>20s}" for name in peers))
    worst, all_identical = 0.0, True
    for step in STEPS:
        start = time.perf_counter()
        run = ppr.simulate(plant, controller, reference=step, duration=PPR_DURATION, **options)
        ppr_time = time.perf_counter() - start
        p = model.parameters({model.P_REF: step})
        start = time.perf_counter()
        y_ref, m_ref, _, _ = scipy_loop.closed_loop(p, intervals, period, replay=run.control,
                                                    rtol=args.rtol, atol_scale=atol_scale,
                                                    method=args.method)
        ref_time = time.perf_counter() - start
        y_half = scipy_loop.closed_loop(p, intervals, period, replay=run.control,
                                        rtol=0.5 * args.rtol, atol_scale=0.5 * atol_scale,
                                        method=args.method)[0]
        row: dict[str, Any] = {"step_mm": step, "ppr_time_s": ppr_time, "ppr_steps": run.steps,
                               "reference_time_s": ref_time,
                               "reference_self_error_nm": float(
                                   np.abs(y_ref - y_half).max() * NM_PER_MM),
                               "reference_min_count_margin_nm": float(
                                   count_margin(y_ref, resolution).min() * NM_PER_MM),
                               "ppr": compare(run.position, run.measured, y_ref, m_ref)}
        control = np.ascontiguousarray(run.control)
        for name, closed_loop in peers.items():
            y, m, _, _ = closed_loop(p, control)
            row[name] = compare(y, m, y_ref, m_ref)
        report["steps"].append(row)
        r = row["ppr"]
        worst = max(worst, r["max_error_nm"])
        all_identical &= r["readings_identical"]
        readings = "identical" if r["readings_identical"] else f"{r['readings_differing']} differ"
        print(f"{step:+8.2f} {r['max_error_nm']:8.4f} {r['at_sample'] * period:6.3f} "
              f"{row['reference_self_error_nm']:11.1e} {readings:>10s} "
              f"{row['reference_min_count_margin_nm']:9.3f} {ppr_time:7.4f} {ref_time:6.2f} "
              f"{run.steps:7d}"
              + "".join(f" {row[name]['max_error_nm']:11.4f} "
                        f"{'same' if row[name]['readings_identical'] else 'DIFFER':>8s}"
                        for name in peers), flush=True)
    met = worst <= BAR_NM and all_identical
    report.update(worst_nm=worst, all_readings_identical=all_identical, bar_met=met)
    print(f"worst ppr error {worst:.4f} nm (bar {BAR_NM} nm); readings identical on "
          f"{sum(r['ppr']['readings_identical'] for r in report['steps'])} of {len(STEPS)}: "
          f"bar {'met' if met else 'NOT met'}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
