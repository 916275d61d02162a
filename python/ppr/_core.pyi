"""Type stubs of the Rust extension ``ppr._core``: hand-written (keep in step with crates/ppr-py), apart
from the parameter types, generated from the core's descriptions (``python -m ppr.parameter_description``)."""

from typing import Any, Literal, Protocol, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

# --- generated from the core's parameter descriptions: python -m ppr.parameter_description

class PlantParameters(Protocol):
    """The fields of the core's 'plant' parameters."""
    inertia: float  # J: inertia at the motor shaft; finite and > 0 N m s^2
    damping_forward: float  # D for omega > 0: viscous damping; finite and >= 0 N m/(rad/s)
    damping_backward: float  # D for omega <= 0: viscous damping; finite and >= 0 N m/(rad/s)
    screw_ratio: float  # G_r: ball-screw ratio; finite and > 0 mm/rad
    amplifier_gain: float  # K_A: voltage amplifier gain; finite and > 0
    back_emf_constant: float  # K_B: back-EMF constant; finite and >= 0 V/(rad/s)
    torque_constant: float  # K_T: torque constant; finite and > 0 N m/A
    inductance: float  # L: armature inductance (0: algebraic current); finite and >= 0 H
    resistance: float  # R: armature resistance; finite and > 0 ohm
    voltage_limit: float | None  # limit |u| <= voltage_limit on the command (infinite: none); > 0 V, or infinite for none
    friction: LugreParameters | ElastoplasticParameters | CoulombParameters | StictionSpringParameters | GmsParameters | None  # the friction load T_f (none: no friction)
    sensor: SensorParameters  # the position sensor
    command_resolution: float  # D/A resolution: the held command quantised to this step (0: exact); finite and >= 0 V
    ripple_amplitude: float  # A: motor torque ripple A sin(2 pi theta / p + phi) added to K_T i (0: none); finite (N m)
    ripple_period: float  # p: the ripple's period in motor angle (slot period, 2 pi / slots); finite and > 0 rad
    ripple_phase: float  # phi: the ripple's phase at theta = 0; finite (rad)
    amplifier_time_constant: float  # tau_a: the amplifier's first-order lag, bandwidth 1/(2 pi tau_a) (0: ideal; the adaptive steppers); finite and >= 0 s

class SensorParameters(Protocol):
    """The fields of the core's 'sensor' parameters."""
    resolution: float  # quantisation step (0: exact); finite and >= 0 mm
    noise_std: float  # standard deviation of Gaussian noise before quantisation; finite and >= 0 mm
    time_constant: float  # tau_s: the sensor's first-order lag, bandwidth 1/(2 pi tau_s) (0: none; the adaptive steppers); finite and >= 0 s

class FrictionVariationParameters(Protocol):
    """The fields of the core's 'friction_variation' parameters."""
    static_amplitude: float  # relative standard deviation of T_s along the travel; in [0, 1)
    coulomb_amplitude: float  # relative standard deviation of T_c along the travel; in [0, 1)
    stiffness_amplitude: float  # relative standard deviation of K_s along the travel; in [0, 1)
    correlation_length: float  # correlation length l of the fields; in [1e-6, 1e6] mm
    seed: int  # seed of the fields' stream; an integer in [0, 2**64)
    modes: int  # Fourier modes per field; an integer in [1, 64]
    start_position: float  # table position at t = 0 along the fields; in [-1e6, 1e6] mm
    periodic_amplitude: float  # relative amplitude of the periodic part of both levels (the screw's period); in [0, 1)
    period: float  # period P of the periodic part (the lead screw's lead); in [0.001, 1e6] mm
    periodic_phase: float  # phase of the periodic part at y = 0; in [0, 6.283185307179586) rad

class DwellStictionParameters(Protocol):
    """The fields of the core's 'dwell_stiction' parameters."""
    gain: float  # relative rise of T_s after a long dwell; finite and >= 0
    time_constant: float  # dwell time of half the rise; finite and > 0 s
    stuck_speed: float  # speed at or below which a bristle contact counts as stuck; finite and > 0 rad/s
    initial_dwell: float  # dwell time accumulated at t = 0; finite and >= 0 s

