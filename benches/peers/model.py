"""The closed loop of W1/W2 written down independently of ppr: parameters and metrics.

Parameters live in one flat float64 vector (indices ``P_*``) so that the numba peer can take
a 2-d array of them, one row per trial. The values are Table 1 / Table 2 of Huang, Chen and
Lee (2004) and ppr's documented LuGre preset (v_s = 5e-3 rad/s, sigma1 = 2 sqrt(mean K_s J),
sigma2 = 0), typed in here, not read from ppr; ``compare.py`` checks them against
``ppr.Plant.paper()`` / ``ppr.PPR.paper()`` before it times anything.

Equations (state ``x = [i, theta, omega, z]``):

* ``L di/dt = K_A u - R i - K_B omega``
* ``J domega/dt = K_T i - D(omega) omega - T_f``, ``D`` forward for ``omega > 0``
* LuGre: ``g(v) = T_c + (T_s - T_c) exp(-(v/v_s)^2)`` (levels on the side of ``v``, forward
  for ``v >= 0``), ``sigma0 = K_s`` on the side of ``z`` (forward for ``z >= 0``),
  ``dz/dt = v - sigma0 |v| z / g(v)``, ``T_f = sigma0 z + sigma1 dz/dt + sigma2 v``
* ``y = G_r theta`` mm, quantised to 1 um (round half away from zero), 250 Hz, ZOH.
* PPR (Table 2): velocity ``(y_m(k) - y_m(k-1)) F_s`` (0 at k = 0); region 0 if
  ``|v| > V_s``, else I if ``|e| > E_I`` (ramp reset), else II if ``|e| > E_II`` (ramp +=
  ``sign(e) S_r``; a ramp against the error's sign restarts at ``sign(e) S_r``, Eq. 18, ppr's
  ``ramp_on_sign_change="restart"``), else III; thresholds with a relative slack of 1e-9.
"""

from __future__ import annotations

import math

import numpy as np

(P_J, P_DF, P_DB, P_GR, P_KA, P_KB, P_KT, P_L, P_R,
 P_KSF, P_KSB, P_TCF, P_TCB, P_TSF, P_TSB, P_VS, P_S1, P_S2,
 P_RES, P_KP, P_VSTICK, P_EI, P_EII, P_UPL, P_SR, P_REF) = range(26)
N_PARAMS = 26

#: Table 1, ppr's LuGre preset and Table 2, by index.
NOMINAL: dict[int, float] = {
    P_J: 2.02e-3, P_DF: 50.46e-3, P_DB: 13.85e-3, P_GR: 4.0 / (2.0 * math.pi),
    P_KA: 19.88, P_KB: 0.278, P_KT: 0.278, P_L: 1.1e-3, P_R: 0.53,
    P_KSF: 72.0, P_KSB: 79.0, P_TCF: 0.20, P_TCB: 0.41, P_TSF: 0.44, P_TSB: 0.67,
    P_VS: 5e-3, P_S1: 2.0 * math.sqrt(0.5 * (72.0 + 79.0) * 2.02e-3), P_S2: 0.0,
    P_RES: 1e-3, P_KP: 1.0, P_VSTICK: 0.05, P_EI: 3e-3, P_EII: 0.5e-3, P_UPL: 0.1,
    P_SR: 1e-3, P_REF: 0.1,
}

#: The paths W2 varies (benches/src/lib.rs, W2_VARIED), their Table 1 value and index here.
W2_VARIED: list[tuple[str, float, int]] = [
    ("plant.friction.coulomb_forward", 0.20, P_TCF),
    ("plant.friction.coulomb_backward", 0.41, P_TCB),
    ("plant.friction.static_forward", 0.44, P_TSF),
    ("plant.friction.static_backward", 0.67, P_TSB),
    ("plant.friction.stiffness_forward", 72.0, P_KSF),
    ("plant.friction.stiffness_backward", 79.0, P_KSB),
    ("plant.damping_forward", 50.46e-3, P_DF),
    ("plant.damping_backward", 13.85e-3, P_DB),
]
W2_SEED = 2005

