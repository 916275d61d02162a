"""Issues 15 and 22: the search for a Table 1 GMS friction holding the most claims C1-C7, recorded.

    python benches/search_table1.py [--budget 3600] [--screen 1500] [--workers 2] [--dask]
                                    [--checkpoint FILE] [--out python/ppr/data/search_table1.json]
                                    [--robust 3] [--points 32] [--space table1|round3] [--identify]

Round 3 (issue 22) was run as::

    python benches/search_table1.py --space round3 --dask --workers 2 --budget 4000 --screen 2000 \
        --share 0.5 --identify --robust 4 --points 16 --checkpoint search_round3.checkpoint.json \
        --out python/ppr/data/search_round3.json --history benches/search_round3_history.json.gz
    python benches/search_table1.py --space round3_single --dask --workers 2 --budget 1500 --screen 600 \
        --share 0.5 --identify --robust 3 --points 16 --checkpoint search_round3_single.checkpoint.json \
        --out python/ppr/data/search_round3_single.json --history benches/search_round3_single_history.json.gz
    python benches/search_table1.py --space round3_single --robust-only --robust 3 --also 353 498 440 \
        --identify --points 16 --out python/ppr/data/search_round3_single.json \
        --history benches/search_round3_single_history.json.gz   # its best linear candidates too
    python benches/search_table1.py --space round3_linear --dask --workers 2 --budget 1600 --screen 640 \
        --keep 6 --draws 8 --share 0.5 --identify --robust 3 --points 16 \
        --starts-from python/ppr/data/search_round3_single.json --starts-measuring --starts 3 \
        --checkpoint search_round3_linear.checkpoint.json --out python/ppr/data/search_round3_linear.json \
        --history benches/search_round3_linear_history.json.gz

Runs :func:`ppr.fidelity.search.search` over :func:`~ppr.fidelity.search.table1_space`
(both element laws, both meanings of "K_s kept", 2-8 elements, ...), started from GMS-A and
the independent study's equal-force GMS, on a process pool of ``--workers`` (or a local Dask
cluster of as many single-threaded workers with ``--dask``), checkpointing every evaluation
to ``--checkpoint`` (a search started again resumes from it). Writes ``--out``: the budget,
wall time, evaluations per second, the best candidates with their nominal claims, the
conflict tables and the whole history; then scores the ``--robust`` best candidates with
:func:`ppr.fidelity.robust_claims` (``--points`` neighbours x 2 sub-steps) and adds their pass
rates to ``--out``.
"""
from __future__ import annotations

import argparse
import importlib
import dataclasses
import gzip
import json
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import ppr
from ppr.files import atomic_write
from ppr.fidelity import claims as _claims
from ppr.fidelity import gather, robust_claims
from ppr.fidelity.table1_identification import table1_identification

S = importlib.import_module("ppr.fidelity.search")  # the module; ppr.fidelity.search is the function
ROOT = Path(__file__).resolve().parents[1]


def _history_bytes(data: dict) -> bytes:
    """The history file's bytes: JSON, gzip-compressed when ``--history`` ends in ``.gz``
    (deterministic: no timestamp in the header)."""
    return (json.dumps(data) + "\n").encode()


def _write_history(path: str, data: dict) -> None:
    raw = _history_bytes(data)
    atomic_write(path, gzip.compress(raw, mtime=0) if str(path).endswith(".gz") else raw)


def _read_history(path: str) -> dict:
    raw = Path(path).read_bytes()
    return json.loads(gzip.decompress(raw) if str(path).endswith(".gz") else raw)


