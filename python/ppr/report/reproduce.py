"""``ppr reproduce``: every experiment of the paper on the simulated table, one report."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .. import presets
from .._core import __version__
from ..experiments.steps import step_comparison
from ..files import staged_folder
from ..plant import Plant
from ..progress import Sections
from . import (fidelity_section, ident_sections, loop_sections, option_claims_section, pulse_sections,
               ramp_readings_section, reference_d1_section)
from .section import Section
from .report_folder import write_report

HEADER = """# ppr: the paper reproduced on the simulated table

Huang, Chen and Lee, "Fast Pointing Control for Systems With Stick-Slip Friction", ASME
JDSMC 126 (2004), DOI 10.1115/1.1789977, rerun on the simulated experimental system: Table 1's
plant with {friction} friction ({plant}), the 1 um sensor at 250 Hz, Table 2's PPR
controller and the paper's best PID. ppr {version}{quick}. Each claim of the paper is set
against what the simulation gives; a claim that does not hold is reported as such, with the
numbers.
"""


def _describe(plant: Plant) -> str:
    for name in presets.names():
        if plant == presets.get(name):
            if name == presets.PAPER:
                return "preset `paper`, `ppr.Plant.paper()`: Table 1 as printed with the LuGre friction"
            return (f"preset `{name}`, `ppr.presets.calibrated({name!r})`: Table 1's motor and screw "
                    f"with the {name} friction calibrated to the claims C1-C7")
    return "a plant given to `reproduce`"


@dataclass(frozen=True)
class Reproduction:
    """What ``reproduce`` wrote: the folder, its sections and the run time (s)."""

    folder: Path
    sections: tuple[Section, ...]
    seconds: float

    def __repr__(self) -> str:
        """Two lines: the folder, the run time and how many claims hold (not the sections)."""
        claims = [c for s in self.sections for c in s.claims]
        return (f"Reproduction: {self.folder}, {len(self.sections)} sections in {self.seconds:.1f} s\n"
                f"  {sum(c.holds for c in claims)} of {len(claims)} claims of the paper hold")


def reproduce(out: Path | str = "ppr-report", *, quick: bool = False,
              plant: Plant | None = None, rescore: bool = False, fidelity_points: int | None = None,
              progress: bool | Callable[[str], None] | None = None) -> Reproduction:
    """Run every experiment and write ``report.md``, ``report.html``, ``results.json`` and
    the PNG figures into ``out``.

    Parameters
    ----------
    out : path
        Output folder: new, empty, or one that ppr wrote before (its ``ppr-manifest.json``
        lists everything in it); any other folder, ``.`` with files of yours included, is
        refused with :class:`ppr.files.WriteError` before any work, and nothing is touched.
        The report is assembled in a staging folder and moved into place at the end (only
        the files of the old manifest are replaced or removed), so an error or Ctrl-C
        leaves no half-written report.
    quick : bool
        A reduced run (fewer PID candidates' steps, shorter logs) for tests, well under a minute.
    plant : Plant, optional
        The simulated table; default :meth:`ppr.Plant.paper`.
    rescore : bool
        Score every preset in the fidelity section in this run (minutes) instead of reading
        the recorded scores (:mod:`ppr.fidelity.recording`).
    fidelity_points : int, optional
        Neighbours per preset when rescoring (default 16, quick 3; each with 8 tables, quick
        2); giving it implies ``rescore``.
    progress : None, bool or callable
        None: a progress bar per section on a terminal, else one line on stderr when a section
        starts and one when it ends, with its seconds; False: nothing; True: bars; a callable
        receives those lines instead (:class:`ppr.progress.Sections`).
    """
    plant = Plant.paper() if plant is None else plant
    target = Path(out)
    start = time.perf_counter()
    with staged_folder(target, command="ppr reproduce") as staging:
        comparison = None
        identification = None

        def identify_plant() -> Section:
            nonlocal identification
            identification = ident_sections.studies(plant)
            return ident_sections.identification_section(identification, staging)

        def steps() -> Section:
            nonlocal comparison
            comparison = step_comparison(plant)
            return loop_sections.steps_section(plant, staging, comparison)

        plan: list[tuple[str, Callable[[], Section]]] = [
            ("analysis of the plant (Eqs. 5, 8-12, 27)", lambda: loop_sections.analysis_section(plant)),
            ("identification of the plant (Sec. 2, Figs. 3-4)", identify_plant),
            ("presliding measurement (Fig. 12, Eq. 24)",
             lambda: ident_sections.presliding_section(identification, staging)),
            ("design of the PPR parameters (Table 2)", lambda: ident_sections.design_section(identification)),
            ("V_s from the PI tracking test (Fig. 8)", lambda: loop_sections.stick_velocity_section(plant, staging)),
            ("pulse-response variability (Figs. 9-11)",
             lambda: pulse_sections.pulses_section(plant, staging, quick)),
            ("step responses, PPR against PID (Figs. 14-15)", steps),
            ("the 80-candidate PID search (Sec. 4)", lambda: loop_sections.pid_search_section(plant, staging, quick)),
            ("robustness to the 20 kgw load (Fig. 16)", lambda: loop_sections.robustness_section(plant, staging)),
            ("microscopic slips (Sec. 4)", lambda: loop_sections.slips_section(plant, comparison)),
            ("the phase plane (Fig. 6)", lambda: loop_sections.phase_plane_section(plant, staging)),
            ("fidelity: friction models calibrated to the claims C1-C7",
             lambda: fidelity_section.fidelity_section(quick, rescore=rescore, points=fidelity_points,
                                                     plant=plant)),
            ("fidelity: PPR's ramp on a sign change of the error (Eqs. 17-19)",
             lambda: ramp_readings_section.ramp_readings_section(quick)),
            ("fidelity: the claims under each physics option (recorded)",
             option_claims_section.option_claims_section),
            ("fidelity: the reference's D1 and ppr's GMS", reference_d1_section.reference_d1_section),
        ]
        sections = []
        bars = Sections(len(plan), progress)
        for title, run in plan:
            with bars.section(title):
                sections.append(run())
        fidelity_of_run = next(s for s in sections if s.key == "fidelity")
        preset = next((n for n in presets.names() if plant == presets.get(n)), None)
        sections = fidelity_section.with_robust_verdicts(sections, fidelity_of_run, preset)
        seconds = time.perf_counter() - start
        header = HEADER.format(version=__version__, quick=", quick run (reduced)" if quick else "",
                               friction=type(plant.friction).__name__ if plant.friction else "no",
                               plant=_describe(plant))
        fidelity = next(s.data for s in sections if s.key == "fidelity")
        write_report(staging, sections, header,
                     {"ppr_version": __version__, "quick": quick, "runtime_s": seconds,
                      "section_seconds": dict(bars.seconds),
                      "fidelity": {k: fidelity[k] for k in ("scores", "ppr_version", "scored_utc",
                                                             "points", "stale", "most_claims")}})
    return Reproduction(folder=target, sections=tuple(sections), seconds=seconds)
