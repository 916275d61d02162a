"""ppr: simulate and control precision pointing axes with stick-slip friction.

Built around the PPR controller (proportional, pulse, ramp) of Huang, Chen and Lee, "Fast
Pointing Control for Systems With Stick-Slip Friction", ASME JDSMC 126 (2004),
DOI 10.1115/1.1789977. The simulator and the controllers are Rust (``ppr._core``).

Units, everywhere: positions mm, time s, voltage V, torque N m, angles rad, motor speed
rad/s, table speed mm/s.

>>> import ppr
>>> r = ppr.simulate(ppr.Plant.table1(), ppr.PPR.paper(), reference=0.1, duration=2.0)
>>> r.step_metrics().settling_time < 0.5
True
"""

from __future__ import annotations

from . import analysis
from . import comparison, design, fidelity, identify
from ._core import __version__
from .axis import Axis, AxisState
from .comparison import Comparison, compare
from .controllers import PID, PPR, Controller, ControllerStepper, OpenLoop, StepController
from .errors import InvalidParameter, PprError, RangeWarning, SimulationDiverged, SweepChunkFailed
from .fidelity import calibrate
from .friction import (GMS, Coulomb, DwellStiction, ElastoPlastic, FrictionModel,
                       FrictionVariation, LuGre, StictionSpring)
from .parameter_files import load_controller
from .monte_carlo import (Choice, Fixed, Grid, LogNormal, MonteCarlo, Normal, SignedUniform,
                          Summary, SweepResult, Truncated, Uniform)
from .plant import Plant, Sensor
from .pid_compensators import AntiHuntPID, DitherPID, LuGreObserverPID
from .simulation import SIGNALS, SimulationResult, StepMetrics, simulate
from .pulse_compensators import ImpulsiveControl, VariablePPR

__all__ = [
    "__version__",
    "analysis",
    "design",
    "identify",
    "fidelity",
    "comparison",
    "calibrate",
    "Plant",
    "Sensor",
    "LuGre",
    "ElastoPlastic",
    "Coulomb",
    "StictionSpring",
    "GMS",
    "FrictionModel",
    "FrictionVariation",
    "DwellStiction",
    "PID",
    "PPR",
    "OpenLoop",
    "Controller",
    "ControllerStepper",
    "load_controller",
    "StepController",
    "simulate",
    "compare",
    "Comparison",
    "Axis",
    "AxisState",
    "SimulationResult",
    "StepMetrics",
    "SIGNALS",
    "InvalidParameter",
    "PprError",
    "RangeWarning",
    "SimulationDiverged",
    "SweepChunkFailed",
    "MonteCarlo",
    "SweepResult",
    "Summary",
    "Fixed",
    "Uniform",
    "SignedUniform",
    "Normal",
    "LogNormal",
    "Truncated",
    "Choice",
    "Grid",
    "VariablePPR",
    "ImpulsiveControl",
    "AntiHuntPID",
    "LuGreObserverPID",
    "DitherPID",
]
