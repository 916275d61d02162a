"""Tunes the defaults of ``ppr.pid_compensators`` on Table 1 and prints the search.

    PYTHONPATH=python python benches/tune_pid_compensators.py [anti_hunt] [observer] [dither]

Every candidate runs the paper's six steps (+-0.05, 0.1, 0.2 mm from rest) on
``ppr.Plant.paper()`` for 2 s at 250 Hz and is ranked by the criterion of the paper's PID search
(``ppr.experiments.pid_search.CRITERION``): the worst settling time to 1 um over the six steps
(a candidate that leaves a step unsettled ranks below every one that settles them all, by how
many it settles), then the mean settling time, then the worst overshoot. Hunting is measured on
4 s runs of the same steps after t = 1 s: the peak-to-peak true position (um) and the number of
reversals of the measured position.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import sys
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

import ppr
from ppr.experiments.common import COUNT, STEPS, parallel_map
from ppr.experiments.pid_search import KD, KI, KP, Candidate

DURATION = 2.0
HUNT_DURATION = 4.0
HUNT_FROM = 1.0


@dataclass(frozen=True)
class Score:
    """One candidate on the six steps, with the scores of the paper's PID search."""

    controller: Any
    scores: Candidate

    @property
    def worst(self) -> float:
        return self.scores.worst_settling

    @property
    def mean(self) -> float:
        return self.scores.mean_settling


def score(plant: ppr.Plant, candidates: Sequence[Any], steps: Sequence[float] = STEPS) -> list[Score]:
    """Every candidate on every step, ranked best first."""
    jobs = [(c, s) for c in candidates for s in steps]

    def run(job):
        c, s = job
        m = ppr.simulate(plant, c, reference=s, duration=DURATION).step_metrics(COUNT)
        return m.settling_time, m.overshoot

    out = parallel_map(run, jobs)
    n = len(steps)
    scores = []
    for i, c in enumerate(candidates):
        chunk = out[i * n:(i + 1) * n]
        gains = (c.kp, getattr(c, "ki", 0.0), getattr(c, "kd", 0.0))  # PPR has kp only
        scores.append(Score(c, Candidate(*gains, settling_times=tuple(t for t, _ in chunk),
                                         overshoots=tuple(o for _, o in chunk))))
    return sorted(scores, key=lambda s: s.scores.key())


def hunting(plant: ppr.Plant, controller: Any, step: float) -> tuple[float, int]:
    """``(peak-to-peak true position after 1 s in um, reversals of the measured position)``
    of a 4 s run of ``step``."""
    r = ppr.simulate(plant, controller, reference=step, duration=HUNT_DURATION)
    late = np.asarray(r.time) >= HUNT_FROM
    y = np.asarray(r.position)[late]
    moves = np.diff(np.asarray(r.measured)[late])
    signs = np.sign(moves[moves != 0])
    return 1e3 * float(y.max() - y.min()), int(np.sum(signs[1:] != signs[:-1]))


def describe(s: Score) -> str:
    return (f"settled {s.scores.settled}/6, worst {s.worst:.3f} s, mean {s.mean:.3f} s, "
            f"worst overshoot {s.scores.worst_overshoot:.1f} %")


def show(ranked: Sequence[Score], fields: Sequence[str], top: int = 10) -> None:
    """The best ``top`` candidates, their ``fields`` and scores."""
    for n, s in enumerate(ranked[:top]):
        values = " ".join(f"{f} {getattr(s.controller, f):g}" if isinstance(getattr(s.controller, f), float)
                          else f"{f} {getattr(s.controller, f)}" for f in fields)
        print(f"  {n + 1:>2}. {values}: {describe(s)}")


def hunting_table(plant: ppr.Plant, rows: Sequence[tuple[str, Any]]) -> None:
    print(f"  hunting after {HUNT_FROM:g} s of {HUNT_DURATION:g} s runs: p2p um / reversals, per step "
          + " ".join(f"{s:+g}" for s in STEPS))
    for name, c in rows:
        cells = [hunting(plant, c, s) for s in STEPS]
        print(f"  {name:<44} " + "  ".join(f"{a:.2f}/{n}" for a, n in cells)
              + f"   total reversals {sum(n for _, n in cells)}")


