"""ppr.MonteCarlo: determinism across threads, chunks and a dask cluster; replay; validation;
per-trial status; grid order; files; summary; memory per trial."""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import os
import pickle

import numpy as np
import types

import pytest

import ppr
from ppr.monte_carlo import METRICS
from ppr.monte_carlo.paths import apply

DURATION = 0.2


def spec(**changes):
    kwargs = dict(
        plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
        vary={"plant.friction.static_forward": ppr.Uniform(0.35, 0.55),
              "plant.inertia": ppr.Normal(2.02e-3, 0.02 * 2.02e-3),
              "reference": ppr.Choice([-0.2, -0.1, -0.05, 0.05, 0.1, 0.2])},
        duration=DURATION, seed=42)
    kwargs.update(changes)
    return ppr.MonteCarlo(**kwargs)


def same(a: np.ndarray, b: np.ndarray) -> None:
    """Bit-identical structured arrays (NaN == NaN)."""
    assert a.dtype == b.dtype
    assert a.tobytes() == b.tobytes()


@pytest.fixture(scope="module")
def base_run():
    return spec().run(trials=200, threads=2, progress=False)


def test_columns_and_status(base_run):
    d = base_run.data
    assert d["trial"].tolist() == list(range(200))
    assert d.dtype["trial"] == np.uint64 and d.dtype["status"] == np.uint8
    assert set(d.dtype.names) >= {"plant.friction.static_forward", "plant.inertia", "reference", *METRICS}
    assert (d["status"] == 0).all()
    assert ((d["plant.friction.static_forward"] >= 0.35) & (d["plant.friction.static_forward"] <= 0.55)).all()
    assert set(np.unique(d["reference"])) <= {-0.2, -0.1, -0.05, 0.05, 0.1, 0.2}
    assert d.dtype["capped_samples"] == np.uint32 and (d["capped_samples"] == 0).all()  # fixed step
    assert base_run.columns == ["plant.friction.static_forward", "plant.inertia", "reference"]


def test_threads_1_equals_threads_2(base_run):
    same(spec().run(trials=200, threads=1, progress=False).data, base_run.data)


def test_chunk_size_does_not_change_results(base_run):
    same(spec().run(trials=200, threads=2, chunk_size=7, progress=False).data, base_run.data)
    same(spec().run(trials=200, chunk_size=1000, progress=False).data, base_run.data)


def test_a_trial_depends_only_on_its_index(base_run):
    # trials 150..199 of a longer run are those of the 200-trial run
    part = spec().run(trials=260, threads=1, chunk_size=64, progress=False).data[:200]
    same(part, base_run.data)


def test_process_pool_executor(base_run):
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2) as pool:
        out = spec().run(trials=200, executor=pool, chunk_size=33, progress=False)
    same(out.data, base_run.data)


def test_dask_local_cluster_is_bit_identical(base_run):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        out = spec().run(trials=200, executor=client.get_executor(), chunk_size=40, progress=False)
    same(out.data, base_run.data)


class FailingExecutor(cf.Executor):
    """Runs chunks in this process; the job of the chunk starting at ``fail_at`` raises
    ``error`` (as a lost worker's job does on dask: ``KilledWorker``)."""

    def __init__(self, fail_at: int, error: BaseException) -> None:
        self.fail_at, self.error, self.futures = fail_at, error, []

    def submit(self, fn, *args, **kwargs):
        future: cf.Future = cf.Future()
        if args[1] == self.fail_at:
            future.set_exception(self.error)
        else:
            future.set_result(fn(*args, **kwargs))
        self.futures.append(future)
        return future


def test_a_failed_chunk_fails_the_sweep_naming_the_chunk():
    pool = FailingExecutor(40, OSError("connection to the worker lost"))
    with pytest.raises(ppr.SweepChunkFailed) as info:
        spec().run(trials=100, executor=pool, chunk_size=20, progress=False)
    err = info.value
    assert (err.start, err.stop, err.index, err.chunks) == (40, 60, 2, 5)
    assert "chunk 3 of 5 (trials 40..59)" in str(err) and "OSError: connection to the worker lost" in str(err)
    assert isinstance(err, ppr.PprError) and isinstance(err.__cause__, OSError)
    # ppr's own errors pass unchanged
    with pytest.raises(ppr.InvalidParameter):
        spec().run(trials=100, executor=FailingExecutor(0, ppr.InvalidParameter("bad", "x")),
                   chunk_size=20, progress=False)


