"""Which of the paper's claims can a friction family meet together? Differential evolution on a
subset of the claims C1-C7 only, over the family's search box (``ppr.fidelity.families``).

    python examples/claim_conflicts.py gms_keeps_levels C7
    python examples/claim_conflicts.py gms_keeps_levels C6,C7 --maxiter 15

Prints one JSON line: whether each claim is met at the best point found, the claims' numbers
there, how many simulations the search made and which claims it ever met together.
"""

from __future__ import annotations

import argparse
import json

from ppr.fidelity import ClaimMargin, Target, calibrate
from ppr.fidelity.families import base_plant, bounds
from ppr.friction_registry import calibration_families


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("family", choices=calibration_families())
    parser.add_argument("claims", help="comma-separated claim ids, e.g. C6,C7")
    parser.add_argument("--maxiter", type=int, default=15)
    parser.add_argument("--popsize", type=int, default=6)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    claims = args.claims.split(",")
    targets = [Target(ClaimMargin(c), low=0.0, high=0.0) for c in claims]
    fit = calibrate(base_plant(args.family), bounds(args.family), targets, maxiter=args.maxiter,
                    popsize=args.popsize, seed=args.seed)
    print(json.dumps({"family": args.family, "claims": claims, "cost": fit.cost,
                      "met": [r.met for r in fit.residuals], "margins": [r.value for r in fit.residuals],
                      "simulations": fit.evaluations, "search": fit.met_together(targets),
                      "parameters": fit.parameters}))


if __name__ == "__main__":
    main()
