"""Type stubs of the Rust extension ``ppr._core`` (hand-written; keep in step with crates/ppr-py)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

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
) -> dict[str, Any]: ...
def sample_times(duration: float, sample_rate: float, substep: float) -> npt.NDArray[np.float64]: ...
def step_metrics(
    time: npt.NDArray[np.float64],
    reference: npt.NDArray[np.float64],
    position: npt.NDArray[np.float64],
    region: npt.NDArray[np.int8],
    tolerance: float,
) -> dict[str, Any]: ...
def p_loop(plant: Any, kp: float) -> tuple[float, float, float]: ...
def steady_state_error_band(plant: Any, kp: float) -> tuple[float, float]: ...
def presliding_range(plant: Any) -> tuple[float, float]: ...
def stick_time_constant(plant: Any, ki: float) -> float: ...
def breakaway_voltage(plant: Any) -> tuple[float, float]: ...

# Monte Carlo / parameter sweeps. A distribution is one of ("fixed", v), ("uniform", low, high),
# ("normal", mean, std), ("lognormal", mu, sigma), ("choice", [v, ...]),
# ("truncated", inner, low, high); grid entries are (path, [v, ...]).
Distribution = tuple[Any, ...]

def sweep_paths(plant: Any, controller: Any) -> list[str]: ...
def sweep_validate(
    plant: Any,
    controller: Any,
    reference: float,
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    tolerance: float,
    varied: list[tuple[str, Distribution]],
    grid: list[tuple[str, list[float]]],
) -> None: ...
def sweep_run(
    plant: Any,
    controller: Any,
    reference: float,
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    tolerance: float,
    varied: list[tuple[str, Distribution]],
    grid: list[tuple[str, list[float]]],
    start: int,
    stop: int,
    threads: int | None,
) -> dict[str, npt.NDArray[Any]]:
    """Columns of length stop - start: "trial" (uint64), "status" (uint8: 0 ok, 1 invalid
    parameters drawn, 2 truncation gave up), each swept path (float64), settling_time,
    overshoot, overshoot_abs, final_error, rise_time, peak, peak_time (float64, NaN unless
    status 0), pulse_count, ramp_count, region_0 .. region_3 (uint32, 0 unless status 0)."""
    ...
def sweep_trial_values(
    plant: Any,
    controller: Any,
    reference: float,
    duration: float,
    sample_rate: float,
    substep: float,
    seed: int,
    tolerance: float,
    varied: list[tuple[str, Distribution]],
    grid: list[tuple[str, list[float]]],
    trial: int,
) -> list[tuple[str, float]]: ...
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
