"""``ppr sweep CONFIG.toml``: exit codes, the summary, --out, bad configurations."""

from __future__ import annotations

import os
import pathlib
import stat
import subprocess
import sys
import tempfile
import textwrap

import numpy as np
import pytest

import ppr
import ppr.cli

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "sweep.toml"

SMALL = """
[base]
plant = "paper"
friction = "lugre"
controller = "ppr"
reference = 0.1
duration = 0.2
seed = 7
trials = 12

[vary]
"plant.inertia" = { normal = [2.02e-3, 4.04e-5] }
reference = { choice = [-0.1, 0.05, 0.1] }
"plant.friction.static_forward" = { normal = [0.44, 0.05], truncate = [0.3, 0.6] }

[criteria]
settled_within = 0.5
overshoot_below = 1.5e-3
"""


def run(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        code = ppr.cli.main(list(argv))
    except SystemExit as exc:
        code = 0 if exc.code is None else exc.code
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, text: str) -> str:
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_sweep_prints_summary_and_saves(tmp_path, capsys):
    out_file = tmp_path / "rows.npz"
    code, out, err = run(capsys, "sweep", write(tmp_path, SMALL), "--threads", "2",
                         "--out", str(out_file))
    assert code == 0, err
    assert "yield" in out and "settling time p50 [s]" in out and "trials" in out
    data = np.load(out_file)["data"]
    assert len(data) == 12 and "plant.inertia" in data.dtype.names
    assert sorted(os.listdir(tmp_path)) == ["rows.npz", "sweep.toml"]
    # the same rows as the Python API
    from ppr.monte_carlo.config import load_config

    cfg = load_config(str(tmp_path / "sweep.toml"))
    assert cfg.spec.run(12, threads=1, progress=False).data.tobytes() == data.tobytes()


def test_csv_out_and_trials_override(tmp_path, capsys):
    out_file = tmp_path / "rows.csv"
    code, out, err = run(capsys, "sweep", write(tmp_path, SMALL), "--trials", "5", "--out", str(out_file))
    assert code == 0, err
    back = ppr.SweepResult.load(out_file)
    assert back.data["trial"].tolist() == [0, 1, 2, 3, 4]


def test_exit_0_when_trials_fail_the_criteria(tmp_path, capsys):
    strict = SMALL.replace("settled_within = 0.5", "settled_within = 1e-6")
    code, out, err = run(capsys, "sweep", write(tmp_path, strict))
    assert code == 0, err
    assert "12 of 12 trials fail the criteria" in out


def test_grid_config_defaults_trials_to_grid_size(tmp_path, capsys):
    grid = """
    [base]
    controller = "pid"
    duration = 0.02
    [vary]
    "controller.kp" = { grid = [0.5, 1] }
    "controller.kd" = { grid = [0, 0.001, 0.003] }
    """
    code, out, err = run(capsys, "sweep", write(tmp_path, grid))
    assert code == 0, err
    assert out.splitlines()[0].split() == ["trials", "6"]


@pytest.mark.parametrize("change, key", [
    (("friction = \"lugre\"", "friction = \"sticky\""), "base.friction"),
    (("controller = \"ppr\"", "controller = \"lqr\""), "base.controller"),
    (("normal = [2.02e-3, 4.04e-5]", "normal = [2.02e-3, -4.04e-5]"), "vary.plant.inertia"),
    (("normal = [2.02e-3, 4.04e-5]", "gaussian = [2.02e-3, 4.04e-5]"), "vary.plant.inertia"),
    (("normal = [2.02e-3, 4.04e-5]", "uniform = [3e-3, 1e-3]"), "vary.plant.inertia"),
    (("\"plant.inertia\"", "\"plant.inertya\""), "plant.inertya"),
    (("seed = 7", "seed = -7"), "base.seed"),
    (("seed = 7", "sed = 7"), "base.sed"),
    (("overshoot_below = 1.5e-3", "overshoot_below = \"small\""), "criteria.overshoot_below"),
    (("trials = 12", "trials = 0"), "base.trials"),
    (("[criteria]", "[criteria\n"), "sweep.toml"),
    (("seed = 7", "seed = 7\nstuck_band = [2e-3, 1e-3]"), "stuck_band.high"),
    (("seed = 7", "seed = 7\nstuck_band = 3e-3"), "base.stuck_band"),
    (("seed = 7", "seed = 7\nstepper = \"rk4\""), "base.stepper"),
    (("seed = 7", "seed = 7\nstepper = \"exact\""), "base.stepper"),  # LuGre: not piecewise affine
])
def test_bad_config_exits_2_naming_the_key(tmp_path, capsys, change, key):
    code, out, err = run(capsys, "sweep", write(tmp_path, SMALL.replace(*change)))
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], err
    assert out == ""


def test_missing_trials_and_bad_out(tmp_path, capsys):
    no_trials = SMALL.replace("trials = 12", "")
    code, _, err = run(capsys, "sweep", write(tmp_path, no_trials))
    assert code == 2 and "base.trials" in err
    code, _, err = run(capsys, "sweep", write(tmp_path, SMALL), "--out", str(tmp_path / "x.txt"))
    assert code == 2 and "--out" in err
    code, _, err = run(capsys, "sweep", str(tmp_path / "missing.toml"))
    assert code == 2 and "missing.toml" in err


def test_unwritable_out_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    (tmp_path / "file").write_text("")
    ran = []
    monkeypatch.setattr(ppr.MonteCarlo, "run", lambda *a, **k: ran.append(1))
    for out in (tmp_path / "file" / "rows.csv", tmp_path / "missing" / "rows.csv", tmp_path):
        code, stdout, err = run(capsys, "sweep", write(tmp_path, SMALL), "--out", str(out))
        assert code == 2 and stdout == "", err
        assert len(err.strip().splitlines()) == 1 and str(out) in err and "Traceback" not in err
    assert ran == []