class LugreParameters(Protocol):
    """The fields of the core's 'lugre' parameters."""
    stiffness_forward: float  # K_s (sigma0) for positive deflection; in (0, 1e5] N m/rad
    stiffness_backward: float  # K_s (sigma0) for negative deflection; in (0, 1e5] N m/rad
    stribeck_velocity: float  # v_s: Stribeck velocity; finite and > 0 rad/s
    bristle_damping: float  # sigma1: bristle damping; finite and >= 0 N m s/rad
    viscous: float  # sigma2: viscous friction; finite and >= 0 N m s/rad
    coulomb_forward: float  # T_c forward: Coulomb friction torque; finite and >= 0 N m
    coulomb_backward: float  # |T_c| backward: Coulomb friction torque; finite and >= 0 N m
    static_forward: float  # T_s forward: maximum static friction torque (>= T_c); finite and >= 0 N m
    static_backward: float  # |T_s| backward: maximum static friction torque (>= T_c); finite and >= 0 N m
    variation: FrictionVariationParameters | None  # levels and stiffness varied along the travel (none: uniform)
    dwell: DwellStictionParameters | None  # static friction rising with the dwell time (none: constant)

class ElastoplasticParameters(Protocol):
    """The fields of the core's 'elastoplastic' parameters."""
    stiffness_forward: float  # K_s (sigma0) for positive deflection; in (0, 1e5] N m/rad
    stiffness_backward: float  # K_s (sigma0) for negative deflection; in (0, 1e5] N m/rad
    stribeck_velocity: float  # v_s: Stribeck velocity; finite and > 0 rad/s
    bristle_damping: float  # sigma1: bristle damping; finite and >= 0 N m s/rad
    viscous: float  # sigma2: viscous friction; finite and >= 0 N m s/rad
    coulomb_forward: float  # T_c forward: Coulomb friction torque; finite and >= 0 N m
    coulomb_backward: float  # |T_c| backward: Coulomb friction torque; finite and >= 0 N m
    static_forward: float  # T_s forward: maximum static friction torque (>= T_c); finite and >= 0 N m
    static_backward: float  # |T_s| backward: maximum static friction torque (>= T_c); finite and >= 0 N m
    variation: FrictionVariationParameters | None  # levels and stiffness varied along the travel (none: uniform)
    dwell: DwellStictionParameters | None  # static friction rising with the dwell time (none: constant)
    breakaway_ratio: float  # z_ba / z_ss: the purely elastic fraction of the steady-state deflection; in (0, 1)

class CoulombParameters(Protocol):
    """The fields of the core's 'coulomb' parameters."""
    coulomb_forward: float  # T_c forward: Coulomb friction torque; finite and >= 0 N m
    coulomb_backward: float  # |T_c| backward: Coulomb friction torque; finite and >= 0 N m
    static_forward: float  # T_s forward: maximum static friction torque (>= T_c); finite and >= 0 N m
    static_backward: float  # |T_s| backward: maximum static friction torque (>= T_c); finite and >= 0 N m
    variation: FrictionVariationParameters | None  # levels and stiffness varied along the travel (none: uniform)
    dwell: DwellStictionParameters | None  # static friction rising with the dwell time (none: constant)

class StictionSpringParameters(Protocol):
    """The fields of the core's 'stiction_spring' parameters."""
    stiffness_forward: float  # K_s (sigma0) for positive deflection; in (0, 1e5] N m/rad
    stiffness_backward: float  # K_s (sigma0) for negative deflection; in (0, 1e5] N m/rad
    bristle_damping: float  # sigma1: damping of the presliding spring while stuck; finite and >= 0 N m s/rad
    coulomb_forward: float  # T_c forward: Coulomb friction torque; finite and >= 0 N m
    coulomb_backward: float  # |T_c| backward: Coulomb friction torque; finite and >= 0 N m
    static_forward: float  # T_s forward: maximum static friction torque (>= T_c); finite and >= 0 N m
    static_backward: float  # |T_s| backward: maximum static friction torque (>= T_c); finite and >= 0 N m

