"""Sweeps streamed to a Parquet dataset, resumable after a crash (issue 24).

``MonteCarlo.run(out="x.parquet")`` writes one part file per chunk; a run killed with
SIGKILL and resumed gives the same files, bit for bit, as an undisturbed run; a different
spec is refused; a Dask cluster's workers write the same files; an unwritable path or a full
disk fails at once, keeping the finished chunks.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import ppr
import ppr.cli
from ppr.files import WriteError
from ppr.monte_carlo import dataset as ds
from ppr.monte_carlo import streaming
from ppr.monte_carlo.summary import summarize, summarize_batches

pa = pytest.importorskip("pyarrow")
import pyarrow.dataset as pads  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

TRIALS, CHUNK = 250, 60  # 5 chunks, the last short


def spec(**changes) -> ppr.MonteCarlo:
    kwargs = dict(plant=ppr.Plant.table1(), controller=ppr.PPR.paper(),
                  vary={"plant.inertia": ppr.Normal(2.02e-3, 4.04e-5),
                        "reference": ppr.Choice([-0.1, 0.05, 0.1]),
                        "controller.kp": ppr.Grid([0.8, 1.0])},
                  duration=0.2, seed=5)
    kwargs.update(changes)
    return ppr.MonteCarlo(**kwargs)


def files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def memory() -> ppr.SweepResult:
    return spec().run(TRIALS, chunk_size=CHUNK, progress=False)


@pytest.fixture(scope="module")
def streamed(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("ref") / "study.parquet"
    spec().run(TRIALS, chunk_size=CHUNK, progress=False, out=path)
    return path


def same_summary(a, b) -> None:
    assert str(a) == str(b)
    for field in ("trials", "ok", "passed", "never_settled", "settling_percentiles",
                  "overshoot_percentiles", "status_counts", "worst"):
        assert getattr(a, field) == getattr(b, field), field


def test_streamed_rows_equal_the_in_memory_ones(memory, streamed):
    names = sorted(os.listdir(streamed))
    assert names == [ds.MANIFEST] + [f"part-{k:06d}.parquet" for k in range(5)]
    opened = ppr.SweepResult.open(streamed, spec())
    assert len(opened) == TRIALS and opened.missing == []
    assert opened.data.dtype == memory.data.dtype
    assert opened.data.tobytes() == memory.data.tobytes()  # bit for bit, NaN included
    # each part holds its chunk, in trial order
    part = pq.read_table(streamed / "part-000004.parquet")
    assert part.column("trial").to_pylist() == list(range(240, 250))


def test_streamed_summary_equals_the_in_memory_one(memory, streamed):
    opened = ppr.SweepResult.open(streamed)
    for criteria in ((0.5, 1.5e-3), (0.1, 1e-4)):
        same_summary(opened.summary(*criteria), memory.summary(*criteria))
    assert memory.summary().ok > 0


def test_summary_in_passes_equals_numpy():
    """Past EXACT_IN_MEMORY ok trials the percentiles are selected in passes over the batches."""
    rng = np.random.default_rng(3)
    for n in (1, 7, 1000, 4099):
        data = np.zeros(n, dtype=[("trial", "u8"), ("status", "u1"), ("settling_time", "f8"),
                                  ("overshoot_abs", "f8")])
        data["trial"] = np.arange(n)
        data["status"] = rng.choice([0, 0, 0, 1, 3], n)
        data["settling_time"] = np.where(rng.random(n) < 0.1, np.nan, np.round(rng.exponential(0.2, n), 3))
        data["overshoot_abs"] = np.round(rng.exponential(1e-3, n), 6)
        batches = lambda: [data[i:i + 97] for i in range(0, n, 97)][::-1]  # noqa: E731
        same_summary(summarize_batches(batches, 0.3, 1e-3, exact_in_memory=0), summarize(data, 0.3, 1e-3))


def test_units_and_spec_are_recorded(streamed):
    schema = pq.read_schema(streamed / "part-000000.parquet")
    assert schema.field("plant.inertia").metadata == {b"unit": b"N m s^2"}
    assert schema.field("settling_time").metadata == {b"unit": b"s"}
    recorded = json.loads(schema.metadata[b"ppr_sweep"])
    manifest = json.loads((streamed / ds.MANIFEST).read_text())
    assert manifest["spec"] == recorded
    assert manifest["digest"] == schema.metadata[b"ppr_sweep_digest"].decode() == ds.digest(recorded)
    assert recorded["seed"] == 5 and recorded["duration"] == 0.2 and recorded["chunk_size"] == CHUNK
    assert recorded["plant"] == repr(ppr.Plant.table1()) and recorded["controller"] == repr(ppr.PPR.paper())
    assert set(recorded["vary"]) == {"plant.inertia", "reference", "controller.kp"}
    assert recorded["stepper"] == "auto" and recorded["trials"] == TRIALS and recorded["ppr_version"]


def test_plain_readers_read_the_files(memory, streamed):
    pd = pytest.importorskip("pandas")
    table = pads.dataset(streamed, format="parquet").to_table().sort_by("trial")
    assert table.num_rows == TRIALS
    np.testing.assert_array_equal(table.column("settling_time").to_numpy(), memory.data["settling_time"])
    frame = pd.read_parquet(streamed).sort_values("trial")
    np.testing.assert_array_equal(frame["plant.inertia"].to_numpy(), memory.data["plant.inertia"])
    # ppr's own reader: a column subset and a filter
    opened = ppr.SweepResult.open(streamed)
    sub = opened.to_pandas(columns=["overshoot_abs"], filter=pads.field("trial") >= 200)
    assert list(sub.columns) == ["overshoot_abs"] and sub.index.tolist() == list(range(200, 250))
    assert sub.attrs["units"] == {"overshoot_abs": "mm"}
    np.testing.assert_array_equal(sub["overshoot_abs"].to_numpy(), memory.data["overshoot_abs"][200:])


def test_replay_of_a_streamed_trial(memory, streamed):
    opened = ppr.SweepResult.open(streamed, spec())
    i = int(np.flatnonzero(memory.data["status"] == 0)[3])
    with_row = opened.replay(i)
    assert with_row.step_metrics(1e-3).settling_time == memory.replay(i).step_metrics(1e-3).settling_time
    with pytest.raises(ppr.InvalidParameter, match="seed"):
        ppr.SweepResult.open(streamed, spec(seed=6))
    with pytest.raises(ppr.InvalidParameter, match="replay needs the sweep"):
        ppr.SweepResult.open(streamed).replay(i)


KILLED = """
import sys
import ppr
sys.path.insert(0, {tests!r})
from test_sweep_streaming import spec
spec().run({trials}, chunk_size={chunk}, threads=1, progress=False, out={out!r})
"""


def test_sigkill_then_resume_equals_an_undisturbed_run(tmp_path):
    trials, chunk = 1200, 40  # 30 chunks, about 20 ms each on one core
    killed = tmp_path / "killed.parquet"
    script = KILLED.format(tests=str(Path(__file__).parent), trials=trials, chunk=chunk, out=str(killed))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env)
    deadline = time.monotonic() + 60
    try:
        while not (killed.is_dir() and len(list(killed.glob("part-*.parquet"))) >= 3):
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "no part file after 60 s"
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    parts = sorted(p.name for p in killed.glob("part-*.parquet"))
    assert 3 <= len(parts) < 30, parts
    assert ppr.SweepResult.open(killed).missing  # not finished
    seen = []
    resumed = spec().run(trials, threads=1, out=killed, resume=True,
                         progress=lambda done, total: seen.append((done, total)))
    assert seen[-1][0] == seen[-1][1] == trials - chunk * len(parts)  # only the rest ran
    undisturbed = tmp_path / "undisturbed.parquet"
    spec().run(trials, chunk_size=chunk, threads=1, out=undisturbed, progress=False)
    assert files(killed) == files(undisturbed)  # every part and the manifest, bit for bit
    assert not [n for n in os.listdir(killed) if n.startswith(".")]  # the killed run's temp file went
    assert resumed.data.tobytes() == ppr.SweepResult.open(undisturbed).data.tobytes()


def test_resume_with_another_spec_is_refused(streamed, tmp_path):
    before = files(streamed)
    with pytest.raises(ppr.InvalidParameter, match=r"seed: 5 in the dataset, 6 here") as info:
        spec(seed=6).run(TRIALS, out=streamed, resume=True, progress=False)
    assert info.value.name == "seed"
    with pytest.raises(ppr.InvalidParameter, match=r"duration: 0\.2 in the dataset, 0\.3 here.*trials"):
        spec(duration=0.3).run(TRIALS + 1, out=streamed, resume=True, progress=False)
    with pytest.raises(ppr.InvalidParameter, match="chunk_size"):
        spec().run(TRIALS, out=streamed, resume=True, chunk_size=50, progress=False)
    assert files(streamed) == before  # nothing touched


def test_resume_of_a_finished_sweep_runs_nothing(streamed):
    before = files(streamed)
    seen = []
    spec().run(TRIALS, out=streamed, resume=True, progress=lambda d, t: seen.append((d, t)))
    assert seen == [] and files(streamed) == before


def test_an_existing_dataset_is_never_overwritten(streamed, tmp_path):
    before = files(streamed)
    with pytest.raises(WriteError, match="not empty.*resume=True"):
        spec().run(TRIALS, chunk_size=CHUNK, out=streamed, progress=False)
    assert files(streamed) == before
    plain = tmp_path / "old.parquet"
    plain.write_bytes(b"a file")
    with pytest.raises(WriteError, match="not a folder"):
        spec().run(10, out=plain, progress=False)
    assert plain.read_bytes() == b"a file"
    empty = tmp_path / "empty.parquet"
    empty.mkdir()
    spec().run(10, out=empty, progress=False)  # an empty folder is fine
    with pytest.raises(ppr.InvalidParameter, match="out"):
        spec().run(10, out=tmp_path / "x.npz", progress=False)
    with pytest.raises(ppr.InvalidParameter, match="resume"):
        spec().run(10, resume=True, progress=False)


def test_unwritable_path_fails_before_any_trial(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    ran = []
    with pytest.raises(WriteError) as info:
        spec().run(TRIALS, out=blocker / "study.parquet", progress=lambda d, t: ran.append(d))
    assert ran == [] and "\n" not in str(info.value) and str(blocker / "study.parquet") in str(info.value)


def test_full_disk_fails_at_the_first_chunk_and_keeps_the_finished(tmp_path, monkeypatch, memory):
    path = tmp_path / "study.parquet"
    real = pq.write_table
    calls = []

    def full(table, where, **kw):
        calls.append(1)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(table, where, **kw)

    def never(table, where, **kw):
        raise OSError(errno.ENOSPC, "No space left on device")

    computed = []
    run_chunk = streaming.run_chunk
    monkeypatch.setattr(streaming, "run_chunk", lambda *a: computed.append(a) or run_chunk(*a))
    monkeypatch.setattr(pq, "write_table", never)
    with pytest.raises(WriteError, match="part-000000.parquet: No space left on device"):
        spec().run(TRIALS, chunk_size=CHUNK, out=tmp_path / "first.parquet", progress=False)
    assert len(computed) == 1  # failed at the first chunk
    assert os.listdir(tmp_path / "first.parquet") == [ds.MANIFEST]
    monkeypatch.setattr(pq, "write_table", full)
    with pytest.raises(WriteError, match="No space left on device") as info:
        spec().run(TRIALS, chunk_size=CHUNK, out=path, progress=False)
    assert "\n" not in str(info.value) and "part-000002.parquet" in str(info.value)
    assert sorted(p.name for p in path.glob("part-*")) == ["part-000000.parquet", "part-000001.parquet"]
    assert not [n for n in os.listdir(path) if n.startswith(".")]  # no temporary file left
    monkeypatch.setattr(pq, "write_table", real)
    resumed = spec().run(TRIALS, out=path, resume=True, progress=False)
    assert resumed.data.tobytes() == memory.data.tobytes()


def test_dask_cluster_workers_write_the_same_files(streamed, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    path = tmp_path / "dask.parquet"
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        spec().run(TRIALS, chunk_size=CHUNK, executor=client.get_executor(), out=path, progress=False)
    assert files(path) == files(streamed)


def python_controller(time, reference, measured):
    return 1.2 * (reference - measured)


def test_python_controller_streams_from_worker_processes(tmp_path):
    s = spec(controller=python_controller, vary={"plant.inertia": ppr.Normal(2.02e-3, 4.04e-5)})
    path = tmp_path / "py.parquet"
    opened = s.run(12, threads=2, chunk_size=3, out=path, progress=False)
    assert opened.data.tobytes() == s.run(12, threads=1, progress=False).data.tobytes()
    assert len(list(path.glob("part-*.parquet"))) == 4


def test_keep_trajectories_of_a_streamed_run(tmp_path, memory):
    opened = spec().run(TRIALS, chunk_size=CHUNK, out=tmp_path / "t.parquet", keep_trajectories=3,
                        progress=False)
    assert len(opened.trajectories) == 3
    for i, t in enumerate(opened.trajectories):
        assert (t is None) == (memory.data["status"][i] != 0)


SMALL = """
[base]
plant = "paper"
controller = "ppr"
duration = 0.2
seed = {seed}
trials = 40

