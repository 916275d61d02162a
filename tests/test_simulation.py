"""`ppr.simulate` and its result: the paper's PPR claims, PID for the record, determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ppr

STEPS = [0.05, 0.1, 0.2, -0.05, -0.1, -0.2]
COUNT = 1e-3  # mm: one sensor count


@pytest.fixture(scope="module")
def plant() -> ppr.Plant:
    return ppr.Plant.table1()


@pytest.mark.parametrize("step", STEPS)
def test_ppr_points_within_one_micrometre_in_half_a_second_without_overshoot(plant, step):
    run = ppr.simulate(plant, ppr.PPR.paper(), reference=step, duration=2.0)
    m = run.step_metrics(tolerance=COUNT)
    print(f"PPR {step:+.2f} mm: settles to 1 um at {m.settling_time:.3f} s, overshoot "
          f"{m.overshoot_abs * 1e3:.2f} um, final error {m.final_error * 1e3:+.2f} um, "
          f"{m.pulse_count} pulses, {m.ramp_count} ramps, regions {m.region_samples}")
    assert m.settling_time <= 0.5
    assert m.overshoot_abs <= 1.5 * COUNT
    assert abs(m.final_error) <= COUNT
    # the default (stepper="auto": error-controlled ROS2 here) reads what the fixed 10 us step
    # reads, sample for sample, and that one needs no refinement on the paper's steps
    fixed = ppr.simulate(plant, ppr.PPR.paper(), reference=step, duration=2.0, stepper="fixed")
    assert fixed.refinements == 0
    assert np.array_equal(fixed.measured, run.measured)
    assert np.array_equal(fixed.control, run.control)
    # every region of Table 2 is used on the way
    assert m.pulse_count >= 1 and m.ramp_count >= 1 and m.region_samples[3] > 0


def test_best_pid_of_the_paper_is_recorded(plant):
    """The paper's best PID (1, 10, 0.003) on the same steps. Its figures (10-60 % overshoot,
    1.5-2 s) are a fidelity question (a later issue): recorded here, not asserted."""
    rows = []
    for step in STEPS:
        m = ppr.simulate(plant, ppr.PID.paper(), reference=step, duration=2.0).step_metrics()
        rows.append((step, m.settling_time, m.overshoot, m.final_error * 1e3))
        assert np.isfinite(m.overshoot)
    print("\nPID (1, 10, 0.003): step [mm], settling to 1 um [s], overshoot [%], final error [um]")
    for row in rows:
        print("  %+.2f  %6.3f  %6.2f  %+.2f" % row)


def test_identical_runs_are_bit_identical(plant):
    noisy = dataclasses.replace(plant, sensor=ppr.Sensor(resolution=1e-3, noise_std=0.3e-3))
    a = ppr.simulate(noisy, ppr.PPR.paper(), reference=0.1, duration=1.0, seed=5)
    b = ppr.simulate(noisy, ppr.PPR.paper(), reference=0.1, duration=1.0, seed=5)
    c = ppr.simulate(noisy, ppr.PPR.paper(), reference=0.1, duration=1.0, seed=6)
    for name in ppr.SIGNALS:
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.measured.tobytes() != c.measured.tobytes()


def test_sensor_quantises_to_its_resolution(plant):
    run = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.5)
    counts = run.measured / 1e-3
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.all(np.abs(run.measured - run.position) <= 0.5e-3 + 1e-12)


def test_noise_has_the_requested_spread():
    plant = dataclasses.replace(ppr.Plant.table1(), friction=None,
                                sensor=ppr.Sensor(resolution=0.0, noise_std=2e-3))
    run = ppr.simulate(plant, ppr.OpenLoop([0.0]), reference=0.0, duration=20.0)
    noise = run.measured - run.position
    assert abs(noise.mean()) < 3 * 2e-3 / np.sqrt(noise.size)
    assert noise.std() == pytest.approx(2e-3, rel=0.05)  # 5001 draws: 1 % standard error


def test_result_shapes_units_and_velocity_estimate(plant):
    run = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=2.0)
    assert run.time.shape == (501,)
    assert run.time[-1] == pytest.approx(2.0)
    assert run.region.dtype == np.int8
    assert set(np.unique(run.region)) <= {0, 1, 2, 3}
    np.testing.assert_allclose(run.velocity_estimate[1:], np.diff(run.measured) * 250.0, rtol=1e-12)
    assert run.velocity_estimate[0] == 0.0
    with pytest.raises(ValueError):
        run.position[0] = 1.0  # results are read-only
    # simulate fills the frozen result without its __init__: every field is there, and the
    # object equals one built through the constructor
    names = [f.name for f in dataclasses.fields(ppr.SimulationResult)]
    assert sorted(vars(run)) == sorted(names)
    assert ppr.SimulationResult(**{n: getattr(run, n) for n in names}) == run


@pytest.mark.parametrize("duration", [1 / 250, 16.38, 16.384], ids=["1", "4096", "4097"])
def test_a_float_reference_an_array_and_a_list_give_one_result_at_any_length(plant, duration):
    # short results are copied into numpy's memory, long ones keep the core's buffers: both
    # read-only, the fields in their declared order, the inputs as the run used them
    runs = [ppr.simulate(plant, ppr.PPR.paper(), reference=r, duration=duration,
                         sample_rate=sample_rate, seed=seed)
            for r, sample_rate, seed in [(0.1, 250.0, 0), (np.array([0.1]), 250, np.uint64(0)),
                                         ([0.1], np.float32(250.0), 0)]]
    names = [f.name for f in dataclasses.fields(ppr.SimulationResult)]
    for run in runs:
        assert list(vars(run)) == names
        assert run.time.shape == (round(duration * 250) + 1,)
        assert (type(run.sample_rate), type(run.substep), type(run.seed)) == (float, float, int)
        for name in ppr.SIGNALS:
            assert not getattr(run, name).flags.writeable, name
            assert getattr(run, name).tobytes() == getattr(runs[0], name).tobytes(), name
        assert (run.steps, run.refinements, run.sample_rate) == (runs[0].steps,
                                                                runs[0].refinements, 250.0)


def test_pid_run_has_no_regions(plant):
    run = ppr.simulate(plant, ppr.PID(kp=1.0), reference=0.1, duration=0.2)
    assert np.all(run.region == -1)
    np.testing.assert_allclose(run.control, 1.0 * (0.1 - run.measured), rtol=0, atol=1e-15)


def test_reference_as_array_and_function(plant):
    t = np.arange(251) * (1.0 / 250.0)  # the sample times k T, as the core forms them
    ramp = 0.05 * t
    a = ppr.simulate(plant, ppr.PID(kp=3.0), reference=ramp, duration=1.0)
    b = ppr.simulate(plant, ppr.PID(kp=3.0), reference=lambda time: 0.05 * time, duration=1.0)
    np.testing.assert_array_equal(a.reference, ramp)
    assert a.position.tobytes() == b.position.tobytes()
    np.testing.assert_array_equal(a.time, t)


def test_voltage_limit_clips_what_the_plant_sees(plant):
    limited = dataclasses.replace(plant, voltage_limit=0.05)
    free = ppr.simulate(plant, ppr.PID(kp=1.0), reference=0.2, duration=0.5)
    slow = ppr.simulate(limited, ppr.PID(kp=1.0), reference=0.2, duration=0.5)
    assert slow.control[0] == free.control[0] == pytest.approx(0.2)  # the command itself
    assert slow.position[10] < 0.5 * free.position[10]
    # at standstill the current follows the clipped voltage: K_A u / R
    assert np.max(np.abs(slow.current)) <= plant.amplifier_gain * 0.05 / plant.resistance + 1e-9


def test_computation_delay_shifts_the_input_by_one_sample(plant):
    voltages = np.r_[0.0, 0.2, np.zeros(49)]
    now = ppr.simulate(plant, ppr.OpenLoop(voltages), reference=0.0, duration=0.2)
    late = ppr.simulate(plant, ppr.OpenLoop(np.r_[voltages[1:], 0.0]), reference=0.0,
                        duration=0.2, computation_delay=True)
    assert now.position.tobytes() == late.position.tobytes()


def test_to_pandas_and_plot(plant, tmp_path):
    import pandas as pd

    run = ppr.simulate(plant, ppr.PPR.paper(), reference=0.05, duration=1.0)
    frame = run.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == list(ppr.SIGNALS)
    assert frame.index.name == "time" and len(frame) == 251
    import matplotlib

    matplotlib.use("Agg")
    fig = run.plot()
    path = tmp_path / "step.png"
    fig.savefig(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "position [mm]" in labels and "control [V]" in labels


def test_metrics_match_a_direct_computation(plant):
    run = ppr.simulate(plant, ppr.PID.paper(), reference=0.1, duration=2.0)
    m = run.step_metrics(tolerance=2e-3)
    outside = np.flatnonzero(np.abs(run.reference - run.position) > 2e-3)
    expected = run.time[outside[-1] + 1] if outside.size and outside[-1] + 1 < run.time.size else np.nan
    assert m.settling_time == expected
    assert m.overshoot_abs == pytest.approx(max(0.0, run.position.max() - 0.1), abs=1e-15)
    assert m.overshoot == pytest.approx(100 * m.overshoot_abs / 0.1)
    assert m.final_error == 0.1 - run.position[-1]


def _longest_stuck(run, low, high):
    e = np.abs(run.reference - run.measured)
    inside = (e >= low - 1e-9) & (e <= high + 1e-9)
    best, k, n = 0.0, 0, len(e)
    while k < n:
        if not inside[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and inside[j + 1] and run.measured[j + 1] == run.measured[k]:
            j += 1
        best = max(best, (run.time[j + 1] if j + 1 < n else run.time[j]) - run.time[k])
        k = j + 1
    return best


@pytest.mark.parametrize("band", [(1.5e-3, 4e-3), (0.5e-3, 1.5e-3), (0.0, 0.0)])
def test_longest_stuck_matches_a_direct_computation(plant, band):
    run = ppr.simulate(plant, ppr.PID.paper(), reference=-0.1, duration=2.0)
    m = run.step_metrics(stuck_band=band)
    assert m.stuck_band == band
    assert m.longest_stuck == pytest.approx(_longest_stuck(run, *band), abs=1e-12)
    with pytest.raises(ppr.InvalidParameter, match="stuck_band.high"):
        run.step_metrics(stuck_band=(2e-3, 1e-3))


def test_ctrl_c_stops_a_long_run_promptly():
    import signal
    import subprocess
    import sys
    import time

    script = (
        "import ppr, signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)  # even if the parent ignores it\n"
        "print('started', flush=True)\n"
        "try:\n"
        # the fixed step: the default (adaptive) rests in long steps and is done in a second
        # (its Ctrl-C test: tests/test_adaptive.py)
        "    ppr.simulate(ppr.Plant.table1(), ppr.PPR.paper(), reference=0.1, duration=3000.0,\n"
        "                 stepper='fixed')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(7)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.0)  # well inside the run (about 10 minutes of work)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    waited = time.monotonic() - sent
    assert proc.returncode == 7, out
    assert "interrupted" in out
    print(f"stopped {waited:.2f} s after SIGINT")


def test_step_metrics_repr_states_units_and_never(plant):
    run = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.5)
    m = run.step_metrics()
    text = repr(m)
    assert f"settling_time={m.settling_time:.6g} s," in text
    assert f"overshoot={m.overshoot:.6g} %" in text and f"peak={m.peak:.6g} mm" in text
    assert "tolerance=0.001 mm" in text and "stuck_band=(0.0015, 0.004) mm" in text
    short = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.01).step_metrics()
    assert np.isnan(short.settling_time) and np.isnan(short.rise_time)
    assert "settling_time=never" in repr(short) and "rise_time=never" in repr(short)
    assert "nan" not in repr(short)
