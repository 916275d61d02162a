"""Type stubs of the Rust extension ``ppr._core`` (hand-written; keep in step with crates/ppr-py)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
#: The default local error per step of stepper="adaptive", mm.
DEFAULT_STEP_TOLERANCE: float

def paper_plant() -> dict[str, Any]:
    """Rust `Plant::paper()`: dotted `ppr.Plant` field names -> values (field units)."""
    ...
def validate_plant(plant: Any) -> None: ...
def validate_friction(friction: Any) -> None: ...
def validate_sensor(sensor: Any) -> None: ...
def validate_controller(controller: Any) -> None: ...
def simulate(
    plant: Any,
    controller: Any,
    reference: npt.NDArray[np.float64],
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    computation_delay: bool,
    stepper: str = "auto",  # "auto", "fixed", "exact", "split" or "adaptive"; checked by the core
    step_tolerance: float | None = None,  # mm, stepper="adaptive" only (checked for all)
) -> dict[str, Any]:
    """The per-sample signals (read-only float64 arrays, region int8) by name, and the ints
    "refinements", "capped_samples" and "steps"."""
    ...
def simulate_python(
    plant: Any,
    call: Any,  # call(time, reference, measured) if takes_time, else call(reference, measured)
    takes_time: bool,
    region_of: Any,  # None, or the object whose int attribute `region` is read after each step
    reference: npt.NDArray[np.float64],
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
def p_loop(plant: Any, kp: float) -> tuple[float, float, float]: ...
def steady_state_error_band(plant: Any, kp: float) -> tuple[float, float]: ...
def presliding_range(plant: Any) -> tuple[float, float]: ...
def stick_time_constant(plant: Any, ki: float) -> float: ...
def breakaway_voltage(plant: Any) -> tuple[float, float]: ...

# Monte Carlo / parameter sweeps. A distribution is one of ("fixed", v), ("uniform", low, high),
# ("normal", mean, std), ("lognormal", mu, sigma), ("choice", [v, ...]),
# ("signed_uniform", low, high), ("truncated", inner, low, high); grid entries are (path, [v, ...]).
Distribution = tuple[Any, ...]

def sweep_paths(plant: Any, controller: Any) -> list[str]: ...

#: A sweep as the core reads it: (plant, controller, reference mm, duration s, sample_rate Hz,
#: substep s, seed, tolerance mm, stuck_band (low, high) mm, varied [(path, distribution tuple)],
#: grid [(path, [values])], (stepper "auto" | "fixed" | "exact" | "split" | "adaptive", step_tolerance mm)).
SweepArgs = tuple[Any, Any, float, float, float, float, int, float, tuple[float, float],
                  list[tuple[str, Distribution]], list[tuple[str, list[float]]], tuple[str, float]]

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

    def __init__(self, controller: Any, sample_rate: float) -> None: ...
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

    def __init__(self, plant: Any, sample_rate: float, substep: float, seed: int,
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