#: How the ``P_*`` names map onto ppr's attributes (used only for the cross-check).
PPR_ATTRIBUTES: dict[int, str] = {
    P_J: "plant.inertia", P_DF: "plant.damping_forward", P_DB: "plant.damping_backward",
    P_GR: "plant.screw_ratio", P_KA: "plant.amplifier_gain", P_KB: "plant.back_emf_constant",
    P_KT: "plant.torque_constant", P_L: "plant.inductance", P_R: "plant.resistance",
    P_KSF: "plant.friction.stiffness_forward", P_KSB: "plant.friction.stiffness_backward",
    P_TCF: "plant.friction.coulomb_forward", P_TCB: "plant.friction.coulomb_backward",
    P_TSF: "plant.friction.static_forward", P_TSB: "plant.friction.static_backward",
    P_VS: "plant.friction.stribeck_velocity", P_S1: "plant.friction.bristle_damping",
    P_S2: "plant.friction.viscous", P_RES: "plant.sensor.resolution",
    P_KP: "controller.kp", P_VSTICK: "controller.stick_velocity",
    P_EI: "controller.pulse_error_limit", P_EII: "controller.target_tolerance",
    P_UPL: "controller.pulse_level", P_SR: "controller.ramp_slope",
}

SAMPLE_RATE = 250.0
SUBSTEP = 10e-6
DURATION = 2.0
TOLERANCE = 1e-3

#: Columns of a metrics row (as ppr's ``StepMetrics`` / ``SweepResult.data``).
METRICS = ("settling_time", "overshoot", "overshoot_abs", "final_error", "rise_time", "peak",
           "peak_time", "pulse_count", "ramp_count", "region_0", "region_1", "region_2",
           "region_3")


def parameters(overrides: dict[int, float] | None = None) -> np.ndarray:
    """The nominal parameter vector with ``overrides`` (index -> value) applied."""
    p = np.empty(N_PARAMS)
    for k, v in NOMINAL.items():
        p[k] = v
    for k, v in (overrides or {}).items():
        p[k] = v
    return p


def w2_parameters(data: np.ndarray) -> np.ndarray:
    """One parameter row per trial from the drawn columns of ppr's ``SweepResult.data``."""
    rows = np.tile(parameters(), (len(data), 1))
    for path, _, index in W2_VARIED:
        rows[:, index] = data[path]
    rows[:, P_REF] = data["reference"]
    return rows


def loop_size(duration: float = DURATION, sample_rate: float = SAMPLE_RATE,
              substep: float = SUBSTEP) -> tuple[int, int, float, float]:
    """``(intervals N, sub-steps per sample, sub-step h, period T)`` as ppr defines them:
    ``N = round(duration F_s)``, the largest ``h <= substep`` that divides ``T`` evenly."""
    period = 1.0 / sample_rate
    intervals = max(1, round(duration * sample_rate))
    per_sample = max(1, math.ceil(period / substep * (1.0 - 1e-12)))
    return intervals, per_sample, period / per_sample, period


def quantise(position: float, resolution: float) -> float:
    """Nearest multiple of ``resolution``, halves away from zero (Rust's ``f64::round``).

    Plain arithmetic on floats only, so that the numba peer compiles this same function."""
    q = position / resolution
    t = np.trunc(q)
    if abs(q - t) >= 0.5:
        t += np.copysign(1.0, q)
    return t * resolution


#: Relative slack of PPR's region thresholds.
SLACK = 1e-9


