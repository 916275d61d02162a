"""Report sections of the closed-loop experiments (Secs. 3.2-4, Figs. 6, 8, 14-16)."""

from __future__ import annotations

import math
from pathlib import Path

from .. import analysis
from ..controllers import PID, PPR
from ..experiments.common import STEPS, step_runs
from ..formatting import fmt, markdown_table, settling_text
from ..experiments.phase_plane import plot_phase_plane
from ..experiments.pid_search import CRITERION, PAPER_CHOICE, pid_search
from ..experiments.robustness import LOAD, robustness
from ..experiments.slips import DEFINITION, slip_study
from ..experiments.steps import StepComparison
from ..experiments.stick_velocity import stick_velocity
from ..plant import Plant
from ..fidelity.claims import by_id, evaluate
from ..fidelity.evidence import Evidence, step_rows
from .claims_table import Claim, from_spec, within
from .section import Figure, Section

#: The paper's own arithmetic differs from its Table 1 by up to 2 % (it prints 9.15 Hz and
#: 1.12 s where Table 1 gives 9.12 Hz and 1.14 s): the tolerance of the analysis claims.
ANALYSIS_TOLERANCE = 0.02


def analysis_section(plant: Plant) -> Section:
    """Eqs. (5), (8)-(12), (24), (27) for the plant, and P control stalling in the band."""
    modes = analysis.p_loop(plant, 1.0)
    e_n, e_p = analysis.steady_state_error_band(plant, 1.0)
    u_f, u_b = analysis.breakaway_voltage(plant)
    tau = analysis.stick_time_constant(plant, 10.0)
    runs = step_runs(plant, PID(kp=1.0), STEPS)
    stalls = [float(step - r.position[-1]) for step, r in zip(STEPS, runs)]
    inside = sum(e_n <= e <= e_p for e in stalls)
    tol = f"within {ANALYSIS_TOLERANCE:.0%} (the paper's own rounding)"
    claims = (
        Claim("natural frequency of the P loop, Kp = 1 (Eq. 9)", "Hz", "9.15", modes.natural_frequency,
              within(modes.natural_frequency, 9.15, ANALYSIS_TOLERANCE), tol),
        Claim("damping ratio forward (Eq. 9)", "-", "0.84", modes.damping_forward,
              within(modes.damping_forward, 0.84, ANALYSIS_TOLERANCE), tol),
        Claim("damping ratio backward (Eq. 9)", "-", "0.69", modes.damping_backward,
              within(modes.damping_backward, 0.69, ANALYSIS_TOLERANCE), tol),
        Claim("P-control error band, lower e_n (Eq. 12)", "um", "-64", e_n * 1e3,
              within(e_n * 1e3, -64.0, ANALYSIS_TOLERANCE), tol),
        Claim("P-control error band, upper e_p (Eq. 12)", "um", "42", e_p * 1e3,
              within(e_p * 1e3, 42.0, ANALYSIS_TOLERANCE), tol),
        Claim("P control (Kp = 1) stalls inside the band (Eq. 11)", "steps", "all",
              f"{inside} of {len(STEPS)}", inside == len(STEPS), "every final error in [e_n, e_p]"),
        Claim("integrator time constant in the stuck state, Ki = 10 (Eq. 27)", "s", "1.12", tau,
              within(tau, 1.12, ANALYSIS_TOLERANCE), tol),
        Claim("breakaway command u_m (Sec. 3.4, from Eq. 5)", "V", "about 0.05",
              f"{u_f:.4f} / {u_b:.4f}", abs(0.5 * (u_f + u_b) - 0.05) <= 0.01,
              "mean of forward / backward within 0.01 V of 0.05 V"),
    )
    body = (
        "The paper's closed-form results (Secs. 2-3), computed from the simulated plant "
        "(Table 1), and P control (Kp = 1 V/mm) run on the six steps: it stalls where static "
        "friction balances the proportional command.\n\n"
        + markdown_table(["step [mm]", "P-control final error [um]", "inside [e_n, e_p]"],
                         [(f"{s:+.2f}", fmt(e, 1, 1e3), "yes" if e_n <= e <= e_p else "no")
                          for s, e in zip(STEPS, stalls)])
    )
    data = {"natural_frequency_hz": modes.natural_frequency, "damping_forward": modes.damping_forward,
            "damping_backward": modes.damping_backward, "error_band_mm": [e_n, e_p],
            "breakaway_voltage_v": [u_f, u_b], "stick_time_constant_s": tau,
            "p_control_final_errors_mm": dict(zip(map(str, STEPS), stalls))}
    return Section("analysis", "Analysis of the plant (Secs. 2-3, Eqs. 5, 8-12, 27)", body,
                   data=data, claims=claims)


