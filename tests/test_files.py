"""``ppr.files``: outputs written whole or not at all, with the user's umask, checked first."""

from __future__ import annotations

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


def test_staged_folder_replaces_the_target_at_the_end(tmp_path):
    target = tmp_path / "deep" / "report"
    with staged_folder(target) as staging:
        (staging / "a.txt").write_text("first")
        assert not target.exists() and staging.parent == target.parent
    assert (target / "a.txt").read_text() == "first"
    with staged_folder(target) as staging:
        (staging / "b.txt").write_text("second")
        assert (target / "a.txt").exists()  # the old folder stays until the new one is done
    assert sorted(os.listdir(target)) == ["b.txt"]
    assert os.listdir(target.parent) == ["report"]


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
def test_staged_folder_removed_on_any_exception(tmp_path, error):
    target = tmp_path / "report"
    target.mkdir()
    (target / "old.txt").write_text("old")
    with pytest.raises(error):
        with staged_folder(target) as staging:
            (staging / "half.txt").write_text("half")
            raise error()
    assert os.listdir(tmp_path) == ["report"]
    assert os.listdir(target) == ["old.txt"]


def test_staged_folder_keeps_the_result_when_it_cannot_be_moved(tmp_path, monkeypatch):
    target = tmp_path / "report"

    def refuse(staging, final):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(files, "_move_into_place", refuse)
    with pytest.raises(WriteError) as info:
        with staged_folder(target) as staging:
            (staging / "report.md").write_text("done")
    message = str(info.value)
    assert "\n" not in message and str(target) in message and "Permission denied" in message
    assert f"kept at {staging}" in message and (staging / "report.md").read_text() == "done"


def test_staged_folder_over_a_file_is_a_write_error(tmp_path):
    (tmp_path / "report").write_text("a file")
    with pytest.raises(WriteError, match="not a folder"):
        with staged_folder(tmp_path / "report"):
            pass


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
