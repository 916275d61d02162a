"""Benchmark of a sweep streamed to a Parquet dataset (issue 24): peak memory and throughput
against the same sweep in memory.

    python benches/sweep_streaming.py [--trials 100000] [--duration 0.2] [--rounds 2]

Each run is a fresh process (so its peak resident set size, ``resource.getrusage``, is its
own): the in-memory sweep (``MonteCarlo.run``) and the streamed one
(``MonteCarlo.run(out="x.parquet")``, then ``SweepResult.open(...).summary()``), alternated
``--rounds`` times; the best time of each gives the throughput ratio. A streamed run of a
tenth of the trials shows whether the peak grows with the trials. The targets: 1e6 trials
stream under 400 MB, at most 5 % slower than in memory. At the end the streamed rows are
checked against the in-memory ones, bit for bit. A benchmark script, not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

TARGET_MB = 400.0
TARGET_COST = 0.05


def sweep(duration: float):
    import ppr

    return ppr.MonteCarlo(
        plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
        vary={"plant.friction.static_forward": ppr.Uniform(0.35, 0.55),
              "plant.inertia": ppr.Normal(2.02e-3, 0.02 * 2.02e-3),
              "reference": ppr.Choice([-0.2, -0.1, -0.05, 0.05, 0.1, 0.2])},
        duration=duration, seed=42)


def peak_rss_mb() -> float:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 2**20 if sys.platform == "darwin" else rss / 1024  # bytes on macOS, KiB on Linux


def child(mode: str, trials: int, duration: float, out: str, save: str | None) -> None:
    """One run in this process; prints a JSON line."""
    import ppr  # noqa: F401
    import pyarrow.dataset  # noqa: F401  (both modes pay the same imports)

    spec = sweep(duration)
    start_mb = peak_rss_mb()
    t0 = time.perf_counter()
    if mode == "memory":
        result = spec.run(trials, progress=False)
        summary = result.summary()
        if save:
            result.save(save)
    else:
        result = spec.run(trials, out=out, progress=False)
        summary = result.summary()
    seconds = time.perf_counter() - t0
    print(json.dumps({"mode": mode, "trials": trials, "seconds": seconds, "peak_mb": peak_rss_mb(),
                      "start_mb": start_mb, "ok": summary.ok}))


def run_child(mode: str, trials: int, duration: float, out: str, save: str | None = None) -> dict:
    argv = [sys.executable, __file__, "--child", mode, "--trials", str(trials), "--duration",
            str(duration), "--out", out] + (["--save", save] if save else [])
    done = subprocess.run(argv, check=True, capture_output=True, text=True)
    line = json.loads(done.stdout.strip().splitlines()[-1])
    print(f"{mode:>6}: {trials} trials in {line['seconds']:.1f} s, {trials / line['seconds']:,.0f} trials/s, "
          f"peak RSS {line['peak_mb']:.0f} MB (after imports {line['start_mb']:.0f} MB)", flush=True)
    return line


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=100_000)
    ap.add_argument("--duration", type=float, default=0.2, help="s per trial")
    ap.add_argument("--rounds", type=int, default=2, help="in-memory / streamed pairs to time")
    ap.add_argument("--child", choices=["memory", "stream"], help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    ap.add_argument("--save", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child, args.trials, args.duration, args.out, args.save)
        return 0
    import numpy as np

    import ppr

    with tempfile.TemporaryDirectory(prefix="ppr-bench-") as tmp:
        runs: dict[str, list[dict]] = {"memory": [], "stream": []}
        for r in range(args.rounds):
            save = os.path.join(tmp, "memory.npz") if r == 0 else None
            runs["memory"].append(run_child("memory", args.trials, args.duration, "", save))
            runs["stream"].append(run_child("stream", args.trials, args.duration,
                                            os.path.join(tmp, f"stream{r}.parquet")))
        small = run_child("stream", max(1, args.trials // 10), args.duration, os.path.join(tmp, "small.parquet"))
        best = {m: min(x["seconds"] for x in v) for m, v in runs.items()}
        cost = best["stream"] / best["memory"] - 1.0
        peak = max(x["peak_mb"] for x in runs["stream"])
        mem_peak = max(x["peak_mb"] for x in runs["memory"])
        print(f"throughput streamed / in memory (best of {args.rounds}): {best['memory'] / best['stream']:.3f} "
              f"(streaming costs {100 * cost:+.1f} %, target <= {100 * TARGET_COST:.0f} %: "
              f"{'met' if cost <= TARGET_COST else 'NOT met'})")
        print(f"peak RSS streamed: {peak:.0f} MB at {args.trials} trials, {small['peak_mb']:.0f} MB at "
              f"{small['trials']} (in memory: {mem_peak:.0f} MB); target {TARGET_MB:.0f} MB at 1e6 trials")
        memory = ppr.SweepResult.load(os.path.join(tmp, "memory.npz")).data
        streamed = ppr.SweepResult.open(os.path.join(tmp, "stream0.parquet")).data
        identical = memory.tobytes() == streamed.tobytes()
        parts = len([n for n in os.listdir(os.path.join(tmp, "stream0.parquet")) if n.startswith("part-")])
        size = sum(os.path.getsize(os.path.join(tmp, "stream0.parquet", n))
                   for n in os.listdir(os.path.join(tmp, "stream0.parquet")))
        print(f"dataset: {parts} part files, {size / 2**20:.1f} MB ({size / args.trials:.0f} bytes a trial); "
              f"in memory {memory.nbytes / args.trials:.0f} bytes a trial")
        print(f"streamed rows identical to the in-memory ones: {identical}")
        np.testing.assert_array_equal(memory["trial"], streamed["trial"])
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
