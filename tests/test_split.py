"""``stepper="split"``: the explicit split step against independent oracles and the fixed step.

* LuGre open loop against the tight ``solve_ivp`` reference of ``test_accuracy`` (the plant
  written out again there, no library code), and its second-order convergence.
* The six paper steps under Table 2's PPR: the split step at 10 us against the fixed ROS2 step
  at 1 us, true positions within ``STEP_TOL`` and sensor readings identical.
* The per-run stability check refuses a stiff contact at a long sub-step by name.

Run with ``pytest -s`` to see the measured differences.
"""

import dataclasses

import numpy as np
import pytest
from test_accuracy import DURATION, POS_TOL, SAMPLE_RATE, T, _lugre, _max_err, _plant
from test_accuracy import reference, voltages  # noqa: F401  (the module's fixtures)

import ppr

STEPS = (0.05, 0.1, 0.2, -0.05, -0.1, -0.2)  # mm, the paper's six steps
STEP_TOL = 0.2e-6  # mm (0.2 nm, the bar of issue 12): split at 10 us vs fixed at 1 us


def _split_open_loop(voltages, substep):
    return ppr.simulate(_plant(_lugre()), ppr.OpenLoop(list(voltages)), reference=0.0,
                        duration=DURATION, sample_rate=SAMPLE_RATE, substep=substep,
                        stepper="split")


def test_split_open_loop_matches_solve_ivp(voltages, reference):  # noqa: F811
    err, k = _max_err(_split_open_loop(voltages, 10e-6), reference["y"])
    print(f"\nsplit, LuGre open loop, 10 us: max |y - y_ref| = {err:.3e} mm at t = {k * T:.3f} s")
    assert err <= POS_TOL, f"{err:.3e} mm at sample {k}"


def test_split_is_second_order(voltages, reference):  # noqa: F811
    substeps = [100e-6, 50e-6, 25e-6]
    errs = [_max_err(_split_open_loop(voltages, h), reference["y"])[0] for h in substeps]
    orders = [np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])]
    print(f"\nsplit errors {errs} mm at {substeps} s, orders {orders}")
    assert min(errs) > 1e-10, errs
    for p in orders:
        assert 1.6 <= p <= 2.6, (orders, errs)


def _step(step, stepper, substep):
    return ppr.simulate(ppr.Plant.paper(), ppr.PPR.paper(), reference=step, duration=2.0,
                        substep=substep, stepper=stepper)


@pytest.mark.parametrize("step", STEPS)
def test_split_six_steps_match_the_fixed_step_at_one_microsecond(step):
    fixed = _step(step, "fixed", 1e-6)
    split = _step(step, "split", 10e-6)
    diff = float(np.abs(np.asarray(split.position) - np.asarray(fixed.position)).max())
    print(f"\nstep {step:+} mm: split 10 us vs fixed 1 us, max |dy| = {diff * 1e6:.3f} nm")
    np.testing.assert_array_equal(split.measured, fixed.measured)
    assert diff <= STEP_TOL, f"{diff:.3e} mm"


def test_split_runs_are_bit_identical():
    a, b = _step(0.1, "split", 10e-6), _step(0.1, "split", 10e-6)
    for field in ("position", "measured", "control", "current", "speed", "friction_torque"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_split_refuses_a_stiff_contact_at_a_long_substep():
    stiff = ppr.LuGre.paper()
    stiff = dataclasses.replace(stiff, stiffness_forward=1e5, stiffness_backward=1e5)
    plant = dataclasses.replace(ppr.Plant.paper(), friction=stiff)
    with pytest.raises(ppr.InvalidParameter, match=r"substep.*h sqrt\(K_s / J\).*<= 0\.5") as info:
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.1, substep=1e-3,
                     stepper="split")
    assert info.value.name == "substep"
    # the same contact at 10 us is inside the bounds
    r = ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.1, substep=10e-6,
                     stepper="split")
    assert np.isfinite(r.position).all()


def test_split_refuses_friction_it_does_not_run_by_name():
    plant = ppr.Plant.paper()
    coulomb = dataclasses.replace(plant, friction=ppr.Coulomb.paper())
    with pytest.raises(ppr.InvalidParameter, match="split") as info:
        ppr.simulate(coulomb, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="split")
    assert info.value.name == "stepper"
    with pytest.raises(ppr.InvalidParameter, match="fixed.*exact.*split"):
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="splitt")


def test_cli_runs_the_split_stepper(capsys):
    import ppr.cli

    code = ppr.cli.main(["simulate", "--stepper", "split"])
    out = capsys.readouterr().out
    assert code == 0
    expected = _step(0.1, "split", 10e-6).step_metrics()
    assert f"{expected.settling_time:.4g}" in out
    assert ppr.cli.main(["simulate", "--stepper", "split", "--substep", "1e-3",
                         "--friction", "coulomb"]) != 0


def test_a_sweep_takes_the_split_stepper_and_its_rows_are_the_single_runs():
    sweep = ppr.MonteCarlo(plant=ppr.Plant.paper(), controller=ppr.PPR.paper(),
                           vary={"reference": ppr.SignedUniform(0.05, 0.2),
                                 "plant.friction.stiffness_forward": ppr.Uniform(65.0, 80.0)},
                           duration=1.0, seed=3, stepper="split")
    one = sweep.run(trials=6, threads=1, progress=False)
    two = sweep.run(trials=6, threads=2, chunk_size=4, progress=False)
    assert one.data.tobytes() == two.data.tobytes()
    fixed = dataclasses.replace(sweep, stepper="fixed").run(trials=6, progress=False)
    assert one.data.tobytes() != fixed.data.tobytes()
    for i in range(6):
        m = one.replay(i).step_metrics()
        assert m.settling_time == one.data["settling_time"][i]
        assert m.overshoot_abs == one.data["overshoot_abs"][i]
