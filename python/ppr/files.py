"""Output files and folders: written whole or not at all, with the user's umask.

The bottom layer of ``ppr`` (standard library only, nothing from ``ppr``):

- :func:`atomic_write` writes a file through a temporary sibling and a rename;
- :func:`staged_folder` builds a folder in a temporary sibling and renames it into place;
- :func:`check_writable` tells, before any work starts, whether an output can be written;
- :func:`spare_path` is a fresh file in the system temp folder, for output that must not be
  lost when its own path fails.

Temporary files and folders are created with mode 0o666 / 0o777, so the process umask
applies as for any file the user creates (:mod:`tempfile` would make them 0o600 / 0o700).
Every failure is a :class:`WriteError` naming the path.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable, Iterator, TypeVar, Union

__all__ = ["WriteError", "atomic_write", "staged_folder", "check_writable", "spare_path"]

PathLike = Union[str, "os.PathLike[str]"]
#: What :func:`atomic_write` writes: the bytes, or a function writing to a binary file.
Content = Union[bytes, Callable[[BinaryIO], object]]

T = TypeVar("T")
_ATTEMPTS = 100
_BINARY = getattr(os, "O_BINARY", 0)


class WriteError(OSError):
    """An output path that cannot be written; the message is one line naming the path.

    Attributes
    ----------
    path : str
        The output path (file or folder) as given.
    reason : str
        Why, e.g. ``"Permission denied"`` or ``"folder /x does not exist"``.
    """

    def __init__(self, path: PathLike, reason: str) -> None:
        self.path = os.fspath(path)
        self.reason = reason
        super().__init__(f"cannot write {self.path}: {reason}")

    def __str__(self) -> str:
        return str(self.args[0])


def _reason(exc: OSError) -> str:
    if isinstance(exc, WriteError):
        return exc.reason
    return exc.strerror or str(exc) or type(exc).__name__


def _fresh(folder: Path, prefix: str, suffix: str, make: Callable[[Path], T]) -> tuple[Path, T]:
    """A new path ``folder/prefix<random>suffix`` and what ``make`` returned creating it
    (``make`` must raise ``FileExistsError`` if the path is taken)."""
    for _ in range(_ATTEMPTS):
        candidate = folder / f"{prefix}{secrets.token_hex(4)}{suffix}"
        try:
            return candidate, make(candidate)
        except FileExistsError:
            continue
    raise FileExistsError(f"no unused temporary name in {folder}")  # pragma: no cover


def _new_file(path: Path) -> int:
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _BINARY, 0o666)


def atomic_write(path: PathLike, content: Content) -> None:
    """Write ``content`` to ``path``: the whole of it, or nothing (``path`` untouched).

    Parameters
    ----------
    path : str or path-like
        The file; its folder must exist. An existing file is replaced.
    content : bytes or callable
        The bytes, or a function that writes them to the binary file object it is given.

    Raises
    ------
    WriteError
        ``path`` cannot be written (folder missing or read-only, a folder by that name, ...);
        the temporary file is removed, also on any other exception or Ctrl-C.
    """
    target = Path(os.path.abspath(path))
    try:
        tmp, fd = _fresh(target.parent, f".{target.name}.", ".tmp", _new_file)
    except OSError as exc:
        raise WriteError(path, _reason(exc)) from exc
    try:
        with os.fdopen(fd, "wb") as f:
            if isinstance(content, (bytes, bytearray, memoryview)):
                f.write(content)
            else:
                content(f)
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, WriteError):
            raise WriteError(path, _reason(exc)) from exc
        raise


@contextlib.contextmanager
def staged_folder(target: PathLike) -> Iterator[Path]:
    """Build the folder ``target`` in a temporary sibling; it replaces ``target`` at the end.

    ``with staged_folder("report") as staging:`` yields the temporary folder (created beside
    ``target``, missing parents created). When the block ends normally, ``staging`` is renamed
    to ``target`` (an existing ``target`` folder is replaced); when it raises (any exception,
    Ctrl-C included), ``staging`` is removed and ``target`` is untouched.

    Raises
    ------
    WriteError
        The staging folder cannot be created, or it cannot be moved into place (then it is
        kept, and the message says where it is).
    """
    final = Path(os.path.abspath(target))
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        staging, _ = _fresh(final.parent, f".{final.name}.", ".tmp", lambda p: p.mkdir(0o777))
    except OSError as exc:
        raise WriteError(target, _reason(exc)) from exc
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    try:
        _move_into_place(staging, final)
    except OSError as exc:
        kept = f"; the finished folder is kept at {staging}" if staging.is_dir() else ""
        raise WriteError(target, _reason(exc) + kept) from exc


def _move_into_place(staging: Path, final: Path) -> None:
    """Rename ``staging`` to ``final``; an existing ``final`` folder is set aside first and
    removed only once ``staging`` is in place (put back if that fails)."""
    if not final.exists() and not final.is_symlink():
        os.rename(staging, final)
        return
    if not final.is_dir() or final.is_symlink():
        raise NotADirectoryError(20, "exists and is not a folder")
    old = final.parent / f".{final.name}.old.{secrets.token_hex(8)}"
    os.rename(final, old)
    try:
        os.rename(staging, final)
    except BaseException:
        os.rename(old, final)
        raise
    shutil.rmtree(old, ignore_errors=True)


def check_writable(path: PathLike, *, folder: bool = False) -> None:
    """Check, before any work, that ``path`` can be written; nothing is left behind.

    A file needs an existing folder in which a file can be created, and must not be a
    folder. A folder (``folder=True``; created with its parents if missing, replaced if it
    exists) must not be an existing file, and its nearest existing ancestor must be a folder
    in which a file can be created.

    Raises
    ------
    WriteError
        With the reason, e.g. ``"folder /x does not exist"`` or ``"Permission denied"``.
    """
    target = Path(os.path.abspath(path))
    if folder:
        if target.exists() and not target.is_dir():
            raise WriteError(path, "exists and is not a folder")
        base = target.parent
        while not base.exists() and base != base.parent:
            base = base.parent
    else:
        if target.is_dir():
            raise WriteError(path, "is a folder")
        base = target.parent
        if not base.exists():
            raise WriteError(path, f"folder {base} does not exist")
    if not base.is_dir():
        raise WriteError(path, f"{base} is not a folder")
    try:
        probe, fd = _fresh(base, ".ppr-probe.", ".tmp", _new_file)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise WriteError(path, _reason(exc)) from exc


def spare_path(name: str) -> Path:
    """A new empty file in the system temp folder, named after ``name`` (e.g. the output path
    that failed): where to save finished work that its own path could not take.

    Raises
    ------
    WriteError
        The temp folder cannot be written either.
    """
    stem, suffix = os.path.splitext(os.path.basename(os.fspath(name)))
    folder = Path(tempfile.gettempdir())
    try:
        path, fd = _fresh(folder, f"{stem or 'ppr'}-", suffix, _new_file)
    except OSError as exc:
        raise WriteError(folder, _reason(exc)) from exc
    os.close(fd)
    return path
