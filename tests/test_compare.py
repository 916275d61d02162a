"""`ppr compare` and `ppr.compare`: controllers against friction models through the sweeps engine."""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import io
import json
import math
import re
import threading
from pathlib import Path

import numpy as np
import pytest

import ppr
from ppr.comparison.cells import wilson_interval
from ppr import comparison
from ppr.cli import main
from ppr.comparison import (CONTROLLERS, DEFAULT_FRICTION, FRICTION, STEP_SIZES, VARIED_FIELDS, command, compare,
                            write)
from ppr.comparison.comparison_folder import FILES
from ppr.files import MANIFEST, WriteError
from ppr.friction_registry import model as friction_model

PNG = b"\x89PNG\r\n\x1a\n"
#: A small configuration that runs in a few seconds: 2 built-in controllers x 2 models x 8 trials.
TINY = dict(builtin=["PPR (Table 2)", "P (Eq. 10)"], friction=["lugre", "stiction_spring"],
            steps=[0.01, 0.1], trials_per_step=2, progress=False)


def p_control(t: float, r: float, y: float) -> float:
    """A Python P controller: the built-in P (Eq. 10) bit for bit."""
    return 1.0 * (r - y)


def boom(t: float, r: float, y: float) -> float:
    if t > 0.1:
        raise RuntimeError("boom")
    return 0.0


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.fixture(scope="module")
def tiny() -> comparison.Comparison:
    return compare(**TINY)


# -- the API ---------------------------------------------------------------------------------

def test_the_tiny_comparison_has_a_cell_per_controller_and_model(tiny):
    assert [(c.controller, c.friction) for c in tiny.cells] == [
        (a, b) for a in TINY["builtin"] for b in TINY["friction"]]
    assert tiny.settings.trials_per_cell == 8 and len(tiny.trials) == 32
    for cell in tiny.cells:
        rows = tiny.rows(cell.controller, cell.friction)
        assert cell.trials == len(rows) == 8
        # both directions of every step, trials_per_step times each
        assert sorted(rows["reference"].tolist()) == sorted([0.01, -0.01, 0.1, -0.1] * 2)


def test_the_friction_levels_and_stiffness_are_drawn_within_ten_percent(tiny):
    for model in TINY["friction"]:
        preset = friction_model(model).preset()
        rows = tiny.trials[tiny.trials["friction"] == model]
        for name in VARIED_FIELDS:
            v = rows[f"plant.friction.{name}"] / getattr(preset, name)
            assert v.min() >= 0.9 and v.max() <= 1.1 and v.std() > 0, name


def test_every_cell_is_recomputed_from_its_trials(tiny):
    for cell in tiny.cells:
        rows = tiny.rows(cell.controller, cell.friction)
        t = rows["settling_time"]
        settled = int(np.sum((rows["status"] == 0) & (t <= 2.0)))
        assert cell.settled == settled and cell.share == settled / 8
        assert cell.longest_stuck_max == rows["longest_stuck"].max()
        never = np.where(np.isnan(t), np.inf, t)
        median = np.sort(never)[3]  # inverted_cdf: the 4th of 8
        assert (math.isnan(cell.settling_median) and math.isinf(median)) or cell.settling_median == median
        assert cell.share_low <= cell.share <= cell.share_high


def test_the_wilson_interval_is_the_textbook_one():
    # Newcombe (1998), Table I: 8 of 8 gives 0.6756-1; 0 of 10 gives 0-0.2775
    assert wilson_interval(8, 8) == pytest.approx((0.6756, 1.0), abs=5e-5)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=5e-5)


def test_the_p_controller_never_settles_and_reads_never(tiny):
    """P control stalls short of 1 um (Eq. 10's band): the table says "never", not nan."""
    cell = tiny.cell("P (Eq. 10)", "lugre")
    assert cell.settled == 0 and math.isnan(cell.settling_median) and math.isnan(cell.settling_p95)
    row = next(line for line in tiny.table().splitlines() if line.startswith("| P (Eq. 10) | lugre"))
    cells = [x.strip() for x in row.strip("|").split("|")]
    assert cells[5:7] == ["never", "never"] and "nan" not in row
    assert all(cells), row


def test_a_trial_replays_to_its_row(tiny):
    rows = tiny.rows("PPR (Table 2)", "stiction_spring")
    m = tiny.replay("PPR (Table 2)", "stiction_spring", 3).step_metrics()
    assert m.overshoot_abs == rows["overshoot_abs"][3] and m.final_error == rows["final_error"][3]