class GmsParameters(Protocol):
    """The fields of the core's 'gms' parameters."""
    stiffness_forward: float  # K_s (sigma0) for positive deflection; in (0, 1e5] N m/rad
    stiffness_backward: float  # K_s (sigma0) for negative deflection; in (0, 1e5] N m/rad
    coulomb_forward: float  # T_c forward: Coulomb friction torque; finite and >= 0 N m
    coulomb_backward: float  # |T_c| backward: Coulomb friction torque; finite and >= 0 N m
    static_forward: float  # T_s forward: maximum static friction torque (>= T_c); finite and >= 0 N m
    static_backward: float  # |T_s| backward: maximum static friction torque (>= T_c); finite and >= 0 N m
    stribeck_velocity: float  # v_s: Stribeck velocity; finite and > 0 rad/s
    stribeck_shape: float  # delta: Stribeck exponent (2: Gaussian); in (0, 10]
    elements: int  # N: Maxwell-slip elements; an integer in [1, 16]
    spread: float  # p: break-away deflections delta_i proportional to (i/N)^p; in [0, 20]
    attraction: float  # C: attraction parameter of the slipping elements (friction lag); finite and > 0 N m/s
    bristle_damping: float  # sigma1: total damping of the stuck elements; finite and >= 0 N m s/rad
    viscous: float  # sigma2: viscous friction; finite and >= 0 N m s/rad
    asperity_spread: float  # a: asperity multipliers uniform in [1 - a, 1 + a]; in [0, 1)
    seed: int  # seed of the asperity stream; an integer in [0, 2**64)
    element_law: Literal['equal_stiffness', 'equal_force']  # how K_s and T_s are shared among the elements
    variation: FrictionVariationParameters | None  # levels varied along the travel: every element's break-away level scaled at the table position (none: uniform)
    dwell: DwellStictionParameters | None  # static levels rising with the dwell time (none: constant)
    lag_law: Literal['lampaert', 'constant_rate']  # slip relaxation: rate C / |s(v)| (lampaert) or relaxation_rate (constant_rate)
    relaxation_rate: float  # relaxation rate of a slipping element under lag_law constant_rate; finite and > 0 1/s

class PidParameters(Protocol):
    """The fields of the core's 'pid' parameters."""
    kp: float  # K_p: proportional gain; finite and >= 0 V/mm
    ki: float  # K_i: integral gain; finite and >= 0 V/(mm s)
    kd: float  # K_d: derivative gain; finite and >= 0 V s/mm
    derivative: Literal['measurement', 'error']  # what the derivative differentiates

class PprParameters(Protocol):
    """The fields of the core's 'ppr' parameters."""
    kp: float  # K_p: proportional gain (Eq. 10); finite and >= 0 V/mm
    stick_velocity: float  # V_s: speed below which the axis counts as stuck (Eq. 7); finite and >= 0 mm/s
    pulse_error_limit: float  # E_I: error limit below which no pulse is given (Eq. 14); finite and >= 0 mm
    target_tolerance: float  # E_II: target tolerance (Eqs. 13, 30), <= E_I; finite and >= 0 mm
    pulse_level: float  # u_PL: pulse level (Eq. 15); finite and >= 0 V
    ramp_slope: float  # S_r: ramp slope (Eq. 28); finite and >= 0 V/sample
    ramp_reset: Literal['pulse', 'motion', 'never']  # when the ramp command u_r returns to zero
    ramp_on_sign_change: Literal['unwind', 'restart', 'flip']  # what u_r does when the error changes sign while ramping (Eqs. 18-19)

class OpenLoopParameters(Protocol):
    """The fields of the core's 'open_loop' parameters."""
    voltages: Sequence[float]  # the voltages, one per sample, the last one held; V