def anti_hunt(plant: ppr.Plant) -> None:
    print("== AntiHuntPID: the paper's 80 PID gains x reset x integral clamp ==")
    resets = ("never", "velocity_reversal", "error_crossing")
    limits = (math.inf, 0.1, 0.05)
    print(f"grid: kp {KP} x ki {KI} x kd {KD} x reset {resets} x integral_limit {limits} V; "
          "integration_band 0 (any band below one 1 um count acts only at e = 0, one of a count "
          "or more leaves a 1 um error)")
    candidates = [ppr.AntiHuntPID(kp=p, ki=i, kd=d, reset=r, integral_limit=lim)
                  for p, i, d in itertools.product(KP, KI, KD) for r in resets for lim in limits]
    ranked = score(plant, candidates)
    show(ranked, ("kp", "ki", "kd", "reset", "integral_limit"))
    best = ranked[0].controller
    plain = [s for s in ranked if s.controller.reset == "never" and math.isinf(s.controller.integral_limit)]
    paper = next(s for s in ranked if (s.controller.kp, s.controller.ki, s.controller.kd) == (1.0, 10.0, 0.003)
                 and s.controller.reset == "never" and math.isinf(s.controller.integral_limit))
    same_gains = next(s for s in plain if (s.controller.kp, s.controller.ki, s.controller.kd)
                      == (best.kp, best.ki, best.kd))
    print(f"chosen: {best}")
    print(f"  chosen:                       {describe(ranked[0])}")
    print(f"  plain PID, same gains:        {describe(same_gains)}")
    print(f"  best plain PID {plain[0].controller.kp:g}/{plain[0].controller.ki:g}/{plain[0].controller.kd:g}: "
          f"{describe(plain[0])}")
    print(f"  paper's PID (1, 10, 0.003):   {describe(paper)}")
    for band in (0.5e-3, 1e-3):
        banded = dataclasses.replace(best, integration_band=band)
        print(f"  chosen with integration_band {1e3 * band:g} um: {describe(score(plant, [banded])[0])}")
    rows = [("paper's PID (1, 10, 0.003)", ppr.PID.paper())]
    for r in resets[1:]:
        rows.append((f"paper's gains, reset {r}", ppr.AntiHuntPID(kp=1.0, ki=10.0, kd=0.003, reset=r)))
    rows.append((f"plain PID {best.kp:g}/{best.ki:g}/{best.kd:g}", ppr.PID(kp=best.kp, ki=best.ki, kd=best.kd)))
    rows.append(("chosen", best))
    hunting_table(plant, rows)


def final_errors(plant: ppr.Plant, controller: Any) -> list[float]:
    """``|e|`` at the end of the 2 s run of each step, um."""
    return [1e3 * abs(ppr.simulate(plant, controller, reference=s, duration=DURATION).step_metrics(COUNT).final_error)
            for s in STEPS]


def observer(plant: ppr.Plant) -> None:
    print("== LuGreObserverPID: PD/PID gains x observer gain x velocity filter ==")
    kps, kis, kds = (0.5, 1.0, 2.0, 3.0), (0.0, 5.0, 10.0), (0.0, 0.003, 0.01)
    gains, taus = (0.0, 0.3, 1.0, 3.0, 10.0, 30.0), (0.0, 0.02)
    print(f"grid: kp {kps} x ki {kis} x kd {kds} x observer_gain {gains} 1/s x "
          f"velocity_time_constant {taus} s; nominal model LuGre.paper(), Table 1 constants")
    candidates = [ppr.LuGreObserverPID(kp=p, ki=i, kd=d, observer_gain=k, velocity_time_constant=t)
                  for p, i, d, k, t in itertools.product(kps, kis, kds, gains, taus)]
    ranked = score(plant, candidates)
    show(ranked, ("kp", "ki", "kd", "observer_gain", "velocity_time_constant"))
    best = ranked[0].controller
    print(f"chosen: {best}")
    print(f"  chosen: {describe(ranked[0])}")
    pd = [s for s in ranked if s.controller.ki == 0.0]
    print(f"  best PD + observer (ki = 0): kp {pd[0].controller.kp:g} kd {pd[0].controller.kd:g} "
          f"k {pd[0].controller.observer_gain:g} tau {pd[0].controller.velocity_time_constant:g}: {describe(pd[0])}")
    e_n, e_p = ppr.analysis.steady_state_error_band(plant, kp=1.0)
    print(f"P-control stall band (Eq. 11, kp 1): e_n {1e3 * e_n:.1f} um, e_p {1e3 * e_p:.1f} um")
    fine = dataclasses.replace(plant, sensor=ppr.Sensor(resolution=1e-6, noise_std=0.0))
    rows = [("P, kp 1", ppr.PID(kp=1.0)),
            ("P + feed-forward, k 0", ppr.LuGreObserverPID(kp=1.0)),
            ("P + observer k 1", ppr.LuGreObserverPID(kp=1.0, observer_gain=1.0)),
            ("P + observer k 3", ppr.LuGreObserverPID(kp=1.0, observer_gain=3.0)),
            ("chosen", best)]
    print("final |e| after 2 s, um, per step " + " ".join(f"{s:+g}" for s in STEPS)
          + "; with the 1 um sensor, then with a 1 nm sensor (the quantised velocity's share)")
    for name, c in rows:
        coarse, smooth = final_errors(plant, c), final_errors(fine, c)
        print(f"  {name:<26} 1 um: " + " ".join(f"{e:5.2f}" for e in coarse)
              + "   1 nm: " + " ".join(f"{e:5.2f}" for e in smooth))
    s_fine = score(fine, [best])[0]
    print(f"  chosen with a 1 nm sensor: {describe(s_fine)}")
    observer_mismatch(plant, best)


