"""Report section: why the reference simulator's GMS "D1" and ppr's GMS differed, computed in
the run (:mod:`ppr.fidelity.reference_d1`), and the two-mass drive train, a measured dead end."""

from __future__ import annotations

from ..fidelity import reference_d1
from ..plant import Plant
from ..presets import initial_stiffness
from .section import Section

#: The two-mass probe's findings, as it measured them (``../shared/probes/two_mass.md``; ppr
#: has no two-mass plant, so they are cited, not recomputed).
TWO_MASS = ("The two-mass drive train (motor and screw, a compliant drive, the table under the "
            "sensor) is a measured dead end, from the independent probe "
            "`../shared/probes/two_mass.md` (ppr has no two-mass plant: these are the probe's "
            "figures, not recomputed here): the table's sensor cannot see the drive wind up, so "
            "C6 read at the table gives 0.3 / 0.5 um where the paper has 3.9 / 5.4 um; the "
            "windup throws the table at break-away, so C2 failed in all 540 configurations tried "
            "(at best 1.8 um, median 10.7 um, against 1.5 um); and a realistic table adds under "
            "1 % to J (through the 4 mm lead a 20 kg table reflects 0.4 % of J), so the structure "
            "the windup needs is not the paper's.")


def reference_d1_section() -> Section:
    """D1's contact under ppr's two lag laws, each with the unwinding and the restarting ramp:
    C6's loading, C1's and C2's numbers; then the two-mass probe's findings."""
    rows = reference_d1.measure()
    contact = reference_d1.d1().friction
    ratio = initial_stiffness(contact)[0] / Plant.paper().friction.stiffness_forward
    body = (
        "The independent reference simulator's one-body GMS \"D1\" (four equal-force elements at "
        "Table 1's levels and K_s, v_s 0.1 rad/s) held C2, C3, C5, C6 and C7 on single runs there, "
        "while ppr's GMS \"with the same settings\" held 2 of 7. A side-by-side diagnosis "
        "(`../shared/probes/gms_refsim_vs_ppr.md`) found two rules that differ; ppr now has both "
        "as options, and this table computes D1 under each, in this run (Fig. 12's loading for "
        "C6, the paper's six PPR steps for C1 and C2, 10 us sub-step):\n\n"
        + reference_d1.table(rows) + "\n\n"
        "1. **The friction lag.** The reference relaxes a slipping element at a constant 300 1/s "
        "(ppr `lag_law=\"constant_rate\"`); Lampaert's law relaxes at C / |s(v)|, so at C = 300 "
        "N m/s the lag is 2-3 times faster, the slipping forces follow s(v) down in the loading's "
        "count-boundary limit cycle and the contact runs away below T_s (the peak / T_s column), "
        "with a short presliding; at C of about 100 N m/s (D1 mapped, 300 |s(v)|) the contact "
        "reaches T_s at Eq. 24's presliding.\n"
        "2. **PPR's ramp on a sign change of the error.** The reference restarts the ramp; ppr "
        "unwound it by S_r a sample (Eq. 19 read literally). Restarting removes most of the "
        "overrun after a creep past the target (the C2 column), and is now Table 2's rule "
        "(ramp readings section).\n\n"
        "With both rules aligned ppr's D1 is the reference's up to chaotic single steps. What "
        "stays from D1 for a preset is in the searches of the fidelity section: its equal-force "
        f"contact does not measure as Table 1 (its initial stiffness is {ratio:.2f} times K_s, the "
        f"harmonic number of its {contact.elements} elements, so the identification's K_s comes out "
        "high).\n\n" + TWO_MASS
    )
    return Section("reference_d1", "Fidelity: the reference simulator's D1 and ppr's GMS; the two-mass dead end",
                   body, data={"rows": rows})