class VariablePprParameters(Protocol):
    """The fields of the core's 'variable_ppr' parameters."""
    kp: float  # K_p: proportional gain (Eq. 10); finite and >= 0 V/mm
    stick_velocity: float  # V_s: speed below which the axis counts as stuck (Eq. 7); finite and >= 0 mm/s
    pulse_error_limit: float  # E_I: error limit below which no pulse is given (Eq. 14); finite and >= 0 mm
    target_tolerance: float  # E_II: target tolerance (Eqs. 13, 30), <= E_I; finite and >= 0 mm
    pulse_level: float  # u_PL: pulse level (Eq. 15); finite and >= 0 V
    ramp_slope: float  # S_r: ramp slope (Eq. 28); finite and >= 0 V/sample
    ramp_reset: Literal['pulse', 'motion', 'never']  # when the ramp command u_r returns to zero
    ramp_on_sign_change: Literal['unwind', 'restart', 'flip']  # what u_r does when the error changes sign while ramping (Eqs. 18-19)
    pulse_start: float  # u_PL,0: the level of a pulse's first sample, <= pulse_level; finite and >= 0 V
    pulse_growth: float  # S_p: growth of the level per further stuck region-I sample; finite and >= 0 V/sample

class ImpulsiveParameters(Protocol):
    """The fields of the core's 'impulsive' parameters."""
    kp: float  # K_p of the far-field PD law; finite and >= 0 V/mm
    kd: float  # K_d of the far-field PD law (on the measurement); finite and >= 0 V s/mm
    switch_error: float  # E_s: error below which pulses replace the PD law; finite and > 0 mm
    tolerance: float  # error at or below which no pulse is fired, <= switch_error; finite and >= 0 mm
    pulse_height: float  # h: pulse height; finite and > 0 V
    model_gain: float  # a: displacement per squared sample of pulse width; finite and > 0 mm/sample^2
    model_offset: float  # b: displacement offset of the pulse model; finite (mm)
    stop_time: float  # how long the measurement stays unchanged before the next pulse; finite and >= 0 s

class AntiHuntPidParameters(Protocol):
    """The fields of the core's 'anti_hunt_pid' parameters."""
    kp: float  # K_p: proportional gain; finite and >= 0 V/mm
    ki: float  # K_i: integral gain; finite and >= 0 V/(mm s)
    kd: float  # K_d: derivative gain; finite and >= 0 V s/mm
    derivative: Literal['measurement', 'error']  # what the derivative differentiates
    integration_band: float  # the integral integrates only while |e| > integration_band; finite and >= 0 mm
    integral_limit: float | None  # clamp |K_i I| <= integral_limit (infinite: none); > 0 V, or infinite for none
    reset: Literal['never', 'velocity_reversal', 'error_crossing']  # when the integral resets

class LugreObserverPidParameters(Protocol):
    """The fields of the core's 'lugre_observer_pid' parameters."""
    kp: float  # K_p: proportional gain; finite and >= 0 V/mm
    ki: float  # K_i: integral gain; finite and >= 0 V/(mm s)
    kd: float  # K_d: derivative gain; finite and >= 0 V s/mm
    derivative: Literal['measurement', 'error']  # what the derivative differentiates
    observer_gain: float  # k: gain of the observer's correction term; finite and >= 0 1/s
    velocity_time_constant: float  # low-pass time constant of the first-difference velocity (0: raw); finite and >= 0 s
    friction: LugreParameters  # the observer's nominal LuGre model (no variation, no dwell)
    screw_ratio: float  # G_r: table millimetres per motor radian; finite and > 0 mm/rad
    amplifier_gain: float  # K_A: amplifier gain; finite and > 0
    torque_constant: float  # K_T: torque constant; finite and > 0 N m/A
    resistance: float  # R: armature resistance; finite and > 0 ohm

class DitherPidParameters(Protocol):
    """The fields of the core's 'dither_pid' parameters."""
    kp: float  # K_p: proportional gain; finite and >= 0 V/mm
    ki: float  # K_i: integral gain; finite and >= 0 V/(mm s)
    kd: float  # K_d: derivative gain; finite and >= 0 V s/mm
    derivative: Literal['measurement', 'error']  # what the derivative differentiates
    dither_amplitude: float  # A: dither amplitude; finite and >= 0 V
    dither_frequency: float  # f: dither frequency, at most half the sample rate; finite and > 0 Hz
    dither_wave: Literal['square', 'sine']  # the dither's wave