def stick_velocity_section(plant: Plant, folder: Path) -> Section:
    """Sec. 3.2, Fig. 8."""
    s = stick_velocity(plant)
    s.plot(folder / "fig08_stick_velocity.png")
    d = s.to_json()
    body = (
        "A PI controller (Kp = 1, Ki = 5) tracks a +-0.05 mm triangle at 0.1 mm/s; the "
        "first-difference velocity of Eq. (6) is read while the table is stuck (true speed "
        f"below 1e-3 rad/s, {d['stuck_fraction']:.0%} of the samples). With the 1 um sensor at "
        f"250 Hz the estimate is quantised in steps of {d['count_step_mm_s']:.2f} mm/s: while "
        f"stuck it stays within +-{d['stuck_band_mm_s']:.2f} mm/s, and the smallest non-zero "
        f"reading is {d['moving_minimum_mm_s']:.2f} mm/s. Any V_s between the two separates "
        "sticking from motion, the paper's 0.05 mm/s among them. The paper's Fig. 8 shows a "
        "continuous +-0.05 mm/s band while sticking, which a 1 um / 4 ms first difference cannot "
        "produce: its sensor must have resolved finer than 1 um (or been filtered); the "
        "simulation keeps the stated 1 um."
    )
    claims = (Claim("velocity estimate while sticking stays within V_s (Sec. 3.2, Fig. 8)", "mm/s",
                    "+-0.05", d["stuck_band_mm_s"], d["stuck_band_mm_s"] <= 0.05,
                    "largest |estimate| while the true speed is ~0"),)
    return Section("stick_velocity", "Determination of V_s (Sec. 3.2, Fig. 8)", body,
                   (Figure("fig08_stick_velocity.png", "Fig. 8 (simulated): PI tracking test"),),
                   data=d, claims=claims)


def model_name(plant: Plant) -> str:
    """The friction model of ``plant`` as the notes name it (its class name)."""
    return type(plant.friction).__name__ if plant.friction is not None else "no friction"


def step_evidence(c: StepComparison) -> Evidence:
    """The evidence of C1-C5 from the Figs. 14-15 runs (the protocol of
    ``ppr.fidelity.evidence.gather``: the same durations, sub-step and settling band)."""
    return Evidence(substep=c.ppr[0].substep, ppr=step_rows(c.steps, c.metrics("ppr")),
                    pid=step_rows(c.steps, c.metrics("pid")))


def steps_section(plant: Plant, folder: Path, comparison: StepComparison) -> Section:
    """Figs. 14-15 and the pointing claims: C1-C5 (``ppr.fidelity.claims``) on these runs, and
    the final accuracy."""
    c = comparison
    c.plot_positions(folder / "fig14_steps.png")
    c.plot_controls(folder / "fig15_control.png")
    ppr_final = max(abs(m.final_error) for m in c.metrics("ppr")) * 1e3
    specs = [by_id(k) for k in ("C1", "C2", "C3", "C4", "C5")]
    values = evaluate(step_evidence(c), specs)
    model = model_name(plant)
    rows = [from_spec(spec, values[spec.id], model) for spec in specs]
    claims = (
        *rows[:2],
        Claim("PPR accuracy up to 1 um (Sec. 5)", "um", "1", ppr_final, ppr_final <= 1.0,
              "largest |final error| over the six steps at the end of the run"),
        *rows[2:],
    )
    durations = [float(r.time[-1]) for r in (c.ppr[0], c.pid[0])]
    body = (
        "Steps of 0.05, 0.1 and 0.2 mm in both directions from rest, PPR with Table 2 against "
        "the paper's best PID (Kp = 1, Ki = 10, Kd = 0.003, derivative on the measurement); "
        f"runs of {' and '.join(f'{d:g} s' for d in durations)} (PPR, PID). Settling: the first "
        "time from which the true position stays within 1 um of the target to the end of the run "
        "('never' when it does not settle within the run). These runs are the evidence of the "
        "claims C1-C5, decided as in the fidelity section. Pulse widths count consecutive "
        "region-I samples (4 ms each): the variable-width pulses of Sec. 3.4.\n\n" + c.table()
    )
    data = {"rows": c.rows(), "claims": {spec.id: values[spec.id].detail for spec in specs}}
    return Section("step_responses", "Step responses, PPR against PID (Figs. 14-15)", body,
                   (Figure("fig14_steps.png", "Fig. 14 (simulated): responses to input steps"),
                    Figure("fig15_control.png", "Fig. 15 (simulated): control efforts, PPR regions shaded")),
                   data=data, claims=claims)


def pid_search_section(plant: Plant, folder: Path, quick: bool) -> Section:
    """Sec. 4: the 80 candidates."""
    steps = (0.1, -0.1) if quick else STEPS
    search = pid_search(plant, steps=steps)
    search.plot(folder / "pid_search.png")
    rank = search.rank_of(PAPER_CHOICE)
    best = search.ranking[0]
    body = (
        CRITERION + "\n\n"
        + (f"Quick run: steps {steps} only.\n\n" if quick else "")
        + f"Best: Kp = {best.kp:g}, Ki = {best.ki:g}, Kd = {best.kd:g}; the paper's "
        f"(1, 10, 0.003) ranks {rank} of {len(search.ranking)}.\n\n" + search.table()
    )
    claims = (Claim("(1, 10, 0.003) is the best of the 80 PID candidates (Sec. 4)", "rank", "1", f"{rank}",
                    rank == 1, "rank under the worst-settling criterion above",
                    f"{model_name(plant)} (this run): best ({best.kp:g}, {best.ki:g}, {best.kd:g}) settles "
                    f"{best.settled} of {len(steps)} steps, worst {settling_text(best.worst_settling)}, "
                    f"worst overshoot {best.worst_overshoot:.1f} %"),)
    return Section("pid_search", "The PID search (Sec. 4)", body,
                   (Figure("pid_search.png", "The 80-candidate PID search, worst settling time"),),
                   data={"steps_mm": list(steps), "paper_rank": rank, "candidates": search.to_json()},
                   claims=claims)