@pytest.mark.parametrize("ext", [".csv", ".npz"])
def test_a_finished_sweep_is_never_lost_to_a_write_error(tmp_path, capsys, monkeypatch, ext):
    """The folder of --out goes away during the run: one line naming it, the rows saved in the
    system temp folder, and where."""
    folder = tmp_path / "results"
    folder.mkdir()
    real_run = ppr.MonteCarlo.run

    def run_then_lose_the_folder(self, *args, **kwargs):
        result = real_run(self, *args, **kwargs)
        folder.rmdir()
        return result

    monkeypatch.setattr(ppr.MonteCarlo, "run", run_then_lose_the_folder)
    out_file = folder / f"rows{ext}"
    code, out, err = run(capsys, "sweep", write(tmp_path, SMALL), "--out", str(out_file))
    assert code == 1 and "yield" in out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert str(out_file) in lines[0] and "12 rows were saved to " in lines[0]
    spare = pathlib.Path(lines[0].split("saved to ", 1)[1].split(" instead")[0])
    try:
        assert spare.parent == pathlib.Path(tempfile.gettempdir()) and spare.suffix == ext
        assert len(ppr.SweepResult.load(spare)) == 12
    finally:
        spare.unlink()


def test_a_failed_rescue_still_names_both_paths(tmp_path, capsys, monkeypatch):
    from ppr import files

    (tmp_path / "file").write_text("")
    monkeypatch.setattr(ppr.cli, "check_writable", lambda *a, **k: None)  # as if it changed later
    monkeypatch.setattr(files.tempfile, "gettempdir", lambda: str(tmp_path / "file"))
    out_file = tmp_path / "file" / "rows.csv"
    code, _, err = run(capsys, "sweep", write(tmp_path, SMALL), "--out", str(out_file))
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert str(out_file) in err and "elsewhere failed too" in err and "Traceback" not in err


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_out_file_gets_the_umask(tmp_path, capsys, umask):
    old = os.umask(umask)
    try:
        out_file = tmp_path / "rows.csv"
        code, _, err = run(capsys, "sweep", write(tmp_path, SMALL), "--trials", "2", "--out", str(out_file))
    finally:
        os.umask(old)
    assert code == 0, err
    assert stat.S_IMODE(out_file.stat().st_mode) == 0o666 & ~umask


def test_stuck_band_reaches_the_spec(tmp_path):
    from ppr.monte_carlo.config import load_config

    cfg = load_config(write(tmp_path, SMALL.replace("seed = 7", "seed = 7\nstuck_band = [0.5e-3, 2e-3]")))
    assert cfg.spec.stuck_band == (0.5e-3, 2e-3)
    assert load_config(write(tmp_path, SMALL)).spec.stuck_band == (1.5e-3, 4e-3)


def test_the_stepper_reaches_the_spec_and_the_rows(tmp_path, capsys):
    from ppr.monte_carlo.config import load_config

    spring = SMALL.replace('friction = "lugre"', 'friction = "stiction_spring"')
    assert load_config(write(tmp_path, SMALL)).spec.stepper == "auto"
    exact = write(tmp_path, spring.replace("seed = 7", 'seed = 7\nstepper = "exact"'))
    spec = load_config(exact).spec
    assert spec.stepper == "exact" and isinstance(spec.plant.friction, ppr.StictionSpring)
    expected = spec.run(12, progress=False).data.tobytes()
    out_file = tmp_path / "rows.npz"
    code, _, err = run(capsys, "sweep", exact, "--out", str(out_file))
    assert code == 0, err
    assert np.load(out_file)["data"].tobytes() == expected
    # --stepper overrides base.stepper, and is checked against the friction model
    code, _, err = run(capsys, "sweep", write(tmp_path, spring), "--stepper", "exact", "--out", str(out_file))
    assert code == 0, err
    assert np.load(out_file)["data"].tobytes() == expected
    code, out, err = run(capsys, "sweep", write(tmp_path, SMALL), "--stepper", "exact")
    assert code == 2 and out == ""
    assert "--stepper exact" in err and "StictionSpring" in err and len(err.strip().splitlines()) == 1


def test_example_config_parses():
    from ppr.monte_carlo.config import load_config

    cfg = load_config(str(EXAMPLE))
    assert cfg.trials == 1000 and cfg.settled_within == 0.5 and cfg.overshoot_below == 1.5e-3
    assert set(cfg.spec.vary) >= {"plant.inertia", "reference"}


def test_help_states_units():
    proc = subprocess.run([sys.executable, "-m", "ppr.cli", "sweep", "--help"],
                          capture_output=True, text=True, check=True)
    text = " ".join(proc.stdout.split())
    assert "reference (mm)" in text and "duration (s)" in text and "N m s^2" in text


def test_subprocess_end_to_end(tmp_path):
    out_file = tmp_path / "rows.csv"
    proc = subprocess.run([sys.executable, "-m", "ppr.cli", "sweep", write(tmp_path, SMALL),
                           "--trials", "4", "--out", str(out_file)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "yield" in proc.stdout and out_file.exists()
    assert proc.stderr == ""  # no progress bar when stderr is not a terminal


def test_scheduler(tmp_path, capsys):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        out_file = tmp_path / "rows.npz"
        code, out, err = run(capsys, "sweep", write(tmp_path, SMALL), "--scheduler",
                             cluster.scheduler_address, "--out", str(out_file))
    assert code == 0, err
    from ppr.monte_carlo.config import load_config

    local = load_config(str(tmp_path / "sweep.toml")).spec.run(12, progress=False)
    assert np.load(out_file)["data"].tobytes() == local.data.tobytes()
