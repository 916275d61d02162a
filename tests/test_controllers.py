"""The controllers sample by sample (``ppr.ControllerStepper``) and against ``ppr.simulate``.

* The stepper is the simulator's controller: fed the ``reference`` and ``measured`` arrays of a
  run it reproduces ``control`` and ``region`` bit for bit.
* PPR follows Table 2 of the paper on hand-made measurement sequences (``e = r - y``,
  ``y-dot`` the first difference of Eq. 6): region 0 ``|y-dot| > V_s``, ``u = K_p e``; region I
  ``|e| > E_I``, stuck, ``u = K_p e + u_PL sign(e)``; region II ``E_II < |e| <= E_I``, stuck,
  ``u_r(k) = sign(e) S_r + u_r(k-1)``, ``u = K_p e + u_r`` (Eq. 19); region III ``|e| <= E_II``,
  stuck, ``u = K_p e + u_R`` (Eq. 31).
* Hypothesis properties: an independent transcription of Table 2 and of the documented PID
  law agree with the steppers bit for bit; PPR and PID are odd (negating reference and
  measurements negates the output); PID with ``ki = kd = 0`` is ``kp e`` exactly.
* The ramp-reset rule measured on the six steps of Fig. 14 (``pytest -s`` prints it).
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ppr

settings.register_profile(
    "ppr-controllers",
    deadline=None,
    max_examples=150,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
PROFILE = settings.get_profile("ppr-controllers")

RATE = 250.0
COUNT = 1e-3  # mm: one count of the paper's sensor
STEPS = [0.05, -0.05, 0.1, -0.1, 0.2, -0.2]  # mm, Fig. 14
SLACK = 1e-9  # the documented relative slack of the PPR thresholds


@pytest.fixture(scope="module")
def plant() -> ppr.Plant:
    return ppr.Plant.table1()


def replay(stepper: ppr.ControllerStepper, reference, measured) -> tuple[np.ndarray, np.ndarray]:
    control, region = [], []
    for r, y in zip(reference, measured):
        control.append(stepper.step(float(r), float(y)))
        region.append(stepper.region)
    return np.array(control), np.array(region, dtype=np.int8)


def sign(x: float) -> float:
    return 1.0 if x > 0 else -1.0 if x < 0 else 0.0


# --------------------------------------------------------------------------------------------
# The stepper against the simulator
# --------------------------------------------------------------------------------------------

CONTROLLERS = {
    "ppr": ppr.PPR.paper(),
    "ppr-motion": dataclasses.replace(ppr.PPR.paper(), ramp_reset="motion"),
    "ppr-never": dataclasses.replace(ppr.PPR.paper(), ramp_reset="never"),
    "pid": ppr.PID.paper(),
    "pid-error": dataclasses.replace(ppr.PID.paper(), derivative="error"),
    "p": ppr.PID(kp=1.0),
    "open-loop": ppr.OpenLoop([0.2, 0.05, -0.1, 0.0]),
}


@pytest.mark.parametrize("name", ["ppr", "ppr-motion", "ppr-never", "pid", "pid-error", "p"])
@pytest.mark.parametrize("step", STEPS)
def test_stepper_reproduces_a_simulation_bit_for_bit(plant, name, step):
    controller = CONTROLLERS[name]
    run = ppr.simulate(plant, controller, reference=step, duration=1.0)
    control, region = replay(controller.stepper(sample_rate=RATE), run.reference, run.measured)
    assert control.tobytes() == run.control.tobytes()
    assert region.tobytes() == run.region.tobytes()
    if isinstance(controller, ppr.PPR):
        assert set(np.unique(region)) <= {0, 1, 2, 3}
    else:
        assert (region == -1).all()


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_stepper_reproduces_noisy_delayed_staircase_runs(plant, name):
    """Sensor noise, a computation delay, a staircase reference and Coulomb friction: the
    controller still sees only (reference, measured), so the stepper still reproduces it."""
    controller = CONTROLLERS[name]
    noisy = dataclasses.replace(plant, sensor=ppr.Sensor(resolution=1e-3, noise_std=0.4e-3))
    t = np.arange(376) / RATE
    staircase = np.select([t < 0.5, t < 1.0], [0.1, -0.05], 0.15)
    for p, delay in [(noisy, True), (dataclasses.replace(noisy, friction=ppr.Coulomb.paper()),
                                     False)]:
        run = ppr.simulate(p, controller, reference=staircase, duration=1.5, seed=11,
                           computation_delay=delay)
        control, region = replay(controller.stepper(sample_rate=RATE), run.reference,
                                 run.measured)
        assert control.tobytes() == run.control.tobytes()
        assert region.tobytes() == run.region.tobytes()


def test_region_counts_of_a_run_are_the_runs_of_its_regions(plant):
    """``step_metrics``' region bookkeeping against the region array of the same run."""
    run = ppr.simulate(plant, ppr.PPR.paper(), reference=-0.1, duration=2.0)
    m = run.step_metrics()
    assert m.region_samples == tuple(int((run.region == k).sum()) for k in range(4))
    assert m.pulse_count == sum(1 for k, _ in itertools.groupby(run.region) if k == 1)


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_reset_restores_the_initial_behaviour(name):
    controller = CONTROLLERS[name]
    stepper = controller.stepper(sample_rate=RATE)
    fresh = controller.stepper(sample_rate=RATE)
    initial = (fresh.region, fresh.ramp)
    reference = [0.1] * 12 + [-0.05] * 12
    measured = [0.0, 0.0, 0.003, 0.05, 0.09, 0.097, 0.097, 0.098, 0.098, 0.099, 0.0995, 0.1,
                0.1, 0.1, 0.08, 0.03, -0.02, -0.04, -0.045, -0.047, -0.047, -0.049, -0.05, -0.05]
    first = replay(stepper, reference, measured)
    stepper.reset()
    assert (stepper.region, stepper.ramp) == initial
    again = replay(stepper, reference, measured)
    assert first[0].tobytes() == again[0].tobytes()
    assert first[1].tobytes() == again[1].tobytes()
    assert first[0].tobytes() == replay(fresh, reference, measured)[0].tobytes()
    assert stepper.sample_rate == RATE