class TargetParameters(Protocol):
    """The fields of the core's 'target' parameters."""
    plant: PlantParameters  # the plant
    controller: PidParameters | PprParameters | OpenLoopParameters | VariablePprParameters | ImpulsiveParameters | AntiHuntPidParameters | LugreObserverPidParameters | DitherPidParameters  # the controller
    reference: float  # the step size; finite (mm)

FrictionParameters = Union[LugreParameters, ElastoplasticParameters, CoulombParameters, StictionSpringParameters, GmsParameters]
ControllerParameters = Union[PidParameters, PprParameters, OpenLoopParameters, VariablePprParameters, ImpulsiveParameters, AntiHuntPidParameters, LugreObserverPidParameters, DitherPidParameters]

# --- end of the generated parameter types

Plant = PlantParameters
Sensor = SensorParameters
Controller = ControllerParameters
FrictionModel = FrictionParameters
#: Every parameter object the core converts.
ParameterObject = Union[PlantParameters, SensorParameters, FrictionParameters, ControllerParameters,
                        FrictionVariationParameters, DwellStictionParameters]

class FieldDict(TypedDict, total=False):
    """One described field (see ppr.parameter_description.FieldDescription)."""
    name: str
    slot: Literal["real", "seed", "count", "choice", "sequence", "optional", "nested", "model"]
    doc: str
    unit: str
    low: float
    low_closed: bool
    high: float
    high_closed: bool
    allowed: str
    choices: list[str]
    kinds: list[str]

__version__: str
#: The default local error per step of stepper="adaptive", mm.
DEFAULT_STEP_TOLERANCE: float

def parameter_description() -> dict[str, list[FieldDict]]:
    """Every described parameter type of the core: kind -> its fields, flat, in order."""
    ...
def core_presets() -> dict[str, dict[str, Any]]:
    """The core's paper() presets (plant, sensor, each friction model, PID, PPR) by kind, as
    dicts of their fields and "_kind" (nested objects as dicts)."""
    ...
def parameters_of(obj: ParameterObject) -> dict[str, Any]:
    """obj converted to the core and back: a dict of its fields and "_kind"."""
    ...
def validate_plant(plant: Plant) -> None: ...
def validate_friction(friction: FrictionModel | None) -> None: ...
def validate_sensor(sensor: Sensor) -> None: ...
def validate_controller(controller: Controller) -> None: ...
def simulate(
    plant: Plant,
    controller: Controller,
    reference: float | npt.NDArray[np.float64],  # one constant value, or one per sample
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    computation_delay: bool,
    stepper: str = "auto",  # "auto", "fixed", "exact", "split" or "adaptive"; checked by the core
    step_tolerance: float | None = None,  # mm, stepper="adaptive" only (checked for all)
) -> dict[str, Any]:
    """The fields of the run's ``SimulationResult`` by name, in field order: the per-sample
    signals (read-only float64 arrays, region int8), the ints "refinements",
    "capped_samples" and "steps", then plant, controller, sample_rate, substep and seed as the
    run used them; and "peak_voltage" (no field), the largest ``|control|``, V."""
    ...
def simulate_python(
    plant: Plant,
    controller: Any,  # the object the result names (call, region_of come from it)
    call: Any,  # call(time, reference, measured) if takes_time, else call(reference, measured)
    takes_time: bool,
    region_of: Any,  # None, or the object whose int attribute `region` is read after each step
    reference: float | npt.NDArray[np.float64],
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    computation_delay: bool,
    stepper: str = "auto",
    step_tolerance: float | None = None,
) -> dict[str, Any]:
    """`simulate` with a controller written in Python (the GIL held throughout); its
    exceptions propagate with a note naming the sample and time."""
    ...