def ppr_sample(p: np.ndarray, ym: float, speed: float, ramp: float) -> tuple[float, int, float]:
    """One PPR sample (Table 2) for measurement ``ym`` (mm) and velocity estimate ``speed``
    (mm/s): ``(u V, region, ramp V)``. Plain arithmetic, so that the numba peer compiles this
    same function; both peers run it."""
    e = p[P_REF] - ym
    sign_e = 1.0 if e > 0.0 else (-1.0 if e < 0.0 else 0.0)
    u = p[P_KP] * e
    if abs(speed) > p[P_VSTICK] * (1.0 + SLACK):
        g = 0
    elif abs(e) > p[P_EI] * (1.0 + SLACK):
        g = 1
        ramp = 0.0
        u += p[P_UPL] * sign_e
    elif abs(e) > p[P_EII] * (1.0 + SLACK):
        g = 2
        ramp = sign_e * p[P_SR] if ramp * sign_e < 0.0 else ramp + sign_e * p[P_SR]
        u += ramp
    else:
        g = 3
        u += ramp
    return u, g, ramp


def step_metrics(period: float, reference: float, position: np.ndarray, region: np.ndarray,
                 tolerance: float, out: np.ndarray) -> None:
    """Step metrics of a constant-reference step into ``out`` (columns ``METRICS``).

    Plain loops so that numba can compile the same function (``njit(step_metrics)``).
    """
    n = position.shape[0]
    start = position[0]
    step = reference - start
    direction = 1.0 if step > 0.0 else (-1.0 if step < 0.0 else 0.0)
    settling = math.nan
    for k in range(n - 1, -1, -1):
        if abs(reference - position[k]) > tolerance:
            break
        settling = k * period
    over_abs = 0.0
    peak = 0.0
    peak_time = 0.0
    t10 = math.nan
    t90 = math.nan
    for k in range(n):
        travelled = (position[k] - start) * direction
        over_abs = max(over_abs, (position[k] - reference) * direction)
        if travelled > peak:
            peak = travelled
            peak_time = k * period
        if math.isnan(t10) and travelled >= 0.1 * abs(step):
            t10 = k * period
        if math.isnan(t90) and travelled >= 0.9 * abs(step):
            t90 = k * period
    pulses = 0
    ramps = 0
    counts = np.zeros(4)
    previous = -1
    last_stuck = -1
    for k in range(n):
        r = region[k]
        if 0 <= r < 4:
            counts[r] += 1
        if r == 1 and previous != 1:
            pulses += 1
        if r == 2 and last_stuck != 2:
            ramps += 1
        if r != 0:
            last_stuck = r
        previous = r
    out[0] = settling
    out[1] = 100.0 * over_abs / abs(step) if step != 0.0 else math.nan
    out[2] = over_abs
    out[3] = reference - position[n - 1]
    out[4] = t90 - t10 if step != 0.0 else math.nan
    out[5] = peak
    out[6] = peak_time
    out[7] = pulses
    out[8] = ramps
    out[9:13] = counts


def check_against_ppr(ppr_module: object) -> list[str]:
    """Differences between the typed-in parameters and ppr's presets (empty when equal)."""
    plant = ppr_module.Plant.paper()  # type: ignore[attr-defined]
    controller = ppr_module.PPR.paper()  # type: ignore[attr-defined]
    problems = []
    for index, path in PPR_ATTRIBUTES.items():
        obj: object = {"plant": plant, "controller": controller}[path.split(".")[0]]
        for part in path.split(".")[1:]:
            obj = getattr(obj, part)
        if not math.isclose(float(obj), NOMINAL[index], rel_tol=1e-15, abs_tol=0.0):  # type: ignore[arg-type]
            problems.append(f"{path}: ppr {obj!r}, here {NOMINAL[index]!r}")
    if plant.voltage_limit is not None or plant.sensor.noise_std != 0.0:
        problems.append("ppr's preset has a voltage limit or sensor noise; the peers do not")
    if controller.ramp_reset != "pulse":
        problems.append(f"controller.ramp_reset is {controller.ramp_reset!r}, peers: 'pulse'")
    if controller.ramp_on_sign_change != "restart":
        problems.append(f"controller.ramp_on_sign_change is {controller.ramp_on_sign_change!r}, peers: 'restart'")
    return problems
