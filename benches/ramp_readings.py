"""The three readings of PPR's ramp on a change of the error's sign, measured on the presets
(issue 22, "The ramp of PPR as the paper defines it"; :mod:`ppr.fidelity.ramp_readings`).

    PYTHONPATH=python python benches/ramp_readings.py [--robust] [--presets NAME ...] [--json FILE]

Prints the table of the report's ramp-readings section (``ppr reproduce``) for each reading of
``ppr.PPR.ramp_on_sign_change`` and preset; ``--robust`` adds the claims held by the rule of
:mod:`ppr.fidelity.robust` (at the nominal point and on >= 50 % of the 16 points x 8 tables
neighbourhood, a few minutes per reading on 2 cores) and their pass rates.
"""

from __future__ import annotations

import argparse
import json
import sys

from ppr import presets
from ppr.fidelity import ramp_readings
from ppr.fidelity.recording import POINTS, SPREAD, TABLES
from ppr.fidelity.robust import robust_claims


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", nargs="+", default=list(ramp_readings.PRESETS), choices=presets.names())
    parser.add_argument("--rules", nargs="+", default=list(ramp_readings.RULES), choices=ramp_readings.RULES)
    parser.add_argument("--robust", action="store_true", help="also the neighbourhood's pass rates")
    parser.add_argument("--json", help="write every figure to this file")
    args = parser.parse_args(argv)
    figures = {n: {r: ramp_readings.measure(n, r) for r in args.rules} for n in args.presets}
    print(ramp_readings.table(figures))
    if args.robust:
        print("\n| preset | reading | claims held | pass rates |\n|---|---|---|---|")
        for name in args.presets:
            for rule in args.rules:
                scores = robust_claims(presets.get(name), points=POINTS, tables=TABLES, spread=SPREAD,
                                       ppr=ramp_readings.reading(rule))
                figures[name][rule]["pass_rate"] = {s.claim.id: s.pass_rate for s in scores.scores}
                figures[name][rule]["holds"] = {s.claim.id: s.holds for s in scores.scores}
                rates = ", ".join(f"{s.claim.id} {100 * s.pass_rate:.0f} %" for s in scores.scores)
                held = [s.claim.id for s in scores.scores if s.holds]
                print(f"| `{name}` | {rule} | {len(held)}: {', '.join(held) or '-'} | {rates} |", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