def _write(path: Path, data: dict) -> None:
    atomic_write(path, (json.dumps(data, indent=1) + "\n").encode())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=3600)
    ap.add_argument("--screen", type=int, default=1500)
    ap.add_argument("--keep", type=int, default=8)
    ap.add_argument("--children", type=int, default=8)
    ap.add_argument("--tables", type=int, default=3)
    ap.add_argument("--draws", type=int, default=0,
                    help="robust objective: each candidate as this many neighbourhood draws (0: nominal tables)")
    ap.add_argument("--share", type=float, default=1.0,
                    help="a claim is held when it holds on this share of a candidate's evaluations")
    ap.add_argument("--starts-from", type=Path,
                    help="a record of an earlier search: its best candidates start this one too")
    ap.add_argument("--starts", type=int, default=8, help="best candidates taken from --starts-from")
    ap.add_argument("--starts-measuring", action="store_true",
                    help="take --starts-from's robustly scored candidates that measure as Table 1 instead")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--space", choices=("table1", "round3", "round3_single", "round3_linear"), default="table1",
                    help="table1: round 2's space and starts (GMS-A, the equal-force study); round3: "
                         "ppr.fidelity.search_space.round3_space and round3_starts (lag law, position field); "
                         "round3_single: the same on one element (linear presliding); round3_linear: one "
                         "deterministic element (no asperities, no position field)")
    ap.add_argument("--preset-name", default=None,
                    help="the name the chosen candidate is recorded under (default: gms_keeps_table1 for "
                         "--space table1, round3_best for round3: not a registered preset)")
    ap.add_argument("--identify", action="store_true",
                    help="run the paper's identification (ppr.fidelity.table1_identification) on every "
                         "robustly scored candidate and record whether it measures as Table 1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dask", action="store_true")
    ap.add_argument("--checkpoint", default=str(ROOT / "search_table1.checkpoint.json"))
    ap.add_argument("--out", default=str(ROOT / "python/ppr/data/search_table1.json"))
    ap.add_argument("--history", default=str(ROOT / "benches/search_table1_history.json.gz"),
                    help="every evaluation (gzip-compressed JSON when it ends in .gz)")
    ap.add_argument("--robust", type=int, default=3)
    ap.add_argument("--points", type=int, default=32)
    ap.add_argument("--robust-only", action="store_true", help="score the recorded best only")
    ap.add_argument("--also", type=int, nargs="*", default=[],
                    help="candidate indices (of the history) scored besides the best")
    ap.add_argument("--preset-only", action="store_true", help="choose the preset from the recorded scores")
    args = ap.parse_args()
    out = Path(args.out)

    if not (args.robust_only or args.preset_only):
        def progress(line: str) -> None:
            print(time.strftime("%H:%M:%S"), line, flush=True)

        cluster = client = None
        if args.dask:
            from dask.distributed import Client, LocalCluster

            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
            client = Client(cluster)
            executor = client.get_executor()
        else:
            executor = ProcessPoolExecutor(args.workers)
        space, starts = {"table1": (S.table1_space(), [S.GMS_A, S.EQUAL_FORCE_STUDY]),
                         "round3": (S.round3_space(), S.round3_starts()),
                         "round3_single": (S.round3_single_space(), S.round3_single_starts()),
                         "round3_linear": (S.round3_linear_space(), S.round3_linear_starts())}[args.space]
        if args.starts_from is not None:
            earlier = json.loads(args.starts_from.read_text())
            names = {d.name for d in space}
            if args.starts_measuring:  # the earlier record's robustly scored ones that measure as Table 1
                taken = [e["parameters"] for e in earlier.get("robust", [])
                         if e.get("identification", {}).get("holds")][:args.starts]
            else:
                taken = [e["parameters"] for e in earlier["best"][:args.starts]]
            # onto this space: the names it lacks must be off in the earlier point
            for p in taken:
                if all(not p[k] for k in p if k not in names and k in ("asperity_spread", "texture",
                                                                         "periodic_amplitude")):
                    starts.append({k: v for k, v in p.items() if k in names})
        try:
            result = S.search(space, budget=args.budget, screen=args.screen, seed=args.seed, keep=args.keep,
                              children=args.children, tables=args.tables, draws=args.draws,
                              share=args.share, starts=starts, executor=executor,
                              checkpoint=args.checkpoint, progress=progress)
        finally:
            executor.shutdown(wait=True)
            if client is not None:
                client.close()
                cluster.close()
        data = result.to_json(best=10, history=False)
        history = result.to_json(best=0)["history"]
        _write_history(args.history, {"claims": data["claims"], "settings": data["settings"],
                                      "candidates": history})
        data["history_file"] = Path(args.history).name
        data["executor"] = (f"dask LocalCluster {args.workers} workers x 1 thread" if args.dask
                            else f"ProcessPoolExecutor({args.workers})")
        data["machine"] = {"cpus": os.cpu_count(), "python": platform.python_version(),
                           "ppr": ppr.__version__, "load_average_at_end": list(os.getloadavg())}
        data["space_name"] = args.space
        data["started_utc"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(time.time() - result.seconds))
        # the best candidates' nominal claims with their details (table 0, 10 us)
        for entry, c in zip(data["best"], result.best(len(data["best"]))):
            plant = dataclasses.replace(ppr.Plant.paper(), friction=c.friction())
            ev = _claims.evaluate(gather(plant))
            entry["nominal"] = {i: {"holds": bool(v.holds), "number": S._num(v.number), "detail": v.detail}
                                for i, v in ev.items()}
            entry["friction"] = repr(c.friction())
        _write(out, data)
        print(f"wrote {out}: {result.evaluations} evaluations, {result.seconds:.0f} s, "
              f"{result.rate:.3g} /s", flush=True)

    data = json.loads(out.read_text())
    if "history" in data:  # a record written with the history inside: move it to --history
        _write_history(args.history, {"claims": data["claims"], "settings": data["settings"],
                                      "candidates": data.pop("history")})
        data["history_file"] = Path(args.history).name
        _write(out, data)
    scored = list(data.get("robust", []))
    done = {r["index"] for r in scored}
    history = {c["index"]: c for c in _read_history(args.history)["candidates"]}
    todo = [] if args.preset_only else [*data["best"][:args.robust], *(history[i] for i in args.also)]
    for entry in (e for e in todo if e["index"] not in done):
        g = S.gms_keeps_table1(**entry["parameters"])
        plant = dataclasses.replace(ppr.Plant.paper(), friction=g)
        t = time.perf_counter()
        rc = robust_claims(plant, points=args.points, threads=args.workers)
        scored.append({"index": entry["index"], "parameters": entry["parameters"], **rc.to_json(),
                       "seconds": time.perf_counter() - t})
        if args.identify:
            try:
                check = table1_identification(plant)
                scored[-1]["identification"] = {"holds": check.holds, "summary": check.summary(),
                                                **check.to_json()}
            except ppr.InvalidParameter as exc:  # e.g. the breakaway ramp ends below a high local level
                scored[-1]["identification"] = {"holds": False, "summary": f"the identification failed: {exc}"}
        print(f"candidate #{entry['index']}: {rc.holding} claims robust; "
              + ", ".join(f"{s.claim.id} {s.pass_rate:.0%}" for s in rc.scores), flush=True)
        data["robust"] = scored
        _write(out, data)
    # the preset: the scored candidate holding the most claims robustly, then the highest mean
    # pass rate, then the search's order
    share = data["settings"].get("share", 1.0)
    candidates = [S.Candidate(c["index"], c["round"], c["parameters"],
                              tuple(S.Evaluation.from_json(e) for e in c["evaluations"]), share)
                  for c in history.values()]
    rank = {c.index: k for k, c in enumerate(sorted(candidates, key=S.Candidate.key))}

    def merit(r: dict) -> tuple:
        rates = [c["pass_rate"] for c in r["claims"]]
        measures = r.get("identification", {}).get("holds", True)  # scored with --identify: it must
        return (not measures, -r["claims_holding"], -sum(rates) / len(rates), rank[r["index"]])

    chosen = min(data["robust"], key=merit)
    name = args.preset_name or (ppr.presets.GMS_KEEPS_TABLE1 if args.space == "table1" else f"{args.space}_best")
    data["preset"] = {"name": name, "candidate": chosen["index"],
                      "parameters": chosen["parameters"],
                      "friction": repr(S.gms_keeps_table1(**chosen["parameters"])),
                      "rule": "of the robustly scored best candidates, "
                              + ("one that measures as Table 1 if any, then " if args.identify else "")
                              + f"the one holding the most claims (nominal and a pass rate >= "
                              f"{100 * chosen['hold_share']:.0f} %), then the highest mean pass rate, "
                              "then the search's order",
                      "claims_holding": chosen["claims_holding"],
                      "pass_rates": {c["id"]: c["pass_rate"] for c in chosen["claims"]},
                      **({"identification": chosen["identification"]} if "identification" in chosen else {})}
    _write(out, data)
    print(f"preset {name}: candidate #{chosen['index']}, {chosen['claims_holding']} "
          f"claims robust", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
