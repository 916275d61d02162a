"""Identification of the Table 1 quantities from logs of a real axis (Sec. 2, Eq. 24).

Every function takes the arrays a user logs on the axis, sampled at the controller's fixed
rate: ``time`` (s), ``voltage`` (the command ``u`` in V, held from one sample to the next as
a DAC and :func:`ppr.simulate` hold it) and ``position`` (the table position ``y`` in mm as
the sensor reads it). The motor constants ``K_A``, ``K_B``, ``K_T``, ``R``, ``L`` and the
screw ratio ``G_r`` come from the data sheets: pass a :class:`MotorConstants` (or a
:class:`ppr.Plant`, whose constants are taken and whose inertia, damping and friction are
ignored). Motor speed is ``omega = (dy/dt) / G_r`` in rad/s.

The three experiments, one log per direction each:

* :func:`step_response`: open-loop voltage steps without reversal, Eqs. (1)-(4): ``J``,
  ``D`` and ``T_c``;
* :func:`breakaway`: a slow open-loop voltage ramp from rest, Eq. (5): ``u_m`` and ``T_s``;
* :func:`presliding`: a slow position ramp under P control (Fig. 12: ``K_p = 3`` V/mm,
  2 um/s), Eq. (24): ``K_s``.

:func:`table1` runs all six and returns an :class:`Identification`;
:meth:`Identification.plant` makes it a :class:`ppr.Plant` (what was not identified taken
from a friction model's preset and listed by :meth:`Identification.assumed`). The logs a
rig records, their protocol and their CSV files: :mod:`ppr.identify.protocol`
(:func:`write_logs`, :func:`read_logs`, :func:`from_folder`, :meth:`Log.from_csv`). Where
the procedure reads a friction model's values off (LuGre's ``T_s``):
:func:`procedure_bias`. Bad data raise
:class:`ppr.InvalidParameter` naming the argument, its value and what is required.

Where the method departs from the paper's letter, and why:

* Eqs. (1)-(3) neglect the armature inductance. With Table 1's ``L = 1.1`` mH the electrical
  time constant ``L/R = 2.1`` ms is a fifth of the mechanical one, and on the paper plant a
  first-order fit reads ``J`` 5 % and ``T_c`` 6 % high forward (1 % and 3 % backward). :func:`step_response` therefore fits, by
  default (``method="armature"``), the model of Fig. 2(b) with the data-sheet ``L`` kept:
  ``L di/dt = K_A u - R i - K_B omega``, ``J domega/dt = K_T i - D omega - T_c``, with only
  ``J``, ``D`` and the constant friction torque unknown (the paper's "dc component"), plus
  the state at the start of the fitted window. ``method="first_order"`` is the paper's
  Eq. (2) (``L`` neglected); both report the equivalent ``K`` and ``p`` of Eq. (2). The
  model is fitted to the position itself (output error, exact zero-order-hold
  discretisation), not to a differentiated speed, so the sensor's counts and noise enter
  as white measurement error.
* Eq. (24) is fitted with the sensor's quantisation as part of the measurement model
  (interval-censored maximum likelihood, see :func:`presliding`), below the Coulomb level
  when ``T_c`` is known, because above it the count changes of the closed loop dither the
  contact into creep.
"""

# ``step_response``, ``breakaway`` and ``presliding`` name both a submodule and its function;
# imported in this order, the package attribute is the function.
from .constants import MotorConstants
from .log import Log
from .quality import FitQuality
from .step_response import Method, StepResponseFit, step_response
from .breakaway import BreakawayFit, breakaway
from .presliding import PreslidingFit, presliding
from .table import Identification, table1
from .protocol import LOG_NAMES, from_folder, read_logs, run_experiment, write_logs
from .bias import procedure_bias, bias_warnings

__all__ = [
    "MotorConstants",
    "Log",
    "FitQuality",
    "StepResponseFit",
    "BreakawayFit",
    "PreslidingFit",
    "Identification",
    "step_response",
    "breakaway",
    "presliding",
    "table1",
    "LOG_NAMES",
    "run_experiment",
    "write_logs",
    "read_logs",
    "from_folder",
    "procedure_bias",
    "bias_warnings",
]
