"""The checking of output targets, before anything is staged.

An output file's folder must exist (:meth:`roadfrf.io.atomic.OutputSet.folder`
creates one as part of a set), a name ending in ``/`` is a folder, and an
existing target must be a regular file that may be written: a device node,
a named pipe or a socket is refused, never replaced. A symbolic link is
followed, so that the file it points to is replaced and the link kept.
:func:`check_target` and :func:`check_folder` do these checks before any
work; :func:`roadfrf.io.atomic.atomic_write` and
:func:`roadfrf.io.atomic.atomic_path` do them again when writing.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import InputError

__all__ = ["check_target", "check_folder"]


_KINDS = (
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _as_path(path, parameter: str = "path") -> Path:
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(
            f"{parameter} = {path!r:.40}; a file name (str or os.PathLike) is required.",
            parameter=parameter,
        )
    text = os.fspath(path)
    if not text:
        raise InputError(f"{parameter} is empty; a file name is required.", parameter=parameter)
    if "\x00" in text:
        raise InputError(
            f"{parameter} holds a NUL character; a file name is required.", parameter=parameter
        )
    return Path(text)


def _target(path) -> Path:
    """The file to (re)place: its folder exists, and it is a regular file or nothing yet.

    A symbolic link is followed: the file it points to is replaced, the link kept.
    """
    target = _as_path(path)
    text = os.fspath(path) if not isinstance(path, bytes) else os.fsdecode(path)
    if text.endswith(("/", os.sep)):
        raise InputError(
            f"{text}: names a folder (it ends in '/'); a file name to write is required."
        )
    if target.is_symlink():
        target = Path(os.path.realpath(target))
    folder = target.parent
    if not folder.is_dir():
        raise InputError(f"{text}: folder {folder} does not exist; an existing folder is required.")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(
            f"{text}: folder {folder} is read-only; a folder roadfrf may write in is required."
        )
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise InputError(f"{text}: cannot be examined ({exc.strerror}).") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{text}: is a folder; a file name to write is required.")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(
            f"{text}: exists and is {_kind(st.st_mode)}; roadfrf replaces only regular files, "
            "so name a new file or a regular one."
        )
    if not os.access(target, os.W_OK):
        raise InputError(
            f"{text}: exists and is read-only (mode {stat.S_IMODE(st.st_mode):03o}); "
            "make it writable or name another file."
        )
    return target


def check_target(path) -> Path:
    """Check, before any work, that ``path`` can be written as an output file.

    Parameters
    ----------
    path : str or os.PathLike
        The output file.

    Returns
    -------
    Path
        The file that will be replaced or created (a symbolic link resolved).

    Raises
    ------
    InputError
        When its folder does not exist, the name ends in ``/``, or it exists
        and is a folder, not a regular file, or read-only.
    """
    return _target(path)


def check_folder(path) -> Path:
    """Check, before any work, that ``path`` is a folder or can be created as one.

    Parameters
    ----------
    path : str or os.PathLike
        The output folder.

    Returns
    -------
    Path
        The folder.

    Raises
    ------
    InputError
        When ``path`` (or a folder above it) exists and is not a folder, or
        the nearest existing folder above it cannot be written.
    """
    p = _as_path(path, "out_dir")
    q = p
    while not q.is_dir():
        if q.exists() or q.is_symlink():
            raise InputError(f"{path}: {q} exists and is not a folder; a folder is required.")
        if q.parent == q:
            break
        q = q.parent
    if q != p and not os.access(q, os.W_OK | os.X_OK):
        raise InputError(f"{path}: cannot create it, since folder {q} is read-only.")
    return p
