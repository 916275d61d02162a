"""The ``ppr`` console command: in-process through ``ppr.cli.main`` and as a real subprocess.

``ppr.cli.main`` returns the exit code; argparse leaves through ``SystemExit`` (0 for
``--help`` / ``--version``, 2 for bad arguments), which :func:`run` turns into a code as well.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import shutil
import stat
import subprocess
import sys

import pytest

import ppr
import ppr.cli

SETTLING = "settling time to +-1 um [s]"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """``ppr argv...`` in-process: (exit code, stdout, stderr)."""
    try:
        code = ppr.cli.main(list(argv))
    except SystemExit as exc:
        code = 0 if exc.code is None else exc.code
    out, err = capsys.readouterr()
    return code, out, err


def table(out: str) -> dict[str, str]:
    """The ``key  value`` rows of ``ppr simulate``, keyed by their label."""
    rows = {}
    for line in out.splitlines():
        key, sep, value = line.partition("  ")
        assert sep, f"not a 'key  value' row: {line!r}"
        rows[key.strip()] = value.strip()
    return rows


def number(text: str) -> float:
    return math.nan if text == "never" else float(text)


def formatted(value: float, scale: float = 1.0, digits: int = 3) -> str:
    return "never" if math.isnan(value) else f"{value * scale:.{digits}f}"


def expected_rows(controller, friction, step=0.1) -> dict[str, str]:
    """What ``ppr simulate`` must print, computed through the Python API."""
    plant = dataclasses.replace(ppr.Plant.table1(), friction=friction)
    m = ppr.simulate(plant, controller, reference=step, duration=2.0).step_metrics(1e-3)
    rows = {
        SETTLING: formatted(m.settling_time),
        "overshoot [%]": formatted(m.overshoot, digits=2),
        "overshoot [um]": formatted(m.overshoot_abs, 1e3, 2),
        "final error [um]": formatted(m.final_error, 1e3, 2),
        "rise time 10-90 % [s]": formatted(m.rise_time),
    }
    if isinstance(controller, (ppr.PPR, ppr.VariablePPR)):
        rows["samples in regions 0/I/II/III"] = "/".join(map(str, m.region_samples))
        rows["pulses"] = str(m.pulse_count)
        rows["ramps"] = str(m.ramp_count)
    return rows


def test_version(capsys):
    code, out, err = run(capsys, "--version")
    assert code == 0
    assert out == f"ppr {ppr.__version__}\n"
    assert re.fullmatch(r"\d+\.\d+\.\d+\S*", ppr.__version__)


def test_version_of_the_installed_command():
    exe = shutil.which("ppr")
    assert exe, "the ppr console script is not on PATH"
    done = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"ppr {ppr.__version__}"


def test_module_entry_point():
    done = subprocess.run([sys.executable, "-m", "ppr.cli", "--version"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"ppr {ppr.__version__}"
    done = subprocess.run([sys.executable, "-m", "ppr.cli", "simulate", "--duration", "0.5"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert SETTLING in table(done.stdout)


def test_simulate_with_defaults_prints_the_ppr_step_metrics(capsys):
    code, out, err = run(capsys, "simulate")
    assert code == 0, err
    assert err == ""
    rows = table(out)
    assert rows["controller"] == repr(ppr.PPR.paper())
    assert rows["friction"] == "lugre"
    assert rows["step [mm]"] == "0.1"
    for key, value in expected_rows(ppr.PPR.paper(), ppr.LuGre.paper()).items():
        assert rows[key] == value, key
    # the paper's claim for PPR: within one count in well under half a second
    assert number(rows[SETTLING]) < 0.5
    regions = [int(n) for n in rows["samples in regions 0/I/II/III"].split("/")]
    assert sum(regions) == 501  # 2 s at 250 Hz
    assert int(rows["pulses"]) >= 1 and int(rows["ramps"]) >= 1


def test_simulate_pid_is_the_papers_best_pid(capsys):
    code, out, err = run(capsys, "simulate", "--controller", "pid")
    assert code == 0, err
    rows = table(out)
    assert rows["controller"] == repr(ppr.PID.paper())
    for key, value in expected_rows(ppr.PID.paper(), ppr.LuGre.paper()).items():
        assert rows[key] == value, key
    assert "pulses" not in rows and "samples in regions 0/I/II/III" not in rows


def test_simulate_p_is_eq_10_and_takes_kp(capsys):
    code, out, err = run(capsys, "simulate", "--controller", "p")
    assert code == 0, err
    rows = table(out)
    assert rows["controller"] == repr(ppr.PID(kp=1.0))
    for key, value in expected_rows(ppr.PID(kp=1.0), ppr.LuGre.paper()).items():
        assert rows[key] == value, key
    code, out, err = run(capsys, "simulate", "--controller", "p", "--kp", "3")
    assert code == 0, err
    assert table(out)["controller"] == repr(ppr.PID(kp=3.0))


@pytest.mark.parametrize("flag, make", [
    ("variable_ppr", ppr.VariablePPR.paper_tuned),
    ("impulsive", ppr.ImpulsiveControl.paper_tuned),
    ("anti_hunt_pid", ppr.AntiHuntPID.paper_tuned),
    ("lugre_observer_pid", ppr.LuGreObserverPID.paper_tuned),
    ("dither_pid", ppr.DitherPID.paper_tuned),
])
def test_simulate_runs_each_compensator_with_its_tuned_defaults(capsys, flag, make):
    code, out, err = run(capsys, "simulate", "--controller", flag)
    assert code == 0, err
    rows = table(out)
    assert rows["controller"] == repr(make())
    for key, value in expected_rows(make(), ppr.LuGre.paper()).items():
        assert rows[key] == value, key
    assert ("pulses" in rows) == (flag == "variable_ppr")
    code, out, err = run(capsys, "simulate", "--controller", flag, "--kp", "2")
    assert code == 0, err
    assert table(out)["controller"] == repr(dataclasses.replace(make(), kp=2.0))


def test_simulate_refuses_a_gain_the_compensator_has_not(capsys):
    code, out, err = run(capsys, "simulate", "--controller", "impulsive", "--ki", "5")
    assert code == 2 and out == ""
    assert "controller.ki" in err and "impulsive" in err, err


def test_simulate_pid_gains_and_ppr_options(capsys):
    code, out, _ = run(capsys, "simulate", "--controller", "pid", "--ki", "5", "--kd", "0")
    assert code == 0
    assert table(out)["controller"] == repr(ppr.PID(kp=1.0, ki=5.0, kd=0.0))
    code, out, _ = run(capsys, "simulate", "--ramp-reset", "never", "--kp", "2", "--step", "-0.05")
    assert code == 0
    rows = table(out)
    expected = dataclasses.replace(ppr.PPR.paper(), kp=2.0, ramp_reset="never")
    assert rows["controller"] == repr(expected)
    for rule in ("unwind", "restart", "flip"):
        code, out, _ = run(capsys, "simulate", "--ramp-on-sign-change", rule, "--step", "-0.05")
        assert code == 0
        assert table(out)["controller"] == repr(dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change=rule))
    assert rows["step [mm]"] == "-0.05"
    for key, value in expected_rows(expected, ppr.LuGre.paper(), step=-0.05).items():
        assert rows[key] == value, key


@pytest.mark.parametrize("name, friction", [
    ("lugre", ppr.LuGre.paper()),
    ("elastoplastic", ppr.ElastoPlastic.paper()),
    ("coulomb", ppr.Coulomb.paper()),
    ("stiction_spring", ppr.StictionSpring.paper()),
    ("none", None),
])
@pytest.mark.parametrize("controller, flag", [(ppr.PPR.paper(), "ppr"), (ppr.PID(kp=1.0), "p")])
def test_simulate_each_friction_model(capsys, name, friction, controller, flag):
    code, out, err = run(capsys, "simulate", "--friction", name, "--controller", flag)
    assert code == 0, err
    rows = table(out)
    assert rows["friction"] == name
    for key, value in expected_rows(controller, friction).items():
        assert rows[key] == value, key


def test_p_control_with_coulomb_friction_stalls_inside_eq_11(capsys):
    """The CLI's final error of P control lies in Eq. (11)'s band, -64.3 to +42.2 um."""
    code, out, _ = run(capsys, "simulate", "--controller", "p", "--friction", "coulomb")
    assert code == 0
    rows = table(out)
    assert -64.3 <= float(rows["final error [um]"]) <= 42.2
    assert rows[SETTLING] == "never"


def test_tolerance_changes_the_settling_label(capsys):
    code, out, _ = run(capsys, "simulate", "--tolerance", "0.005")
    assert code == 0
    assert "settling time to +-5 um [s]" in table(out)


def test_simulate_help_gives_the_units(capsys):
    code, out, err = run(capsys, "simulate", "--help")
    assert code == 0
    for unit in ("mm", "s", "Hz", "V/mm"):
        assert re.search(rf"(?<![\w/]){re.escape(unit)}(?![\w/])", out), unit
    for option in ("--controller", "--step", "--friction", "--duration", "--sample-rate",
                   "--substep", "--tolerance", "--kp", "--ki", "--kd", "--ramp-reset"):
        assert option in out
    for choice in ("ppr", "pid", "lugre", "elastoplastic", "coulomb", "none"):
        assert choice in out


def test_top_level_help(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    assert "simulate" in out and "--version" in out


def test_no_command_prints_usage_and_exits_2(capsys):
    code, out, _ = run(capsys)
    assert code == 2
    assert "usage: ppr" in out


def reason_lines(err: str) -> list[str]:
    """The lines of stderr that are not argparse's usage block."""
    lines, in_usage = [], False
    for line in err.splitlines():
        if line.startswith("usage:"):
            in_usage = True
            continue
        if in_usage and line.startswith(" "):
            continue
        in_usage = False
        lines.append(line)
    return lines


