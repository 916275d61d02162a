"""``ppr calibrate FAMILY``: calibrate a friction family to the paper's claims, record the run."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from .._core import __version__
from ..files import WriteError, atomic_write, check_writable
from .calibration import calibrate
from .families import base_plant, bounds
from .parameter_neighbourhood import value_at
from .targets import CLAIM_TARGETS

__all__ = ["run"]


def _merge(path: Path, family: str, entry: dict[str, Any]) -> None:
    """Put ``entry`` under ``family`` in the JSON file ``path`` (written whole or not at all)."""
    data = json.loads(path.read_text()) if path.exists() else {}
    data[family] = entry
    atomic_write(path, (json.dumps(data, indent=2, sort_keys=True) + "\n").encode())


def run(family: str, *, maxiter: int, popsize: int, seed: int, substep: float,
        threads: int | None, out: str | None, start: str | None = None, neighbours: int = 0) -> int:
    if out is not None:
        try:
            check_writable(out)
        except WriteError as exc:
            print(f"ppr calibrate: error: --out {exc}", file=sys.stderr)
            return 2
    plant, box = base_plant(family), bounds(family)
    x0 = {p: value_at(plant, p) for p in box}
    origin = "the family's paper() preset in the initial population"
    if start is not None:
        recorded = json.loads(Path(start).read_text()).get(family)
        if recorded is None:
            print(f"ppr calibrate: error: {start} has no run of {family}", file=sys.stderr)
            return 2
        x0.update({p: v for p, v in recorded["parameters"].items() if p in box})
        origin = f"the parameters recorded in {Path(start).name} in the initial population"

    def progress(generation: int, best: float) -> None:
        print(f"ppr calibrate {family}: generation {generation}, best cost {best:.4g}",
              file=sys.stderr, flush=True)

    result = calibrate(plant, box, CLAIM_TARGETS, substep=substep, seed=seed, maxiter=maxiter,
                       popsize=popsize, threads=threads, x0=x0, neighbours=neighbours,
                       progress=progress)
    print(result.table())
    print(f"cost {result.cost:.4g} after {result.evaluations} evaluations, "
          f"{result.generations} generations, {result.seconds:.0f} s ({result.message})")
    if out is not None:
        entry = {**result.to_json(), "ppr_version": __version__,
                 "search": result.met_together(CLAIM_TARGETS),
                 "settings": {"targets": "CLAIM_TARGETS", "maxiter": maxiter, "popsize": popsize,
                              "seed": seed, "substep_s": substep, "bounds": box,
                              "neighbours": neighbours, "neighbour_spread": 0.05,
                              "neighbour_substeps_s": [10e-6, 5e-6] if neighbours else [],
                              "start": origin}}
        _merge(Path(out), family, entry)
        print(f"wrote {family} to {out}")
    return 0