def test_a_python_controller_appears_with_every_metric_and_matches_the_builtin():
    """Run in two worker processes; the Python P controller's rows are the built-in P's."""
    c = compare({"python P": p_control}, builtin=["P (Eq. 10)"], friction=["stiction_spring"],
                steps=[0.02], trials_per_step=3, threads=2, progress=False)
    assert c.controllers == ("P (Eq. 10)", "python P")
    mine, builtin = c.rows("python P", "stiction_spring"), c.rows("P (Eq. 10)", "stiction_spring")
    for name in mine.dtype.names:
        if name != "controller":
            assert same_bits(mine[name], builtin[name]), name
    row = next(line for line in c.table().splitlines() if line.startswith("| python P |"))
    assert len(row.strip("|").split("|")) == len(comparison.result.TABLE_HEADER)
    assert all(x.strip() for x in row.strip("|").split("|"))


def test_the_results_do_not_depend_on_the_thread_count():
    one = compare(**TINY, threads=1)
    two = compare(**TINY, threads=2)
    assert same_bits(one.trials, two.trials)
    np.testing.assert_equal([dataclasses.asdict(c) for c in one.cells],  # NaN equals NaN
                            [dataclasses.asdict(c) for c in two.cells])


def test_an_exception_in_a_python_controller_propagates_naming_the_trial():
    with pytest.raises(RuntimeError, match="boom") as info:
        compare({"boom": boom}, builtin=[], friction=["lugre"], steps=[0.01], trials_per_step=1,
                threads=1, progress=False)
    assert any("sweep trial 0" in n for n in info.value.__notes__)


