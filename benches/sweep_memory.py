"""Benchmark of ppr.MonteCarlo: peak memory of a 100 000-trial sweep and trials per second.

    python benches/sweep_memory.py [--trials 100000] [--duration 0.2]

Runs the sweep of 0.2 s trials on 1 thread and on 2 threads (same rows, bit for bit), and
reports the peak resident set size (``resource.getrusage``, against the 200 MB target),
trials per second on each, and the scaling ratio. A benchmark script, not a test.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time

import ppr

TARGET_MB = 200.0


def peak_rss_mb() -> float:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 2**20 if sys.platform == "darwin" else rss / 1024  # bytes on macOS, KiB on Linux


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=100_000)
    ap.add_argument("--duration", type=float, default=0.2, help="s per trial")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts to time")
    args = ap.parse_args()
    sweep = ppr.MonteCarlo(
        plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
        vary={"plant.friction.static_forward": ppr.Uniform(0.35, 0.55),
              "plant.inertia": ppr.Normal(2.02e-3, 0.02 * 2.02e-3),
              "reference": ppr.Choice([-0.2, -0.1, -0.05, 0.05, 0.1, 0.2])},
        duration=args.duration, seed=42)
    before = peak_rss_mb()
    rates = {}
    rows = {}
    for threads in args.threads:
        t0 = time.perf_counter()
        out = sweep.run(trials=args.trials, threads=threads, progress=None)
        seconds = time.perf_counter() - t0
        rates[threads] = args.trials / seconds
        rows[threads] = out.data
        print(f"threads={threads}: {args.trials} trials in {seconds:.1f} s, {rates[threads]:,.0f} trials/s")
        del out
    first, last = rows[args.threads[0]], rows[args.threads[-1]]
    identical = first.tobytes() == last.tobytes()
    peak = peak_rss_mb()
    print(f"rows: {first.nbytes / len(first):.0f} bytes per trial, {first.nbytes / 2**20:.1f} MB per result")
    print(f"peak RSS {peak:.0f} MB (at start {before:.0f} MB), target {TARGET_MB:.0f} MB: "
          f"{'met' if peak <= TARGET_MB else 'NOT met'}")
    if 1 in rates and 2 in rates:
        print(f"scaling 2 threads / 1 thread: {rates[2] / rates[1]:.2f}x")
    print(f"rows identical across thread counts: {identical}")
    print(ppr.SweepResult(last, sweep).summary())
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
