"""Re-record the robust scores of every preset (what the report's fidelity section reads).

``python -m ppr.fidelity.rescore --out python/ppr/data/fidelity_scores.json``

A few minutes on 2 cores with the default 16 neighbours x 8 tables (a deterministic preset
runs each neighbour once). ``--only NAME ...`` rescores some presets and keeps the others'
recorded scores (the scoring is deterministic; the kept ones must have been scored with the
same neighbourhood, tables and claim definitions).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

from .. import presets
from ..errors import InvalidParameter
from ..friction_registry import preset
from ..files import atomic_write
from ..progress import Sections
from .recording import POINTS, TABLES, claims_fingerprint, most_claims, score

__all__ = ["main"]


def _write(record: dict[str, Any], out: Path) -> None:
    atomic_write(out, (json.dumps(record, indent=2, sort_keys=True) + "\n").encode())


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ppr.fidelity.rescore", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=POINTS,
                        help=f"neighbours per preset (default {POINTS})")
    parser.add_argument("--tables", type=int, default=TABLES,
                        help=f"tables (seeds of the friction's random parts) per neighbour (default {TABLES})")
    parser.add_argument("--out", required=True, type=Path, help="the recording to write")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        help="score only these presets (of " + ", ".join(presets.names())
                        + "); keep the others recorded in --out")
    args = parser.parse_args(argv)
    if args.points < 1:
        parser.error(f"--points {args.points}: must be >= 1")
    if args.tables < 1:
        parser.error(f"--tables {args.tables}: must be >= 1")
    for name in args.only or ():
        try:
            preset(name)
        except InvalidParameter as exc:  # an unknown or retired name, named
            parser.error(f"--only {exc}")
    kept: dict[str, Any] = {}
    if args.only and args.out.exists():
        old = json.loads(args.out.read_text())
        if (old["points"], old.get("tables", 1)) != (args.points, args.tables) \
                or old["claims_fingerprint"] != claims_fingerprint():
            parser.error(f"--only: {args.out} was scored with {old['points']} points x "
                         f"{old.get('tables', 1)} tables or other claim definitions; rescore every preset")
        kept = {n: s for n, s in old["presets"].items() if n not in args.only}
    names = args.only or presets.names()
    with Sections(1).section(f"scoring {len(names)} presets over {args.points} neighbours x "
                             f"{args.tables} tables"):
        record = score(args.points, names, args.tables)
    record["presets"] = dict(sorted({**kept, **record["presets"]}.items()))
    _write(record, args.out)
    for name in names:
        s = record["presets"][name]
        print(f"{name}: {s['claims_holding']} of {len(s['claims'])} hold; pass rates "
              + ", ".join(f"{c['id']} {100 * c['pass_rate']:.0f} %" for c in s["claims"]), file=sys.stderr)
    print(f"wrote {args.out}; most claims holding: {most_claims(record)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
