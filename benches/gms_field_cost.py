"""The GMS position field's own cost (issue 23): W1 per attempted step, with / without it.

    PYTHONPATH=CHECKOUT/python python benches/gms_field_cost.py [--runs N]

Prints one JSON line: the seconds of process CPU time per attempted adaptive step (``steps +
refinements``) of W1 (``ppr.simulate``, one 2 s PPR step of +0.1 mm, best of ``--runs``) on
``presets.get("gms_keeps_table1")`` without a field, with the texture (static and Coulomb
amplitudes 0.05, 32 modes) and with the texture and a 5 % periodic part, and their ratios to
the preset. Per attempt, because the field changes the dynamics (more steps). To compare two
builds, run it alternately with each checkout's ``python/`` on ``PYTHONPATH``.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from typing import Any

import ppr
from ppr import presets


def plants() -> dict[str, ppr.Plant]:
    """The preset and the preset with the field."""
    base = presets.get("gms_keeps_table1")

    def with_field(**field: Any) -> ppr.Plant:
        variation = ppr.FrictionVariation(**field)
        return dataclasses.replace(base, friction=dataclasses.replace(base.friction, variation=variation))

    return {
        "none": base,
        "texture": with_field(static_amplitude=0.05, coulomb_amplitude=0.05),
        "texture+periodic": with_field(static_amplitude=0.05, coulomb_amplitude=0.05, periodic_amplitude=0.05),
    }


def per_attempt(plant: ppr.Plant, runs: int) -> float:
    """Best CPU seconds per attempted step of W1 over ``runs`` runs."""
    best = float("inf")
    attempts = 1
    for _ in range(runs):
        start = time.process_time()
        run = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=2.0)
        best = min(best, time.process_time() - start)
        attempts = int(run.steps + run.refinements)
    return best / attempts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args(argv)
    seconds = {name: per_attempt(p, args.runs) for name, p in plants().items()}
    ratios = {name: s / seconds["none"] for name, s in seconds.items()}
    print(json.dumps({"per_attempt_s": seconds, "ratio": ratios}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