BAD = [
    (["simulate", "--controller", "foo"], ["--controller", "foo"]),
    (["simulate", "--friction", "dry"], ["--friction", "dry"]),
    (["simulate", "--ramp-reset", "sometimes"], ["--ramp-reset", "sometimes"]),
    (["simulate", "--step", "abc"], ["--step", "abc"]),
    (["simulate", "--duration", "two"], ["--duration", "two"]),
    (["simulate", "--sample-rate", "fast"], ["--sample-rate", "fast"]),
    (["simulate", "--bogus"], ["--bogus"]),
    (["frobnicate"], ["frobnicate"]),
    # accepted by argparse, rejected by the core: the reason is the InvalidParameter message
    (["simulate", "--substep", "1"], ["substep", "1.0", "1e-3"]),
    (["simulate", "--substep", "1e-7"], ["substep", "1e-7", "1e-6"]),
    (["simulate", "--duration", "0"], ["duration", "0.0", "> 0"]),
    (["simulate", "--duration", "1e9"], ["duration", "3600"]),
    (["simulate", "--sample-rate", "0"], ["sample_rate", "0.0"]),
    (["simulate", "--step", "nan"], ["reference", "NaN"]),
    (["simulate", "--tolerance", "0"], ["tolerance", "0.0", "> 0 mm"]),
    (["simulate", "--kp", "-1"], ["controller.kp", "-1.0", ">= 0"]),
    (["simulate", "--controller", "pid", "--ki", "-10"], ["controller.ki", "-10.0"]),
]