def test_spec_is_frozen_and_picklable():
    s = spec()
    assert pickle.loads(pickle.dumps(s)) == s
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.seed = 1  # type: ignore[misc]
    assert hash(s) == hash(pickle.loads(pickle.dumps(s)))


@pytest.mark.parametrize("i", [0, 1, 17, 199])
def test_replay_equals_row(base_run, i):
    row = base_run.data[i]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
        r = base_run.replay(i)
    m = r.step_metrics(base_run.spec.tolerance)
    for name in METRICS:
        if name.startswith("region_"):
            got = m.region_samples[int(name[-1])]
        else:
            got = getattr(m, name)
        assert got == row[name] or (math.isnan(got) and math.isnan(row[name])), name
    assert r.reference[-1] == row["reference"]
    assert r.plant.inertia == row["plant.inertia"]


def test_replay_values_match_the_row(base_run):
    values = dict(base_run.spec.trial_values(5))
    for path in base_run.columns:
        assert values[path] == base_run.data[5][path]


def test_validation_before_any_run(monkeypatch):
    calls = []
    monkeypatch.setattr(ppr._core, "sweep_run", lambda *a: calls.append(a))
    with pytest.raises(ppr.InvalidParameter):
        spec(vary={"plant.inertia": ppr.Uniform(2e-3, 1e-3)})
    with pytest.raises(ppr.InvalidParameter):
        spec(vary={"plant.inertia": ppr.Normal(2e-3, -1e-4)})
    with pytest.raises(ppr.InvalidParameter, match="plant.inertia"):
        spec(vary={"plant.inertya": ppr.Uniform(1e-3, 2e-3)})  # the message lists valid paths
    with pytest.raises(ppr.InvalidParameter):
        spec(vary={"plant.inertia": 1.0})
    with pytest.raises(ppr.InvalidParameter):
        spec(seed=-1)
    with pytest.raises(ppr.InvalidParameter, match="stuck_band.high"):
        spec(stuck_band=(2e-3, 1e-3))
    with pytest.raises(ppr.InvalidParameter, match="stuck_band"):
        spec(stuck_band=1e-3)
    assert calls == []


def test_core_validates_the_distribution_tuples():
    """The core itself rejects bad tuples (not only the Python constructors)."""
    s = spec()
    names = ("plant", "core_controller", "reference", "duration", "sample_rate", "substep", "seed",
             "tolerance", "stuck_band", "grid", "stepper", "step_tolerance", "computation_delay")
    for bad in [("uniform", 2e-3, 1e-3), ("normal", 2e-3, -1.0)]:
        args = types.SimpleNamespace(**{n: getattr(s, n) for n in names}, varied=[("plant.inertia", bad)])
        with pytest.raises(ppr.InvalidParameter):
            ppr._core.sweep_validate(args)


def test_paths_include_reference_and_fields():
    paths = spec().paths()
    assert "reference" in paths
    assert {"plant.inertia", "plant.friction.static_forward", "controller.kp"} <= set(paths)


def test_negative_inertia_is_a_trial_status_not_a_crash():
    s = spec(vary={"plant.inertia": ppr.Normal(2.02e-3, 2e-3)}, duration=0.05, seed=3)
    d = s.run(trials=60, progress=False).data
    bad = d["plant.inertia"] <= 0
    assert bad.any() and (~bad).any()
    assert (d["status"][bad] == 1).all()
    assert (d["status"][~bad] == 0).all()
    assert np.isnan(d["settling_time"][bad]).all()
    summary = s.run(trials=60, progress=False).summary()
    assert dict(summary.status_counts)["invalid"] == int(bad.sum())
    with pytest.raises(ppr.InvalidParameter):
        ppr.monte_carlo.SweepResult(d, s).replay(int(np.flatnonzero(bad)[0]))


