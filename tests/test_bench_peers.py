"""The split-step numba peer of benches/ (issue 12's yardstick) models the same closed loop as ppr.

Skipped without numba (CI does not install it: it is in the ``bench`` extra).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")
pytest.importorskip("scipy")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))

import ppr  # noqa: E402
from peers import model, split_step  # noqa: E402

INTERVALS, SUBSTEPS, H, PERIOD = model.loop_size()


def test_parameters_are_ppr_presets() -> None:
    assert model.check_against_ppr(ppr) == []


@pytest.mark.parametrize("step", [0.1, -0.2])
def test_split_step_closed_loop_reads_what_ppr_reads(step: float) -> None:
    run = ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=step, duration=2.0)
    p = model.parameters({model.P_REF: step})
    y, measured, control, region = split_step.closed_loop(p, INTERVALS, SUBSTEPS, H, PERIOD,
                                                          np.empty(0))
    np.testing.assert_array_equal(measured, run.measured)
    np.testing.assert_array_equal(region, run.region)
    np.testing.assert_array_equal(control, run.control)
    # two second-order 10 us schemes, both within a fraction of a nm of the exact solution
    assert np.abs(y - run.position).max() < 1e-6


def test_split_step_is_second_order_under_replayed_voltage() -> None:
    """Halving h cuts the error against the 1.25 us run about 4x (under ppr's voltages)."""
    run = ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=0.1, duration=0.4)
    n = len(run.control) - 1
    control = np.ascontiguousarray(run.control)
    p = model.parameters()

    def position(per_sample: int) -> np.ndarray:
        return split_step.closed_loop(p, n, per_sample, PERIOD / per_sample, PERIOD, control)[0]

    fine = position(3200)
    errors = [np.abs(position(k) - fine).max() for k in (100, 200, 400)]
    assert 3.0 < errors[0] / errors[1] < 5.0
    assert 3.0 < errors[1] / errors[2] < 5.0