def sample_times(duration: float, sample_rate: float, substep: float) -> npt.NDArray[np.float64]: ...
def step_metrics(
    time: npt.NDArray[np.float64],
    reference: npt.NDArray[np.float64],
    position: npt.NDArray[np.float64],
    measured: npt.NDArray[np.float64],
    region: npt.NDArray[np.int8],
    tolerance: float,
    stuck_band: tuple[float, float],
) -> dict[str, Any]: ...
def p_loop(plant: Plant, kp: float) -> tuple[float, float, float]: ...
def steady_state_error_band(plant: Plant, kp: float) -> tuple[float, float]: ...
def presliding_range(plant: Plant) -> tuple[float, float]: ...
def stick_time_constant(plant: Plant, ki: float) -> float: ...
def breakaway_voltage(plant: Plant) -> tuple[float, float]: ...

# Monte Carlo / parameter sweeps. A distribution is one of ("fixed", v), ("uniform", low, high),
# ("normal", mean, std), ("lognormal", mu, sigma), ("choice", [v, ...]),
# ("signed_uniform", low, high), ("truncated", inner, low, high); grid entries are (path, [v, ...]).
Distribution = tuple[Any, ...]

def sweep_paths(plant: Plant, controller: Controller) -> list[str]: ...

class SweepArgs(Protocol):
    """A sweep as the core reads it, by attribute (ppr.monte_carlo.SweepSpec is one)."""
    plant: Plant
    core_controller: Controller
    reference: float  # mm
    duration: float  # s
    sample_rate: float  # Hz
    substep: float  # s
    seed: int
    tolerance: float  # mm
    stuck_band: tuple[float, float]  # (low, high) mm
    varied: list[tuple[str, Distribution]]
    grid: list[tuple[str, list[float]]]
    stepper: str  # "auto" | "fixed" | "exact" | "split" | "adaptive"
    step_tolerance: float  # mm
    computation_delay: bool  # u(k) held over [(k+1) T, (k+2) T)

def sweep_validate(spec: SweepArgs) -> None: ...
def sweep_run(spec: SweepArgs, start: int, stop: int, threads: int | None) -> dict[str, npt.NDArray[Any]]:
    """Columns of length stop - start: "trial" (uint64), "status" (uint8: 0 ok, 1 invalid
    parameters drawn, 2 truncation gave up, 3 diverged: SimulationDiverged), each swept path (float64), settling_time,
    overshoot, overshoot_abs, final_error, rise_time, peak, peak_time, longest_stuck (float64, NaN unless
    status 0), pulse_count, ramp_count, region_0 .. region_3, capped_samples (uint32, 0 unless
    status 0; capped_samples: samples where the exact stepper hit its cap of mode switches)."""
    ...
def sweep_trial_values(spec: SweepArgs, trial: int) -> list[tuple[str, float]]: ...
def sweep_trial_seed(seed: int, trial: int) -> int:
    """The sensor-noise seed of trial `trial` (pass it as `seed` to `simulate` to replay)."""
    ...

class ControllerStepper:
    """A controller stepping sample by sample: positions mm, output V."""

    def __init__(self, controller: Controller, sample_rate: float) -> None: ...
    def step(self, reference: float, measured: float) -> float: ...
    def reset(self) -> None: ...
    @property
    def region(self) -> int: ...
    @property
    def ramp(self) -> float | None: ...
    @property
    def sample_rate(self) -> float: ...

class Axis:
    """A simulated axis stepped sample by sample: `step(volts) -> measured_mm`."""

    def __init__(self, plant: Plant, sample_rate: float, substep: float, seed: int,
                 computation_delay: bool, stepper: str = "auto",
                 step_tolerance: float | None = None) -> None: ...
    def step(self, voltage: float) -> float: ...
    def reset(self) -> None: ...
    @property
    def time(self) -> float: ...  # s
    @property
    def samples(self) -> int: ...
    @property
    def position(self) -> float: ...  # mm, true
    @property
    def measured(self) -> float: ...  # mm
    @property
    def state(self) -> tuple[float, float, float, float, float]:
        """(current A, angle rad, speed rad/s, friction torque N m, bristle deflection rad)."""
        ...
    @property
    def applied(self) -> float: ...  # V
    @property
    def refinements(self) -> int: ...
    @property
    def capped_samples(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def period(self) -> float: ...  # s
