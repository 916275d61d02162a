"""Output files and folders: written whole or not at all, with the user's umask.

A bottom layer of ``ppr`` (standard library only; from ``ppr`` only the error base
:class:`ppr.PprError`, of the lowest layer :mod:`ppr.ppr_error`):

- :func:`atomic_write` writes a file through a temporary sibling and a rename;
- :func:`staged_folder` builds an output folder in a staging folder and moves it into place,
  writing only into a folder ppr made itself (recognised by its :data:`MANIFEST`);
- :func:`check_writable` tells, before any work starts, whether an output can be written;
- :func:`spare_path` is a fresh file in the system temp folder, for output that must not be
  lost when its own path fails.

Temporary files and folders are created with mode 0o666 / 0o777, so the process umask
applies as for any file the user creates (:mod:`tempfile` would make them 0o600 / 0o700).
Every failure is a :class:`WriteError` naming the path (a :class:`ppr.PprError` and an ``OSError``).
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable, Iterator, TypeVar, Union

from .ppr_error import PprError

__all__ = ["MANIFEST", "WriteError", "atomic_write", "check_writable", "spare_path", "staged_folder"]

PathLike = Union[str, "os.PathLike[str]"]
#: What :func:`atomic_write` writes: the bytes, or a function writing to a binary file.
Content = Union[bytes, Callable[[BinaryIO], object]]

T = TypeVar("T")
_ATTEMPTS = 100
_BINARY = getattr(os, "O_BINARY", 0)


class WriteError(PprError, OSError):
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


#: The file by which ppr recognises an output folder it wrote itself: JSON with the command
#: that wrote it, the ppr version and the list of files (relative paths) it wrote.
MANIFEST = "ppr-manifest.json"
_STAGING_PREFIX = ".ppr-staging."


def _manifest_files(folder: Path) -> set[str] | None:
    """The files the manifest of ``folder`` lists, or None where it has no readable one."""
    try:
        record = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        listed = record["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not isinstance(listed, list) or not all(isinstance(f, str) for f in listed):
        return None
    return set(listed)


def _contents(folder: Path) -> set[str]:
    """Every file, link and (empty) folder below ``folder``, as relative POSIX paths; a
    folder that holds anything is named through what it holds."""
    found: set[str] = set()
    for root, dirs, names in os.walk(folder):
        base = Path(root).relative_to(folder)
        for name in names:
            found.add((base / name).as_posix())
        for name in list(dirs):
            sub = Path(root) / name
            if sub.is_symlink() or not any(sub.iterdir()):
                found.add((base / name).as_posix())
                dirs.remove(name)
    return found


def _foreign(folder: Path) -> list[str]:
    """What in the existing folder ``folder`` ppr did not write (sorted): everything, where
    it has no manifest; nothing, where it is empty."""
    contents = _contents(folder)
    owned = _manifest_files(folder)
    allowed = set() if owned is None else owned | {MANIFEST}
    # a staging folder of a run of ppr's that was killed (or is running) is not the user's
    return sorted(c for c in contents
                  if c not in allowed and not c.split("/")[0].startswith(_STAGING_PREFIX))


def _check_output_folder(path: PathLike, target: Path) -> None:
    """Refuse an output folder that exists and holds anything ppr did not write there, or
    that cannot be written (the folder itself where it exists, else its nearest existing
    ancestor). Nothing is created or removed."""
    if target.exists() or target.is_symlink():
        if not target.is_dir():
            raise WriteError(path, "exists and is not a folder")
        foreign = _foreign(target)
        if foreign:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
            raise WriteError(
                path, f"the folder holds files ppr did not write ({shown}); nothing was "
                "changed: choose a new or empty folder, or move those files away")
        base = target
    else:
        base = target.parent
        while not base.exists() and base != base.parent:
            base = base.parent
        if not base.is_dir():
            raise WriteError(path, f"{base} is not a folder")
    _probe(path, base)


def _probe(path: PathLike, base: Path) -> None:
    """Create and remove a file in ``base``: the one sure test that it can be written."""
    try:
        probe, fd = _fresh(base, ".ppr-probe.", ".tmp", _new_file)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise WriteError(path, _reason(exc)) from exc


@contextlib.contextmanager
def staged_folder(target: PathLike, *, command: str = "ppr") -> Iterator[Path]:
    """Build the output folder ``target`` in a staging folder; it goes into place at the end.

    ppr writes only into a folder it made itself: ``target`` must be new, empty, or a folder
    whose :data:`MANIFEST` (written by ppr) lists everything in it. Anything else, ``.``
    with the user's files included, is refused before the block runs, and nothing is
    touched. The staging folder is a sibling of a new ``target`` (missing parents created),
    and a hidden folder inside an existing one, so a mount point or a folder whose parent
    is read-only works too.

    When the block ends normally, the files of the staging folder are moved into
    ``target`` (each by a rename), the files of the previous manifest that this run did not
    write are removed, and the new manifest, listing what was written, is written last. No
    other file is ever removed. When the block raises (any exception, Ctrl-C included),
    the staging folder is removed and ``target`` is untouched.

    Parameters
    ----------
    target : str or path-like
        The output folder.
    command : str
        What writes it (e.g. ``"ppr reproduce"``), recorded in the manifest.

    Raises
    ------
    WriteError
        ``target`` is refused (not ppr's, not a folder, not writable), or the result cannot
        be moved into place (then the staging folder is kept, and the message says where).
    """
    final = Path(os.path.abspath(target))
    _check_output_folder(target, final)
    existing = final.is_dir()
    try:
        if existing:
            staging, _ = _fresh(final, _STAGING_PREFIX, ".tmp", lambda p: p.mkdir(0o777))
        else:
            final.parent.mkdir(parents=True, exist_ok=True)
            staging, _ = _fresh(final.parent, f".{final.name}.", ".tmp", lambda p: p.mkdir(0o777))
    except OSError as exc:
        raise WriteError(target, _reason(exc)) from exc
    try:
        yield staging
        written = sorted(_contents(staging))
        if MANIFEST in written:
            raise WriteError(target, f"{MANIFEST} is ppr's own record and cannot be an output")
        manifest = {"written_by": command, "ppr_version": _version(), "files": written}
        try:
            atomic_write(staging / MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())
        except WriteError as exc:  # the staging folder went away or became read-only
            raise WriteError(target, exc.reason) from exc
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    try:
        if existing:
            _move_files_into(staging, final, written)
        else:
            os.rename(staging, final)
    except OSError as exc:
        kept = f"; the finished folder is kept at {staging}" if staging.is_dir() else ""
        raise WriteError(target, _reason(exc) + kept) from exc


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("ppr")
    except Exception:  # pragma: no cover - not installed (source tree)
        return "unknown"


def _move_files_into(staging: Path, final: Path, written: list[str]) -> None:
    """Move the staged files into the existing folder ``final``; remove the files of its old
    manifest that were not written again, then the emptied staging folder."""
    before = _manifest_files(final) or set()
    for name in written:
        destination = final / name
        destination.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / name, destination)
    for name in sorted(before - set(written)):
        old = final / name
        with contextlib.suppress(FileNotFoundError):
            if old.is_dir() and not old.is_symlink():
                old.rmdir()  # only an empty folder: never a user's files
            else:
                old.unlink()
        _remove_empty_parents(old.parent, final)
    os.replace(staging / MANIFEST, final / MANIFEST)
    shutil.rmtree(staging)  # what is left is empty folders only


def _remove_empty_parents(folder: Path, top: Path) -> None:
    while folder != top and top in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent


def check_writable(path: PathLike, *, folder: bool = False) -> None:
    """Check, before any work, that ``path`` can be written; nothing is left behind.

    A file needs an existing folder in which a file can be created, and must not be a
    folder. An output folder (``folder=True``) is checked as :func:`staged_folder` will
    check it: new (created with its parents; its nearest existing ancestor must be a
    folder in which a file can be created), or an existing folder that can be written and
    holds nothing but what ppr wrote there (its :data:`MANIFEST`), or nothing at all.

    Raises
    ------
    WriteError
        With the reason, e.g. ``"folder /x does not exist"``, ``"Permission denied"`` or
        ``"the folder holds files ppr did not write (notes.txt); ..."``.
    """
    target = Path(os.path.abspath(path))
    if folder:
        _check_output_folder(path, target)
        return
    if target.is_dir():
        raise WriteError(path, "is a folder")
    base = target.parent
    if not base.exists():
        raise WriteError(path, f"folder {base} does not exist")
    if not base.is_dir():
        raise WriteError(path, f"{base} is not a folder")
    _probe(path, base)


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