def test_fresh_ppr_stepper_state():
    s = ppr.PPR.paper().stepper(sample_rate=RATE)
    assert s.ramp == 0.0
    assert s.region in (0, 1, 2, 3)
    assert ppr.PID.paper().stepper().region == -1
    assert ppr.PID.paper().stepper().ramp is None
    assert ppr.OpenLoop([1.0]).stepper().ramp is None
    assert ppr.PPR.paper().stepper().sample_rate == 250.0  # the default


# --------------------------------------------------------------------------------------------
# PPR: Table 2 on hand-made measurement sequences (paper presets, 250 Hz, 1 um counts)
# --------------------------------------------------------------------------------------------

KP, V_S, E_I, E_II, U_PL, S_R = 1.0, 0.05, 3e-3, 0.5e-3, 0.1, 1e-3  # Table 2


def test_table_2_presets():
    c = ppr.PPR.paper()
    assert (c.kp, c.stick_velocity, c.pulse_error_limit, c.target_tolerance, c.pulse_level,
            c.ramp_slope, c.ramp_reset) == (KP, V_S, E_I, E_II, U_PL, S_R, "pulse")


def test_a_pulse_at_rest_far_from_the_target():
    for r in (0.1, -0.1, 0.0035, -1.0):
        s = ppr.PPR.paper().stepper(sample_rate=RATE)
        u = s.step(r, 0.0)  # the first sample reads y-dot = 0: stuck
        assert s.region == 1
        assert u == KP * r + U_PL * sign(r)  # Eq. (15)
        assert s.ramp == 0.0


def test_region_0_when_a_count_changes():
    s = ppr.PPR.paper().stepper(sample_rate=RATE)
    s.step(0.1, 0.0)
    # one count in 4 ms is 0.25 mm/s > V_s = 0.05 mm/s, whatever the error
    for y in (0.001, 0.002, 0.001, 0.0995 - 0.0005, 0.1 - 0.0015, 0.1 - 0.0005, 0.1 + 0.0005):
        u = s.step(0.1, y)
        assert s.region == 0, y
        assert u == KP * (0.1 - y)  # Eq. (10)


