"""Report section of the pulse experiments (Figs. 9-11)."""

from __future__ import annotations

from pathlib import Path

from ..experiments.pulses import LEVELS, POSITIONS, WIDTHS, pulse_study
from ..fidelity.claims import by_id
from ..fidelity.evidence import gather
from ..plant import Plant
from .claims_table import from_spec
from .section import Figure, Section

#: Quick-run reduction: fewer positions, widths and levels.
QUICK = {"positions": POSITIONS[::2], "widths": (1, 2, 4), "levels": (0.05, 0.1, 0.2)}


def pulses_section(plant: Plant, folder: Path, quick: bool) -> Section:
    """Figs. 9-11 and which friction variation makes the pulse spread."""
    study = pulse_study(plant, **QUICK) if quick else pulse_study(plant, POSITIONS, WIDTHS, LEVELS)
    names = study.plot(folder)
    from ..experiments import pulses as module

    none = study.spread("none")
    c7 = by_id("C7")
    c7_value = c7.decide(gather(plant, c7.needs))
    best = max(study.variant_names, key=lambda n: study.spread(n)["std_um"])
    body = (
        (module.__doc__ or "").split("\n\n", 1)[1].replace("\n", " ").strip()
        + f" Positions: {len(study.positions)} over {study.positions[-1]:g} mm; correlation length "
        "0.1 mm; dwell before each pulse 0.1-2.5 s (cycled over the positions).\n\n"
        "Figs. 9-11 protocol: displacement of a single 0.1 V, 4 ms pulse from rest, no pulse "
        "before it:\n\n" + study.table() + "\n\n"
        f"The claim C7 (the claims table and the fidelity section) uses another protocol: "
        f"{c7.protocol}. On this plant it measures "
        + c7_value.detail.removeprefix("pulses ") + f"; the single pulse from rest above (forward, no variation) moves it "
        f"{none['min_um']:.2f}-{none['max_um']:.2f} um.\n\n"
        f"Varying T_s barely moves a pulse: the pulse loads the contact so fast that the presliding "
        f"speed is far above the Stribeck velocity and the static peak is never felt. The spread "
        f"comes from the Coulomb level and the contact stiffness; the largest is with "
        f"'{best}'. Figs. 9-11 use '{study.spread_variant}'."
    )
    model = type(plant.friction).__name__ if plant.friction is not None else "no friction"
    claims = (from_spec(c7, c7_value, model),)
    figures = tuple(Figure(n, c) for n, c in zip(names, (
        "Fig. 9 (simulated): identical pulses at four positions",
        "Fig. 10 (simulated): displacement against pulse width",
        "Fig. 11 (simulated): displacement against pulse level")))
    return Section("pulses", "Pulse-response variability (Figs. 9-11)", body, figures,
                   data=study.to_json(), claims=claims)
