"""Writes that leave nothing half-written: a temporary file beside the target, renamed.

Every output of roadfrf goes through :func:`atomic_write`, so an error or
an interruption leaves the old file (or none), never part of a new one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import InputError, RoadFRFError

__all__ = ["atomic_path", "atomic_write"]


def _target(path) -> Path:
    """Check that ``path`` can be (re)placed: its folder exists and it is not itself a folder."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(
            f"{target}: folder {folder} does not exist; an existing folder is required."
        )
    if target.is_dir():
        raise InputError(f"{target}: is a folder; a file name to write is required.")
    return target


def _temporary_beside(target: Path, suffix: str = ".tmp") -> tuple[int, str]:
    """A new temporary file in ``target``'s folder, named after it (hidden)."""
    folder = target.parent if str(target.parent) else Path(".")
    try:
        return tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=folder)
    except OSError as exc:
        raise InputError(f"{target}: cannot write in folder {folder} ({exc.strerror}).") from None


def _replace(tmp: str, target: Path) -> None:
    """Rename the finished temporary file onto ``target`` (atomic on one file system)."""
    _set_default_mode(tmp)
    try:
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(f"{target}: cannot be replaced ({exc.strerror}).") from None


@contextlib.contextmanager
def atomic_write(path, mode: str = "w"):
    """Open a temporary file beside ``path``; rename it onto ``path`` on success.

    On any exception (or interruption) the temporary file is removed and
    ``path`` is left as it was: the old file, or none. The data are flushed
    to the disk (``fsync``) before the rename.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text (UTF-8, ``\\n`` newlines) or binary.

    Yields
    ------
    file object
        The open temporary file.

    Raises
    ------
    InputError
        When the folder does not exist, ``path`` is a folder, or the folder
        cannot be written.
    RoadFRFError
        When the disk fails while writing (the old file, if any, is kept).
    """
    target = _target(path)
    fd, tmp = _temporary_beside(target)
    try:
        if "b" in mode:
            handle = os.fdopen(fd, mode)
        else:
            handle = os.fdopen(fd, mode, encoding="utf-8", newline="\n")
        with handle:
            yield handle
            try:
                handle.flush()
                os.fsync(handle.fileno())
            except OSError as exc:  # a full or failing disk: not the input's fault
                raise RoadFRFError(
                    f"{target}: cannot be written ({exc.strerror or exc}); "
                    "the old file, if any, is kept."
                ) from None
        _replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _set_default_mode(path) -> None:
    """Give a temporary file the permissions a plainly created file would have."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".tmp"):
    """A temporary file name beside ``path`` for a writer that opens files itself.

    The name does not exist when yielded; what the writer leaves under it is
    renamed onto ``path`` on success and removed on any exception.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its folder must exist.
    suffix : str
        Ending of the temporary name (some writers choose a format by it).

    Yields
    ------
    str
        The temporary file name.
    """
    target = _target(path)
    fd, tmp = _temporary_beside(target, suffix=suffix)
    os.close(fd)
    os.unlink(tmp)
    try:
        yield tmp
        _replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
