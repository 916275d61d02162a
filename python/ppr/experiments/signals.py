"""Features of sampled runs used by several experiments (all positions in mm, times in s)."""

from __future__ import annotations

import numpy as np

from ..simulation import SimulationResult


def runs_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` of the maximal runs of True in ``mask`` (stop exclusive)."""
    padded = np.r_[False, np.asarray(mask, dtype=bool), False]
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def pulse_widths(result: SimulationResult) -> list[int]:
    """Widths (samples) of the PPR pulses: runs of consecutive region-I samples (Sec. 3.4)."""
    return [stop - start for start, stop in runs_of(result.region == 1)]


def time_to_band(result: SimulationResult, tolerance: float) -> float:
    """First sample time with ``|r - y| <= tolerance`` (true position), s; NaN if never."""
    inside = np.flatnonzero(np.abs(result.reference - result.position) <= tolerance)
    return float(result.time[inside[0]]) if inside.size else float("nan")