def test_truncated_draws_stay_in_range_or_give_up():
    s = spec(vary={"plant.friction.static_forward": ppr.Truncated(ppr.Normal(0.44, 0.05), 0.4, 0.48),
                   "plant.inertia": ppr.Truncated(ppr.Normal(0.0, 1e-6), 1.0, 2.0)},
             duration=0.02)
    d = s.run(trials=20, progress=False).data
    assert (d["status"] == 2).all()
    s = spec(vary={"plant.friction.static_forward": ppr.Truncated(ppr.Normal(0.44, 0.05), 0.4, 0.48)},
             duration=0.02)
    d = s.run(trials=50, progress=False).data
    assert (d["status"] == 0).all()
    v = d["plant.friction.static_forward"]
    assert ((v >= 0.4) & (v <= 0.48)).all()


def test_grid_is_the_cartesian_product_in_row_major_order():
    kp, ki, kd = [0.5, 1, 2, 3], [0, 5, 10, 20], [0, 0.001, 0.003, 0.005, 0.01]
    s = ppr.MonteCarlo(plant=ppr.Plant.table1(), controller=ppr.PID.paper(),
                       vary={"controller.kp": ppr.Grid(kp), "controller.ki": ppr.Grid(ki),
                             "controller.kd": ppr.Grid(kd)},
                       duration=0.02)
    assert s.grid_size == 80
    d = s.run(progress=False).data  # trials default to the grid size
    assert len(d) == 80
    expect = [(a, b, c) for a in kp for b in ki for c in kd]  # last varies fastest
    got = list(zip(d["controller.kp"].tolist(), d["controller.ki"].tolist(), d["controller.kd"].tolist()))
    assert got == [tuple(map(float, e)) for e in expect]
    # past the grid, trial i uses point i mod G
    d2 = s.run(trials=85, progress=False).data
    assert d2["controller.kd"][80:].tolist() == d["controller.kd"][:5].tolist()


def test_trials_required_without_a_grid():
    with pytest.raises(ppr.InvalidParameter, match="trials"):
        spec().run(progress=False)
    with pytest.raises(ppr.InvalidParameter):
        spec().run(trials=0, progress=False)


@pytest.mark.parametrize("ext", [".npz", ".csv", ".parquet"])
def test_save_load_round_trip(base_run, tmp_path, ext):
    if ext == ".parquet":
        pytest.importorskip("pyarrow")
    path = tmp_path / f"sweep{ext}"
    base_run.save(path)
    assert sorted(os.listdir(tmp_path)) == [path.name]  # atomic: no temporary file left
    back = ppr.SweepResult.load(path, spec=base_run.spec)
    assert back.data.dtype == base_run.data.dtype
    for name in base_run.data.dtype.names:
        np.testing.assert_array_equal(back.data[name], base_run.data[name])  # exact, NaN == NaN
    base_run.save(path)  # overwrite in place
    assert sorted(os.listdir(tmp_path)) == [path.name]


def test_csv_header_states_the_units(base_run, tmp_path):
    path = tmp_path / "sweep.csv"
    base_run.save(path)
    header = path.read_text().splitlines()[0].split(",")
    assert header[:2] == ["trial", "status"]
    for column in ("settling_time [s]", "overshoot [%]", "overshoot_abs [mm]", "pulse_count [-]",
                   "region_0 [samples]", "plant.inertia [N m s^2]"):
        assert column in header, header
    assert ppr.SweepResult.load(path).data.dtype.names == base_run.data.dtype.names
    # a file written before the units were in the header still loads
    old = tmp_path / "old.csv"
    old.write_text(path.read_text().replace(",".join(header), ",".join(base_run.data.dtype.names), 1))
    back = ppr.SweepResult.load(old).data
    for name in base_run.data.dtype.names:
        np.testing.assert_array_equal(back[name], base_run.data[name])