def test_the_ramp_grows_1_mv_per_sample_in_region_2_and_is_held_in_region_3():
    s = ppr.PPR.paper().stepper(sample_rate=RATE)
    s.step(0.1, 0.0)  # pulse
    s.step(0.1, 0.098)  # moving
    assert s.region == 0
    ramp = 0.0
    for _ in range(6):  # stuck 2 um short: region II
        u = s.step(0.1, 0.098)
        ramp += S_R  # Eq. (19)
        assert s.region == 2
        assert s.ramp == ramp
        assert u == KP * (0.1 - 0.098) + ramp  # Eq. (17)
    assert s.ramp == pytest.approx(6e-3, rel=1e-12)
    s.step(0.1, 0.1)  # the ramp pushed it to the target: a count change (region 0)
    assert s.region == 0
    assert s.ramp == ramp  # "pulse": a motion sample keeps the ramp
    for y in (0.1, 0.1, 0.1):  # on target and stuck: region III, u_R held (Eq. 31)
        u = s.step(0.1, y)
        assert s.region == 3
        assert s.ramp == ramp
        assert u == KP * (0.1 - y) + ramp


@pytest.mark.parametrize("rule, after", [("unwind", -S_R), ("restart", S_R), ("flip", 3 * S_R)])
def test_the_ramp_follows_the_sign_of_the_error(rule, after):
    s = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change=rule).stepper(sample_rate=RATE)
    s.step(-0.05, -0.048)
    s.step(-0.05, -0.048)  # e = -2 um, stuck
    assert s.region == 2
    assert s.ramp == -2 * S_R
    s.step(-0.05, -0.052)  # overshot by 2 um: moving
    s.step(-0.05, -0.052)  # e = +2 um, stuck: the ramp turns back, restarts or flips
    assert s.region == 2
    assert s.ramp == pytest.approx(after, rel=1e-12)


def test_successive_region_1_samples_form_a_wider_pulse():
    """Sec. 3.4: a pulse that does not move the table is repeated at the next sample."""
    s = ppr.PPR.paper().stepper(sample_rate=RATE)
    widths = []
    for _ in range(4):
        widths.append((s.step(-0.05, 0.0), s.region))
    assert widths == [(-0.05 * KP - U_PL, 1)] * 4
    s.step(-0.05, -0.001)  # it moved: the pulse ends
    assert s.region == 0
    s.step(-0.05, -0.001)  # stuck again 49 um short: a new pulse
    assert s.region == 1


def test_thresholds_are_inclusive_as_in_table_2():
    """``|y-dot| <= V_s`` is stuck, ``|e| = E_I`` is region II, ``|e| = E_II`` region III; a
    quantised error equal to a threshold up to round-off counts as equal."""
    s = ppr.PPR.paper().stepper(sample_rate=RATE)
    s.step(0.1, 0.0)
    s.step(0.1, 0.0002)  # 0.2 um in 4 ms = V_s exactly: stuck, far: region I
    assert s.region == 1
    s.step(0.1, 0.00041)  # 0.21 um in 4 ms: moving
    assert s.region == 0
    # (0.0969 after 0.097 and 0.1006 after 0.1005 are 0.1 um in 4 ms: stuck)
    for y, region in [(0.097, 0), (0.097, 2), (0.0969, 1), (0.0969, 1), (0.0995, 0),
                      (0.0995, 3), (0.1005, 0), (0.1005, 3), (0.1006, 2), (0.1006, 2)]:
        s.step(0.1, y)
        assert s.region == region, y
    # 0.1 - 0.097 is 0.0030000000000000027 > E_I in floating point, yet region II
    assert 0.1 - 0.097 > E_I


@pytest.mark.parametrize("rule, after_motion, after_pulse", [
    ("motion", 0.0, 0.0), ("pulse", 2 * S_R, 0.0), ("never", 2 * S_R, 3 * S_R)])
def test_ramp_reset_rules(rule, after_motion, after_pulse):
    s = dataclasses.replace(ppr.PPR.paper(), ramp_reset=rule).stepper(sample_rate=RATE)
    s.step(0.1, 0.098)
    s.step(0.1, 0.098)  # ramp 2 mV
    s.step(0.1, 0.099)  # motion sample
    assert s.region == 0
    assert s.ramp == pytest.approx(after_motion, abs=1e-15)
    s.step(0.1, 0.099)  # region II again
    s.step(0.1, 0.0)  # a big jump: motion
    s.step(0.1, 0.0)  # stuck far away: pulse
    assert s.region == 1
    assert s.ramp == pytest.approx(after_pulse, abs=1e-15)


