"""A result whose command leaves a real amplifier's range warns (issue 20).

The paper's plant has no voltage limit, so a step of 1e9 mm "settles" in 0.736 s on a
command of 1e9 V. Such a result carries ``ppr.RangeWarning`` and ``leaves_voltage_range``;
the paper's own runs stay silent.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import ppr
import ppr.cli
from ppr.experiments.common import STEPS
from ppr.simulation import AMPLIFIER_RANGE

PAPER = ppr.Plant.paper()


def test_a_step_of_1e9_mm_warns_and_says_so_on_the_result():
    with pytest.warns(ppr.RangeWarning, match=r"1e\+09 V, beyond the \+-10 V"):
        run = ppr.simulate(PAPER, ppr.PPR.paper(), reference=1e9, duration=2.0)
    assert run.peak_voltage == pytest.approx(1e9, rel=1e-6)
    assert run.voltage_range == AMPLIFIER_RANGE == 10.0
    assert run.leaves_voltage_range
    assert "beyond the +-10 V of a real amplifier" in repr(run)
    assert issubclass(ppr.RangeWarning, UserWarning)


def test_a_python_controller_beyond_10_v_warns_too():
    with pytest.warns(ppr.RangeWarning):
        run = ppr.simulate(PAPER, lambda t, r, y: 10.5, reference=0.1, duration=0.1)
    assert run.peak_voltage == 10.5 and run.leaves_voltage_range


def test_a_command_of_exactly_10_v_either_way_stays_silent_and_one_ulp_more_warns():
    for volts in (10.0, -10.0):
        with warnings.catch_warnings():
            warnings.simplefilter("error", ppr.RangeWarning)
            run = ppr.simulate(PAPER, lambda t, r, y, v=volts: v, reference=0.0, duration=0.01)
        assert run.peak_voltage == 10.0 and not run.leaves_voltage_range
    above = float(np.nextafter(10.0, 11.0))
    with pytest.warns(ppr.RangeWarning):
        run = ppr.simulate(PAPER, lambda t, r, y: -above, reference=0.0, duration=0.01)
    assert run.peak_voltage == above and run.leaves_voltage_range


def test_a_plant_with_a_voltage_limit_clips_and_does_not_warn():
    limited = dataclasses.replace(PAPER, voltage_limit=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.RangeWarning)
        run = ppr.simulate(limited, ppr.PPR.paper(), reference=1e9, duration=0.5)
    assert run.peak_voltage > 1e8 and run.voltage_range == 10.0
    assert not run.leaves_voltage_range
    assert "clipped to the plant's +-10 V" in repr(run)


@pytest.mark.parametrize("controller", [ppr.PPR.paper(), ppr.PID.paper(), ppr.PID(kp=1.0)],
                         ids=["ppr", "pid", "p"])
def test_the_papers_steps_do_not_warn(controller):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.RangeWarning)
        runs = [ppr.simulate(PAPER, controller, reference=s, duration=2.0) for s in (*STEPS, 0.5, -0.5)]
    peaks = [r.peak_voltage for r in runs]
    assert max(peaks) < 1.0, peaks  # measured: PPR 0.6 V, PID 0.53 V on +-0.5 mm
    assert not any(r.leaves_voltage_range for r in runs)


def test_the_cli_prints_the_warning_in_one_line(capsys):
    assert ppr.cli.main(["simulate", "--step", "1e9", "--duration", "0.5"]) == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line]
    assert len(lines) == 1, err
    assert lines[0].startswith("ppr simulate: warning: the command reached 1e+09 V")
    assert ppr.cli.main(["simulate"]) == 0
    assert capsys.readouterr().err == ""
