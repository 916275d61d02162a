"""``ppr.analysis`` against the paper's closed-form results.

The expected values are computed here from the equations of the paper (Huang, Chen and Lee,
JDSMC 2004) with the numbers of its Table 1 written out again, not taken from the library:

* Eq. (5):  ``T_s = u_m K_A K_T / R``, so ``u_m = T_s R / (K_A K_T)``;
* Eq. (8)-(9): ``G_p(s) = K_p K_A K_T G_r / (R J s^2 + (K_B K_T + R D) s + K_p K_A K_T G_r)``
  ``= omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)``;
* Eq. (11): ``e_n = -T_sb R / (K_p K_A K_T) <= e_ss <= e_p = T_sf R / (K_p K_A K_T)``
  (``T_sb`` is the negative backward level of Fig. 1, so ``e_n < 0``);
* Eq. (24): ``y_pd = K_A K_T G_r u_r / (R K_s)``, at breakaway ``u_r = u_m``;
* Eq. (27): ``tau_e = R K_s pi / (K_i K_A K_T 2)`` with the mean ``K_s``
  (``pi / 2`` is ``1 / G_r`` for the 4 mm lead).

Printed values are compared to their printed digits (half a unit of the last digit). Two of
the paper's own printed numbers do not follow from its Table 1 and are not used: Sec. 3.3 says
``omega_n = 9.15 Hz`` and ``zeta = 0.84`` (Table 1 gives 9.12 Hz and 0.847) and Sec. 3.5.1 says
``tau_e = 1.12 s`` (Table 1 and Eq. 27 give 1.14 s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ppr

# Table 1 of the paper
J = 2.02e-3  # N m s^2
D_FORWARD, D_BACKWARD = 50.46e-3, 13.85e-3  # N m/(rad/s)
G_R = 4.0 / (2.0 * math.pi)  # mm/rad
K_A = 19.88
K_B = 0.278  # V/(rad/s)
K_T = 0.278  # N m/A
R = 0.53  # ohm
K_S_FORWARD, K_S_BACKWARD = 72.0, 79.0  # N m/rad
T_SF, T_SB = 0.44, -0.67  # N m, signed as in Fig. 1

REL = 1e-12  # library against the same formula: floating-point round-off only


def omega_n(kp: float, j: float = J) -> float:
    """Eqs. (8)-(9): rad/s."""
    return math.sqrt(kp * K_A * K_T * G_R / (R * j))


def zeta(kp: float, d: float, j: float = J) -> float:
    """Eqs. (8)-(9)."""
    return (K_B * K_T + R * d) / (R * j) / (2.0 * omega_n(kp, j))


def breakaway(t_s: float) -> float:
    """Eq. (5) solved for u_m, V."""
    return t_s * R / (K_A * K_T)


def band(kp: float) -> tuple[float, float]:
    """Eq. (11), mm."""
    return T_SB * R / (kp * K_A * K_T), T_SF * R / (kp * K_A * K_T)


def presliding(t_s: float, k_s: float) -> float:
    """Eq. (24) at u_r = u_m, mm."""
    return K_A * K_T * G_R * breakaway(t_s) / (R * k_s)


def tau_e(ki: float, k_s: float = 0.5 * (K_S_FORWARD + K_S_BACKWARD)) -> float:
    """Eq. (27), s."""
    return R * k_s * math.pi / (ki * K_A * K_T * 2.0)


@pytest.fixture(scope="module")
def plant() -> ppr.Plant:
    return ppr.Plant.paper()


def test_paper_preset_is_table_1(plant):
    assert (plant.inertia, plant.damping_forward, plant.damping_backward) == (J, D_FORWARD,
                                                                              D_BACKWARD)
    assert (plant.amplifier_gain, plant.back_emf_constant, plant.torque_constant,
            plant.resistance) == (K_A, K_B, K_T, R)
    assert plant.screw_ratio == pytest.approx(G_R, rel=REL)
    f = plant.friction
    assert (f.stiffness_forward, f.stiffness_backward) == (K_S_FORWARD, K_S_BACKWARD)
    assert (f.static_forward, f.static_backward) == (T_SF, -T_SB)


# --------------------------------------------------------------------------------------------
# The printed numbers
# --------------------------------------------------------------------------------------------


def test_p_loop_of_the_paper(plant):
    m = ppr.analysis.p_loop(plant, kp=1.0)
    assert isinstance(m, ppr.analysis.LoopModes)
    assert m.natural_frequency == pytest.approx(9.12, abs=0.005)
    assert m.damping_forward == pytest.approx(0.847, abs=0.0005)
    assert m.damping_backward == pytest.approx(0.689, abs=0.0005)
    # the same from the equations
    assert m.natural_frequency == pytest.approx(omega_n(1.0) / (2 * math.pi), rel=REL)
    assert m.damping_forward == pytest.approx(zeta(1.0, D_FORWARD), rel=REL)
    assert m.damping_backward == pytest.approx(zeta(1.0, D_BACKWARD), rel=REL)
    # forward has the larger damping D, so the larger zeta (Sec. 3.3)
    assert m.damping_forward > m.damping_backward


def test_steady_state_error_band_of_the_paper(plant):
    e_n, e_p = ppr.analysis.steady_state_error_band(plant, kp=1.0)
    assert e_n * 1e3 == pytest.approx(-64.25, abs=0.005)  # um
    assert e_p * 1e3 == pytest.approx(42.20, abs=0.005)
    # Eq. (12) prints them to the micrometre
    assert round(e_n * 1e3) == -64 and round(e_p * 1e3) == 42
    assert (e_n, e_p) == pytest.approx(band(1.0), rel=REL)


def test_presliding_range_of_the_paper(plant):
    forward, backward = ppr.analysis.presliding_range(plant)
    assert forward * 1e3 == pytest.approx(3.89, abs=0.005)  # um
    assert backward * 1e3 == pytest.approx(5.40, abs=0.005)
    assert forward == pytest.approx(presliding(T_SF, K_S_FORWARD), rel=REL)
    assert backward == pytest.approx(presliding(-T_SB, K_S_BACKWARD), rel=REL)
    # Eq. (24) at u_m reduces to G_r T_s / K_s
    assert forward == pytest.approx(G_R * T_SF / K_S_FORWARD, rel=REL)
    # Sec. 3.5.1 reads "about 4 um forward and 5 um backward" off Fig. 12
    assert round(forward * 1e3) == 4 and round(backward * 1e3) == 5
    # E_I = 3 um was chosen inside the presliding range
    assert ppr.PPR.paper().pulse_error_limit < min(forward, backward)


def test_stick_time_constant_of_the_paper(plant):
    tau = ppr.analysis.stick_time_constant(plant, ki=10.0)
    assert tau == pytest.approx(1.14, abs=0.005)
    assert tau == pytest.approx(tau_e(10.0), rel=REL)
    # the paper's pi / 2 is 1 / G_r
    assert math.pi / 2 == pytest.approx(1 / G_R, rel=REL)


def test_breakaway_voltage_of_the_paper(plant):
    forward, backward = ppr.analysis.breakaway_voltage(plant)
    assert forward == pytest.approx(0.0422, abs=5e-5)
    assert backward == pytest.approx(0.0643, abs=5e-5)
    assert forward == pytest.approx(breakaway(T_SF), rel=REL)
    assert backward == pytest.approx(breakaway(-T_SB), rel=REL)
    # Sec. 3.4: u_m is "about 0.05 V" and u_PL = 0.1 V is about twice it
    assert 0.04 < forward < backward < 0.07
    assert ppr.PPR.paper().pulse_level > max(forward, backward)


def test_band_is_the_breakaway_voltage_over_kp(plant):
    """Eq. (11) is Eq. (5) divided by K_p: the P loop stalls where K_p e = u_m."""
    e_n, e_p = ppr.analysis.steady_state_error_band(plant, kp=1.0)
    forward, backward = ppr.analysis.breakaway_voltage(plant)
    assert (e_n, e_p) == pytest.approx((-backward, forward), rel=REL)


# --------------------------------------------------------------------------------------------
# Scaling: each formula against its equation at other gains and parameters
# --------------------------------------------------------------------------------------------

GAINS = [0.1, 0.5, 2.0, 3.0, 10.0, 250.0]


@pytest.mark.parametrize("kp", GAINS)
def test_natural_frequency_grows_as_sqrt_kp_and_damping_falls_as_its_inverse(plant, kp):
    m = ppr.analysis.p_loop(plant, kp=kp)
    assert m.natural_frequency == pytest.approx(omega_n(kp) / (2 * math.pi), rel=REL)
    assert m.damping_forward == pytest.approx(zeta(kp, D_FORWARD), rel=REL)
    assert m.damping_backward == pytest.approx(zeta(kp, D_BACKWARD), rel=REL)
    # written out: omega_n ~ sqrt(kp), zeta ~ 1 / sqrt(kp)
    assert m.natural_frequency == pytest.approx(math.sqrt(kp) * omega_n(1.0) / (2 * math.pi),
                                                rel=REL)
    assert m.damping_forward == pytest.approx(zeta(1.0, D_FORWARD) / math.sqrt(kp), rel=REL)


@pytest.mark.parametrize("kp", GAINS)
def test_error_band_scales_as_one_over_kp(plant, kp):
    e_n, e_p = ppr.analysis.steady_state_error_band(plant, kp=kp)
    assert (e_n, e_p) == pytest.approx(band(kp), rel=REL)
    assert (e_n * kp, e_p * kp) == pytest.approx(band(1.0), rel=REL)
    assert e_n < 0 < e_p


@pytest.mark.parametrize("ki", [0.5, 1.0, 5.0, 20.0, 100.0])
def test_stick_time_constant_scales_as_one_over_ki(plant, ki):
    tau = ppr.analysis.stick_time_constant(plant, ki=ki)
    assert tau == pytest.approx(tau_e(ki), rel=REL)
    assert tau * ki == pytest.approx(tau_e(1.0), rel=REL)


@pytest.mark.parametrize("k_s", [(72.0, 79.0), (1e3, 1e3), (150.0, 50.0), (1e5, 1.0)])
def test_stiffness_enters_presliding_and_tau_e_as_the_equations_say(plant, k_s):
    """A stiffer contact: a shorter presliding range (Eq. 24) and a slower integrator in the
    stuck state (Eq. 27; the paper: K_s ~ 1e3 N m/rad makes tau_e "even larger")."""
    for model in (ppr.LuGre, ppr.ElastoPlastic):
        friction = dataclasses.replace(model.paper(), stiffness_forward=k_s[0],
                                       stiffness_backward=k_s[1])
        stiff = dataclasses.replace(plant, friction=friction)
        forward, backward = ppr.analysis.presliding_range(stiff)
        assert forward == pytest.approx(presliding(T_SF, k_s[0]), rel=REL)
        assert backward == pytest.approx(presliding(-T_SB, k_s[1]), rel=REL)
        assert ppr.analysis.stick_time_constant(stiff, ki=10.0) == pytest.approx(
            tau_e(10.0, 0.5 * (k_s[0] + k_s[1])), rel=REL)


def test_inertia_changes_the_p_loop_but_not_the_static_results(plant):
    heavy = dataclasses.replace(plant, inertia=4 * J)
    m = ppr.analysis.p_loop(heavy, kp=1.0)
    assert m.natural_frequency == pytest.approx(omega_n(1.0, 4 * J) / (2 * math.pi), rel=REL)
    assert m.natural_frequency == pytest.approx(0.5 * omega_n(1.0) / (2 * math.pi), rel=REL)
    assert m.damping_forward == pytest.approx(zeta(1.0, D_FORWARD, 4 * J), rel=REL)
    # Eqs. (5), (11), (24), (27) are statics: J does not enter
    assert ppr.analysis.breakaway_voltage(heavy) == ppr.analysis.breakaway_voltage(plant)
    assert ppr.analysis.presliding_range(heavy) == ppr.analysis.presliding_range(plant)
    assert (ppr.analysis.stick_time_constant(heavy, 10.0)
            == ppr.analysis.stick_time_constant(plant, 10.0))


def test_static_levels_enter_breakaway_and_band_linearly(plant):
    levels = dict(static_forward=2 * T_SF, static_backward=-3 * T_SB)
    grippy = dataclasses.replace(plant, friction=dataclasses.replace(plant.friction, **levels))
    forward, backward = ppr.analysis.breakaway_voltage(grippy)
    assert forward == pytest.approx(breakaway(2 * T_SF), rel=REL)
    assert backward == pytest.approx(breakaway(-3 * T_SB), rel=REL)
    e_n, e_p = ppr.analysis.steady_state_error_band(grippy, kp=2.0)
    assert e_n == pytest.approx(3 * T_SB * R / (2.0 * K_A * K_T), rel=REL)
    assert e_p == pytest.approx(2 * T_SF * R / (2.0 * K_A * K_T), rel=REL)


def test_coulomb_friction_gives_the_same_breakaway_and_band(plant):
    coulomb = dataclasses.replace(plant, friction=ppr.Coulomb.paper())
    assert ppr.analysis.breakaway_voltage(coulomb) == pytest.approx(
        (breakaway(T_SF), breakaway(-T_SB)), rel=REL)
    assert ppr.analysis.steady_state_error_band(coulomb, kp=1.0) == pytest.approx(band(1.0),
                                                                                  rel=REL)


def test_p_loop_neglects_inductance_and_friction(plant):
    """Eqs. (8)-(9) neglect L and T_f: neither changes the result."""
    ref = ppr.analysis.p_loop(plant, kp=1.0)
    assert ppr.analysis.p_loop(dataclasses.replace(plant, inductance=0.0), kp=1.0) == ref
    assert ppr.analysis.p_loop(dataclasses.replace(plant, friction=None), kp=1.0) == ref


def test_p_control_stalls_inside_the_predicted_band(plant):
    """Eq. (11) against a simulation: P control with Coulomb friction (Fig. 1) stops with an
    error inside [e_n, e_p], forward and backward."""
    coulomb = dataclasses.replace(plant, friction=ppr.Coulomb.paper())
    e_n, e_p = band(1.0)
    for step in (0.1, -0.1, 0.2, -0.2):
        run = ppr.simulate(coulomb, ppr.PID(kp=1.0), reference=step, duration=1.0)
        e_ss = run.reference[-1] - run.position[-1]
        assert e_n <= e_ss <= e_p, (step, e_ss)
        # it has stopped: the last 0.2 s do not move
        assert np.ptp(run.position[-50:]) == 0.0
