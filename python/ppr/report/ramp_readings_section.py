"""Report section: the three readings of PPR's ramp on a change of the error's sign, computed
in the run (:mod:`ppr.fidelity.ramp_readings`)."""

from __future__ import annotations

from ..controllers import PPR
from ..fidelity import ramp_readings
from ..fidelity.ramp_readings import HIDDEN_STEPS, PRESETS, RULES
from .section import Section

#: The presets of a full and of a quick run.
SECTION_PRESETS = {False: PRESETS, True: PRESETS[:1]}


def ramp_readings_section(quick: bool = False) -> Section:
    """Table 2's PPR under each reading of ``ramp_on_sign_change`` on the presets (quick: on
    ``paper`` only): headline, claims at the nominal point, Sec. 4's second ramp, hidden steps."""
    names = SECTION_PRESETS[quick]
    figures = {n: {rule: ramp_readings.measure(n, rule) for rule in RULES} for n in names}
    hidden = ", ".join(f"{1e3 * s:+g}" for s in HIDDEN_STEPS)
    body = (
        "Eqs. 17-18 write PPR's ramp as u_r = sign(e) S_r t, the error's sign multiplying the whole "
        "ramp; Eq. 19 writes it as the accumulation u_r(k) = sign(e(k)) S_r + u_r(k-1). They differ "
        "when the table overruns the target while ramping: `ramp_on_sign_change` \"unwind\" (Eq. 19 "
        "read literally: the ramp shrinks by S_r a sample, still pushing the old way), \"restart\" (a "
        "new ramp from zero in the new direction) or \"flip\" (t runs on: the magnitude kept, the sign "
        "the error's). Sec. 4: an overrun of about 1 um \"triggered the second ramp\", which \"drove "
        f"the system back to the target within 0.2 s\". `ppr.PPR.paper()` uses "
        f"\"{PPR.paper().ramp_on_sign_change}\". Each row is Table 2's PPR with that reading, computed "
        "in this run: its 1 um settling on the six steps (the claims' evidence, 10 us sub-step) against "
        "the best PID's median, the claims C1-C7 that hold at the preset's nominal point, the slips of "
        "the six steps and the slowest correction (the definition of the slips section), and the "
        f"steps the paper did not test ({hidden} um, 2 s runs). `benches/ramp_readings.py --robust` "
        "adds the neighbourhood's pass rates.\n\n" + ramp_readings.table(figures)
    )
    return Section("ramp_readings", "Fidelity: PPR's ramp on a sign change of the error (Eqs. 17-19, Sec. 4)",
                   body, data={"readings": figures, "presets": list(names), "rules": list(RULES)})
