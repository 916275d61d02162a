"""Wall time of `ppr reproduce` (--quick and full) on this machine: a benchmark, not a test.

    python benches/reproduce_time.py [--repeat N] [--rescore]

Runs each command as a user would (a fresh interpreter, `python -m ppr.cli reproduce`, the
report written to a temporary folder) and prints its wall time against the targets of issue
11 (full within 180 s, --quick within 45 s on a 2-core machine), then the seconds of each
section of the last run (`section_seconds` in results.json). `--rescore` also times the full
run with the fidelity scores recomputed (minutes; no target).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Command-line variants and their wall-time targets, s (None: no target).
VARIANTS: dict[str, tuple[list[str], float | None]] = {
    "--quick": (["--quick"], 45.0),
    "full": ([], 180.0),
    "--rescore": (["--rescore"], None),
}


def timed(options: list[str]) -> tuple[float, dict[str, float]]:
    """Wall time of one `ppr reproduce OPTIONS`, and its seconds per section."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "ppr.cli", "reproduce", "--out", str(out), *options],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        seconds = time.perf_counter() - start
        sections: dict[str, float] = json.loads((out / "results.json").read_text())["section_seconds"]
    return seconds, sections


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="runs of each variant (default 1)")
    parser.add_argument("--rescore", action="store_true", help="also time `ppr reproduce --rescore`")
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}")
    missed = 0
    for label, (options, target) in VARIANTS.items():
        if label == "--rescore" and not args.rescore:
            continue
        runs = [timed(options) for _ in range(args.repeat)]
        median = statistics.median(t for t, _ in runs)
        verdict = "no target" if target is None else (
            f"target {target:.0f} s: {'met' if median <= target else 'MISSED'}")
        missed += target is not None and median > target
        print(f"ppr reproduce {label:10s} median {median:6.1f} s over {len(runs)} run(s); {verdict}")
        for title, seconds in runs[-1][1].items():
            print(f"    {seconds:6.1f} s  {title}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