def _overrun(rule, n=5, m=8):
    """Ramp ``n`` samples 2 um short, jump 4 um past the target (one motion sample, the ramp
    kept by the pulse reset), stay 2 um past for ``m`` samples: their ``u_r`` and ``u``."""
    s = dataclasses.replace(ppr.PPR.paper(), ramp_slope=2.0**-10, ramp_on_sign_change=rule).stepper(RATE)
    for _ in range(n):
        s.step(0.1, 0.098)
        assert s.region == 2
    s.step(0.1, 0.102)
    assert s.region == 0
    out = []
    for _ in range(m):
        u = s.step(0.1, 0.102)
        assert s.region == 2
        out.append((s.ramp, u))
    return out


@pytest.mark.parametrize("rule, units", [
    ("unwind", lambda n, j: n - j),       # Eq. 19: down by S_r a sample, through zero
    ("restart", lambda n, j: -j),         # Eq. 18, t from 0 again
    ("flip", lambda n, j: -(n + j)),      # Eq. 18, t running on
])
def test_ramp_on_a_sign_change_of_the_error(rule, units):
    n, e = 5, 0.1 - 0.102
    for j, (ramp, u) in enumerate(_overrun(rule, n), start=1):
        assert ramp == units(n, j) * 2.0**-10, (rule, j)
        assert u == e + ramp, (rule, j)


def test_the_default_ramp_rules():
    """Table 2's PPR restarts the ramp (Sec. 4's "second ramp"); VariablePPR unwinds it, the
    rule its level was tuned with (benches/tune_pulse.py)."""
    assert ppr.PPR.paper().ramp_on_sign_change == "restart"
    assert ppr.PPR.__dataclass_fields__["ramp_on_sign_change"].default == "restart"
    assert ppr.design.controller(ppr.Plant.paper()).controller.ramp_on_sign_change == "restart"
    assert ppr.VariablePPR().ramp_on_sign_change == "unwind"


@pytest.mark.parametrize("rule", ["unwind", "restart", "flip"])
def test_ramp_on_sign_change_reaches_the_variable_ppr(rule):
    """VariablePPR runs the same state machine: with the level of Table 2 it is PPR."""
    fixed = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change=rule)
    variable = ppr.VariablePPR(pulse_start=0.1, ramp_on_sign_change=rule)
    a, b = fixed.stepper(RATE), variable.stepper(RATE)
    for y in [0.098] * 5 + [0.102] * 8:
        assert a.step(0.1, y) == b.step(0.1, y)
        assert a.ramp == b.ramp


def test_a_sweep_runs_each_reading_as_simulate_does():
    """The reading reaches the sweeps engine (the bindings' generic walk of the description):
    a sweep's row is simulate's run under the same reading, and on +0.05 mm, where the table
    slips past the target while ramping, the three readings settle at three different times."""
    plant, step = ppr.Plant.paper(), 0.05
    settling = {}
    for rule in ("unwind", "restart", "flip"):
        controller = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change=rule)
        sweep = ppr.MonteCarlo(plant, controller, vary={"reference": ppr.Choice([step])}, duration=2.0)
        row = sweep.run(trials=1, progress=False).data[0]
        alone = ppr.simulate(plant, controller, reference=step, duration=2.0).step_metrics(sweep.tolerance)
        assert row["settling_time"] == alone.settling_time, rule
        assert row["overshoot_abs"] == alone.overshoot_abs, rule
        settling[rule] = alone.settling_time
    assert len(set(settling.values())) == 3, settling


def test_the_sample_rate_sets_the_velocity_estimate():
    """Eq. (6) divides by T: one count per sample is motion at 250 Hz, stuck at 1 Hz."""
    fast, slow = (ppr.PPR.paper().stepper(sample_rate=f) for f in (250.0, 1.0))
    for s in (fast, slow):
        s.step(0.1, 0.0)
        s.step(0.1, 0.001)
    assert fast.region == 0
    assert slow.region == 1
    assert slow.sample_rate == 1.0


def test_pid_stepper_integrates_with_its_sample_period():
    for rate in (250.0, 1000.0):
        s = ppr.PID(kp=0.0, ki=10.0).stepper(sample_rate=rate)
        period, integral = 1.0 / rate, 0.0
        for _ in range(5):
            integral += period * 1.0
            assert s.step(1.0, 0.0) == 10.0 * integral


def test_open_loop_plays_then_holds():
    s = ppr.OpenLoop([0.2, -0.1, 0.05]).stepper(sample_rate=RATE)
    assert [s.step(0.0, y) for y in (0.0, 1.0, 2.0, 3.0, 4.0)] == [0.2, -0.1, 0.05, 0.05, 0.05]
    s.reset()
    assert s.step(0.0, 0.0) == 0.2


