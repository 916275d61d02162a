"""Wall time of `ppr reproduce` (full and --quick) on this machine: a benchmark, not a test.

    python benches/reproduce_time.py [--repeat N]

The target is about two minutes for the full run on a 2-core machine and well under a
minute for --quick. Prints the median of N runs of each and the machine's core count.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from ppr.report import reproduce


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="runs of each variant (default 1)")
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}")
    for quick in (True, False):
        times = []
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                reproduce(os.path.join(tmp, "report"), quick=quick, progress=lambda line: None)
                times.append(time.perf_counter() - start)
        label = "--quick" if quick else "full"
        print(f"ppr reproduce {label:8s} median {statistics.median(times):6.1f} s over {len(times)} run(s)")


if __name__ == "__main__":
    main()
