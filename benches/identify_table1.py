"""Issue 22, "keeps Table 1": the paper's identification on every preset, and a small search of
the free GMS parameters of ``gms_keeps_table1`` for an identification that gives back Table 1.

    python benches/identify_table1.py [--random 200] [--seed 0] [--out FILE]

1. :func:`ppr.fidelity.table1_identification` on every preset of :func:`ppr.presets.names`,
   with its wall time.
2. From the preset's recorded free parameters, one-at-a-time scans of the parameters Table 1
   does not print (elements, spread, attraction, Stribeck velocity, sigma1), then
   ``--random`` seeded uniform draws (log-uniform for C, v_s, sigma1) over the box below,
   with either meaning of "K_s kept" (:data:`ppr.presets.KEPT`: Table 1's K_s as the
   break-away secant or as the initial stiffness); the element law and the Stribeck shape
   are the preset's. Every candidate is :func:`ppr.presets.gms_keeps_table1` (Table 1's
   levels and K_s kept), scored by the largest ``|error|`` of T_s and K_s over both
   directions (J and D are checked too).
3. The preset and every candidate whose identification holds, decided on C1-C7 at the
   nominal point (:func:`ppr.fidelity.search.evaluate_table`, 10 us), ranked by claims held,
   so the lead sees what the identification costs in claims. Nothing here changes a preset.

Writes ``--out`` (JSON) and prints a summary.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import math
import time
from pathlib import Path

import numpy as np

from ppr import InvalidParameter, Plant, SimulationDiverged, presets
from ppr.fidelity import table1_identification

S = importlib.import_module("ppr.fidelity.search")

#: The box of the random draws: name -> (low, high, log).
BOX = {"elements": (1, 8, False), "spread": (0.0, 3.0, False), "attraction": (10.0, 2000.0, True),
       "stribeck_velocity": (3e-3, 0.5, True), "bristle_damping": (0.02, 2.0, True)}
#: One-at-a-time scan values around the preset.
KEPT = ("breakaway", "initial")
SCANS = {"elements": [1, 2, 3, 4, 5, 6, 8], "spread": [0.0, 0.25, 0.5, 0.75, 1.0, 2.0, 3.0],
         "attraction": [20.0, 60.0, 130.0, 300.0, 1000.0, 2000.0],
         "stribeck_velocity": [5e-3, 0.02, 0.05, 0.3, 0.5], "bristle_damping": [0.03, 0.4, 0.78, 1.5]}


def _score(free: dict) -> dict:
    plant = dataclasses.replace(Plant.paper(), friction=presets.gms_keeps_table1(**free))
    start = time.perf_counter()
    try:
        check = table1_identification(plant)
    except (InvalidParameter, SimulationDiverged) as exc:  # recorded as a failed candidate
        return {"free": free, "errors": {}, "worst_ts_ks": math.inf, "holds": False,
                "seconds": time.perf_counter() - start, "failed": str(exc)}
    seconds = time.perf_counter() - start
    errors = {f"{q.symbol} {q.direction}": q.error for q in check.quantities}
    worst = max(abs(errors[k]) for k in errors if k.startswith(("T_s", "K_s")))
    return {"free": free, "errors": errors, "worst_ts_ks": worst, "holds": check.holds,
            "seconds": seconds}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--random", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="identify_table1.json")
    a = ap.parse_args()
    t0 = time.perf_counter()
    per_preset = {}
    for name in presets.names():
        start = time.perf_counter()
        check = table1_identification(presets.get(name))
        per_preset[name] = {"seconds": time.perf_counter() - start, **check.to_json(),
                            "summary": check.summary()}
        print(f"{name}: {per_preset[name]['seconds']:.2f} s, {check.summary()}", flush=True)
    base = dict(presets.search_record()["preset"]["parameters"])
    runs = [_score(dict(base))]
    for key, values in SCANS.items():
        for v in values:
            runs.append(_score({**base, key: v}))
            print(f"scan {key}={v}: worst {100 * runs[-1]['worst_ts_ks']:.1f} %", flush=True)
    rng = np.random.default_rng(a.seed)
    for _ in range(a.random):
        free = dict(base)
        for key, (lo, hi, log) in BOX.items():
            u = rng.random()
            if key == "elements":
                free[key] = int(lo + math.floor(u * (hi - lo + 1)))
            else:
                free[key] = float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if log
                                  else lo + u * (hi - lo))
        free["stiffness_kept"] = KEPT[int(rng.integers(len(KEPT)))]
        runs.append(_score(free))
    search_seconds = time.perf_counter() - t0
    ranked = sorted(runs, key=lambda r: r["worst_ts_ks"])
    for r in [runs[0], *(r for r in runs[1:] if r["holds"])]:
        plant = dataclasses.replace(Plant.paper(), friction=presets.gms_keeps_table1(**r["free"]))
        start = time.perf_counter()
        e = S.evaluate_table(plant, 10e-6)
        r["claims"] = {"holds": e["holds"], "count": sum(e["holds"]), "margins": e["margins"],
                       "numbers": e["numbers"], "seconds": time.perf_counter() - start}
    claims_seconds = time.perf_counter() - t0 - search_seconds
    by_claims = sorted((r for r in runs if "claims" in r and r["holds"]),
                       key=lambda r: (-r["claims"]["count"], r["worst_ts_ks"]))
    out = {"per_preset": per_preset, "runs": len(runs), "random": a.random, "seed": a.seed,
           "search_seconds": search_seconds, "claims_seconds": claims_seconds, "within_5_percent": sum(r["worst_ts_ks"] <= 0.05 for r in runs),
           "holds_all": sum(r["holds"] for r in runs), "best": ranked[:10], "preset": runs[0],
           "scans": runs[1:1 + sum(len(v) for v in SCANS.values())], "by_claims": by_claims[:10],
           "all": runs}
    Path(a.out).write_text(json.dumps(out, indent=1))
    print(f"{len(runs)} identifications in {search_seconds:.0f} s; {out['within_5_percent']} with T_s and K_s "
          f"within 5 %, {out['holds_all']} holding all of J, D, T_s, K_s")
    print(f"the preset: {runs[0]['claims']['count']} of 7 claims at its nominal point "
          f"{runs[0]['claims']['holds']}; claims of the {len(by_claims)} that hold in {claims_seconds:.0f} s")
    for r in by_claims[:5]:
        print(f"  {r['claims']['count']} of 7 {r['claims']['holds']}, worst {100 * r['worst_ts_ks']:.1f} %: "
              f"{r['free']}\n    " + ", ".join(f"{k} {100 * v:+.1f} %" for k, v in r["errors"].items()))


if __name__ == "__main__":
    main()
