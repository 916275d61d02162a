"""The stiction spring model and the exact stepper (``ppr.simulate(..., stepper="exact")``).

The exact stepper advances the piecewise-affine plant (stiction spring, or no friction) by
matrix exponentials with the mode switches located to round-off; it is the accuracy oracle of
the fixed sub-step. Units: mm, s, V, N m, rad.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ppr
import ppr.cli

SPRING = dataclasses.replace(ppr.Plant.table1(), friction=ppr.StictionSpring.paper())
NO_FRICTION = dataclasses.replace(ppr.Plant.table1(), friction=None)
U_M = 0.44 / (19.88 * 0.278 / 0.53)  # forward breakaway voltage of Table 1, V


def open_loop() -> ppr.OpenLoop:
    """0.6 s at 250 Hz: a sine of 1.6 u_m (stick, slip both ways), then rest."""
    k = np.arange(150)
    u = np.where(k < 100, 1.6 * U_M * np.sin(2 * np.pi * k / 50), 0.0)
    return ppr.OpenLoop(voltages=tuple(u))


def test_paper_preset_is_table_1_with_the_lugre_damping():
    m = ppr.StictionSpring.paper()
    assert (m.stiffness_forward, m.stiffness_backward) == (72.0, 79.0)
    assert (m.coulomb_forward, m.coulomb_backward, m.static_forward, m.static_backward) == (
        0.20, 0.41, 0.44, 0.67)
    assert m.bristle_damping == ppr.LuGre.paper().bristle_damping
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.stiffness_forward = 1.0  # type: ignore[misc]
    # Eq. (24) works for it: presliding range G_r T_s / K_s
    forward, _ = ppr.analysis.presliding_range(SPRING)
    assert forward == pytest.approx(4 / (2 * math.pi) * 0.44 / 72.0)


@pytest.mark.parametrize("field, bad", [("stiffness_forward", 0.0), ("stiffness_backward", 2e5),
                                        ("bristle_damping", -1.0), ("static_forward", 0.1)])
def test_bad_fields_are_named(field, bad):
    with pytest.raises(ppr.InvalidParameter) as info:
        dataclasses.replace(ppr.StictionSpring.paper(), **{field: bad})
    assert info.value.name == f"plant.friction.{field}"


def test_exact_without_friction_matches_the_fixed_step_at_1us():
    exact = ppr.simulate(NO_FRICTION, open_loop(), reference=0.0, duration=0.6, stepper="exact")
    fine = ppr.simulate(NO_FRICTION, open_loop(), reference=0.0, duration=0.6, substep=1e-6,
                        stepper="fixed")
    assert np.abs(exact.position).max() > 0.01
    # 1e-9 rad at the motor is 6.4e-10 mm at the table
    assert np.abs(exact.position - fine.position).max() < 1e-9 * 4 / (2 * math.pi)


def test_fixed_step_converges_to_the_exact_stepper():
    exact = ppr.simulate(SPRING, open_loop(), reference=0.0, duration=0.6, stepper="exact")
    errors = [np.abs(ppr.simulate(SPRING, open_loop(), reference=0.0, duration=0.6,
                                  substep=h).position - exact.position).max()
              for h in (40e-6, 10e-6, 2.5e-6)]
    assert errors[0] > errors[1] > errors[2]
    order = math.log(errors[0] / errors[2]) / math.log(16.0)
    assert 1.8 < order < 2.3, errors  # switches placed inside the sub-step: second order
    assert errors[1] < 1e-6  # mm, at the default 10 us


def test_exact_runs_are_bit_identical_and_record_their_inputs():
    # +0.2 mm: the step Table 2's PPR settles on this table with every ramp rule (on +0.1 mm
    # the restarting ramp hunts around the target)
    a = ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.2, duration=1.0, stepper="exact")
    b = ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.2, duration=1.0, stepper="exact")
    for name in ppr.SIGNALS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.refinements == 0
    assert a.step_metrics().settling_time < 0.5
    # +0.1 mm, the step this test ran before issue 22, with the ramp unwinding (Eq. 19)
    unwound = dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change="unwind")
    c = ppr.simulate(SPRING, unwound, reference=0.1, duration=1.0, stepper="exact")
    d = ppr.simulate(SPRING, unwound, reference=0.1, duration=1.0, stepper="exact")
    for name in ppr.SIGNALS:
        np.testing.assert_array_equal(getattr(c, name), getattr(d, name))
    assert c.step_metrics().settling_time < 0.5


def test_exact_and_fine_fixed_step_read_the_same_sensor_counts():
    """+0.05 mm PPR step: the 1 us fixed step and the exact stepper agree count for count."""
    exact = ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.05, duration=2.0, stepper="exact")
    fine = ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.05, duration=2.0, substep=1e-6)
    np.testing.assert_array_equal(exact.measured, fine.measured)
    assert np.abs(exact.position - fine.position).max() < 1e-5


@pytest.mark.parametrize("friction", [ppr.LuGre.paper(), ppr.ElastoPlastic.paper(),
                                      ppr.Coulomb.paper()])
def test_exact_stepper_rejects_the_other_models(friction):
    plant = dataclasses.replace(ppr.Plant.table1(), friction=friction)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.simulate(plant, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="exact")
    assert isinstance(info.value, ValueError)
    assert info.value.name == "stepper"
    assert "stepper" in str(info.value) and "StictionSpring" in str(info.value)


def test_unknown_stepper_is_named():
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.1, duration=0.1, stepper="rk4")
    assert info.value.name == "stepper" and '"rk4"' in str(info.value)


def test_cli_runs_the_exact_stepper(capsys):
    code = ppr.cli.main(["simulate", "--friction", "stiction_spring", "--stepper", "exact", "--step", "0.2"])
    out = capsys.readouterr().out
    assert code == 0
    expected = ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.2, duration=2.0,
                            stepper="exact").step_metrics()
    assert f"{expected.settling_time:.4g}" in out


def test_stiction_spring_fields_are_sweepable():
    sweep = ppr.MonteCarlo(plant=SPRING, controller=ppr.PPR.paper(),
                           vary={"plant.friction.stiffness_forward": ppr.Uniform(65.0, 80.0),
                                 "plant.friction.static_forward": ppr.Uniform(0.4, 0.48)},
                           duration=0.3, seed=3)
    out = sweep.run(trials=3)
    values = out.data["plant.friction.stiffness_forward"]
    assert len(values) == 3 and ((65.0 <= values) & (values <= 80.0)).all()


# -- the exact stepper in sweeps (ppr.MonteCarlo(stepper="exact")) and its capped samples --

#: A degenerate contact, T_c = T_s: PPR's steps chatter between stick and slip and some
#: samples hit the exact stepper's cap of 64 mode switches.
DEGENERATE = dataclasses.replace(SPRING, friction=dataclasses.replace(
    ppr.StictionSpring.paper(), coulomb_forward=0.44, coulomb_backward=0.67))


def exact_sweep(plant=DEGENERATE, **changes) -> ppr.MonteCarlo:
    kwargs = dict(plant=plant, controller=ppr.PPR.paper(),
                  vary={"plant.inertia": ppr.Normal(2.02e-3, 4.04e-5),
                        "reference": ppr.Choice([-0.1, 0.05, 0.1])},
                  duration=0.5, seed=3, stepper="exact")
    kwargs.update(changes)
    return ppr.MonteCarlo(**kwargs)


def test_simulation_result_counts_the_capped_samples():
    run = ppr.simulate(DEGENERATE, ppr.PPR.paper(), reference=0.1, duration=0.5, stepper="exact")
    assert isinstance(run.capped_samples, int) and 0 < run.capped_samples < len(run.time)
    assert ppr.simulate(SPRING, ppr.PPR.paper(), reference=0.1, duration=0.5,
                        stepper="exact").capped_samples == 0
    assert ppr.simulate(DEGENERATE, ppr.PPR.paper(), reference=0.1, duration=0.5).capped_samples == 0


def test_exact_sweeps_are_bit_identical_across_threads_chunks_and_a_process_pool():
    from concurrent.futures import ProcessPoolExecutor

    for plant in (SPRING, DEGENERATE):
        sweep = exact_sweep(plant)
        one = sweep.run(30, threads=1, progress=False).data
        assert (one["status"] == 0).all()
        for other in (sweep.run(30, threads=2, chunk_size=7, progress=False).data,
                      sweep.run(30, chunk_size=1, progress=False).data):
            assert other.tobytes() == one.tobytes()
        with ProcessPoolExecutor(2) as pool:
            assert sweep.run(30, executor=pool, chunk_size=4, progress=False).data.tobytes() == one.tobytes()
        # the exact stepper is not the fixed step
        fixed = dataclasses.replace(sweep, stepper="fixed").run(30, threads=2, progress=False).data
        assert fixed["peak"].tobytes() != one["peak"].tobytes()
        assert (fixed["capped_samples"] == 0).all()
    assert one.dtype["capped_samples"] == np.uint32 and (one["capped_samples"] > 0).all()


def test_exact_sweep_rows_replay_with_their_capped_samples():
    import warnings

    out = exact_sweep().run(6, progress=False, keep_trajectories=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
        for i in (0, 5):
            run = out.replay(i)
            assert run.capped_samples == out.data["capped_samples"][i] > 0
            assert run.step_metrics().peak == out.data["peak"][i]
    assert [t.capped_samples for t in out.trajectories] == out.data["capped_samples"][:2].tolist()
    assert "capped_samples" not in out.columns


@pytest.mark.parametrize("plant, stepper, words", [
    (ppr.Plant.table1(), "exact", "StictionSpring"),  # LuGre is not piecewise affine
    (dataclasses.replace(ppr.Plant.table1(), friction=ppr.GMS.paper()), "exact", "GMS"),
    (SPRING, "rk4", '"fixed", "exact", "split" or "adaptive"'),
    (SPRING, 1, '"fixed", "exact", "split" or "adaptive"'),
])
def test_a_sweeps_stepper_is_checked_at_construction(plant, stepper, words):
    with pytest.raises(ppr.InvalidParameter) as info:
        exact_sweep(plant, stepper=stepper)
    assert info.value.name == "stepper" and words in str(info.value)


def test_stepper_is_part_of_the_sweeps_identity():
    fixed = exact_sweep(SPRING, stepper="fixed")
    assert fixed != exact_sweep(SPRING) and hash(fixed) != hash(exact_sweep(SPRING))
    assert ppr.MonteCarlo(plant=SPRING, controller=ppr.PPR.paper()).stepper == "auto"