def robustness_section(plant: Plant, folder: Path) -> Section:
    """Fig. 16."""
    r = robustness(plant)
    r.plot(folder / "fig16_robustness.png")
    rows = r.rows()
    loaded = [x for x in rows if x["load"] == "loaded"]
    times = [x["settling_time_s"] for x in loaded]
    never = sum(not math.isfinite(t) for t in times)
    worst_t = max(times) if never == 0 else math.nan  # a step that never settles: "never"
    worst_o = max(x["overshoot_um"] for x in loaded)
    late = sum(math.isfinite(t) and t > 0.5 for t in times)
    ok = never == 0 and late == 0 and worst_o <= 1.5
    duration = float(r.loaded[0].time[-1])
    body = (
        f"The load raises T_s by {LOAD['static']:.0%}, T_c by {LOAD['coulomb']:.0%} and J and D by "
        f"{LOAD['inertia']:.0%}; the PPR controller is Table 2's, designed for the unloaded table. "
        f"Runs of {duration:g} s; settling to 1 um as in Figs. 14-15 ('never' when a step does "
        "not settle within the run).\n\n" + r.table()
    )
    over = [x for x in loaded if x["overshoot_um"] > 1.5]
    note = (f"{model_name(plant)}, loaded: {len(times) - never} of {len(times)} steps settle"
            + (f" (the slowest at {fmt(max(t for t in times if math.isfinite(t)))} s)" if never < len(times) else "")
            + (f", {never} never settle within the {duration:g} s run" if never else "")
            + (f", {late} settle later than 0.5 s" if late else "")
            + (f"; overshoot above 1.5 um on {len(over)} ("
               + ", ".join(f"{x['step_mm']:+.2f} mm: {x['overshoot_um']:.2f} um" for x in over) + ")"
               if over else ""))
    claims = (Claim("PPR keeps its performance with the 20 kgw load (Fig. 16)", "s, um",
                    "uniform performance",
                    f"worst settling {settling_text(worst_t)}, worst overshoot {worst_o:.2f} um",
                    ok, "loaded: every step settles to 1 um within 0.5 s, overshoot <= 1.5 um; "
                    "the paper's claim, its Fig. 14 thresholds (C1, C2)", note),)
    return Section("robustness", "Robustness to a 20 kgw load (Fig. 16)", body,
                   (Figure("fig16_robustness.png", "Fig. 16 (simulated): loaded table"),),
                   data={"rows": rows, "load": LOAD}, claims=claims)


def slips_section(plant: Plant, comparison: StepComparison) -> Section:
    """Sec. 4: microscopic slips and the second ramp."""
    s = slip_study(plant, comparison.ppr)
    ppr_times = [x.correction_time for x in s.slips]
    worst = max(ppr_times) if ppr_times else math.nan
    body = DEFINITION + "\n\n" + (
        s.table() if s.slips else "No slip occurred on the six steps.")
    claims = (
        Claim("a second ramp corrects a ~1 um slip within 0.2 s (Sec. 4)", "s", "0.2",
              worst if ppr_times else "no slip", bool(ppr_times) and worst <= 0.2,
              "every slip of the six steps corrected within 0.2 s"),
        Claim("PID takes about 5x longer to correct the same error (Sec. 4)", "-", "about 5",
              s.ratio, math.isfinite(s.ratio) and s.ratio >= 2.5,
              "median PID / median PPR correction time at least 2.5 (half the paper's factor)"),
    )
    return Section("slips", "Microscopic slips and the second ramp (Sec. 4)", body,
                   data=s.to_json(), claims=claims)


def phase_plane_section(plant: Plant, folder: Path) -> Section:
    """Fig. 6."""
    from ..simulation import simulate

    run = simulate(plant, PPR.paper(), reference=0.05, duration=1.0)
    plot_phase_plane(run, PPR.paper(), folder / "fig06_phase_plane.png")
    body = ("The regions of Table 2 in the (e, y-dot) plane and the samples of a +0.05 mm PPR "
            "step: P control while moving, pulses while stuck far away, the ramp near the target.")
    return Section("phase_plane", "The phase plane (Fig. 6)", body,
                   (Figure("fig06_phase_plane.png", "Fig. 6 (simulated): PPR regions and a trajectory"),),
                   data={"step_mm": 0.05, "samples": int(run.time.size)})


