"""Fidelity: how well a friction model reproduces the paper's evidence, and calibration.

* :mod:`.claims` - the seven claims C1-C7 that together constrain the table's friction;
* :mod:`.evidence` - the simulated evidence they are decided on;
* :mod:`.targets` - calibration targets (presliding, breakaway, pulse, step metric, claim);
* :func:`calibrate` - fit parameters to targets by differential evolution;
* :func:`neighbourhood` - parameter sets drawn around a plant (module ``.parameter_neighbourhood``,
  with :func:`with_values` setting values at dotted paths);
* :func:`robust_claims` - each claim's pass rate over a +-5 % neighbourhood and stochastic tables;
* :data:`COMPARED_PRESET` - the preset the report's fidelity section sets beside ``paper``.
* :func:`search` - the Table 1 GMS friction holding the most claims (module ``.search``);
* :func:`table1_identification` - whether the paper's identification on a plant gives back
  Table 1's ``J``, ``D``, ``T_s``, ``K_s`` within 5 % (module ``.table1_identification``).
"""

from .calibration import CalibrationResult, TargetResidual, calibrate, evaluate_targets
from .claims import CLAIMS, ClaimSpec, ClaimValue
from .evidence import Evidence, gather
from .parameter_neighbourhood import neighbourhood, with_values
from .recording import COMPARED_PRESET
from .robust import HOLD_SHARE, STRETCH_SHARE, ClaimScore, RobustClaims, robust_claims
from .search import (Candidate, Choice, Evaluation, Integer, Real, SearchResult, conflicts,
                     keeps_table1, search, gms_keeps_table1, table1_space)
from .table1_identification import QuantityCheck, Table1Identification, table1_identification
from .targets import (CLAIM_TARGETS, Breakaway, ClaimMargin, Presliding, PulseDisplacement,
                      StepMetric, Target)

__all__ = ["COMPARED_PRESET", "calibrate", "CalibrationResult", "TargetResidual", "evaluate_targets", "with_values",
           "CLAIMS", "ClaimSpec", "ClaimValue", "Evidence", "gather", "HOLD_SHARE", "STRETCH_SHARE", "ClaimScore",
           "RobustClaims", "neighbourhood", "robust_claims", "CLAIM_TARGETS", "Breakaway",
           "ClaimMargin", "Presliding", "PulseDisplacement", "StepMetric", "Target", "search",
           "Candidate", "Choice", "Evaluation", "Integer", "Real", "SearchResult", "conflicts",
           "keeps_table1", "gms_keeps_table1", "table1_space", "QuantityCheck", "Table1Identification",
           "table1_identification"]
