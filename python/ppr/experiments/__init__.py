"""The paper's experiments on the simulated table, one function each (for notebooks too).

Each returns a frozen result with its numbers, a markdown table and a plot method.
"""

from .common import STEPS, parallel_map, step_runs
from .identification import IdentificationStudy, identification_study
from .phase_plane import plot_phase_plane
from .pid_search import PidSearch, pid_search
from .pulses import PulseStudy, pulse_study
from .robustness import Robustness, loaded, robustness
from .slips import SlipStudy, find_slips, slip_study
from .steps import StepComparison, step_comparison
from .stick_velocity import StickVelocity, stick_velocity

__all__ = [
    "STEPS", "parallel_map", "step_runs", "IdentificationStudy", "identification_study",
    "plot_phase_plane", "PidSearch", "pid_search", "PulseStudy", "pulse_study",
    "Robustness", "loaded", "robustness", "SlipStudy", "find_slips", "slip_study",
    "StepComparison", "step_comparison", "StickVelocity", "stick_velocity",
]
