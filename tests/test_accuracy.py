"""Accuracy of ``ppr.simulate`` against independent oracles.

Nothing here shares code with the library: the plant equations of Section 2 /
Table 1 of the paper (DC motor + ball screw, LuGre friction) are written out
again below and integrated with SciPy.

* LuGre open loop: compared with a tight-tolerance stiff ``solve_ivp``
  reference (restarted at every sample, because the ZOH voltage jumps there).
  The test checks that reference against a looser tolerance and against a
  different integrator family before using it.
* Order of convergence: the library's error at substeps h, h/2, h/4 must
  fall off as h**2.
* Linear plant (no friction, symmetric damping) under P control: compared with
  the exact zero-order-hold discretisation (matrix exponential), both with the
  armature inductance and with L = 0 (algebraic current).

Run with ``pytest -s`` to see the measured errors.
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import ppr

# --------------------------------------------------------------------------
# Plant constants (Table 1 of the paper), written out independently.
# --------------------------------------------------------------------------
J = 2.02e-3  # N m s^2
D_F = 50.46e-3  # N m/(rad/s), forward
D_B = 13.85e-3  # N m/(rad/s), backward
G_R = 4.0 / (2.0 * np.pi)  # mm/rad
K_A = 19.88
K_B = 0.278  # V/(rad/s)
K_T = 0.278  # N m/A
L_ARM = 1.1e-3  # H
R_ARM = 0.53  # ohm

# LuGre parameters
S0_F, S0_B = 72.0, 79.0  # N m/rad
TC_F, TC_B = 0.20, 0.41  # N m (magnitudes)
TS_F, TS_B = 0.44, 0.67  # N m (magnitudes)
V_S = 5e-3  # rad/s
S1 = 0.781  # N m s/rad
S2 = 0.0  # N m s/rad

SAMPLE_RATE = 250.0
T = 1.0 / SAMPLE_RATE
DURATION = 2.0
N = int(round(DURATION * SAMPLE_RATE))  # 500 intervals, N + 1 samples

POS_TOL = 1e-7  # mm  (0.1 nm)


def _plant(friction, **overrides):
    """A ppr.Plant with every field set explicitly to the values used here."""
    fields = dict(
        inertia=J,
        damping_forward=D_F,
        damping_backward=D_B,
        screw_ratio=G_R,
        amplifier_gain=K_A,
        back_emf_constant=K_B,
        torque_constant=K_T,
        inductance=L_ARM,
        resistance=R_ARM,
        friction=friction,
        sensor=ppr.Sensor(resolution=0.0),
        voltage_limit=None,
    )
    fields.update(overrides)
    return dataclasses.replace(ppr.Plant.table1(), **fields)


def _lugre():
    return ppr.LuGre(
        stiffness_forward=S0_F,
        stiffness_backward=S0_B,
        coulomb_forward=TC_F,
        coulomb_backward=TC_B,
        static_forward=TS_F,
        static_backward=TS_B,
        stribeck_velocity=V_S,
        bristle_damping=S1,
        viscous=S2,
    )


# --------------------------------------------------------------------------
# Open-loop voltage sequence (500 samples at 250 Hz).
# Breakaway at standstill: u = T_s R / (K_A K_T) = 0.042 V fwd, 0.064 V bwd.
# --------------------------------------------------------------------------
# (first sample, end sample (exclusive), voltage at first sample, voltage at end)
_SEGMENTS = [
    (0, 5, 0.0, 0.0),  # at rest
    (5, 50, 0.015, 0.015),  # step below Coulomb: presliding, sticks (omega -> 0)
    (50, 112, 0.015, 0.10),  # ramp through breakaway
    (112, 175, 0.10, 0.10),  # forward sliding
    (175, 195, 0.10, 0.04),  # slowing down
    (195, 295, 0.04, -0.10),  # stop, reversal through presliding, backward breakaway
    (295, 350, -0.10, -0.10),  # backward sliding
    (350, 370, -0.10, 0.0),  # slowing down
    (370, 425, 0.0, 0.0),  # stop and stick
    (425, 462, 0.02, 0.02),  # forward creep from backward-deflected bristles
    (462, 500, 0.06, 0.06),  # step breakaway, forward sliding
]


def _voltages():
    u = np.empty(N)
    for k0, k1, v0, v1 in _SEGMENTS:
        k = np.arange(k0, k1)
        u[k0:k1] = v0 + (v1 - v0) * (k - k0) / (k1 - k0)
    return u


# --------------------------------------------------------------------------
# Independent nonlinear reference
# --------------------------------------------------------------------------
def _rhs(t, x, u):
    i, _theta, w, z = x
    damping = D_F if w > 0 else D_B
    s0 = S0_F if z >= 0 else S0_B
    tc, ts = (TC_F, TS_F) if w >= 0 else (TC_B, TS_B)
    g = tc + (ts - tc) * np.exp(-((w / V_S) ** 2))
    dz = w - s0 * abs(w) * z / g
    tf = s0 * z + S1 * dz + S2 * w
    return np.array(
        [
            (K_A * u - R_ARM * i - K_B * w) / L_ARM,
            w,
            (K_T * i - damping * w - tf) / J,
            dz,
        ]
    )


def _jac(t, x, u):
    _i, _theta, w, z = x
    damping = D_F if w > 0 else D_B
    s0 = S0_F if z >= 0 else S0_B
    tc, ts = (TC_F, TS_F) if w >= 0 else (TC_B, TS_B)
    e = np.exp(-((w / V_S) ** 2))
    g = tc + (ts - tc) * e
    dg = (ts - tc) * e * (-2.0 * w / V_S**2)
    sgn = np.sign(w)
    ddz_dw = 1.0 - s0 * z * (sgn * g - abs(w) * dg) / g**2
    ddz_dz = -s0 * abs(w) / g
    jm = np.zeros((4, 4))
    jm[0, 0] = -R_ARM / L_ARM
    jm[0, 2] = -K_B / L_ARM
    jm[1, 2] = 1.0
    jm[2, 0] = K_T / J
    jm[2, 2] = (-damping - (S1 * ddz_dw + S2)) / J
    jm[2, 3] = -(s0 + S1 * ddz_dz) / J
    jm[3, 2] = ddz_dw
    jm[3, 3] = ddz_dz
    return jm


# absolute tolerance per state (i [A], theta [rad], omega [rad/s], z [rad])
_ATOL = np.array([1e-12, 1e-14, 1e-12, 1e-16])


def _reference(u, rtol, atol_scale, method):
    """Integrate every sample interval separately; return y(kT) [mm], omega(kT)."""
    x = np.zeros(4)
    ys, ws = [0.0], [0.0]
    kw = {"jac": _jac} if method in ("LSODA", "Radau", "BDF") else {}
    for k, uk in enumerate(u):
        sol = solve_ivp(
            _rhs,
            (k * T, (k + 1) * T),
            x,
            method=method,
            rtol=rtol,
            atol=_ATOL * atol_scale,
            args=(uk,),
            **kw,
        )
        assert sol.success, sol.message
        x = sol.y[:, -1]
        ys.append(G_R * x[1])
        ws.append(x[2])
    return np.array(ys), np.array(ws)


@pytest.fixture(scope="module")
def voltages():
    return _voltages()


@pytest.fixture(scope="module")
def reference(voltages):
    y, w = _reference(voltages, rtol=1e-12, atol_scale=0.1, method="LSODA")
    return {"y": y, "omega": w}


def _run_open_loop(voltages, substep):
    r = ppr.simulate(
        _plant(_lugre()),
        ppr.OpenLoop(list(voltages)),
        reference=0.0,
        duration=DURATION,
        sample_rate=SAMPLE_RATE,
        substep=substep,
        stepper="fixed",  # the fixed step's order is measured
    )
    return r


def _max_err(r, y_ref):
    pos = np.asarray(r.position, dtype=float)
    assert pos.shape == (N + 1,), pos.shape
    err = np.abs(pos - y_ref)
    return float(err.max()), int(err.argmax())


# --------------------------------------------------------------------------
# 1. LuGre open loop vs solve_ivp
# --------------------------------------------------------------------------
def test_reference_is_converged(voltages, reference):
    """The tight LSODA reference agrees with a 100x looser LSODA run and with
    an explicit 8th-order integrator far below the 0.1 nm test tolerance."""
    y = reference["y"]
    y_loose, _ = _reference(voltages, rtol=1e-10, atol_scale=10.0, method="LSODA")
    y_dop, _ = _reference(voltages, rtol=1e-12, atol_scale=0.1, method="DOP853")
    d_loose = np.abs(y - y_loose).max()
    d_dop = np.abs(y - y_dop).max()
    print(
        f"\nreference self-check: |tight - loose| = {d_loose:.3e} mm, "
        f"|LSODA - DOP853| = {d_dop:.3e} mm"
    )
    assert d_loose < 1e-3 * POS_TOL, d_loose
    assert d_dop < 1e-3 * POS_TOL, d_dop


def test_voltage_sequence_exercises_friction_regimes(voltages, reference):
    """The reference trajectory sticks, breaks away, slides both ways and reverses."""
    w = reference["omega"]
    driven = np.abs(np.concatenate([voltages, voltages[-1:]])) > 0
    stuck = driven & (np.abs(w) < 1e-5)  # rad/s, well below the Stribeck velocity
    assert stuck.any(), "no sticking under a nonzero voltage"
    first_stuck = int(np.argmax(stuck))
    assert (w[first_stuck:] > 2.0).any(), "no forward breakaway after sticking"
    assert w.max() > 2.0 and w.min() < -2.0, "no sliding in both directions"
    k_fwd = int(np.argmax(w > 2.0))
    assert (w[k_fwd:] < -2.0).any(), "no reversal from forward to backward sliding"
    k_bwd = int(np.argmax(w < -2.0))
    assert (np.abs(w[k_bwd:]) < 1e-5).any(), "no sticking after backward sliding"


def test_lugre_open_loop_matches_solve_ivp(voltages, reference):
    r = _run_open_loop(voltages, substep=10e-6)
    time = np.asarray(r.time, dtype=float)
    np.testing.assert_allclose(time, np.arange(N + 1) * T, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        np.asarray(r.control, dtype=float)[:N], voltages, rtol=0, atol=1e-15
    )
    err, k = _max_err(r, reference["y"])
    print(f"\nLuGre open loop, substep 10 us: max |y - y_ref| = {err:.3e} mm at t = {k * T:.3f} s")
    assert err <= POS_TOL, (
        f"max position error {err:.3e} mm at sample {k} (t = {k * T:.3f} s) "
        f"exceeds {POS_TOL:.0e} mm; ppr {r.position[k]!r} vs reference {reference['y'][k]!r}"
    )


# --------------------------------------------------------------------------
# 2. Order of convergence
# --------------------------------------------------------------------------
def test_second_order_convergence(voltages, reference):
    substeps = [100e-6, 50e-6, 25e-6]  # all divide the 4 ms sample period
    errs = []
    for h in substeps:
        err, k = _max_err(_run_open_loop(voltages, substep=h), reference["y"])
        errs.append(err)
        print(f"\nsubstep {h * 1e6:.0f} us: max |y - y_ref| = {err:.3e} mm at t = {k * T:.3f} s", end="")
    orders = [np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])]
    print(f"\nobserved orders: {orders[0]:.3f}, {orders[1]:.3f}")
    # the errors must be well above the reference's own error (~1e-12 mm)
    assert min(errs) > 1e-10, f"errors {errs} too close to the reference accuracy"
    for p in orders:
        assert 1.6 <= p <= 2.6, (
            f"observed orders {orders} (errors {errs} mm at substeps {substeps} s) "
            "are not second order"
        )


# --------------------------------------------------------------------------
# 3. Linear plant under P control vs exact ZOH discretisation
# --------------------------------------------------------------------------
KP = 1.0
REF_STEP = 0.1  # mm


def _linear_zoh(inductance):
    """Exact ZOH closed loop. States (i, theta, omega), or (theta, omega) if L = 0."""
    if inductance > 0:
        a = np.array(
            [
                [-R_ARM / inductance, 0.0, -K_B / inductance],
                [0.0, 0.0, 1.0],
                [K_T / J, 0.0, -D_F / J],
            ]
        )
        b = np.array([K_A / inductance, 0.0, 0.0])
        i_theta = 1
    else:
        a = np.array([[0.0, 1.0], [0.0, -(D_F + K_T * K_B / R_ARM) / J]])
        b = np.array([0.0, K_T * K_A / (R_ARM * J)])
        i_theta = 0
    n = len(b)
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a
    m[:n, n] = b
    e = expm(m * T)
    ad, bd = e[:n, :n], e[:n, n]
    x = np.zeros(n)
    ys, us = [0.0], []
    for _ in range(N):
        uk = KP * (REF_STEP - G_R * x[i_theta])
        us.append(uk)
        x = ad @ x + bd * uk
        ys.append(G_R * x[i_theta])
    return np.array(ys), np.array(us)


@pytest.mark.parametrize("inductance", [L_ARM, 0.0], ids=["L=1.1mH", "L=0"])
def test_linear_p_loop_matches_exact_zoh(inductance):
    plant = _plant(None, damping_backward=D_F, inductance=inductance)
    r = ppr.simulate(
        plant,
        ppr.PID(kp=KP),
        reference=REF_STEP,
        duration=DURATION,
        sample_rate=SAMPLE_RATE,
        substep=10e-6,
    )
    y_ref, u_ref = _linear_zoh(inductance)
    err, k = _max_err(r, y_ref)
    u_err = float(np.abs(np.asarray(r.control, dtype=float)[:N] - u_ref).max())
    print(
        f"\nlinear P loop, L = {inductance:g} H: max |y - y_zoh| = {err:.3e} mm "
        f"at t = {k * T:.3f} s, max |u - u_zoh| = {u_err:.3e} V"
    )
    assert err <= POS_TOL, (
        f"L = {inductance:g} H: max position error {err:.3e} mm at sample {k} "
        f"(t = {k * T:.3f} s); ppr {r.position[k]!r} vs exact ZOH {y_ref[k]!r}"
    )
    assert u_err <= KP * err + 1e-12, f"control differs from kp*(r - y_zoh) by {u_err:.3e} V"