# --------------------------------------------------------------------------------------------
# Hypothesis properties
# --------------------------------------------------------------------------------------------


class Table2:
    """Table 2 transcribed from the paper and the ``ppr.PPR`` docstring, independent of ppr."""

    def __init__(self, c: ppr.PPR, rate: float) -> None:
        self.c = c
        self.inverse_period = 1.0 / (1.0 / rate)
        self.previous: float | None = None
        self.ramp = 0.0
        self.region = 3

    @staticmethod
    def exceeds(x: float, limit: float) -> bool:
        return x > limit * (1.0 + SLACK)

    def step(self, r: float, y: float) -> float:
        c = self.c
        e = r - y
        v = 0.0 if self.previous is None else (y - self.previous) * self.inverse_period
        self.previous = y
        if self.exceeds(abs(v), c.stick_velocity):
            self.region = 0
            if c.ramp_reset == "motion":
                self.ramp = 0.0
            return c.kp * e
        if self.exceeds(abs(e), c.pulse_error_limit):
            self.region = 1
            if c.ramp_reset != "never":
                self.ramp = 0.0
            return c.kp * e + c.pulse_level * sign(e)
        if self.exceeds(abs(e), c.target_tolerance):
            self.region = 2
            if self.ramp * sign(e) < 0 and c.ramp_on_sign_change == "restart":
                self.ramp = sign(e) * c.ramp_slope
            elif self.ramp * sign(e) < 0 and c.ramp_on_sign_change == "flip":
                self.ramp = sign(e) * (abs(self.ramp) + c.ramp_slope)
            else:
                self.ramp += sign(e) * c.ramp_slope
            return c.kp * e + self.ramp
        self.region = 3
        return c.kp * e + self.ramp


class DiscretePid:
    """The ``ppr.PID`` docstring's law: backward-Euler integral, D(0) = 0."""

    def __init__(self, c: ppr.PID, rate: float) -> None:
        self.c, self.period = c, 1.0 / rate
        self.inverse_period = 1.0 / self.period
        self.integral = 0.0
        self.previous: float | None = None

    def step(self, r: float, y: float) -> float:
        c = self.c
        e = r - y
        self.integral += self.period * e
        x = y if c.derivative == "measurement" else e
        slope = 0.0 if self.previous is None else (x - self.previous) * self.inverse_period
        self.previous = x
        d = -slope if c.derivative == "measurement" else slope
        return c.kp * e + c.ki * self.integral + c.kd * d


@st.composite
def ppr_params(draw) -> ppr.PPR:
    e_i = draw(st.sampled_from([E_I, 0.0, 1e-3]) | st.floats(0.0, 0.01))
    return ppr.PPR(
        kp=draw(st.sampled_from([KP, 0.0]) | st.floats(0.0, 20.0)),
        stick_velocity=draw(st.sampled_from([V_S, 0.0]) | st.floats(0.0, 1.0)),
        pulse_error_limit=e_i,
        target_tolerance=draw(st.sampled_from([min(E_II, e_i), 0.0, e_i]) | st.floats(0.0, e_i)),
        pulse_level=draw(st.sampled_from([U_PL]) | st.floats(0.0, 1.0)),
        ramp_slope=draw(st.sampled_from([S_R]) | st.floats(0.0, 0.01)),
        ramp_reset=draw(st.sampled_from(["pulse", "motion", "never"])),
        ramp_on_sign_change=draw(st.sampled_from(["unwind", "restart", "flip"])),
    )


@st.composite
def pid_params(draw) -> ppr.PID:
    return ppr.PID(kp=draw(st.floats(0.0, 20.0)), ki=draw(st.floats(0.0, 50.0)),
                   kd=draw(st.floats(0.0, 0.1)),
                   derivative=draw(st.sampled_from(["measurement", "error"])))


@st.composite
def sequences(draw) -> list[tuple[float, float]]:
    """(reference, measured) pairs near a target: whole and half counts held for a few
    samples (stuck) or changing (moving), now and then a reference step or any float."""
    target = draw(st.integers(-300, 300)) * COUNT
    out = []
    for _ in range(draw(st.integers(1, 12))):
        if draw(st.integers(0, 9)) == 0:
            target = draw(st.floats(-10.0, 10.0))
        y = target + draw(st.integers(-12, 12)) * 0.5 * COUNT
        if draw(st.integers(0, 9)) == 0:
            y = draw(st.floats(-10.0, 10.0))
        out += [(target, y)] * draw(st.integers(1, 4))
    return out