@pytest.mark.parametrize("argv, mentions", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_arguments_exit_2_with_a_one_line_reason(capsys, argv, mentions):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    reasons = reason_lines(err)
    assert len(reasons) == 1, err
    reason = reasons[0]
    assert re.match(r"ppr( simulate)?: error: ", reason), reason
    for word in mentions:
        assert word in reason, (word, reason)


def test_core_rejections_print_only_the_reason(capsys):
    """An InvalidParameter from the core is one line, without argparse's usage block."""
    code, out, err = run(capsys, "simulate", "--substep", "1")
    assert (code, out) == (2, "")
    assert err == ("ppr simulate: error: invalid parameter substep = 1.0: must be in "
                   "[1e-6, 1e-3] s (1 us to 1 ms, and at most the sample period 1/sample_rate)\n")


def test_bad_arguments_of_the_installed_command():
    exe = shutil.which("ppr")
    assert exe, "the ppr console script is not on PATH"
    for argv in (["simulate", "--substep", "1"], ["simulate", "--controller", "foo"],
                 ["simulate", "--step", "abc"]):
        done = subprocess.run([exe, *argv], capture_output=True, text=True, timeout=60)
        assert done.returncode == 2, (argv, done.stderr)
        assert done.stdout == ""
        assert len(reason_lines(done.stderr)) == 1, done.stderr
        assert "error:" in done.stderr
        assert "Traceback" not in done.stderr


def test_simulate_writes_plot_and_csv(tmp_path, capsys):
    import csv

    png, table = tmp_path / "step.png", tmp_path / "step.csv"
    assert ppr.cli.main(["simulate", "--step", "0.05", "--plot", str(png), "--csv", str(table)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.reader(table.open()))
    assert rows[0][0] == "time [s]" and "position [mm]" in rows[0] and "control [V]" in rows[0]
    run = ppr.simulate(ppr.Plant.table1(), ppr.PPR.paper(), reference=0.05, duration=2.0)
    assert len(rows) == 1 + run.time.size
    column = rows[0].index("position [mm]")
    assert [float(r[column]) for r in rows[1:]] == run.position.tolist()  # exact round trip
    assert {r[rows[0].index("region [-]")] for r in rows[1:]} <= {"0", "1", "2", "3"}
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


@pytest.mark.parametrize("option, path, reason", [
    ("--csv", "/nonexistent-folder/x.csv", "does not exist"),
    ("--plot", "step.jpg", "must be a .png file"),
    ("--csv", "{file}/x.csv", "is not a folder"),
    ("--plot", "{file}/x.png", "is not a folder"),
    ("--csv", "{folder}", "is a folder"),
])
def test_simulate_rejects_unwritable_outputs_before_running(option, path, reason, capsys, tmp_path,
                                                            monkeypatch):
    (tmp_path / "file").write_text("")
    path = path.format(file=tmp_path / "file", folder=tmp_path)
    monkeypatch.setattr(ppr.cli, "simulate", lambda *a, **k: pytest.fail("ran before the check"))
    with pytest.raises(SystemExit) as info:
        ppr.cli.main(["simulate", option, path])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert reason in err and err.count("error:") == 1 and path in err
    assert len(reason_lines(err)) == 1


@pytest.mark.parametrize("option, name", [("--csv", "step.csv"), ("--plot", "step.png")])
def test_simulate_write_failure_after_the_run_is_one_line(option, name, capsys, tmp_path, monkeypatch):
    """The output folder is removed during the run: one line naming the file, exit 1."""
    folder = tmp_path / "out"
    folder.mkdir()
    real = ppr.cli.simulate

    def run_then_lose_the_folder(*args, **kwargs):
        result = real(*args, **kwargs)
        folder.rmdir()
        return result

    monkeypatch.setattr(ppr.cli, "simulate", run_then_lose_the_folder)
    path = str(folder / name)
    code, out, err = run(capsys, "simulate", "--duration", "0.2", option, path)
    assert code == 1 and SETTLING in out
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"ppr simulate: error: cannot write {path}: ")


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_simulate_outputs_get_the_umask(capsys, tmp_path, umask):
    old = os.umask(umask)
    try:
        code, _, err = run(capsys, "simulate", "--duration", "0.2", "--csv", str(tmp_path / "s.csv"),
                           "--plot", str(tmp_path / "s.png"))
    finally:
        os.umask(old)
    assert code == 0, err
    for name in ("s.csv", "s.png"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~umask, name


def test_reproduce_refuses_an_unwritable_out_before_any_work(capsys, tmp_path, monkeypatch):
    import ppr.report

    (tmp_path / "file").write_text("")
    monkeypatch.setattr(ppr.report, "reproduce", lambda *a, **k: pytest.fail("ran before the check"))
    for out in (tmp_path / "file", tmp_path / "file" / "report"):
        code, stdout, err = run(capsys, "reproduce", "--out", str(out))
        assert code == 2 and stdout == ""
        assert len(err.strip().splitlines()) == 1 and str(out) in err and "Traceback" not in err


@pytest.mark.parametrize("failure", ["folder removed", "figure write fails"])
def test_reproduce_write_failure_after_the_work_is_one_line(capsys, tmp_path, monkeypatch, failure):
    import ppr.report
    from ppr.files import staged_folder

    parent = tmp_path / "reports"
    parent.mkdir()
    out = parent / "report"

    def fake_reproduce(target, **kwargs):
        with staged_folder(target) as staging:
            (staging / "report.md").write_text("done")
            if failure == "folder removed":
                shutil.rmtree(parent)
            else:
                raise PermissionError(13, "Permission denied", str(staging / "fig.png"))

    monkeypatch.setattr(ppr.report, "reproduce", fake_reproduce)
    code, _, err = run(capsys, "reproduce", "--out", str(out))
    assert code == 1
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"ppr reproduce: error: cannot write {out}: ")


def test_calibrate_without_scipy_says_how_to_install_it(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "scipy", None)
    code, _, err = run(capsys, "calibrate", "lugre", "--maxiter", "1")
    assert code == 2 and "pip install 'ppr[calibrate]'" in err and "Traceback" not in err


def test_calibrate_refuses_an_unwritable_out_before_any_work(capsys, tmp_path, monkeypatch):
    import ppr.fidelity.command

    (tmp_path / "file").write_text("")
    monkeypatch.setattr(ppr.fidelity.command, "calibrate", lambda *a, **k: pytest.fail("ran"))
    out = tmp_path / "file" / "fit.json"
    code, _, err = run(capsys, "calibrate", "lugre", "--out", str(out))
    assert code == 2 and str(out) in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, rescore, points", [
    ([], False, None), (["--rescore"], True, None), (["--fidelity-points", "2"], False, 2),
])
def test_reproduce_reads_the_recorded_scores_unless_told_to_rescore(monkeypatch, capsys, argv, rescore, points):
    import ppr.report
    from ppr.report import Reproduction

    calls = []

    def fake(out, **options):
        calls.append(options)
        return Reproduction(folder=out, sections=(), seconds=0.0)

    monkeypatch.setattr(ppr.report, "reproduce", fake)
    code, _, _ = run(capsys, "reproduce", "--quick", "--out", "x", *argv)
    assert code == 0
    assert (calls[0]["rescore"], calls[0]["fidelity_points"]) == (rescore, points)


def test_reproduce_help_gives_the_measured_durations(capsys):
    _, out, _ = run(capsys, "reproduce", "--help")
    assert "20 minutes" not in out and "about 6 minutes" not in out  # stale (issue 20)
    assert re.search(r"--quick.*about \d+ s", " ".join(out.split()))
    assert re.search(r"--rescore.*\b\d+(-\d+)? minutes", " ".join(out.split()))
