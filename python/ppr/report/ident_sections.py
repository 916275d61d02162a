"""Report sections of identification, presliding and design (Sec. 2, Figs. 3-4 and 12, Table 2)."""

from __future__ import annotations

from pathlib import Path

from ..experiments.identification import IdentificationStudy, elastoplastic, identification_study
from ..fidelity.claims import by_id
from ..fidelity.evidence import Evidence, loading_of
from ..formatting import fmt, markdown_table
from ..plant import Plant
from .claims_table import Claim, from_spec
from .section import Figure, Section

#: The issue's recovery tolerances: J, D, T_c, T_s within 5 %, K_s within 10 %.
TOLERANCE = {"inertia": 5.0, "damping": 5.0, "coulomb": 5.0, "static": 5.0, "stiffness": 10.0}


def studies(plant: Plant) -> tuple[IdentificationStudy, IdentificationStudy]:
    """The identification of ``plant`` and of the same contact with elasto-plastic friction."""
    model = type(plant.friction).__name__ if plant.friction is not None else "no friction"
    return (identification_study(plant, f"this run ({model})"),
            identification_study(elastoplastic(plant), "elasto-plastic"))


#: Why a friction model's identification misses (only the run model's is ever named).
_WHY_MODEL = {
    ("LuGre", "static"): ("LuGre has no true stiction: its bristles creep under any load, and the "
                          "slow ramp sets the table sliding below T_s"),
    ("LuGre", "stiffness"): ("LuGre presliding is no linear spring (tangent stiffness "
                             "sigma0 (1 - T_f / g)), so Eq. (24) reads K_s low"),
    ("GMS", "stiffness"): ("the spread of the elements' break-away deflections makes the virgin "
                           "presliding curve concave: Eq. (24), fitted below T_c, reads its stiffness "
                           "there, not its secant to T_s"),
}


def _model(study: IdentificationStudy) -> str:
    f = study.plant.friction
    return type(f).__name__ if f is not None else "no friction"


def _errors(study: IdentificationStudy, prefix: str, reference: str = "table1") -> list[float]:
    """Identified against Table 1 as printed (``reference="table1"``, ``Plant.paper()``) or
    against the simulated plant's own values (``"own"``), percent."""
    truth = Plant.paper() if reference == "table1" else study.plant
    ref = IdentificationStudy(study.label, truth, study.identified, {}, study.design).truth()
    return [100 * (getattr(study.identified, k) - v) / v for k, v in ref.items() if k.startswith(prefix)]


def _recovered(study: IdentificationStudy, prefix: str, reference: str = "table1") -> bool:
    return all(abs(e) <= TOLERANCE[prefix] for e in _errors(study, prefix, reference))


