"""``ppr.files``: outputs written whole or not at all, with the user's umask, checked first."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

from ppr import files
from ppr.files import WriteError, atomic_write, check_writable, spare_path, staged_folder


@pytest.fixture(params=[0o022, 0o077], ids=["umask022", "umask077"])
def umask(request):
    old = os.umask(request.param)
    yield request.param
    os.umask(old)


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_atomic_write_bytes_and_callback(tmp_path):
    target = tmp_path / "a.bin"
    atomic_write(target, b"one")
    assert target.read_bytes() == b"one"
    atomic_write(str(target), lambda f: f.write(b"two"))  # replaces
    assert target.read_bytes() == b"two"
    assert os.listdir(tmp_path) == ["a.bin"]


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt(), RuntimeError("bug")])
def test_atomic_write_failure_leaves_the_old_file_and_no_temporary(tmp_path, error):
    target = tmp_path / "a.bin"
    target.write_bytes(b"old")

    def fail(f):
        f.write(b"half")
        raise error

    with pytest.raises(type(error) if not isinstance(error, OSError) else WriteError) as info:
        atomic_write(target, fail)
    if isinstance(error, OSError):
        assert str(target) in str(info.value) and "disk full" in str(info.value)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["a.bin"]


def test_files_and_folders_get_the_umask(tmp_path, umask):
    atomic_write(tmp_path / "f.txt", b"x")
    assert mode(tmp_path / "f.txt") == 0o666 & ~umask
    with staged_folder(tmp_path / "out") as staging:
        atomic_write(staging / "inner.txt", b"y")
    assert mode(tmp_path / "out") == 0o777 & ~umask
    assert mode(tmp_path / "out" / "inner.txt") == 0o666 & ~umask
    spare = spare_path("rows.csv")
    try:
        assert mode(spare) == 0o666 & ~umask
    finally:
        spare.unlink()


def _listing(folder: Path) -> list[str]:
    return sorted(os.listdir(folder))


def test_staged_folder_replaces_its_own_folder_at_the_end(tmp_path):
    target = tmp_path / "deep" / "report"
    with staged_folder(target, command="test") as staging:
        (staging / "a.txt").write_text("first")
        (staging / "figs").mkdir()
        (staging / "figs" / "f.png").write_text("png")
        assert not target.exists() and staging.parent == target.parent
    assert (target / "a.txt").read_text() == "first"
    record = json.loads((target / files.MANIFEST).read_text())
    assert record["files"] == ["a.txt", "figs/f.png"] and record["written_by"] == "test"
    with staged_folder(target) as staging:
        (staging / "b.txt").write_text("second")
        assert (target / "a.txt").exists()  # the old files stay until the new ones are done
    assert _listing(target) == ["b.txt", files.MANIFEST]  # a.txt and figs/ were ppr's
    assert os.listdir(target.parent) == ["report"]


@pytest.mark.parametrize("layout", ["no manifest", "manifest plus a user file", "an empty user folder",
                                    "a user file beside a broken manifest"])
def test_staged_folder_refuses_a_folder_with_user_files_and_touches_nothing(tmp_path, layout):
    target = tmp_path / "mydir"
    target.mkdir()
    if layout == "no manifest":
        (target / "precious.txt").write_text("mine")
    elif layout == "manifest plus a user file":
        with staged_folder(target) as staging:
            (staging / "report.md").write_text("ppr")
        (target / "precious.txt").write_text("mine")
    elif layout == "an empty user folder":
        (target / "precious").mkdir()
    else:
        (target / files.MANIFEST).write_text("not json")
        (target / "precious.txt").write_text("mine")
    before = {p: p.read_bytes() for p in target.rglob("*") if p.is_file()}
    dirs = sorted(str(p) for p in target.rglob("*") if p.is_dir())
    ran = []
    with pytest.raises(WriteError) as info:
        with staged_folder(target):
            ran.append(True)
    message = str(info.value)
    assert not ran  # refused before the work
    assert "\n" not in message and str(target) in message and "precious" in message
    assert "did not write" in message
    assert {p: p.read_bytes() for p in target.rglob("*") if p.is_file()} == before
    assert sorted(str(p) for p in target.rglob("*") if p.is_dir()) == dirs
    assert _listing(tmp_path) == ["mydir"]  # no staging left anywhere


def test_staged_folder_refuses_the_current_folder_with_files(tmp_path, monkeypatch):
    (tmp_path / "thesis.tex").write_text("mine")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(WriteError, match=r"thesis\.tex"):
        with staged_folder("."):
            pass
    assert _listing(tmp_path) == ["thesis.tex"]


def test_staged_folder_writes_into_an_existing_empty_folder_without_renaming_it(tmp_path, monkeypatch):
    """An existing folder (a mount point, say) is written into: renaming it would fail with
    'Device or resource busy', so any rename of the folder itself fails here."""
    target = tmp_path / "mnt"
    target.mkdir()
    real_rename, real_replace = os.rename, os.replace

    def busy_if_target(src, dst, *a, **k):
        if Path(src) == target or Path(dst) == target:
            raise OSError(16, "Device or resource busy")
        return real_rename(src, dst, *a, **k)

    def replace_busy_if_target(src, dst, *a, **k):
        if Path(src) == target or Path(dst) == target:
            raise OSError(16, "Device or resource busy")
        return real_replace(src, dst, *a, **k)

    monkeypatch.setattr(os, "rename", busy_if_target)
    monkeypatch.setattr(os, "replace", replace_busy_if_target)
    for text in ("one", "two"):
        with staged_folder(target) as staging:
            assert staging.parent == target  # staged inside, hidden
            (staging / "report.md").write_text(text)
        assert (target / "report.md").read_text() == text
        assert _listing(target) == [files.MANIFEST, "report.md"]


def test_staged_folder_ignores_a_killed_runs_staging_folder(tmp_path):
    target = tmp_path / "report"
    with staged_folder(target) as staging:
        (staging / "a.txt").write_text("1")
    leftover = target / ".ppr-staging.dead.tmp"
    leftover.mkdir()
    (leftover / "a.txt").write_text("half")
    with staged_folder(target) as staging:
        (staging / "a.txt").write_text("2")
    assert (target / "a.txt").read_text() == "2"


def test_staged_folder_never_removes_a_user_file_added_during_the_run(tmp_path):
    target = tmp_path / "report"
    with staged_folder(target) as staging:
        (staging / "a.txt").write_text("1")
    with staged_folder(target) as staging:
        (target / "notes.txt").write_text("written while ppr ran")
        (staging / "b.txt").write_text("2")
    assert (target / "notes.txt").read_text() == "written while ppr ran"
    assert _listing(target) == ["b.txt", "notes.txt", files.MANIFEST]
    with pytest.raises(WriteError, match="notes.txt"):  # and the next run refuses the folder
        with staged_folder(target):
            pass


def test_staged_folder_refuses_an_unwritable_folder_before_the_work(tmp_path, monkeypatch):
    def denied(path):
        raise OSError(30, "Read-only file system", str(path))

    for target in (tmp_path / "existing", tmp_path / "new" / "report"):
        if target.name == "existing":
            target.mkdir()
        monkeypatch.setattr(files, "_new_file", denied)  # as a read-only mount does (also for root)
        ran = []
        with pytest.raises(WriteError, match="Read-only file system"):
            with staged_folder(target):
                ran.append(True)
        monkeypatch.undo()
        assert not ran
        assert not [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]


def test_check_writable(tmp_path):
    check_writable(tmp_path / "new.csv")
    check_writable(tmp_path / "a" / "b", folder=True)  # parents made later
    assert os.listdir(tmp_path) == []  # the probe leaves nothing
    (tmp_path / "file").write_text("")
    cases = [
        (lambda: check_writable(tmp_path / "missing" / "x.csv"), "does not exist"),
        (lambda: check_writable(tmp_path / "file" / "x.csv"), "is not a folder"),
        (lambda: check_writable(tmp_path), "is a folder"),
        (lambda: check_writable(tmp_path / "file", folder=True), "not a folder"),
        (lambda: check_writable(tmp_path / "file" / "sub" / "r", folder=True), "is not a folder"),
        (lambda: check_writable(tmp_path, folder=True), r"did not write \(file\)"),
    ]
    for call, reason in cases:
        with pytest.raises(WriteError, match=reason) as info:
            call()
        assert str(info.value).startswith("cannot write ") and "\n" not in str(info.value)


def test_check_writable_tries_a_real_file(tmp_path, monkeypatch):
    def denied(path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(files, "_new_file", denied)  # as a read-only folder does (not for root)
    with pytest.raises(WriteError, match="Permission denied"):
        check_writable(tmp_path / "x.csv")
    with pytest.raises(WriteError, match="Permission denied"):
        check_writable(tmp_path / "report", folder=True)