RATES = st.sampled_from([RATE, 1000.0, 100.0]) | st.floats(1.0, 1e4)


@settings(PROFILE)
@given(controller=ppr_params(), samples=sequences(), rate=RATES)
def test_ppr_stepper_is_table_2(controller, samples, rate):
    stepper, oracle = controller.stepper(sample_rate=rate), Table2(controller, rate)
    for r, y in samples:
        u = stepper.step(r, y)
        assert u == oracle.step(r, y), (r, y)
        assert stepper.region == oracle.region, (r, y)
        assert stepper.ramp == oracle.ramp, (r, y)


@settings(PROFILE)
@given(controller=pid_params(), samples=sequences(), rate=RATES)
def test_pid_stepper_is_the_documented_law(controller, samples, rate):
    stepper, oracle = controller.stepper(sample_rate=rate), DiscretePid(controller, rate)
    for r, y in samples:
        assert stepper.step(r, y) == oracle.step(r, y), (r, y)
        assert stepper.region == -1


@settings(PROFILE)
@given(controller=ppr_params() | pid_params(), samples=sequences(), rate=RATES)
def test_output_is_odd_symmetric(controller, samples, rate):
    plus, minus = controller.stepper(sample_rate=rate), controller.stepper(sample_rate=rate)
    for r, y in samples:
        assert minus.step(-r, -y) == -plus.step(r, y), (r, y)
        assert minus.region == plus.region
        if isinstance(controller, ppr.PPR):
            assert minus.ramp == -plus.ramp


@settings(PROFILE)
@given(controller=ppr_params(),
       samples=st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), max_size=20),
       rate=RATES)
def test_ppr_region_is_always_0_to_3(controller, samples, rate):
    stepper = controller.stepper(sample_rate=rate)
    for r, y in samples:
        u = stepper.step(r, y)
        assert stepper.region in (0, 1, 2, 3)
        assert math.isfinite(u)


@settings(PROFILE)
@given(kp=st.floats(0.0, 1e3), derivative=st.sampled_from(["measurement", "error"]),
       samples=st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), max_size=20),
       rate=RATES)
def test_pid_without_integral_and_derivative_is_kp_e_exactly(kp, derivative, samples, rate):
    stepper = ppr.PID(kp=kp, ki=0.0, kd=0.0, derivative=derivative).stepper(sample_rate=rate)
    for r, y in samples:
        assert stepper.step(r, y) == kp * (r - y)


# --------------------------------------------------------------------------------------------
# The ramp-reset rule on the six steps of Fig. 14
# --------------------------------------------------------------------------------------------


def test_ramp_reset_rule_measured_on_the_six_steps(plant):
    """The measurement the ``ppr.PPR`` docstring cites: settling to one count (1e-3 mm) on
    +-0.05, +-0.1, +-0.2 mm with the paper presets, 2 s runs."""
    settling = {}
    for rule in ("pulse", "motion", "never"):
        controller = dataclasses.replace(ppr.PPR.paper(), ramp_reset=rule)
        settling[rule] = [
            ppr.simulate(plant, controller, reference=step, duration=2.0)
            .step_metrics(tolerance=1e-3).settling_time
            for step in STEPS
        ]
    print("\nsettling time to 1 um [s] by ramp_reset rule")
    print("  step [mm]  " + "  ".join(f"{step:+6.2f}" for step in STEPS) + "     worst")
    worst = {rule: max(math.inf if math.isnan(t) else t for t in times)
             for rule, times in settling.items()}
    for rule, times in settling.items():
        print(f"  {rule:<9}  " + "  ".join(f"{t:6.3f}" for t in times) + f"  {worst[rule]:8.3f}")
    unwound = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change="unwind")
    unwound_worst = max(ppr.simulate(plant, unwound, reference=step, duration=2.0)
                        .step_metrics(tolerance=1e-3).settling_time for step in STEPS)
    assert 0.25 < unwound_worst <= 0.35, unwound_worst
    assert worst["pulse"] <= 0.25, settling["pulse"]
    assert worst["never"] <= 0.25, settling["never"]
    assert worst["motion"] > 0.5, settling["motion"]
