"""W1 and W2 through ppr and three independent peers, in one run on one machine.

    python benches/compare.py [--quick] [--json OUT] [--repeats N] [--trials N]
                              [--scipy-trials N] [--threads 1,2] [--max-load 1.5]
                              [--skip-ros2-w2]

Legs: (a) ppr's default path (``ppr.simulate(plant, controller, reference=..., duration=...)``
/ ``ppr.MonteCarlo(...).run(trials=...)``, ``stepper="auto"``: error-controlled RODAS3 on LuGre,
8 trials at once on SIMD lanes in W2;
with ``--threads`` also ``run(threads=N)``), the same with ``stepper="fixed"`` (the 10 us
ROS2 step, the SIMD lanes in W2) and ``stepper="split"``, and
W1 from Rust (``target/release/workloads``, built on demand); (b) ``scipy.integrate.
solve_ivp`` LSODA, rtol 1e-8, restarted at every sample (``peers/scipy_loop.py``); (c) the
yardstick of issue 12, a numba ``@njit`` split-step loop at 10 us (exact current and bristle
relaxation for a predicted mid-step velocity, explicit mechanics; ``peers/split_step.py``),
``prange`` over W2 trials; (d) a numba ``@njit`` port of ppr's ROS2 step at 10 us with a
hand-written 4x4 LU per sub-step (``peers/numba_loop.py``), ``prange`` over W2 trials, and
the same loop with ``np.linalg.solve`` (LAPACK) per sub-step for W1. The peers share no code
with ppr: their equations are written from the paper and ppr's documentation
(``peers/model.py``).

Prints the best and the median of ``--repeats`` runs (default 5; ratios from the best, the
machine being shared), ppr's speed against the split-step peer with issue 12's targets,
whether the step metrics agree (position metrics to one sensor count, 1 um; times on the
same sample), and the accuracy of ppr's and the peers' W1 positions (nm) against a tight
LSODA reference (all under ppr's voltage sequence, so that the comparison is one of
integration, not of closed-loop divergence). W2 through scipy runs a subset of trials
(``--scipy-trials``), extrapolated per trial.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import ppr
from peers import model
from peers.common import (
    fmt_time,
    machine,
    median,
    print_machine,
    rust_workloads,
    timed,
    wait_for_quiet,
)

try:
    import numba
    from peers import numba_loop, split_step
except ImportError as exc:  # pragma: no cover - depends on the environment
    numba = numba_loop = split_step = None  # type: ignore[assignment]
    NUMBA_MISSING = (f"numba is not importable ({exc}); the numba leg is skipped. Install it "
                     "with: pip install -e '.[bench]' (numba>=0.61, scipy>=1.11)")
try:
    from peers import scipy_loop
except ImportError as exc:  # pragma: no cover
    scipy_loop = None  # type: ignore[assignment]
    SCIPY_MISSING = f"scipy is not importable ({exc}); pip install -e '.[bench]'"

POSITION_METRICS = ("overshoot_abs", "final_error", "peak")
#: ``peak_time`` is not among them: where the axis stops at its peak and rests there, the
#: maximum is a plateau flat to ~1e-13 mm and its first sample moves with round-off (the
#: report counts those trials and shows how flat the plateau is).
TIME_METRICS = ("settling_time", "rise_time")
COUNT = 1e-3  # one sensor count, mm
SIZE = model.loop_size()
INTERVALS, SUBSTEPS, H, PERIOD = SIZE
#: rtol of the tight LSODA reference of the accuracy figures (atol scaled alike); its own
#: error is measured against half its tolerances and printed.
REFERENCE_RTOL = 1e-11
#: Issue 12's targets: ppr's default path against the split-step peer, W1 speed and W2
#: throughput on all cores.
W1_TARGET, W2_TARGET = 3.0, 6.0
PPR_W1 = "ppr.simulate (default path)"
PPR_SPLIT_W1 = "ppr.simulate, stepper=\"split\""
PPR_FIXED_W1 = "ppr.simulate, stepper=\"fixed\""
PPR_W2 = "ppr MonteCarlo.run (default path)"
PPR_FIXED_W2 = "ppr MonteCarlo.run, stepper=\"fixed\""
SPLIT_W1 = "numba split-step peer"


def ppr_row(m: ppr.StepMetrics) -> np.ndarray:
    """A ppr ``StepMetrics`` as a metrics row (``model.METRICS``)."""
    return np.array([m.settling_time, m.overshoot, m.overshoot_abs, m.final_error,
                     m.rise_time, m.peak, m.peak_time, m.pulse_count, m.ramp_count,
                     *m.region_samples], dtype=float)


def agreement(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row: ``(agree, identical)``. Agree: position metrics within one count, settling
    and rise time on the same sample (NaN = NaN). Identical: also the peak time and every
    pulse/ramp/region count."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    col = {name: i for i, name in enumerate(model.METRICS)}
    ok = np.ones(len(a), dtype=bool)
    for name in POSITION_METRICS:
        ok &= np.abs(a[:, col[name]] - b[:, col[name]]) <= COUNT * (1 + 1e-9)
    for name in TIME_METRICS:
        x, y = a[:, col[name]], b[:, col[name]]
        ok &= (np.abs(x - y) < 0.5 * PERIOD) | (np.isnan(x) & np.isnan(y))
    same_counts = np.all(a[:, col["pulse_count"]:] == b[:, col["pulse_count"]:], axis=1)
    same_peak = np.abs(a[:, col["peak_time"]] - b[:, col["peak_time"]]) < 0.5 * PERIOD
    return ok, ok & same_counts & same_peak


def first_divergence(y_a: np.ndarray, m_a: np.ndarray, y_b: np.ndarray,
                     m_b: np.ndarray) -> dict[str, Any]:
    """Where two closed-loop runs first read a different count, and how close the true
    position was to a rounding boundary of the sensor there."""
    differ = np.flatnonzero(m_a != m_b)
    if len(differ) == 0:
        return {"first_differing_sample": None,
                "max_position_difference_mm": float(np.abs(y_a - y_b).max())}
    k = int(differ[0])
    q = y_a[k] / model.NOMINAL[model.P_RES]
    boundary = abs(abs(q - math.trunc(q)) - 0.5) * model.NOMINAL[model.P_RES]
    return {"first_differing_sample": k, "time_s": k * PERIOD, "samples_differing": len(differ),
            "position_difference_mm": float(abs(y_a[k] - y_b[k])),
            "distance_to_count_boundary_mm": float(boundary)}


def best(times: list[float]) -> float:
    """The fastest of the repeats (the machine is shared: the others add noise, not work)."""
    return float(min(times))


def w1(args: argparse.Namespace, report: dict[str, Any]) -> None:
    """W1 through every leg, its metrics and its accuracy."""
    plant, controller = ppr.Plant.table1(), ppr.PPR.paper()
    p = model.parameters()
    legs: dict[str, dict[str, Any]] = {}
    times, run = timed(lambda: ppr.simulate(plant, controller, reference=0.1, duration=2.0),
                       args.repeats)
    # the default is stepper="auto": error-controlled ROS2 (stepper="adaptive") on LuGre
    legs[PPR_W1] = {"times_s": times, "metrics": ppr_row(run.step_metrics()),
                    "steps": run.steps, "rejected": run.refinements}
    times, split_run = timed(lambda: ppr.simulate(plant, controller, reference=0.1, duration=2.0,
                                                  stepper="split"), args.repeats)
    legs[PPR_SPLIT_W1] = {"times_s": times, "metrics": ppr_row(split_run.step_metrics())}
    times, fixed_run = timed(lambda: ppr.simulate(plant, controller, reference=0.1,
                                                  duration=2.0, stepper="fixed"),
                             args.repeats)
    legs[PPR_FIXED_W1] = {"times_s": times, "metrics": ppr_row(fixed_run.step_metrics())}
    rust = rust_workloads(["--repeats", str(max(args.repeats, 10))]) if not args.no_rust else None
    if rust:
        legs["ppr (Rust binary)"] = {"times_s": rust["w1"][0]["times_s"]}
    rows = {"ppr": legs[PPR_W1]["metrics"], "ppr-split": legs[PPR_SPLIT_W1]["metrics"],
            "ppr-fixed": legs[PPR_FIXED_W1]["metrics"]}
    if numba_loop is not None:
        compile_times, _ = timed(
            lambda: split_step.w1_metrics(p, *SIZE[:2], H, PERIOD, model.TOLERANCE), 1, 0)
        times, row = timed(lambda: split_step.w1_metrics(p, INTERVALS, SUBSTEPS, H, PERIOD,
                                                         model.TOLERANCE), args.repeats)
        legs[SPLIT_W1] = {"times_s": times, "compile_s": compile_times[0], "metrics": row}
        rows["split"] = row
        compile_times, _ = timed(
            lambda: numba_loop.w1_metrics(p, *SIZE[:2], H, PERIOD, model.TOLERANCE, False), 1, 0)
        times, row = timed(lambda: numba_loop.w1_metrics(p, INTERVALS, SUBSTEPS, H, PERIOD,
                                                         model.TOLERANCE, False), args.repeats)
        legs["numba ROS2 port, hand LU"] = {"times_s": times, "compile_s": compile_times[0],
                                            "metrics": row}
        rows["ros2"] = row
        if not args.quick:
            times, _ = timed(lambda: numba_loop.w1_metrics(
                p, INTERVALS, SUBSTEPS, H, PERIOD, model.TOLERANCE, True), args.repeats)
            legs["numba ROS2 port, np.linalg.solve"] = {"times_s": times}
    if scipy_loop is not None:
        times, row = timed(lambda: scipy_loop.w1_metrics(p, INTERVALS, PERIOD, model.TOLERANCE),
                           args.repeats, warmup=0)
        legs["scipy solve_ivp LSODA rtol 1e-8"] = {"times_s": times, "metrics": row}
        rows["scipy"] = row
    base = best(legs[PPR_W1]["times_s"])
    print(f"\nW1: one 2 s closed-loop PPR step of +0.1 mm, {INTERVALS * SUBSTEPS} sub-steps "
          f"of {H * 1e6:g} us; best and median of {args.repeats} (Rust binary: of its own)")
    for name, leg in legs.items():
        t = best(leg["times_s"])
        leg["best_s"], leg["median_s"] = t, median(leg["times_s"])
        leg["ratio_to_ppr"] = t / base
        extra = f"  (+ {leg['compile_s']:.1f} s JIT compile once)" if "compile_s" in leg else ""
        per_step = (f"{t / (INTERVALS * SUBSTEPS) * 1e9:7.1f} ns/sub-step" if "scipy" not in name
                    else f"{'(adaptive)':>18s}")
        print(f"  {name:34s} {fmt_time(t)} (median {fmt_time(leg['median_s']).strip()})  "
              f"{per_step}  {t / base:6.2f} x ppr's time{extra}")
    if SPLIT_W1 in legs:
        speed = best(legs[SPLIT_W1]["times_s"]) / base
        report["w1_ppr_speed_vs_split_step"] = speed
        print(f"  ppr's default path is {speed:.2f}x as fast as the split-step peer "
              f"(issue 12 target: >= {W1_TARGET:g}x; {run.steps} steps, {run.refinements} "
              f"rejected; {best(legs[PPR_FIXED_W1]['times_s']) / base:.2f}x the fixed 10 us step)")
        split_speed = best(legs[SPLIT_W1]["times_s"]) / best(legs[PPR_SPLIT_W1]["times_s"])
        report["w1_ppr_split_speed_vs_split_step"] = split_speed
        print(f"  ppr with stepper=\"split\" is {split_speed:.2f}x as fast as the split-step peer")
        fixed_speed = best(legs[SPLIT_W1]["times_s"]) / best(legs[PPR_FIXED_W1]["times_s"])
        report["w1_ppr_fixed_speed_vs_split_step"] = fixed_speed
        print(f"  ppr with stepper=\"fixed\" is {fixed_speed:.2f}x as fast as the split-step peer")
    print("  step metrics (settling time s, overshoot um, final error um, pulses, ramps):")
    for name, row in rows.items():
        print(f"    {name:7s} {row[0]:.3f}  {row[2] * 1e3:7.3f}  {row[3] * 1e3:7.3f}  "
              f"{int(row[7])}  {int(row[8])}")
    for name, row in rows.items():
        if name != "ppr":
            ok, same = agreement(rows["ppr"], row)
            print(f"    ppr vs {name}: {'agree' if ok[0] else 'DIFFER'} to one count"
                  f"{', all counts identical' if same[0] else ''}")
            report.setdefault("w1_agreement", {})[name] = {"agree": bool(ok[0]),
                                                           "identical": bool(same[0])}
    if scipy_loop is not None:
        accuracy(run, p, report, fixed_run)
    report["w1"] = {k: {kk: (vv.tolist() if isinstance(vv, np.ndarray) else vv)
                        for kk, vv in v.items()} for k, v in legs.items()}


def accuracy(run: ppr.SimulationResult, p: np.ndarray, report: dict[str, Any],
             fixed: ppr.SimulationResult | None = None) -> None:
    """Max |y - y_ref| at the samples, every leg under ppr's voltage sequence, against a tight
    LSODA reference (``REFERENCE_RTOL``, atol scaled alike) checked at half its tolerances;
    ``fixed`` (ppr's ``stepper="fixed"`` run) against the same reference when its voltages
    are the default's (else it is replayed alone)."""
    scale = REFERENCE_RTOL / scipy_loop.RTOL
    y_ref, m_ref, _, _ = scipy_loop.closed_loop(p, INTERVALS, PERIOD, replay=run.control,
                                                rtol=REFERENCE_RTOL, atol_scale=scale)
    y_half = scipy_loop.closed_loop(p, INTERVALS, PERIOD, replay=run.control,
                                    rtol=0.5 * REFERENCE_RTOL, atol_scale=0.5 * scale)[0]
    y_loose = scipy_loop.closed_loop(p, INTERVALS, PERIOD, replay=run.control)[0]
    nm = 1e6
    acc: dict[str, Any] = {
        "reference_self_error_nm": float(np.abs(y_ref - y_half).max() * nm),
        "ppr_nm": float(np.abs(run.position - y_ref).max() * nm),
        "ppr_readings_equal_reference": bool(np.all(run.measured == m_ref)),
        "lsoda_rtol_1e-8_nm": float(np.abs(y_loose - y_ref).max() * nm)}
    if fixed is not None:
        same = bool(np.array_equal(fixed.control, run.control))
        y_a, m_a = (y_ref, m_ref) if same else scipy_loop.closed_loop(
            p, INTERVALS, PERIOD, replay=fixed.control, rtol=REFERENCE_RTOL,
            atol_scale=scale)[:2]
        acc["ppr_fixed_same_voltages_as_default"] = same
        acc["ppr_fixed_nm"] = float(np.abs(fixed.position - y_a).max() * nm)
        acc["ppr_fixed_readings_equal_reference"] = bool(np.all(fixed.measured == m_a))
    if numba_loop is not None:
        control = np.ascontiguousarray(run.control)
        for key, closed_loop in (
                ("split_step_peer", lambda: split_step.closed_loop(
                    p, INTERVALS, SUBSTEPS, H, PERIOD, control)),
                ("ros2_peer", lambda: numba_loop.closed_loop(
                    p, INTERVALS, SUBSTEPS, H, PERIOD, control, False))):
            y, m, _, _ = closed_loop()
            acc[f"{key}_nm"] = float(np.abs(y - y_ref).max() * nm)
            acc[f"{key}_readings_equal_reference"] = bool(np.all(m == m_ref))
    print(f"  accuracy at the {INTERVALS + 1} samples under ppr's voltage sequence, "
          f"max |y - y_ref| in nm, y_ref LSODA rtol {REFERENCE_RTOL:g}:")
    for key, value in acc.items():
        print(f"    {key:40s} {value:.4g}" if isinstance(value, float) else
              f"    {key:40s} {value}")
    report["w1_accuracy"] = acc


def w2(args: argparse.Namespace, report: dict[str, Any]) -> None:
    """W2 through every leg, and the agreement of the trials' metrics."""
    vary: dict[str, Any] = {path: ppr.Uniform(0.9 * v, 1.1 * v) for path, v, _ in model.W2_VARIED}
    vary["reference"] = ppr.SignedUniform(0.05, 0.2)
    sweep = ppr.MonteCarlo(plant=ppr.Plant.table1(), controller=ppr.PPR.paper(), vary=vary,
                           duration=model.DURATION, seed=model.W2_SEED)
    n = args.trials
    legs: dict[str, dict[str, Any]] = {}
    times, out = timed(lambda: sweep.run(trials=n), args.repeats, 0)
    legs[PPR_W2] = {"times_s": times, "trials": n}
    fixed_sweep = dataclasses.replace(sweep, stepper="fixed")
    times, fixed_out = timed(lambda: fixed_sweep.run(trials=n), args.repeats, 0)
    legs[PPR_FIXED_W2] = {"times_s": times, "trials": n}
    for threads in args.ppr_threads:
        times, _ = timed(lambda t=threads: sweep.run(trials=n, threads=t), args.repeats, 0)
        legs[f"ppr MonteCarlo, {threads} thread(s)"] = {"times_s": times, "trials": n}
    if args.rust_w2:
        rust = rust_workloads(["--repeats", str(args.repeats), "--durations", "0.004",
                               "--w2-trials", str(n), "--threads",
                               ",".join(map(str, args.threads))])
        for entry in rust["w2"] if rust else []:
            legs[f"ppr from Rust, {entry['threads']} thread(s)"] = {"times_s": entry["times_s"],
                                                                   "trials": n}
    data = out.data
    params = model.w2_parameters(data)
    cols = list(model.METRICS)
    rows = {"ppr": np.column_stack([data[c].astype(float) for c in cols]),
            "ppr-fixed": np.column_stack([fixed_out.data[c].astype(float) for c in cols])}
    split_name = None
    if numba_loop is not None:
        peers = [("split", split_step.monte_carlo, "numba split-step prange")]
        if not args.skip_ros2_w2:
            peers.append(("ros2", numba_loop.monte_carlo, "numba ROS2 port prange"))
        for key, monte_carlo, label in peers:
            for threads in args.threads:
                numba.set_num_threads(threads)
                compile_t, _ = timed(lambda f=monte_carlo: f(
                    params[:2], INTERVALS, SUBSTEPS, H, PERIOD, model.TOLERANCE), 1, 0)
                times, rows[key] = timed(lambda f=monte_carlo: f(
                    params, INTERVALS, SUBSTEPS, H, PERIOD, model.TOLERANCE), args.repeats, 0)
                name = f"{label}, {threads} thread(s)"
                legs[name] = {"times_s": times, "trials": n, "first_call_2_trials_s": compile_t[0]}
                if key == "split" and threads == max(args.threads):
                    split_name = name
    if scipy_loop is not None:
        m = min(args.scipy_trials, n)

        def subset() -> np.ndarray:
            return np.array([scipy_loop.w1_metrics(params[i], INTERVALS, PERIOD,
                                                   model.TOLERANCE) for i in range(m)])

        times, rows["scipy"] = timed(subset, max(1, args.scipy_repeats), 0)
        legs["scipy LSODA, 1 thread"] = {"times_s": [t / m * n for t in times], "trials": m,
                                         "extrapolated_from_trials": m}
    base = best(legs[PPR_W2]["times_s"])
    print(f"\nW2: {n} trials of W1, friction levels, K_s and D +-10 %, steps +-(0.05..0.2) mm,"
          f" seed {model.W2_SEED}; best and median of {args.repeats} runs")
    for name, leg in legs.items():
        t = best(leg["times_s"])
        leg["best_s"], leg["median_s"] = t, median(leg["times_s"])
        leg["trials_per_s"] = n / t
        leg["ratio_to_ppr"] = t / base
        note = (f"  (extrapolated from {leg['trials']} trials x {args.scipy_repeats} runs)"
                if "extrapolated_from_trials" in leg else "")
        print(f"  {name:36s} {fmt_time(t)} (median {fmt_time(leg['median_s']).strip()})  "
              f"{n / t:7.1f} trials/s  {t / base:6.2f} x ppr's time{note}")
    if split_name is not None:
        speed = best(legs[split_name]["times_s"]) / base
        report["w2_ppr_throughput_vs_split_step"] = speed
        print(f"  ppr's default path runs {speed:.2f}x the trials/s of the {split_name} "
              f"(issue 12 target: >= {W2_TARGET:g}x)")
        fixed_speed = best(legs[split_name]["times_s"]) / best(legs[PPR_FIXED_W2]["times_s"])
        report["w2_ppr_fixed_throughput_vs_split_step"] = fixed_speed
        print(f"  ppr with stepper=\"fixed\" (the SIMD lanes) runs {fixed_speed:.2f}x the "
              f"trials/s of the {split_name}; the default (the adaptive lanes, issue 23) "
              f"{best(legs[PPR_FIXED_W2]['times_s']) / base:.2f}x the fixed-step lanes")
    agreements: dict[str, Any] = {}
    for name in ("ppr-fixed", "split", "ros2", "scipy"):
        if name not in rows:
            continue
        k = len(rows[name])
        ok, same = agreement(rows["ppr"][:k], rows[name])
        bad, odd = np.flatnonzero(~ok), np.flatnonzero(ok & ~same)
        agreements[name] = {"trials": k, "agree": int(ok.sum()), "identical": int(same.sum()),
                            "disagreeing_trials": bad.tolist(), "not_identical": odd.tolist(),
                            "investigation": [investigate(out, params, name, int(i))
                                              for i in [*bad[:5], *odd[:3]]]
                            if name != "ppr-fixed" else []}
        print(f"  metrics ppr vs {name}: {ok.sum()} of {k} trials agree to one count "
              f"({same.sum()} also in peak time and every pulse/ramp/region count)")
        for info in agreements[name]["investigation"]:
            print(f"    trial {info.pop('trial')}: " + ", ".join(
                f"{key} {value:.3g}" if isinstance(value, float) else f"{key} {value}"
                for key, value in info.items()))
    if numba is not None:
        report["numba_threading_layer"] = numba.threading_layer()
        print(f"  (numba threading layer: {report['numba_threading_layer']})")
    report["w2"] = legs
    report["w2_agreement"] = agreements


def investigate(out: ppr.SweepResult, params: np.ndarray, peer: str, i: int) -> dict[str, Any]:
    """Replays trial ``i`` in ppr and in ``peer`` and finds where the runs part."""
    a = out.replay(i)
    if peer == "ros2":
        y, m, _, _ = numba_loop.closed_loop(params[i], INTERVALS, SUBSTEPS, H, PERIOD,
                                            np.empty(0), False)
    elif peer == "split":
        y, m, _, _ = split_step.closed_loop(params[i], INTERVALS, SUBSTEPS, H, PERIOD,
                                            np.empty(0))
    else:
        y, m, _, _ = scipy_loop.closed_loop(params[i], INTERVALS, PERIOD)
    info = first_divergence(a.position, a.measured, y, m)
    if info["first_differing_sample"] is not None and scipy_loop is not None:
        # which of the two reads right: both under ppr's voltages against the tight reference
        scale = REFERENCE_RTOL / scipy_loop.RTOL
        m_ref = scipy_loop.closed_loop(params[i], INTERVALS, PERIOD, replay=a.control,
                                       rtol=REFERENCE_RTOL, atol_scale=scale)[1]
        info["ppr_readings_off_reference"] = int(np.sum(a.measured != m_ref))
        if peer in ("ros2", "split"):
            control = np.ascontiguousarray(a.control)
            m_peer = (numba_loop.closed_loop(params[i], INTERVALS, SUBSTEPS, H, PERIOD, control,
                                             False) if peer == "ros2" else split_step.closed_loop(
                params[i], INTERVALS, SUBSTEPS, H, PERIOD, control))[1]
            info["peer_readings_off_reference_under_ppr_voltage"] = int(np.sum(m_peer != m_ref))
    direction = np.sign(params[i][model.P_REF])
    ka, kb = int(np.argmax(a.position * direction)), int(np.argmax(y * direction))
    if ka != kb:
        info["peak_time_ppr_s"], info["peak_time_peer_s"] = ka * PERIOD, kb * PERIOD
        info["peer_plateau_between_them_mm"] = float(abs(y[ka] - y[kb]))
        info["ppr_plateau_between_them_mm"] = float(abs(a.position[ka] - a.position[kb]))
    info["trial"] = i
    return info


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke check: 3 repeats, 40 trials")
    parser.add_argument("--json", type=Path, help="write every figure to this file")
    parser.add_argument("--repeats", type=int, help="timed runs per leg (default 5; quick 3)")
    parser.add_argument("--trials", type=int, help="W2 trials (default 1000; quick 40)")
    parser.add_argument("--scipy-trials", type=int, help="W2 trials through scipy (default 50)")
    parser.add_argument("--scipy-repeats", type=int, help="runs of the scipy subset (default 5)")
    parser.add_argument("--threads", help="W2 thread counts of the peers and of extra ppr legs "
                        "with threads=N, e.g. 1,2 (default: the peers on all cores, ppr's "
                        "default path only)")
    parser.add_argument("--max-load", type=float, help="wait for the 1-min load to drop below")
    parser.add_argument("--no-rust", action="store_true", help="skip the Rust binary")
    parser.add_argument("--skip-w2", action="store_true", help="W1 only")
    parser.add_argument("--rust-w2", action="store_true", help="W2 from the Rust binary too")
    parser.add_argument("--skip-ros2-w2", action="store_true",
                        help="W2 without the ROS2 numba peer (it takes ~20 s a run)")
    args = parser.parse_args()
    args.repeats = args.repeats or (3 if args.quick else 5)
    args.trials = args.trials or (40 if args.quick else 1000)
    args.scipy_trials = args.scipy_trials or (4 if args.quick else 50)
    args.scipy_repeats = args.scipy_repeats or (1 if args.quick else 5)
    args.ppr_threads = [int(t) for t in args.threads.split(",")] if args.threads else []
    args.threads = args.ppr_threads or [os.cpu_count() or 1]
    problems = model.check_against_ppr(ppr)
    if problems:
        sys.exit("the peers' parameters differ from ppr's presets:\n  " + "\n  ".join(problems))
    for missing, message in ((numba_loop, "NUMBA_MISSING"), (scipy_loop, "SCIPY_MISSING")):
        if missing is None:
            print("WARNING:", globals()[message], file=sys.stderr)
    wait_for_quiet(args.max_load)
    report: dict[str, Any] = {"machine": machine(), "options": {
        k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}}
    print_machine(report["machine"])
    w1(args, report)
    if not args.skip_w2:
        w2(args, report)
    report["load_1min_at_end"] = round(os.getloadavg()[0], 2)
    print(f"\nload average at the end: {report['load_1min_at_end']}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1, default=_jsonable))
        print(f"wrote {args.json}")


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(type(value))


if __name__ == "__main__":
    main()
