"""``ppr.identify`` on simulated logs with known truth (Sec. 2, Eqs. 1-5 and 24 of the paper).

The truth is Table 1, written out here again. The logs are made the way the paper made its
measurements, with ``ppr.simulate``:

* steps (Sec. 2, Fig. 3): open-loop voltage steps of one sign, six levels of 0.25 s, sampled at
  2 kHz, on the paper plant (``ppr.Plant.table1()``: LuGre friction, 1.1 mH inductance).
  Recover ``J``, ``D`` (each direction) and ``T_c`` within 5 %.
* breakaway ramps (Eq. 5): an open-loop voltage ramp from rest at 5 mV/s, 1 kHz, on the
  elasto-plastic friction (``ppr.ElastoPlastic.paper()``). Not LuGre: LuGre has no true
  stiction, its bristles creep under any load, and under a slow torque ramp the LuGre preset
  starts sliding near the Coulomb level, 30-35 % below ``T_s`` (recorded below), so Eq. (5)
  has no rate-independent answer on it. The elasto-plastic model sticks elastically up to
  98 % of ``T_s``. Recover ``T_s`` within 5 %.
* presliding (Fig. 12, Eq. 24): P control ``K_p = 3`` V/mm, a 2 um/s ramp reference, 1 kHz,
  elasto-plastic friction. Not LuGre: Eq. (22) is a linear spring, LuGre's presliding is not
  (its tangent stiffness is ``sigma0 (1 - T_f / g)``, so the secant slope over the presliding
  range is a third lower than ``sigma0``; recorded below). Recover ``K_s`` within 10 %.

Each with the exact sensor, the 1 um sensor, and the 1 um sensor with 0.5 um of Gaussian
noise (seeded). The tolerances are the issue's.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ppr
from ppr import identify

# Table 1 of the paper
J = 2.02e-3  # N m s^2
D = {+1: 50.46e-3, -1: 13.85e-3}  # N m/(rad/s)
T_C = {+1: 0.20, -1: 0.41}  # N m, magnitudes
T_S = {+1: 0.44, -1: 0.67}  # N m
K_S = {+1: 72.0, -1: 79.0}  # N m/rad
K_A, K_T, R = 19.88, 0.278, 0.53
U_M = {s: T_S[s] * R / (K_A * K_T) for s in (1, -1)}  # Eq. (5), V

MOTOR = identify.MotorConstants.paper()
SENSORS = {
    "exact": ppr.Sensor(resolution=0.0, noise_std=0.0),
    "1um": ppr.Sensor(resolution=1e-3, noise_std=0.0),
    "1um+noise": ppr.Sensor(resolution=1e-3, noise_std=0.5e-3),
}
STEP_LEVELS = (0.15, 0.6, 0.3, 1.0, 0.2, 0.8)  # V
STEP_RATE, RAMP_RATE, PRESLIDING_RATE = 2000.0, 1000.0, 1000.0  # Hz
RAMP_SLOPE = 5e-3  # V/s


def step_log(plant: ppr.Plant, direction: int, seed: int = 1, levels=STEP_LEVELS, hold: float = 0.25):
    """Open-loop voltage steps of one sign (Sec. 2)."""
    n = int(round(hold * STEP_RATE))
    u = np.concatenate([np.full(n, direction * level) for level in levels])
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=len(u) / STEP_RATE,
                       sample_rate=STEP_RATE, seed=seed)
    return identify.Log.from_result(run)


def ramp_log(plant: ppr.Plant, direction: int, seed: int = 2):
    """An open-loop voltage ramp from rest to 5 % beyond the true breakaway (Eq. 5)."""
    duration = 1.05 * U_M[direction] / RAMP_SLOPE
    t = np.arange(int(duration * RAMP_RATE)) / RAMP_RATE
    run = ppr.simulate(plant, ppr.OpenLoop(direction * RAMP_SLOPE * t), reference=0.0,
                       duration=duration, sample_rate=RAMP_RATE, seed=seed)
    return identify.Log.from_result(run)


def presliding_log(plant: ppr.Plant, direction: int, seed: int = 3):
    """Fig. 12: P control, K_p = 3 V/mm, reference ramp of 2 um/s."""
    run = ppr.simulate(plant, ppr.PID(kp=3.0), reference=lambda t: direction * 2e-3 * t,
                       duration=10.0 if direction > 0 else 12.0, sample_rate=PRESLIDING_RATE, seed=seed)
    return identify.Log.from_result(run)


def with_sensor(plant: ppr.Plant, sensor: ppr.Sensor, friction=None) -> ppr.Plant:
    return dataclasses.replace(plant, sensor=sensor, friction=friction or plant.friction)


@pytest.fixture(scope="module", params=list(SENSORS))
def identified(request):
    """Table 1 from the six logs, for each sensor; printed against the truth."""
    sensor = SENSORS[request.param]
    lugre = with_sensor(ppr.Plant.table1(), sensor)
    elasto = with_sensor(ppr.Plant.table1(), sensor, ppr.ElastoPlastic.paper())
    start = time.perf_counter()
    logs = dict(
        steps_forward=step_log(lugre, 1), steps_backward=step_log(lugre, -1),
        ramp_forward=ramp_log(elasto, 1), ramp_backward=ramp_log(elasto, -1),
        presliding_forward=presliding_log(elasto, 1), presliding_backward=presliding_log(elasto, -1),
    )
    simulated = time.perf_counter()
    result = identify.table1(MOTOR, **logs)
    fitted = time.perf_counter()
    print(f"\n[{request.param}] simulation {simulated - start:.2f} s, identification "
          f"{fitted - simulated:.2f} s")
    rows = [
        ("J fwd", result.inertia_forward, J), ("J bwd", result.inertia_backward, J),
        ("D fwd", result.damping_forward, D[1]), ("D bwd", result.damping_backward, D[-1]),
        ("T_c fwd", result.coulomb_forward, T_C[1]), ("T_c bwd", result.coulomb_backward, T_C[-1]),
        ("T_s fwd", result.static_forward, T_S[1]), ("T_s bwd", result.static_backward, T_S[-1]),
        ("K_s fwd", result.stiffness_forward, K_S[1]), ("K_s bwd", result.stiffness_backward, K_S[-1]),
    ]
    for name, got, true in rows:
        print(f"  {name:<8} {got:<12.5g} true {true:<10.5g} {100 * (got / true - 1):+6.2f} %")
    for fit in result.steps:
        print(f"  steps {fit.direction:+d}: speed R^2 {fit.quality.r_squared:.4f}, "
              f"{fit.quality.samples} samples, position rms {fit.position_rms * 1e3:.3f} um")
    for fit in result.preslidings:
        print(f"  presliding {fit.direction:+d}: R^2 {fit.quality.r_squared:.3f}, {fit.quality.samples} "
              f"samples to {fit.voltage_range * 1e3:.1f} mV, noise {fit.noise_std * 1e3:.2f} um")
    return request.param, result


def rel(got: float, true: float) -> float:
    return abs(got / true - 1.0)


def test_inertia_and_damping_within_5_percent(identified):
    _, r = identified
    assert rel(r.inertia_forward, J) <= 0.05
    assert rel(r.inertia_backward, J) <= 0.05
    assert rel(r.inertia, J) <= 0.05
    assert rel(r.damping_forward, D[1]) <= 0.05
    assert rel(r.damping_backward, D[-1]) <= 0.05


def test_coulomb_friction_within_5_percent(identified):
    _, r = identified
    assert rel(r.coulomb_forward, T_C[1]) <= 0.05
    assert rel(r.coulomb_backward, T_C[-1]) <= 0.05
    for fit in r.steps:  # Eq. (4) per step and the fit's constant torque agree
        assert len(fit.coulomb_steps) == len(STEP_LEVELS)
        assert rel(fit.coulomb_fit, fit.coulomb) <= 0.02


def test_static_friction_within_5_percent(identified):
    _, r = identified
    assert rel(r.static_forward, T_S[1]) <= 0.05
    assert rel(r.static_backward, T_S[-1]) <= 0.05
    for fit, s in zip(r.breakaways, (1, -1)):
        assert fit.direction == s
        assert fit.voltage_uncertainty <= 0.02 * U_M[s]  # 5 mV/s over the 0.1 s window
        assert fit.quality.r_squared > 0.9999  # the command is the ramp


def test_presliding_stiffness_within_10_percent(identified):
    _, r = identified
    assert rel(r.stiffness_forward, K_S[1]) <= 0.10
    assert rel(r.stiffness_backward, K_S[-1]) <= 0.10


def test_fit_quality_is_reported(identified):
    name, r = identified
    for fit in r.steps:
        q = fit.quality
        assert q.samples == int(round((fit.window[1] - fit.window[0]) * STEP_RATE))
        assert 0.0 < q.nrmse < 0.05
        # the speed of first differences: exact positions give a perfect fit; 1 um counts at
        # 2 kHz add 0.4 mm/s of noise to each difference, 0.5 um of noise more
        assert q.r_squared > {"exact": 0.99999, "1um": 0.99, "1um+noise": 0.9}[name]
    for fit in r.preslidings:
        assert fit.quality.samples >= 1000
        assert fit.resolution == (0.0 if name == "exact" else pytest.approx(1e-3))
        if name == "1um+noise":
            assert fit.noise_std == pytest.approx(0.5e-3, rel=0.2)
    assert r.presliding_range[0] == pytest.approx(ppr.analysis.presliding_range(ppr.Plant.table1())[0], rel=0.1)
    assert "K_s" in r.table()


def test_the_papers_first_order_fit_is_biased_by_the_inductance():
    """Eq. (2) neglects L = 1.1 mH: on the paper plant it reads J 5 % high and T_c 6 % high
    (forward). Without inductance it is exact, and the default fit, which keeps the data-sheet
    L, is exact on the paper plant."""
    plant = with_sensor(ppr.Plant.table1(), SENSORS["exact"])
    no_l = dataclasses.replace(plant, inductance=0.0)
    print()
    for s in (1, -1):
        log = step_log(plant, s)
        paper = identify.step_response(log.time, log.voltage, log.position, MOTOR, method="first_order")
        armature = identify.step_response(log.time, log.voltage, log.position, MOTOR)
        log0 = step_log(no_l, s)
        exact = identify.step_response(log0.time, log0.voltage, log0.position, MOTOR, method="first_order")
        for label, fit in (("first order, L = 1.1 mH", paper), ("armature,    L = 1.1 mH", armature),
                           ("first order, L = 0     ", exact)):
            print(f"  {s:+d} {label}: J {100 * (fit.inertia / J - 1):+6.2f} %, D "
                  f"{100 * (fit.damping / D[s] - 1):+6.2f} %, T_c {100 * (fit.coulomb / T_C[s] - 1):+6.2f} %"
                  f"  (K = {fit.gain:.3f} (rad/s)/V, p = {fit.pole:.1f} 1/s)")
        assert rel(armature.inertia, J) < 1e-3 and rel(exact.inertia, J) < 1e-3
        assert rel(armature.coulomb, T_C[s]) < 1e-3 and rel(exact.coulomb, T_C[s]) < 1e-3
        assert rel(paper.inertia, J) > 0.01  # the bias the armature model removes
        # Eq. (2)-(3): K and p map back to J and D
        assert exact.gain == pytest.approx(K_A * K_T / (0.278 * K_T + R * D[s]), rel=1e-3)
        assert exact.pole == pytest.approx((0.278 * K_T + R * D[s]) / (R * J), rel=1e-3)


def test_lugre_breakaway_and_presliding_are_recorded():
    """For the record: Eq. (5) and Eq. (24) on the LuGre preset (exact sensor), which has no
    true stiction and a nonlinear presliding spring; not asserted."""
    plant = with_sensor(ppr.Plant.table1(), SENSORS["exact"])
    print()
    for s in (1, -1):
        b = ramp_log(plant, s)
        fit = identify.breakaway(b.time, b.voltage, b.position, MOTOR)
        p = presliding_log(plant, s)
        pre = identify.presliding(p.time, p.voltage, p.position, MOTOR, coulomb=T_C[s])
        print(f"  LuGre {s:+d}: T_s {fit.static_friction:.3f} N m ({100 * (fit.static_friction / T_S[s] - 1):+.1f} %"
              f" of Table 1), K_s {pre.stiffness:.1f} N m/rad ({100 * (pre.stiffness / K_S[s] - 1):+.1f} %)")
        assert math.isfinite(fit.static_friction) and math.isfinite(pre.stiffness)


@settings(max_examples=8, deadline=None)
@given(
    inertia=st.floats(1e-3, 5e-3),
    damping=st.floats(5e-3, 0.1),
    coulomb=st.floats(0.05, 0.5),
    direction=st.sampled_from([1, -1]),
)
def test_random_axes_are_recovered(inertia, damping, coulomb, direction):
    """J, D and T_c of random axes (Coulomb friction, exact sensor) within 1 %."""
    base = ppr.Plant.table1()
    plant = dataclasses.replace(
        base, inertia=inertia, damping_forward=damping, damping_backward=damping,
        friction=ppr.Coulomb(coulomb, coulomb, 1.2 * coulomb, 1.2 * coulomb), sensor=SENSORS["exact"],
    )
    u_min = 2.0 * 1.2 * coulomb / (K_A * K_T / R)  # well above breakaway
    log = step_log(plant, direction, levels=(u_min, 0.8, u_min * 2, 0.4), hold=0.3)
    fit = identify.step_response(log.time, log.voltage, log.position, MOTOR)
    assert fit.direction == direction
    assert rel(fit.inertia, inertia) < 0.01
    assert rel(fit.damping, damping) < 0.01
    assert rel(fit.coulomb, coulomb) < 0.01


# ---------------------------------------------------------------------------------------
# data that cannot support a fit


def check_invalid(call, name: str, fragment: str) -> ppr.InvalidParameter:
    with pytest.raises(ppr.InvalidParameter) as info:
        call()
    err = info.value
    message = str(err)
    assert err.name == name, message
    assert name in message and err.value in message and err.allowed in message, message
    assert fragment in message, message
    return err


@pytest.fixture(scope="module")
def good_steps():
    return step_log(with_sensor(ppr.Plant.table1(), SENSORS["1um"]), 1)


def steps(t, u, y, **kw):
    return lambda: identify.step_response(t, u, y, MOTOR, **kw)


def test_too_short_is_rejected(good_steps):
    t, u, y = good_steps.time, good_steps.voltage, good_steps.position
    check_invalid(steps(t[:10], u[:10], y[:10]), "time", "too short")
    check_invalid(lambda: identify.breakaway(t[:50], u[:50], y[:50], MOTOR), "time", "too short")
    check_invalid(lambda: identify.presliding(t[:50], u[:50], y[:50], MOTOR), "time", "too short")


def test_nan_and_mismatched_lengths_are_rejected(good_steps):
    t, u, y = good_steps.time, good_steps.voltage, good_steps.position
    bad = y.copy()
    bad[100] = np.nan
    err = check_invalid(steps(t, u, bad), "position", "finite")
    assert "sample 100" in str(err)
    check_invalid(steps(t, u[:-1], y), "voltage", "length")
    check_invalid(steps(t, u, y[:-5]), "position", "length")
    check_invalid(steps(t, u.reshape(-1, 1), y), "voltage", "1-d")


def test_non_monotonic_or_non_uniform_time_is_rejected(good_steps):
    t, u, y = good_steps.time, good_steps.voltage, good_steps.position
    back = t.copy()
    back[500] = back[498]
    check_invalid(steps(back, u, y), "time", "strictly increasing")
    jitter = t.copy()
    jitter[500:] += 0.2 / STEP_RATE
    check_invalid(steps(jitter, u, y), "time", "uniformly sampled")


def test_no_motion_is_rejected():
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"])
    below = step_log(plant, 1, levels=(0.01, 0.015))  # below the Coulomb level: presliding only
    check_invalid(steps(below.time, below.voltage, below.position), "position", "no motion")
    zero = np.zeros_like(below.voltage)
    check_invalid(lambda: identify.breakaway(below.time, zero, below.position, MOTOR), "voltage", "non-zero")
    low = ramp_log(plant, 1)
    cut = len(low.time) // 2  # the ramp stops at half the breakaway voltage
    check_invalid(lambda: identify.breakaway(low.time[:cut], low.voltage[:cut], low.position[:cut], MOTOR),
                  "position", "no motion")


def test_reversal_inside_a_step_is_rejected():
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"])
    n = int(0.25 * STEP_RATE)
    u = np.concatenate([np.full(n, 0.5), np.full(n, -0.5), np.full(n, 0.8)])
    run = ppr.simulate(plant, ppr.OpenLoop(u), reference=0.0, duration=len(u) / STEP_RATE, sample_rate=STEP_RATE)
    check_invalid(steps(run.time, run.control, run.measured), "position", "no reversal inside a step")


def test_a_stop_inside_a_step_is_rejected():
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"])
    log = step_log(plant, 1, levels=(0.5, 0.8, 0.01))  # the last step lets the table stick
    check_invalid(steps(log.time, log.voltage, log.position), "voltage", "no stop inside a step")
    ok = identify.step_response(log.time, log.voltage, log.position, MOTOR, stop=0.5)
    assert rel(ok.inertia, J) < 0.05


def test_one_level_or_steps_too_short_for_steady_state_are_rejected():
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"])
    one = step_log(plant, 1, levels=(0.5,), hold=1.0)
    check_invalid(steps(one.time, one.voltage, one.position), "voltage", "two distinct voltage levels")
    short = step_log(plant, 1, levels=(0.5, 0.8) * 10, hold=0.02)
    check_invalid(steps(short.time, short.voltage, short.position), "voltage", "steady state")


def test_breakaway_needs_rest_at_start_and_a_rising_ramp():
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"], ppr.ElastoPlastic.paper())
    moving = step_log(plant, 1, levels=(0.5,), hold=1.0)
    check_invalid(lambda: identify.breakaway(moving.time, moving.voltage, moving.position, MOTOR),
                  "position", "at rest at the start")
    log = ramp_log(plant, 1)
    u = log.voltage.copy()
    u[len(u) // 3] = 0.0
    check_invalid(lambda: identify.breakaway(log.time, u, log.position, MOTOR), "voltage", "rising")


def test_presliding_needs_a_displacement():
    t = np.arange(5000) / 1000.0
    u = 1e-3 * t
    check_invalid(lambda: identify.presliding(t, u, np.zeros_like(t), MOTOR), "position", "presliding")


def test_table1_names_the_log_and_its_direction(good_steps):
    backward = step_log(with_sensor(ppr.Plant.table1(), SENSORS["1um"]), -1)
    bad = good_steps.position.copy()
    bad[7] = np.inf
    logs = dict(steps_forward=good_steps, steps_backward=good_steps, ramp_forward=good_steps,
                ramp_backward=good_steps, presliding_forward=good_steps, presliding_backward=good_steps)
    check_invalid(lambda: identify.table1(MOTOR, **logs), "steps_backward", "backward")
    logs["steps_forward"] = (good_steps.time, good_steps.voltage, bad)
    logs["steps_backward"] = backward
    check_invalid(lambda: identify.table1(MOTOR, **logs), "steps_forward.position", "finite")


def test_motor_constants_are_checked():
    check_invalid(lambda: dataclasses.replace(MOTOR, resistance=0.0), "motor.resistance", "> 0")
    check_invalid(lambda: dataclasses.replace(MOTOR, inductance=float("nan")), "motor.inductance", ">= 0")
    check_invalid(lambda: identify.step_response([0, 1], [0, 1], [0, 1], "paper"), "motor", "MotorConstants")
    assert identify.MotorConstants.from_plant(ppr.Plant.table1()) == MOTOR
    assert MOTOR.torque_per_volt == pytest.approx(K_A * K_T / R)


def test_presliding_at_the_papers_sample_rate_needs_the_coulomb_level():
    """Fig. 12 at the paper's 250 Hz with the 1 um sensor. Under P control every count change
    steps the command by K_p q = 3 mV and jolts the contact; beyond the Coulomb level the
    jolted elasto-plastic contact creeps a fraction of a count at each change (the Stribeck
    drop of its breakaway deflection), so the presliding curve bends there. Fitted below
    T_c (as ``table1`` does) K_s is recovered; over the whole stick phase the backward fit
    (3 counts of creep) reads low (recorded, not asserted)."""
    plant = with_sensor(ppr.Plant.table1(), SENSORS["1um"], ppr.ElastoPlastic.paper())
    print()
    for s in (1, -1):
        run = ppr.simulate(plant, ppr.PID(kp=3.0), reference=lambda t: s * 2e-3 * t,
                           duration=10.0 if s > 0 else 14.0, sample_rate=250.0, seed=3)
        capped = identify.presliding(run.time, run.control, run.measured, MOTOR, coulomb=T_C[s])
        whole = identify.presliding(run.time, run.control, run.measured, MOTOR)
        print(f"  {s:+d}: below T_c K_s {capped.stiffness:.1f} ({100 * (capped.stiffness / K_S[s] - 1):+.1f} %), "
              f"whole stick phase {whole.stiffness:.1f} ({100 * (whole.stiffness / K_S[s] - 1):+.1f} %) "
              f"N m/rad, to {whole.voltage_range * 1e3:.1f} mV")
        assert rel(capped.stiffness, K_S[s]) <= 0.10
