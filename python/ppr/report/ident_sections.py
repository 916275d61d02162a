"""Report sections of identification, presliding and design (Sec. 2, Figs. 3-4 and 12, Table 2)."""

from __future__ import annotations

from pathlib import Path

from ..formatting import fmt, markdown_table
from ..experiments.identification import IdentificationStudy, elastoplastic, identification_study
from ..plant import Plant
from .claims import Claim
from .section import Figure, Section

#: The issue's recovery tolerances: J, D, T_c, T_s within 5 %, K_s within 10 %.
TOLERANCE = {"inertia": 5.0, "damping": 5.0, "coulomb": 5.0, "static": 5.0, "stiffness": 10.0}


def studies(plant: Plant) -> tuple[IdentificationStudy, IdentificationStudy]:
    """The identification of ``plant`` and of the same contact with elasto-plastic friction."""
    return (identification_study(plant, "paper preset"),
            identification_study(elastoplastic(plant), "elasto-plastic"))


def _recovered(study: IdentificationStudy, prefix: str) -> bool:
    return all(abs(r["error_percent"]) <= TOLERANCE[prefix] for r in study.rows()
               if r["quantity"].startswith(prefix))


def identification_section(pair: tuple[IdentificationStudy, IdentificationStudy], folder: Path) -> Section:
    """Sec. 2, Figs. 3-4, Eqs. 2-5."""
    preset, ep = pair
    preset.plot_steps(folder / "fig03_identification.png")
    from ..experiments import identification as module

    body = (
        (module.__doc__ or "").split("\n\n", 1)[1].replace("\n", " ").strip() + " J and D come from "
        "a fit of Eq. (1) with the data-sheet inductance (the paper's first-order Eq. (2) misreads "
        "J by 5 % with the 1.1 mH armature), T_c from Eq. (4), T_s from Eq. (5), K_s from "
        "Eq. (24) (`ppr.identify.table1`).\n\n"
        f"The paper preset ({type(preset.plant.friction).__name__}):\n\n" + preset.table() + "\n\n"
        "The same contact with elasto-plastic friction (true stiction):\n\n" + ep.table() + "\n\n"
        "On the LuGre preset the breakaway of Eq. (5) comes out 30-35 % below T_s: LuGre has no "
        "true stiction, its bristles creep under any load and the slow ramp sets the table "
        "sliding near the Coulomb level. Its presliding is not the linear spring of Eq. (22) "
        "either (tangent stiffness sigma0 (1 - T_f / g)), so Eq. (24) reads K_s low. With the "
        "elasto-plastic model both are recovered within the tolerances."
    )
    claims = (
        Claim("J and D identified from open-loop steps (Sec. 2, Eqs. 2-3, Figs. 3-4)", "%", "conformity",
              max(abs(r["error_percent"]) for r in preset.rows() if r["quantity"].startswith(("inertia", "damping"))),
              _recovered(preset, "inertia") and _recovered(preset, "damping"),
              "largest error of J, D (both directions) within 5 %"),
        Claim("T_s from the breakaway command (Eq. 5)", "%", "T_s of Table 1",
              max(abs(r["error_percent"]) for r in preset.rows() if r["quantity"].startswith("static")),
              _recovered(preset, "static"), "largest error within 5 %",
              "LuGre creeps below T_s (no true stiction)"
              + ("; elasto-plastic: within 5 %" if _recovered(ep, "static") else "")),
    )
    data = {"paper_preset": preset.rows(), "elastoplastic": ep.rows()}
    return Section("identification", "Identification of the plant (Sec. 2, Figs. 3-4, Eqs. 2-5)", body,
                   (Figure("fig03_identification.png", "Figs. 3-4 (simulated): step tests and the identified model"),),
                   data=data, claims=claims)