[vary]
"plant.inertia" = {{ normal = [2.02e-3, 4.04e-5] }}
"""


def test_cli_streams_and_resumes(tmp_path, capsys):
    config = tmp_path / "sweep.toml"
    config.write_text(textwrap.dedent(SMALL.format(seed=3)))
    out = tmp_path / "cli.parquet"
    assert ppr.cli.main(["sweep", str(config), "--out", str(out), "--chunk-size", "10"]) == 0
    captured = capsys.readouterr()
    assert "wrote 40 rows" in captured.out and "4 part files" in captured.out
    assert "sweep: 40/40 trials (100 %)" in captured.err  # stderr is no terminal: progress lines
    before = files(out)
    assert ppr.cli.main(["sweep", str(config), "--out", str(out)]) == 1
    assert "--resume" in capsys.readouterr().err
    assert ppr.cli.main(["sweep", str(config), "--out", str(out), "--resume"]) == 0
    capsys.readouterr()
    config.write_text(textwrap.dedent(SMALL.format(seed=4)))
    assert ppr.cli.main(["sweep", str(config), "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "seed: 3 in the dataset, 4 here" in err and len(err.strip().splitlines()) == 1
    assert files(out) == before
    assert ppr.cli.main(["sweep", str(config), "--out", str(tmp_path / "x.npz"), "--resume"]) == 2
    assert "--resume" in capsys.readouterr().err


def test_dask_dataframe_reads_the_files(memory, streamed):
    dd = pytest.importorskip("dask.dataframe")
    frame = dd.read_parquet(str(streamed)).compute().sort_values("trial")
    np.testing.assert_array_equal(frame["overshoot_abs"].to_numpy(), memory.data["overshoot_abs"])


@pytest.mark.parametrize("reader", ["polars", "duckdb"])
def test_polars_and_duckdb_read_the_files(memory, streamed, reader):
    module = pytest.importorskip(reader)
    pattern = str(streamed / "part-*.parquet")
    if reader == "polars":
        column = module.read_parquet(pattern).sort("trial")["settling_time"].to_numpy()
    else:
        column = module.sql(f"select settling_time from read_parquet('{pattern}') order by trial").fetchnumpy()[
            "settling_time"]
    np.testing.assert_array_equal(np.asarray(column, dtype=float), memory.data["settling_time"])


def test_resume_reruns_a_damaged_part_and_clears_stale_temporaries(streamed, tmp_path):
    import shutil

    copy = tmp_path / "copy.parquet"
    shutil.copytree(streamed, copy)
    damaged = copy / "part-000001.parquet"
    damaged.write_bytes(damaged.read_bytes()[:200])  # e.g. a copy cut short: not whole
    (copy / ".part-000003.parquet.deadbeef.tmp").write_bytes(b"half")  # a killed run's temporary
    notes = copy / "notes.txt"
    notes.write_text("mine")  # not ppr's: kept
    assert ppr.SweepResult.open(copy).missing == [1]
    seen = []
    spec().run(TRIALS, out=copy, resume=True, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(CHUNK, CHUNK)]  # only chunk 1 ran again
    assert notes.read_text() == "mine"
    notes.unlink()
    assert files(copy) == files(streamed)
