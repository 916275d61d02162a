"""Choose the paper preset: score every calibrated family robustly, keep the one with the most
claims holding, and record it (``preset.json``, read by :meth:`ppr.Plant.paper`).

``python -m ppr.fidelity.preset --points 64 --out python/ppr/fidelity/preset.json``
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Mapping, Sequence

from .. import presets
from .._core import __version__
from ..files import atomic_write
from .families import calibrated_plant
from .robust import RobustClaims, robust_claims

__all__ = ["choose", "score_families", "main"]

SUBSTEPS = (10e-6, 5e-6)


def choose(ranks: Mapping[str, tuple[int, float]]) -> str:
    """The family with the most claims holding robustly; ties by the mean pass rate, then the
    first name in sorted order (deterministic). ``ranks``: family -> (claims holding, mean
    pass rate)."""
    return max(sorted(ranks), key=lambda f: tuple(ranks[f]))


def ranks(scores: Mapping[str, RobustClaims]) -> dict[str, tuple[int, float]]:
    """``choose``'s input from scores."""
    return {f: (s.holding, s.mean_pass_rate) for f, s in scores.items()}


def score_families(points: int, families: Sequence[str] | None = None) -> dict[str, RobustClaims]:
    """Every calibrated family (or ``families``) scored over ``points`` neighbours x ``SUBSTEPS``."""
    names = list(presets.names()) if families is None else list(families)
    return {f: robust_claims(calibrated_plant(f), points=points, substeps=SUBSTEPS) for f in names}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ppr.fidelity.preset", description=__doc__)
    parser.add_argument("--points", type=int, default=64, help="neighbours per family (default 64)")
    parser.add_argument("--out", required=True, help="the preset file to write")
    parser.add_argument("--only", nargs="+", metavar="FAMILY",
                        help="score only these families; keep the other scores recorded in --out "
                        "(made with the same --points: the scoring is deterministic)")
    args = parser.parse_args(argv)
    scores = score_families(args.points, args.only)
    recorded: dict = {}
    if args.only and Path(args.out).exists():
        old = json.loads(Path(args.out).read_text())
        if old["points"] != args.points:
            parser.error(f"--only: {args.out} was scored with {old['points']} points, not {args.points}")
        recorded = {f: s for f, s in old["scores"].items() if f not in scores}
    table = {**recorded, **{f: {"claims_holding": s.holding, "mean_pass_rate": s.mean_pass_rate,
                                "pass_rates": {c.claim.id: c.pass_rate for c in s.scores}}
                            for f, s in scores.items()}}
    best = choose({f: (t["claims_holding"], t["mean_pass_rate"]) for f, t in table.items()})
    record = {"family": best, "ppr_version": __version__, "points": args.points,
              "substeps_s": list(SUBSTEPS), "scores": dict(sorted(table.items()))}
    atomic_write(args.out, (json.dumps(record, indent=2, sort_keys=True) + "\n").encode())
    for f, s in scores.items():
        print(f"{f}: {s.holding} of 7 hold; pass rates "
              + ", ".join(f"{c.claim.id} {100 * c.pass_rate:.0f} %" for c in s.scores), file=sys.stderr)
    print(f"preset: {best}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
