"""The friction families ``ppr calibrate FAMILY`` fits to the claims: the presets of the
friction registry (:data:`ppr.friction_registry.PRESETS`) that have a calibration box.

Every family starts from Table 1's plant with its registry entry's ``start()`` friction. The
friction levels may move +-20 % around Table 1 (the paper identified them, Sec. 2); the
dynamic parameters (stiffness, Stribeck velocity, damping, breakaway ratio) range widely:
they are what the claims constrain. ``gms_keeps_levels`` is the GMS model with Table 1's
levels kept and fewer free parameters (a smaller search), started from its analytic fit to
C6. ``paper`` is Table 1 itself (an empty box). The calibrated parameter sets shipped with
ppr (``ppr/data/calibrated.json``, read by :mod:`ppr.presets`) are written by ``ppr
calibrate FAMILY --out FILE``, which records, per family, the settings of the run that
produced it, so it can be re-made.
"""

from __future__ import annotations

import dataclasses

from ..friction_registry import calibration_family
from ..plant import Plant

__all__ = ["base_plant", "bounds"]


def base_plant(family: str) -> Plant:
    """Table 1's plant (:meth:`ppr.Plant.paper`) with the family's ``start()`` friction.

    Raises
    ------
    InvalidParameter
        ``family`` is not a calibration family (a retired name names its new one).
    """
    return dataclasses.replace(Plant.paper(), friction=calibration_family(family).start())


def bounds(family: str) -> dict[str, tuple[float, float]]:
    """The family's search box (path -> (low, high), units of the fields)."""
    box = calibration_family(family).box
    assert box is not None  # a calibration family has a box
    return dict(box)