def presliding_section(pair: tuple[IdentificationStudy, IdentificationStudy], folder: Path) -> Section:
    """Fig. 12, Eq. 24."""
    preset, ep = pair
    preset.plot_presliding(folder / "fig12_presliding.png")
    ep.plot_presliding(folder / "fig12_presliding_elastoplastic.png")
    rows = []
    for s in pair:
        peak = s.presliding_at_peak()
        rows.append((s.label, fmt(peak[0], 2, 1e3), fmt(peak[1], 2, 1e3),
                     fmt(s.identified.stiffness_forward, 1), fmt(s.identified.stiffness_backward, 1)))
    peak = preset.presliding_at_peak()
    body = (
        "A 2 um/s position ramp under P control (Kp = 3 V/mm) loads the contact at about "
        "0.063 N m/s. The presliding range is read where the friction torque peaks; K_s by "
        "Eq. (24) from the slope of displacement against command below T_c.\n\n"
        + markdown_table(["friction", "range forward [um]", "range backward [um]",
                          "K_s forward [N m/rad]", "K_s backward [N m/rad]"], rows)
    )
    claims = (
        Claim("presliding range forward (Fig. 12)", "um", "about 4", peak[0] * 1e3,
              3.5e-3 <= peak[0] <= 4.5e-3, "3.5-4.5 um at the friction peak", _range_note(ep, 0)),
        Claim("presliding range backward (Fig. 12)", "um", "about 5", peak[1] * 1e3,
              4.5e-3 <= peak[1] <= 6e-3, "4.5-6 um at the friction peak", _range_note(ep, 1)),
        Claim("K_s by Eq. (24): 72 forward, 79 backward (Table 1)", "N m/rad", "72 / 79",
              f"{preset.identified.stiffness_forward:.1f} / {preset.identified.stiffness_backward:.1f}",
              _recovered(preset, "stiffness"), "both within 10 %",
              "elasto-plastic: within 10 %" if _recovered(ep, "stiffness") else ""),
    )
    return Section("presliding", "Presliding displacement (Fig. 12, Eq. 24)", body,
                   (Figure("fig12_presliding.png", "Fig. 12 (simulated): presliding, paper preset"),
                    Figure("fig12_presliding_elastoplastic.png", "Fig. 12 (simulated): presliding, elasto-plastic")),
                   data={"ranges_mm": {s.label: list(s.presliding_at_peak()) for s in pair},
                         "stiffness": {s.label: [s.identified.stiffness_forward, s.identified.stiffness_backward]
                                       for s in pair}},
                   claims=claims)


def _range_note(ep: IdentificationStudy, side: int) -> str:
    return (f"LuGre presliding is no linear spring; elasto-plastic: "
            f"{ep.presliding_at_peak()[side] * 1e3:.2f} um")


def design_section(pair: tuple[IdentificationStudy, IdentificationStudy]) -> Section:
    """Secs. 3.4-3.6, Eq. 28, Table 2, from the identified quantities."""
    preset, ep = pair
    body = (
        "The paper's design rules (`ppr.design.controller`): u_PL = 2 u_m, E_I the largest whole "
        "number of sensor counts below the smaller presliding range, E_II half a count, "
        "S_r = u_m / (F_s T_r) with T_r = 0.2 s, V_s = 0.05 mm/s from Sec. 3.2, K_p = 1 V/mm; "
        "u_m is the mean of the two identified breakaway commands.\n\n"
        "From the identified paper preset:\n\n" + preset.design_table() + "\n\n"
        "From the identified elasto-plastic table:\n\n" + ep.design_table()
    )
    def matches(s: IdentificationStudy) -> bool:
        c = s.design.controller
        return (abs(c.pulse_error_limit - 3e-3) < 1e-12 and abs(c.target_tolerance - 0.5e-3) < 1e-12
                and abs(c.pulse_level / 0.1 - 1) <= 0.1 and abs(c.ramp_slope / 1e-3 - 1) <= 0.1)

    claims = (Claim("the design rules give Table 2 (Secs. 3.4-3.6, Eq. 28)", "-", "Table 2",
                    "E_I {:.0f} um, u_PL {:.1f} mV".format(preset.design.controller.pulse_error_limit * 1e3,
                                                          preset.design.controller.pulse_level * 1e3),
                    matches(preset), "E_I, E_II equal; u_PL, S_r within 10 %",
                    "from the LuGre preset's low T_s and K_s; elasto-plastic: "
                    + ("matches" if matches(ep) else "differs")),)
    return Section("design", "Design of the PPR parameters (Secs. 3.4-3.6, Table 2)", body,
                   data={s.label: {k: getattr(s.design.controller, k) for k in
                                   ("stick_velocity", "kp", "pulse_error_limit", "target_tolerance",
                                    "pulse_level", "ramp_slope")} for s in pair},
                   claims=claims)