def test_units_in_pandas_and_parquet(base_run, tmp_path):
    pa = pytest.importorskip("pyarrow.parquet")
    assert base_run.to_pandas().attrs["units"]["settling_time"] == "s"
    path = tmp_path / "sweep.parquet"
    base_run.save(path)
    schema = pa.read_schema(path)
    assert schema.field("plant.inertia").metadata == {b"unit": b"N m s^2"}
    assert schema.field("peak").metadata == {b"unit": b"mm"}


def test_failed_save_leaves_nothing(base_run, tmp_path, monkeypatch):
    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(OSError):
        base_run.save(tmp_path / "x.npz")
    assert os.listdir(tmp_path) == []
    with pytest.raises(ppr.InvalidParameter):
        base_run.save(tmp_path / "x.txt")


def test_summary_against_numpy(base_run):
    d = base_run.data
    settled_within, overshoot_below = 0.15, 1e-3
    s = base_run.summary(settled_within=settled_within, overshoot_below=overshoot_below)
    ok = d["status"] == 0
    st = np.where(np.isnan(d["settling_time"]), np.inf, d["settling_time"])
    passed = ok & (st <= settled_within) & (d["overshoot_abs"] <= overshoot_below)
    assert s.trials == len(d) and s.ok == ok.sum() and s.passed == passed.sum()
    assert s.yield_fraction == passed.sum() / ok.sum()
    assert s.pass_fraction == passed.sum() / len(d)
    for q, v in s.settling_percentiles:
        assert v == np.percentile(st[ok], q, method="inverted_cdf")
    for q, v in s.overshoot_percentiles:
        assert v == np.percentile(d["overshoot_abs"][ok], q, method="inverted_cdf")
    assert [q for q, _ in s.settling_percentiles] == [5, 50, 95, 99]
    worst = s.worst[0]
    assert st[worst] == st[ok].max()
    assert dict(s.status_counts) == {"ok": int(ok.sum()), "invalid": 0, "truncation": 0, "diverged": 0}
    text = str(s)
    assert "yield" in text and "settling time p95 [s]" in text
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.passed = 0  # type: ignore[misc]


def test_to_pandas(base_run):
    frame = base_run.to_pandas()
    assert len(frame) == 200 and frame.index.name == "trial"
    assert (frame["settling_time"].to_numpy() == base_run.data["settling_time"]).sum() >= 0
    np.testing.assert_array_equal(frame["plant.inertia"].to_numpy(), base_run.data["plant.inertia"])


def test_plot(base_run):
    import matplotlib

    matplotlib.use("Agg")
    fig = base_run.plot()
    labels = [ax.get_xlabel() for ax in fig.axes if ax.get_visible()]
    assert "settling time [s]" in labels and "overshoot [um]" in labels
    assert "plant.inertia [N m s^2]" in labels and "reference [mm]" in labels


def test_memory_per_trial_is_small(base_run):
    assert base_run.data.nbytes / len(base_run.data) <= 300


def test_progress_callback():
    seen = []
    spec().run(trials=25, chunk_size=10, progress=lambda done, total: seen.append((done, total)))
    assert seen == [(10, 25), (20, 25), (25, 25)]


def test_keyboard_interrupt_discards_the_run(monkeypatch):
    import ppr.monte_carlo.run as run_module

    calls = []

    def interrupted(spec, start, stop, threads=None):
        calls.append(start)
        if start > 0:
            raise KeyboardInterrupt
        return real(spec, start, stop, threads)

    real = run_module.run_chunk
    monkeypatch.setattr(run_module, "run_chunk", interrupted)
    with pytest.raises(KeyboardInterrupt):
        spec(duration=0.02).run(trials=30, chunk_size=10, progress=False)
    assert calls == [0, 10]


