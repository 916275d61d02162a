"""W2's sweep alone, in wall and process CPU time, with a hash of its rows.

    PYTHONPATH=python python benches/w2_cpu.py [--trials 1000] [--threads 1] [--repeats 3]
                                              [--stepper auto]

Run it with each build's ``python`` folder in turn, alternated, to compare two builds of the
core on a shared machine (process CPU time moves less with the load than the wall clock);
equal hashes mean bit-identical rows. Prints one JSON line.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from pathlib import Path
import sys

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ppr  # noqa: E402
from peers import model  # noqa: E402


def main() -> None:
    """Times the sweep and prints the times, their medians and the rows' hash."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--stepper", default="auto")
    args = parser.parse_args()
    vary: dict[str, object] = {path: ppr.Uniform(0.9 * v, 1.1 * v)
                               for path, v, _ in model.W2_VARIED}
    vary["reference"] = ppr.SignedUniform(0.05, 0.2)
    sweep = ppr.MonteCarlo(plant=ppr.Plant.table1(), controller=ppr.PPR.paper(), vary=vary,
                           duration=model.DURATION, seed=model.W2_SEED, stepper=args.stepper)
    sweep.run(trials=40, progress=False)
    wall: list[float] = []
    cpu: list[float] = []
    for _ in range(args.repeats):
        t, c = time.perf_counter(), time.process_time()
        out = sweep.run(trials=args.trials, threads=args.threads, progress=False)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    data = out.data
    digest = hashlib.sha256(b"".join(np.ascontiguousarray(data[c]).tobytes()
                                     for c in data.dtype.names)).hexdigest()[:16]
    print(json.dumps({"ppr": ppr.__file__, "wall_s": wall, "cpu_s": cpu,
                      "wall_median_s": statistics.median(wall),
                      "cpu_median_s": statistics.median(cpu), "rows_sha256": digest}))


if __name__ == "__main__":
    main()