def test_the_progress_callback_counts_every_trial():
    seen = []
    compare(builtin=["P (Eq. 10)"], friction=["lugre", "stiction_spring"], steps=[0.01],
            trials_per_step=1, progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (4, 4) and [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_the_short_names_of_simulate_work_beside_the_display_names():
    """``compare(builtin=["ppr"])``: the names of ``ppr simulate --controller`` (issue 20)."""
    from ppr.monte_carlo.config import CONTROLLER

    short = comparison.run.short_names()
    assert sorted(short) == sorted(CONTROLLER) and sorted(short.values()) == sorted(CONTROLLERS)
    for name, display in short.items():  # the same controller under both names
        assert CONTROLLER[name]() == CONTROLLERS[display]()
    small = dict(friction=["stiction_spring"], steps=[0.01], trials_per_step=1, progress=False)
    by_short = compare(builtin=["ppr", "P (Eq. 10)"], **small)
    assert by_short.controllers == ("PPR (Table 2)", "P (Eq. 10)")
    by_display = compare(builtin=["PPR (Table 2)", "p"], **small)
    assert same_bits(by_short.trials, by_display.trials)
    with pytest.raises(ppr.InvalidParameter, match="twice"):
        compare(builtin=["ppr", "PPR (Table 2)"], **small)


def test_piped_the_comparison_prints_progress_lines_and_a_short_repr(capsys):
    """Not on a terminal (capsys): lines on stderr, at least the last one (issue 20)."""
    c = compare(builtin=["p"], friction=["lugre", "stiction_spring"], steps=[0.01], trials_per_step=1)
    err = capsys.readouterr().err
    assert err.splitlines()[-1].startswith("compare: 4/4 trials (100 %), "), err
    text = repr(c)
    assert text == str(c) and len(text.splitlines()) == 3 and len(text) < 400, text
    assert text.startswith("Comparison: 1 controllers x 2 friction models x 2 trials")


@pytest.mark.parametrize("kwargs, name", [
    ({"builtin": ["PPR"]}, "builtin"),
    ({"builtin": "PPR (Table 2)"}, "builtin"),
    ({"builtin": []}, "builtin"),
    ({"friction": ["coulomb"]}, "friction"),
    ({"friction": []}, "friction"),
    ({"friction": ["lugre", "lugre"]}, "friction"),
    ({"steps": [0.0]}, "steps"),
    ({"steps": []}, "steps"),
    ({"steps": [math.nan]}, "steps"),
    ({"trials_per_step": 0}, "trials_per_step"),
    ({"trials_per_step": 1.5}, "trials_per_step"),
    ({"variation": 1.0}, "variation"),
    ({"variation": -0.1}, "variation"),
    ({"duration": 0.0}, "duration"),
    ({"settled_within": 3.0}, "settled_within"),
    ({"tolerance": 0.0}, "tolerance"),
    ({"seed": -1}, "seed"),
    ({"threads": 0}, "threads"),
    ({"controllers": [p_control]}, "controllers"),
    ({"controllers": {"x": 3.0}}, "controllers['x']"),
    ({"controllers": {"PPR (Table 2)": p_control}}, "controllers['PPR (Table 2)']"),
    ({"controllers": {"": p_control}}, "controllers"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ppr.InvalidParameter) as info:
        compare(**{**TINY, **kwargs})
    assert info.value.name == name
    assert name.split("[")[0] in str(info.value)


def test_a_controller_that_cannot_go_to_the_workers_is_refused_before_any_trial():
    lock = threading.Lock()  # a lambda goes to worker processes by value; a lock cannot
    progress: list[int] = []
    with pytest.raises(ppr.InvalidParameter, match="cloudpickle") as info:
        compare({"locked": lambda t, r, y: lock.locked() or r - y},
                **{**TINY, "builtin": [], "progress": lambda done, total: progress.append(done)},
                threads=2)
    assert info.value.name == "controller" and progress == []


def test_the_registries_cover_the_issue():
    assert set(FRICTION) == {"lugre", "elastoplastic", "stiction_spring", "gms"}
    assert CONTROLLERS["PPR (Table 2)"]() == ppr.PPR.paper()
    assert CONTROLLERS["PID (1, 10, 0.003)"]() == ppr.PID.paper()
    assert math.isclose(STEP_SIZES[0], 5e-3) and math.isclose(STEP_SIZES[-1], 0.5)


# -- writing ----------------------------------------------------------------------------------

def test_write_leaves_nothing_on_an_error(tiny, tmp_path, monkeypatch):
    def fail(c):
        raise KeyboardInterrupt

    monkeypatch.setattr(comparison.comparison_folder, "markdown", fail)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        write(tiny, out)
    assert list(tmp_path.iterdir()) == []


def test_write_replaces_its_own_folder_and_refuses_one_with_a_user_file(tiny, tmp_path):
    out = tmp_path / "out"
    write(tiny, out)
    write(tiny, out)  # its own folder: replaced
    assert sorted(p.name for p in out.iterdir()) == sorted((*FILES, MANIFEST))
    (out / "precious.txt").write_text("mine")
    with pytest.raises(WriteError, match="precious.txt"):
        write(tiny, out)
    assert (out / "precious.txt").read_text() == "mine"


# -- the command line -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The real ``ppr compare --quick`` (about 30 s on 2 busy cores): its folder and stdout."""
    out = tmp_path_factory.mktemp("compare") / "out"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        assert main(["compare", "--quick", "--out", str(out)]) == 0
    return out, stdout.getvalue()


def _table_rows(text: str) -> list[list[str]]:
    lines = [line for line in text.splitlines() if line.startswith("| ")]
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines[1:]
            if not line.startswith("| controller")]


def test_quick_writes_every_file(quick):
    out, _ = quick
    assert sorted(p.name for p in out.iterdir()) == sorted((*FILES, MANIFEST))
    for name in FILES:
        if name.endswith(".png"):
            assert (out / name).read_bytes().startswith(PNG)
    html = (out / "compare.html").read_text()
    assert re.findall(r'src="([^"]*)"', html) and all(
        s.startswith("data:image/png;base64,") for s in re.findall(r'src="([^"]*)"', html))


# The SHA-256 of ``ppr compare --quick``'s trials.csv, recorded at commit 8f597db and unchanged
# by issue 21's restructuring (the parameter description, the generic conversion). A change of
# any simulated result, of the trials drawn or of the CSV's columns changes it: re-record it only
# with a commit that says which result changed and why. Re-recorded in issue 22: Table 2's PPR
# (``PPR.paper()``) restarts its ramp on a sign change of the error; only the "PPR (Table 2)" rows
# changed (75 of 1152); with its ``ramp_on_sign_change="unwind"`` the file is 8f597db's,
# b35c7436b742cb36be8239dd44488811a46ae9485fed908d0fce51607d4c6bfc (measured when re-recorded).
# Re-recorded in issue 23: the adaptive GMS stepper takes its all-stuck steps with RODAS3; only
# the 288 "gms" rows changed (peak in all, final error in 281, overshoot in 193, peak time in 10,
# longest stuck in 4; no settling time), the other 864 are main's
# (910fb3e2a2ba40041ec5a18007dc393622c45afc4b8251912bcf92d6a36783f4 before).
# Re-recorded in issue 22 (the searched preset as a friction entry): ``--quick`` runs the
# preset gms_constant_lag beside the four models (still 2 trials per signed step with the 40
# cells); its 288 rows were added, the 1152 rows of the models are the file of before bit for bit
# (QUICK_MODEL_ROWS_SHA256, checked below). Re-recorded in issue 23 again, twice. The adaptive
# GMS stepper took its slipping steps on a uniform contact with RODAS3 (the forces in the state)
# and found breakaways inside a step: only 279 "gms" rows (final error in all by up to 0.23 um,
# peak by up to 13 nm, overshoot in 193, longest stuck in 6, peak time in 2) and the final
# error of 2 "gms_constant_lag" rows changed, no settling time or status (the file was
# 01f4dfeb8da2f2f2734e6e467c6bdb642dd760c0bc17fd457af0b1e7045b774f, its models' rows
# d2163cace3d31f3c74a342e64c1bbef6fb70f3c2e985640941c8035cf1bdb29f; then
# 3d611bb9b6bd212eaa62a0ccade9dfb642b401b09e7c95224c585814bef7b636). Then it took them under a
# position field too: only "gms_constant_lag" rows changed (its periodic part; final error in
# 278, overshoot in 239, longest stuck in 24, settling time in 15 by up to 0.096 s, the regions
# and ramp count of 1), the models' rows are the same. Then (c4910f91..., models' rows
# 1180ac9f...) it advanced the all-stuck contact exactly below the elements' guards
# (stepping/gms/stuck_exact.rs): only the 288 "gms" rows changed (final error and peak in all,
# the final error by up to 39 nm and the peak by up to 0.64 nm, overshoot in 193, peak time in
# 11, on plateaus of the position; no status, settling time or count) and the 288
# "gms_constant_lag" rows (equal-force law, the modes the sets of forward-deflected elements:
# peak in all by up to 0.28 nm, final error in 287 by up to 0.12 um, overshoot in 239; no status,
# settling time or count).
QUICK_TRIALS_SHA256 = "b9be42fccef52d90e3e048a30ebecad9f699a731f7cc16f3ecbb61f87e15641c"
#: The digest of the models' rows of that file (written by the csv module as the file is).
QUICK_MODEL_ROWS_SHA256 = "63eaa2fa91cfdb909ebda678f5f887cb05c06000503b7ff5b8e69d7f5b91638c"


def test_quick_trials_keep_their_recorded_digest(quick):
    out, _ = quick
    text = (out / "trials.csv").read_text()
    assert hashlib.sha256(text.encode()).hexdigest() == QUICK_TRIALS_SHA256
    rows = list(csv.reader(io.StringIO(text)))
    models = io.StringIO()
    csv.writer(models, lineterminator="\n").writerows([rows[0], *(r for r in rows[1:] if r[1] in FRICTION)])
    assert len(rows) - 1 == 1440 and models.getvalue().count("\n") == 1 + 1152
    assert hashlib.sha256(models.getvalue().encode()).hexdigest() == QUICK_MODEL_ROWS_SHA256


def test_quick_prints_the_trial_counts_and_every_row_has_all_metrics(quick):
    out, stdout = quick
    cells = len(CONTROLLERS) * len(DEFAULT_FRICTION)
    per_step = comparison.quick_trials_per_step(cells)
    per_cell = per_step * 2 * len(STEP_SIZES)
    counts = (f"{len(CONTROLLERS)} controllers x {len(DEFAULT_FRICTION)} friction models x {per_cell} trials "
              f"({len(STEP_SIZES)} step sizes x 2 directions x {per_step}) = {per_cell * cells} trials")
    assert counts in stdout and counts in (out / "compare.md").read_text()
    for text in (stdout, (out / "compare.md").read_text()):
        rows = _table_rows(text.split("## Friction models")[0])
        assert len(rows) == cells
        for row in rows:
            assert len(row) == len(comparison.result.TABLE_HEADER) and all(row), row
            assert "nan" not in row, row
            assert row[2] == str(per_cell)


def test_the_settled_share_is_recomputed_from_the_trial_csv(quick):
    """An independent count from trials.csv (status and settling time) against summary.json
    and the markdown table."""
    out, _ = quick
    with open(out / "trials.csv", newline="") as f:
        reader = csv.DictReader(f)
        assert "settling_time [s]" in reader.fieldnames and "reference [mm]" in reader.fieldnames
        counts: dict[tuple[str, str], list[int]] = {}
        for row in reader:
            t = float(row["settling_time [s]"])
            ok = row["status"] == "0" and t == t and t <= 2.0
            n = counts.setdefault((row["controller"], row["friction"]), [0, 0])
            n[0] += ok
            n[1] += 1
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["cells"]) == len(counts)
    table = {(r[0], r[1]): r for r in _table_rows((out / "compare.md").read_text().split("## Friction")[0])}
    for cell in summary["cells"]:
        settled, trials = counts[(cell["controller"], cell["friction"])]
        assert (cell["settled"], cell["trials"]) == (settled, trials)
        assert cell["share"] == settled / trials
        assert table[(cell["controller"], cell["friction"])][4].startswith(f"{100 * settled / trials:.1f} (")


def test_the_cli_refuses_an_output_that_is_a_file_before_any_work(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("keep")
    assert main(["compare", "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "not a folder" in err
    assert target.read_text() == "keep"
    assert main(["compare", "--out", str(target / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


@pytest.mark.parametrize("args, text", [
    (["--trials-per-step", "0"], "--trials-per-step 0: must be >= 1"),
    (["--threads", "0"], "--threads 0: must be >= 1"),
    (["--seed", "-1"], "--seed -1: must be >= 0"),
])
def test_the_cli_refuses_bad_numbers(tmp_path, capsys, args, text):
    assert main(["compare", "--out", str(tmp_path / "o"), *args]) == 2
    assert text in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_the_cli_with_a_smaller_size_and_its_seed(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["compare", "--trials-per-step", "1", "--seed", "3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["settings"]["seed"] == 3 and summary["settings"]["trials_per_step"] == 1
    assert summary["trials"] == len(CONTROLLERS) * len(DEFAULT_FRICTION) * 2 * len(STEP_SIZES)


def test_the_cli_writes_nothing_when_interrupted(tmp_path, capsys, monkeypatch):
    def interrupted(**kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(command, "compare", interrupted)
    assert main(["compare", "--quick", "--out", str(tmp_path / "o")]) == 130
    assert "interrupted; nothing written" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_write_returns_the_folder_it_wrote(tiny, tmp_path):
    assert write(tiny, tmp_path / "o") == tmp_path / "o"
    assert (tmp_path / "o" / "trials.csv").read_text() == tiny.csv()


def test_to_pandas_gives_the_cells_and_the_trials(tiny):
    pytest.importorskip("pandas")
    cells = tiny.to_pandas()
    assert len(cells) == len(tiny.cells) and cells.attrs["units"]["settling_p95"] == "s"
    assert cells["settled"].tolist() == [c.settled for c in tiny.cells]
    trials = tiny.trials_to_pandas()
    assert len(trials) == len(tiny.trials) and trials["settling_time"].isna().sum() == np.isnan(
        tiny.trials["settling_time"]).sum()


def test_a_builtin_object_passed_in_runs_in_the_core_like_the_registry_entry():
    c = compare({"P again": ppr.PID(kp=1.0)}, builtin=["P (Eq. 10)"], friction=["lugre"],
                steps=[0.05], trials_per_step=2, progress=False)
    mine, builtin = c.rows("P again", "lugre"), c.rows("P (Eq. 10)", "lugre")
    assert all(same_bits(mine[n], builtin[n]) for n in mine.dtype.names if n != "controller")
    assert c.cell("P again", "lugre").settled == c.cell("P (Eq. 10)", "lugre").settled


def test_the_help_and_the_docstring_give_the_codes_numbers(capsys):
    """``ppr compare --help`` computes its trial counts and types no timing; the ``compare``
    docstring's numbers are those of the registries (issue 20: "1080 trials", "5 min 7 s",
    "5 with the 12 cells" had gone stale)."""
    from ppr.comparison.entries import FULL_TRIALS_PER_STEP, QUICK_TRIAL_BUDGET

    cells = len(CONTROLLERS) * len(DEFAULT_FRICTION)
    per_step = comparison.quick_trials_per_step(cells)
    quick = per_step * 2 * len(STEP_SIZES) * cells
    with pytest.raises(SystemExit):
        main(["compare", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"the quick run: {quick} trials ({per_step} per signed step with the {cells} built-in cells" in text
    assert f"a budget of {QUICK_TRIAL_BUDGET} trials" in text
    full = FULL_TRIALS_PER_STEP * 2 * len(STEP_SIZES)
    assert f"The full run is {full} trials per controller and friction entry ({full * cells} in all" in text
    assert not re.search(r"\d+ min \d+ s|\d+ s under a load", text), text
    doc = " ".join(comparison.run.compare.__doc__.split())
    assert (f"({FULL_TRIALS_PER_STEP}, the full run;" in doc
            and f"which the {cells} cells of the {len(CONTROLLERS)} built-in controllers and the "
                f"{len(DEFAULT_FRICTION)} default friction entries get" in doc), doc
    assert per_step == 2  # what "at least 2 per signed step, which the 40 cells ... get" says