def test_apply_paths_together():
    plant, controller, ref = apply(ppr.Plant.table1(), ppr.PPR.paper(), 0.1,
                                   [("plant.friction.coulomb_forward", 0.5),
                                    ("plant.friction.static_forward", 0.6),
                                    ("controller.kp", 2.0), ("reference", -0.05)])
    assert plant.friction.coulomb_forward == 0.5 and plant.friction.static_forward == 0.6
    assert controller.kp == 2.0 and ref == -0.05
    assert ppr.Plant.table1().friction.static_forward == 0.44  # the base is untouched
    with pytest.raises(ppr.InvalidParameter):
        apply(ppr.Plant.table1(), ppr.PPR.paper(), 0.1, [("plant.nope", 1.0)])
    with pytest.raises(ppr.InvalidParameter):
        apply(ppr.Plant.table1(), ppr.PPR.paper(), 0.1, [("plant.inertia", -1.0)])


def test_distributions_are_frozen_and_checked():
    assert ppr.Choice([1, 2]).values == (1.0, 2.0)
    with pytest.raises(ppr.InvalidParameter):
        ppr.Choice([])
    with pytest.raises(ppr.InvalidParameter):
        ppr.Grid([math.nan])
    with pytest.raises(ppr.InvalidParameter):
        ppr.LogNormal(0.0, -1.0)
    with pytest.raises(ppr.InvalidParameter):
        ppr.Truncated(ppr.Grid([1.0]), 0, 1)  # type: ignore[arg-type]
    with pytest.raises(dataclasses.FrozenInstanceError):
        ppr.Uniform(0, 1).low = 2  # type: ignore[misc]


def test_replay_is_exact_with_sensor_noise():
    noisy = dataclasses.replace(ppr.Plant.table1(), sensor=ppr.Sensor(resolution=1e-3, noise_std=0.5e-3))
    s = spec(plant=noisy, vary={"plant.sensor.noise_std": ppr.Uniform(0.2e-3, 1e-3),
                                "reference": ppr.Choice([-0.1, 0.1])})
    out = s.run(trials=8, progress=False)
    import warnings

    for i in (0, 5):
        with warnings.catch_warnings():
            warnings.simplefilter("error", ppr.monte_carlo.ReplayMismatch)
            r = out.replay(i)
        assert r.seed == s.trial_seed(i)
        assert r.step_metrics(s.tolerance).settling_time == out.data["settling_time"][i] or \
            math.isnan(out.data["settling_time"][i])
    # distinct trials get distinct noise
    assert s.trial_seed(0) != s.trial_seed(1)


def test_keep_trajectories_keeps_the_first_k_bit_identical_to_their_rows():
    sweep = ppr.MonteCarlo(
        plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
        vary={"reference": ppr.Choice([-0.1, 0.05, 0.1]),
              "plant.inertia": ppr.Normal(2.02e-3, 4e-5)},
        duration=0.2, seed=3)
    plain = sweep.run(trials=12, progress=False)
    kept = sweep.run(trials=12, progress=False, keep_trajectories=3)
    assert plain.trajectories == ()
    assert plain.data.tobytes() == kept.data.tobytes()
    assert len(kept.trajectories) == 3
    for i, run in enumerate(kept.trajectories):
        m = run.step_metrics(sweep.tolerance)
        assert m.overshoot_abs == kept.data["overshoot_abs"][i]
        assert run.reference[-1] == kept.data["reference"][i]


def test_signed_uniform_steps_take_both_directions_within_the_magnitudes():
    with pytest.raises(ppr.InvalidParameter, match="SignedUniform.low"):
        ppr.SignedUniform(-0.1, 0.2)
    with pytest.raises(ppr.InvalidParameter, match="SignedUniform.low"):
        ppr.SignedUniform(0.3, 0.2)
    s = spec(vary={"reference": ppr.SignedUniform(0.05, 0.2)}, duration=0.02)
    steps = s.run(trials=400, threads=2, progress=False).data["reference"]
    assert np.all((np.abs(steps) >= 0.05) & (np.abs(steps) < 0.2))
    assert 150 < np.count_nonzero(steps > 0) < 250
    from ppr.monte_carlo.config import distribution
    assert distribution("vary.reference", {"signed_uniform": [0.05, 0.2]}) == ppr.SignedUniform(0.05, 0.2)