def observer_mismatch(plant: ppr.Plant, best: Any) -> None:
    """``best`` (nominal model LuGre.paper()) on tables whose friction is not its model."""
    print("the chosen one against a table whose friction differs from its nominal model "
          "(PPR.paper() on the same table for comparison):")
    f = plant.friction
    tables = []
    for scale in (0.8, 0.9, 1.1, 1.2):
        levels = {n: scale * getattr(f, n) for n in ("coulomb_forward", "coulomb_backward",
                                                     "static_forward", "static_backward")}
        tables.append((f"levels T_c, T_s x {scale:g}", dataclasses.replace(f, **levels)))
    tables.append(("stiffness K_s x 2", dataclasses.replace(f, stiffness_forward=2 * f.stiffness_forward,
                                                            stiffness_backward=2 * f.stiffness_backward)))
    tables += [("elasto-plastic friction", ppr.ElastoPlastic.paper()), ("GMS friction", ppr.GMS.paper())]
    others = [(name, dataclasses.replace(plant, friction=friction)) for name, friction in tables]
    noisy = ppr.Sensor(resolution=plant.sensor.resolution, noise_std=1e-3)
    others.append(("sensor noise 1 um std (seed 0)", dataclasses.replace(plant, sensor=noisy)))
    for name, other in others:
        print(f"  {name}: {describe(score(other, [best])[0])}; "
              f"PPR: {describe(score(other, [ppr.PPR.paper()])[0])}")


def shaking(plant: ppr.Plant, controller: Any, step: float) -> tuple[float, float, float, float]:
    """Over the last 0.5 s of a 2 s run of ``step`` (0: at rest on target): peak-to-peak true
    position (um), peak-to-peak reading (um), RMS voltage (V), RMS current (A)."""
    r = ppr.simulate(plant, controller, reference=step, duration=DURATION)
    late = r.time >= DURATION - 0.5
    rms = lambda x: float(np.sqrt(np.mean(np.square(x[late]))))  # noqa: E731
    return (1e3 * float(np.ptp(r.position[late])), 1e3 * float(np.ptp(r.measured[late])),
            rms(r.control), rms(r.current))


def dither(plant: ppr.Plant) -> None:
    print("== DitherPID: dither amplitude x frequency x wave on two PIDs ==")
    pids = ((1.0, 10.0, 0.003), (3.0, 20.0, 0.005))
    amplitudes, frequencies, waves = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2), (10.0, 25.0, 62.5, 125.0), ("square", "sine")
    print(f"grid: PID (kp, ki, kd) {pids} (the paper's and the best of the paper's grid on the "
          f"simulated table) x amplitude {amplitudes} V x frequency {frequencies} Hz x wave {waves} "
          "(the sine at 125 Hz = sample_rate / 2 reads 0 at every sample)")
    candidates = [ppr.DitherPID(kp=p, ki=i, kd=d, dither_amplitude=a, dither_frequency=f, dither_wave=w)
                  for (p, i, d), a, f, w in itertools.product(pids, amplitudes, frequencies, waves)]
    ranked = score(plant, candidates)
    show(ranked, ("kp", "ki", "kd", "dither_amplitude", "dither_frequency", "dither_wave"))
    dithered = [s for s in ranked if s.controller.dither_amplitude > 0.0
                and not (s.controller.dither_wave == "sine" and s.controller.dither_frequency == 125.0)]
    best = dithered[0].controller
    plain = next(s for s in ranked if s.controller.dither_amplitude == 0.0
                 and (s.controller.kp, s.controller.ki, s.controller.kd) == (best.kp, best.ki, best.kd))
    print(f"chosen (the best with a dither that reaches the plant): {best}")
    print(f"  chosen:                 {describe(dithered[0])}")
    print(f"  same PID, no dither:    {describe(plain)}")
    paper = [s for s in dithered if (s.controller.kp, s.controller.ki, s.controller.kd) == pids[0]]
    print(f"  best dither on the paper's PID: A {paper[0].controller.dither_amplitude:g} V, "
          f"f {paper[0].controller.dither_frequency:g} Hz, {paper[0].controller.dither_wave}: {describe(paper[0])}")
    print("why not: over the last 0.5 s of 2 s runs, at rest on target (reference 0) and after the "
          "+0.1 mm step: p2p position um / p2p reading um / RMS voltage V / RMS current A; "
          f"then the winding's Joule heat at rest, R i_rms^2 (R = {plant.resistance} ohm)")
    base = dataclasses.replace(best, dither_amplitude=0.0)
    for a in amplitudes:
        c = dataclasses.replace(base, dither_amplitude=a)
        rest, step = shaking(plant, c, 0.0), shaking(plant, c, 0.1)
        w = describe(score(plant, [c])[0])
        print(f"  A {a:<5g} V: rest {rest[0]:6.2f} / {rest[1]:4.0f} / {rest[2]:.4f} / {rest[3]:.4f}   "
              f"step {step[0]:6.2f} / {step[1]:4.0f} / {step[2]:.4f} / {step[3]:.4f}   "
              f"heat {plant.resistance * rest[3] ** 2:5.2f} W   {w}")


def main(argv: Sequence[str]) -> None:
    plant = ppr.Plant.paper()
    which = list(argv) or ["anti_hunt"]
    table = {"anti_hunt": anti_hunt, "observer": observer, "dither": dither}
    for name in which:
        table[name](plant)


if __name__ == "__main__":
    main(sys.argv[1:])
