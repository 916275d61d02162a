"""How well a fitted model explains its data."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FitQuality:
    """How well a fitted model explains its data.

    Attributes
    ----------
    signal : str
        What was compared, with its unit.
    r_squared : float
        ``1 - SS_res / SS_tot`` of that signal (1 is perfect).
    rms_residual : float
        Root-mean-square residual, in the unit of ``signal``.
    nrmse : float
        ``rms_residual`` divided by the signal's range (max - min).
    samples : int
        Samples used by the fit.
    """

    signal: str
    r_squared: float
    rms_residual: float
    nrmse: float
    samples: int


def _fit_quality(signal: str, measured: np.ndarray, model: np.ndarray) -> FitQuality:
    res = measured - model
    ss_res = float(res @ res)
    dev = measured - measured.mean()
    ss_tot = float(dev @ dev)
    rms = math.sqrt(ss_res / len(res))
    span = float(np.ptp(measured))
    return FitQuality(
        signal=signal,
        r_squared=1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan"),
        rms_residual=rms,
        nrmse=rms / span if span > 0 else float("nan"),
        samples=int(len(res)),
    )