def _why(study: IdentificationStudy, quantity: str) -> str:
    return _WHY_MODEL.get((_model(study), quantity), "")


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
        f"The plant of this run ({_model(preset)}; 'true' is its own value):\n\n" + preset.table() + "\n\n"
        "The same contact with elasto-plastic friction (true stiction):\n\n" + ep.table() + "\n\n"
        f"The claims are judged against Table 1 as printed (the paper's numbers). On the "
        f"{_model(preset)} plant run here the breakaway of Eq. (5) reads T_s "
        + " / ".join(f"{e:+.1f} %" for e in _errors(preset, "static")) + " from Table 1"
        + (f" ({_why(preset, 'static')})" if _why(preset, "static") else "") + "; with elasto-plastic friction "
        "(the same contact with true stiction) " + " / ".join(f"{e:+.1f} %" for e in _errors(ep, "static"))
        + "."
    )
    t1 = Plant.paper().friction
    statics = (preset.identified.static_forward, preset.identified.static_backward)
    claims = (
        Claim("J and D identified from open-loop steps (Sec. 2, Eqs. 2-3, Figs. 3-4)", "%",
              "Table 1's J, D", max(abs(e) for e in _errors(preset, "inertia") + _errors(preset, "damping")),
              _recovered(preset, "inertia") and _recovered(preset, "damping"),
              "reference: Table 1 as printed; largest error of J, D (both directions) within 5 %",
              f"{_model(preset)} (this run)"),
        Claim("T_s from the breakaway command (Eq. 5)", "N m",
              f"{t1.static_forward:g} / {t1.static_backward:g} (Table 1)",
              f"{statics[0]:.3f} / {statics[1]:.3f}", _recovered(preset, "static"),
              "reference: Table 1 as printed; both within 5 %",
              f"{_model(preset)} (this run): " + " / ".join(f"{e:+.1f} %" for e in _errors(preset, "static"))
              + (f"; {_why(preset, 'static')}" if not _recovered(preset, "static") and _why(preset, "static") else "")),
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
    c6 = by_id("C6")  # decided on the very runs of the table and of Fig. 12
    c6_value = c6.decide(Evidence(substep=preset.logs["presliding_forward"].substep, loading=tuple(
        loading_of(preset.logs[f"presliding_{side}"], preset.plant, d) for side, d in (("forward", 1), ("backward", -1)))))
    t1 = Plant.paper().friction
    model = _model(preset)
    body = (
        "A 2 um/s position ramp under P control (Kp = 3 V/mm) loads the contact at about "
        "0.063 N m/s. The presliding range is read at the friction peak of the first breakaway "
        "(claim C6's definition, on the same runs: the table, Fig. 12 and C6 in the claims table "
        "give one number); where the friction never drops (a contact that creeps, as LuGre's "
        "does) that is the largest friction of the run, which lasts 1.5 T_s over the loading "
        "rate plus 2 s. K_s by Eq. (24) from the slope of displacement against command "
        "below T_c, judged against Table 1's printed 72 / 79 N m/rad.\n\n"
        + markdown_table(["friction", "range forward [um]", "range backward [um]",
                          "K_s forward [N m/rad]", "K_s backward [N m/rad]"], rows)
    )
    ks = (preset.identified.stiffness_forward, preset.identified.stiffness_backward)
    claims = (
        from_spec(c6, c6_value, model),
        Claim("K_s by Eq. (24) (Sec. 3.5.1, Table 1)", "N m/rad",
              f"{t1.stiffness_forward:g} / {t1.stiffness_backward:g}", f"{ks[0]:.1f} / {ks[1]:.1f}",
              _recovered(preset, "stiffness"),
              "reference: the paper's K_s (Table 1 as printed); both within 10 %",
              f"{model} (this run): " + " / ".join(f"{e:+.1f} %" for e in _errors(preset, "stiffness"))
              + " from the paper's; the simulated plant's own K_s "
              + " / ".join(f"{v:g}" for v in _truth(preset, "stiffness")) + " N m/rad"
              + (f"; {_why(preset, 'stiffness')}" if not _recovered(preset, "stiffness") and _why(preset, "stiffness") else "")),
    )
    return Section("presliding", "Presliding displacement (Fig. 12, Eq. 24)", body,
                   (Figure("fig12_presliding.png", "Fig. 12 (simulated): presliding, paper preset"),
                    Figure("fig12_presliding_elastoplastic.png", "Fig. 12 (simulated): presliding, elasto-plastic")),
                   data={"ranges_mm": {s.label: list(s.presliding_at_peak()) for s in pair},
                         "stiffness": {s.label: [s.identified.stiffness_forward, s.identified.stiffness_backward]
                                       for s in pair}},
                   claims=claims)


def _truth(study: IdentificationStudy, prefix: str) -> list[float]:
    return [v for k, v in study.truth().items() if k.startswith(prefix)]


def design_section(pair: tuple[IdentificationStudy, IdentificationStudy]) -> Section:
    """Secs. 3.4-3.6, Eq. 28, Table 2, from the identified quantities."""
    preset, ep = pair
    def matches(s: IdentificationStudy) -> bool:
        c = s.design.controller
        return (abs(c.pulse_error_limit - 3e-3) < 1e-12 and abs(c.target_tolerance - 0.5e-3) < 1e-12
                and abs(c.pulse_level / 0.1 - 1) <= 0.1 and abs(c.ramp_slope / 1e-3 - 1) <= 0.1)

    def pulse_error_rule(s: IdentificationStudy) -> str:
        d = s.design
        return (f"G_r T_s / K_s = {d.presliding_ranges[0] * 1e3:.2f} / {d.presliding_ranges[1] * 1e3:.2f} um, "
                f"so E_I = {d.pulse_error_counts} x {d.sensor_resolution * 1e3:g} um = "
                f"{d.controller.pulse_error_limit * 1e3:g} um")

    body = (
        "The paper's design rules (`ppr.design.controller`): u_PL = 2 u_m, E_I the largest whole "
        "number of sensor counts strictly below the smaller presliding range at break-away, "
        "G_r T_s / K_s (Eq. 24 at u_r = u_m, from the identified T_s and K_s; not the range read "
        "at the friction peak in the presliding section), E_II half a count, "
        "S_r = u_m / (F_s T_r) with T_r = 0.2 s, V_s = 0.05 mm/s from Sec. 3.2, K_p = 1 V/mm; "
        "u_m is the mean of the two identified breakaway commands.\n\n"
        f"From the identified plant of this run ({pulse_error_rule(preset)}):\n\n" + preset.design_table() + "\n\n"
        f"From the identified elasto-plastic table ({pulse_error_rule(ep)}):\n\n" + ep.design_table() + "\n\n"
        f"Elasto-plastic friction {'matches' if matches(ep) else 'does not match'} Table 2."
    )
    claims = (Claim("the design rules give Table 2 (Secs. 3.4-3.6, Eq. 28)", "-", "Table 2",
                    "E_I {:.0f} um, u_PL {:.1f} mV".format(preset.design.controller.pulse_error_limit * 1e3,
                                                          preset.design.controller.pulse_level * 1e3),
                    matches(preset), "reference: Table 2 as printed; E_I, E_II equal; u_PL, S_r within 10 %",
                    f"{_model(preset)} (this run): designed from its identified u_m and presliding "
                    f"range at break-away ({pulse_error_rule(preset)}; the tables below)"),)
    return Section("design", "Design of the PPR parameters (Secs. 3.4-3.6, Table 2)", body,
                   data={s.label: {**{k: getattr(s.design.controller, k) for k in
                                      ("stick_velocity", "kp", "pulse_error_limit", "target_tolerance",
                                       "pulse_level", "ramp_slope")},
                                   "presliding_ranges_at_breakaway_mm": list(s.design.presliding_ranges)}
                         for s in pair},
                   claims=claims)
