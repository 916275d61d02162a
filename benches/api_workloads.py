"""W1 and W2 through the Python API, for timing whole processes of two checkouts.

``python benches/api_workloads.py w1 N`` runs W1 (``ppr.simulate`` of ``Plant.paper()`` under
``PPR.paper()``, a +0.1 mm step over 2 s) N times; ``... w2 N`` runs an N-trial ``ppr.MonteCarlo``
on one thread with the forward static level (N m), the forward stiffness K_s (N m/rad) and the
step (mm) drawn; ``... w1-gms N`` runs W1 on the ``gms_keeps_table1`` preset (GMS's adaptive
stepper). Time it from outside under each checkout's ``PYTHONPATH``, pair by pair
(e.g. ``/usr/bin/time -f %U``): the interpreter's start and ``import ppr`` are included.
"""

import sys

import ppr


def main(argv: list[str]) -> None:
    which, count = argv[0], int(argv[1])
    plant = ppr.Plant.paper()
    if which == "w1":
        for _ in range(count):
            ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=2.0)
    elif which == "w1-gms":
        gms = ppr.presets.get("gms_keeps_table1")
        for _ in range(count):
            ppr.simulate(gms, ppr.PPR.paper(), reference=0.1, duration=2.0)
    elif which == "w2":
        sweep = ppr.MonteCarlo(
            plant=plant, controller=ppr.PPR.paper(),
            vary={"plant.friction.static_forward": ppr.Uniform(0.35, 0.55),
                  "plant.friction.stiffness_forward": ppr.Uniform(65.0, 80.0),
                  "reference": ppr.SignedUniform(0.05, 0.2)},
            duration=2.0, seed=2005)
        sweep.run(trials=count, threads=1)
    else:
        raise SystemExit(f"usage: api_workloads.py w1|w1-gms|w2 COUNT (got {which!r})")


if __name__ == "__main__":
    main(sys.argv[1:])
