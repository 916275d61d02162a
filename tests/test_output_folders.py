"""The commands that write a folder (``ppr reproduce``, ``ppr compare``) never destroy a
user's files: they replace only a folder ppr wrote (its manifest), refuse any other before
the run with a one-line error and a non-zero exit code, and leave no staging folder."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from ppr.cli import main
from ppr.files import MANIFEST

COMMANDS = ["reproduce", "compare"]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _refused(capsys, argv: list[str]) -> str:
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (code, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # one line, no traceback
    return lines[0]


@pytest.mark.parametrize("command", COMMANDS)
def test_a_folder_holding_a_user_file_is_refused_and_kept(command, tmp_path, capsys, monkeypatch):
    mydir = tmp_path / "mydir"
    mydir.mkdir()
    (mydir / "precious.txt").write_text("a week of measurements")
    (mydir / "sub").mkdir()
    (mydir / "sub" / "notes.md").write_text("mine too")
    before = _snapshot(mydir)
    ran = []
    monkeypatch.setattr("ppr.report.reproduce", lambda *a, **k: ran.append(a), raising=True)
    monkeypatch.setattr("ppr.comparison.command.compare", lambda **k: ran.append(k))
    line = _refused(capsys, [command, "--quick", "--out", str(mydir)])
    assert line.startswith(f"ppr {command}: error: --out cannot write {mydir}")
    assert "precious.txt" in line and "did not write" in line
    assert not ran  # refused before the run
    assert _snapshot(mydir) == before
    assert sorted(os.listdir(tmp_path)) == ["mydir"]  # no staging folder beside it


@pytest.mark.parametrize("command", COMMANDS)
def test_the_current_folder_with_files_is_refused(command, tmp_path, capsys, monkeypatch):
    (tmp_path / "thesis.tex").write_text("mine")
    monkeypatch.chdir(tmp_path)
    line = _refused(capsys, [command, "--quick", "--out", "."])
    assert "thesis.tex" in line
    assert sorted(os.listdir(tmp_path)) == ["thesis.tex"]


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unwritable_folder_is_refused_before_the_run(command, tmp_path, capsys, monkeypatch):
    import ppr.files

    def read_only(path):
        raise OSError(30, "Read-only file system", str(path))

    mnt = tmp_path / "mnt"
    mnt.mkdir()
    monkeypatch.setattr(ppr.files, "_new_file", read_only)  # root ignores mode bits; a ro mount does not
    line = _refused(capsys, [command, "--quick", "--out", str(mnt)])
    assert "Read-only file system" in line
    assert os.listdir(mnt) == [] and sorted(os.listdir(tmp_path)) == ["mnt"]


def test_reproduce_replaces_only_the_files_of_its_own_manifest(tmp_path, capsys):
    """A folder an earlier ppr wrote (its manifest lists a figure this run no longer makes):
    the run replaces the folder's files and removes that figure; nothing else is left."""
    out = tmp_path / "report"
    out.mkdir()
    (out / "old_figure.png").write_bytes(b"old")
    (out / "report.md").write_text("old report")
    (out / MANIFEST).write_text(json.dumps({"written_by": "ppr reproduce", "ppr_version": "0.0",
                                            "files": ["old_figure.png", "report.md"]}))
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    capsys.readouterr()
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert not (out / "old_figure.png").exists()
    assert (out / "report.md").read_text() != "old report"
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == \
        sorted([*listed, MANIFEST])
    assert {"report.md", "report.html", "results.json"} <= set(listed)
    assert sorted(os.listdir(tmp_path)) == ["report"]
