"""Writes that leave nothing half-written, and a command's outputs as one transaction.

Every output of roadfrf goes through :func:`atomic_write` (or
:func:`atomic_path`, for a writer that opens its file itself): the data go
to a hidden temporary file beside the target, which is renamed onto the
target when complete, so an error or an interruption leaves the old file
(or none), never part of a new one.

Inside an :class:`OutputSet` the renames wait: each file is *staged* beside
its target, and only when the set closes without an error are all of them
renamed, one after the other with interruptions held back; should one
rename fail, those done before it are undone. On an error or an
interruption every staged file and every folder the set created are
removed, and every target is as it was. The command line runs each command
in one set; :func:`roadfrf.study.reproduce` opens its own (which joins the
command line's when there is one).

Targets are checked before anything is staged (:mod:`roadfrf.io.targets`):
the folder must exist (:meth:`OutputSet.folder` creates one as part of the
set), and an existing target must be a regular file that may be written. A
replaced file keeps its permission bits (and, when allowed, its owner).

:func:`handle_signals` turns SIGINT and SIGTERM into
:class:`~roadfrf.io.signals.Interrupted` while a command runs, so that
SIGTERM, too, leaves no staged file behind; renames and removals hold them
back until done (:mod:`roadfrf.io.signals`).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import secrets
import signal
import stat
import tempfile
import threading
from pathlib import Path

from ..errors import InputError, RoadFRFError
from .signals import _hold_signals, _on_signal
from .targets import _as_path, _target

__all__ = [
    "atomic_path",
    "atomic_write",
    "make_folder",
    "OutputSet",
    "handle_signals",
]


# --------------------------------------------------------------------------
# Signals: raised as Interrupted while a command runs


@contextlib.contextmanager
def handle_signals():
    """Raise :class:`~roadfrf.io.signals.Interrupted` on SIGINT and SIGTERM while the block runs.

    Python's default for SIGTERM ends the process at once, leaving staged
    files behind; with this handler the exception unwinds the stack, so
    every ``with`` block cleans up. The old handlers are restored after the
    block. Outside the main thread (where handlers cannot be set) it does
    nothing.

    Yields
    ------
    None
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(ValueError, OSError):
            old[sig] = signal.signal(sig, _on_signal)
    outer = _CURRENT.get()
    try:
        yield
    except BaseException:
        # a set opened in the block and still open: the interruption came as it
        # was closing, before it could discard; its staged files go now
        current = _CURRENT.get()
        if current is not None and current is not outer:
            with _hold_signals():
                _CURRENT.set(outer)
                current.discard()
        raise
    finally:
        for sig, handler in old.items():
            with contextlib.suppress(ValueError, OSError, TypeError):
                signal.signal(sig, handler)


def _temporary_beside(target: Path, suffix: str = ".tmp") -> tuple[int, str]:
    """A new temporary file in ``target``'s folder, named after it (hidden)."""
    folder = target.parent
    try:
        return tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=folder)
    except OSError as exc:
        raise InputError(f"{target}: cannot write in folder {folder} ({exc.strerror}).") from None


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _take_over_mode(tmp: str, target: Path) -> None:
    """Give the finished file the target's permissions (and owner), or a new file's."""
    try:
        st = os.stat(target)
    except OSError:
        os.chmod(tmp, _default_mode())
        return
    if st.st_uid != os.geteuid() or st.st_gid != os.getegid():
        with contextlib.suppress(OSError, AttributeError):
            os.chown(tmp, st.st_uid, st.st_gid)
    os.chmod(tmp, stat.S_IMODE(st.st_mode))


def _replace(tmp: str, target: Path) -> None:
    """Rename the finished temporary file onto ``target`` (atomic on one file system)."""
    try:
        _take_over_mode(tmp, target)
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(
            f"{target}: cannot be replaced ({exc.strerror}); nothing was written."
        ) from None


def _remove(path) -> bool:
    """Remove a file; ``False`` when it could not be removed (and still exists)."""
    try:
        os.unlink(path)
    except FileNotFoundError:
        return True
    except OSError:
        return False
    return True


def _sync(handle, target: Path) -> None:
    try:
        handle.flush()
        os.fsync(handle.fileno())
    except OSError as exc:  # a full or failing disk: not the input's fault
        raise RoadFRFError(
            f"{target}: cannot be written ({exc.strerror or exc}); the old file, if any, is kept."
        ) from None


# --------------------------------------------------------------------------
# The transaction

_CURRENT: contextvars.ContextVar[OutputSet | None] = contextvars.ContextVar(
    "roadfrf_output_set", default=None
)


class OutputSet:
    """The outputs of one command: all renamed onto their targets together, or none.

    Use it as a context manager. While it is open, :func:`atomic_write` and
    :func:`atomic_path` stage their files instead of renaming them; when
    the block ends without an exception the set commits (every staged file
    renamed onto its target, an existing target keeping its mode), and on
    any exception, ``KeyboardInterrupt`` and :class:`~roadfrf.io.signals.Interrupted` included,
    it discards (every staged file and every folder it created removed,
    every target as it was). A set opened inside another joins it: the
    outermost one commits or discards.

    Attributes
    ----------
    state : {"open", "committed", "discarded"}
        Where the set is.
    written : list of Path
        The targets renamed into place, in the order they were staged
        (empty unless committed).
    left_behind : list of Path
        Staged files or created folders that could not be removed when
        discarding (normally empty).

    Examples
    --------
    >>> with OutputSet() as outputs:                  # doctest: +SKIP
    ...     folder = outputs.folder("results/run1")
    ...     write_profile(folder / "profile.csv", profile)
    ...     write_iri(folder / "iri.csv", report)   # both appear, or neither
    """

    def __init__(self):
        self._staged: list[tuple[str, Path]] = []
        self._folders: list[Path] = []
        self._outer: OutputSet | None = None
        self._token = None
        self.state = "open"
        self.written: list[Path] = []
        self.left_behind: list[Path] = []

    # -- context manager

    def __enter__(self) -> OutputSet:
        """Open the set, or join the one already open.

        Returns
        -------
        OutputSet
            The set the outputs go to: this one, or the outer one it joined.
        """
        outer = _CURRENT.get()
        if outer is not None:
            self._outer = outer
            return outer
        self._token = _CURRENT.set(self)
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        """Commit when the block succeeded, discard otherwise.

        Parameters
        ----------
        exc_type, exc, tb
            The exception leaving the block, if any.

        Returns
        -------
        bool
            ``False``: an exception is never swallowed.
        """
        if self._outer is not None:
            return False
        try:
            with _hold_signals():  # a signal now waits until the set is committed or discarded
                _CURRENT.reset(self._token)
                if exc_type is None:
                    self.commit()
                else:
                    self.discard()
        except BaseException:
            if self.state == "open":  # interrupted before the renames began
                self.discard()
            raise
        return False

    # -- staging

    def folder(self, path) -> Path:
        """An output folder: created (with missing parents) as part of the set.

        Folders created are removed again when the set discards (if empty).

        Parameters
        ----------
        path : str or os.PathLike
            The folder.

        Returns
        -------
        Path
            The folder, now existing.

        Raises
        ------
        InputError
            When ``path`` exists and is not a folder, or cannot be created.
        """
        p = _as_path(path, "out_dir")
        missing = []
        q = p
        while not q.is_dir():
            if q.exists() or q.is_symlink():
                raise InputError(f"{path}: {q} exists and is not a folder; a folder is required.")
            missing.append(q)
            if q.parent == q:
                break
            q = q.parent
        with _hold_signals():
            for q in reversed(missing):
                try:
                    q.mkdir()
                except FileExistsError:
                    if not q.is_dir():
                        raise InputError(f"{path}: {q} exists and is not a folder.") from None
                    continue
                except OSError as exc:
                    raise InputError(
                        f"{path}: cannot create folder {q} ({exc.strerror}); nothing was written."
                    ) from None
                self._folders.append(q)
        return p

    def _stage(self, target: Path, suffix: str) -> tuple[int, str]:
        if self.state != "open":
            raise RoadFRFError(f"{target}: the output set is already {self.state}.")
        if any(_same(target, t) for _, t in self._staged):
            raise InputError(
                f"{target}: is written twice by one command; different files are required."
            )
        with _hold_signals():
            fd, tmp = _temporary_beside(target, suffix)
            self._staged.append((tmp, target))
        return fd, tmp

    def _unstage(self, tmp: str) -> None:
        with _hold_signals():
            self._staged = [(t, target) for t, target in self._staged if t != tmp]
            if not _remove(tmp):
                self.left_behind.append(Path(tmp))

    # -- the end

    def commit(self) -> None:
        """Rename every staged file onto its target; undo them all if one fails.

        SIGINT and SIGTERM are held back while renaming (and raised after).

        Raises
        ------
        InputError
            When a rename fails; every target is then as it was, the staged
            files removed.
        """
        if self.state != "open":
            return
        with _hold_signals():
            done: list[tuple[Path, bool, str | None]] = []  # target, existed, backup of it
            try:
                for i, (tmp, target) in enumerate(self._staged):
                    if not os.path.exists(tmp):
                        raise RoadFRFError(
                            f"{target}: the writer left no file; nothing was written."
                        )
                    existed = os.path.exists(target)
                    last = i == len(self._staged) - 1
                    backup = _backup(target) if existed and not last else None
                    try:
                        _replace(tmp, target)
                    except BaseException:
                        if backup is not None:
                            _remove(backup)
                        raise
                    done.append((target, existed, backup))
            except BaseException:
                for target, existed, backup in reversed(done):
                    _restore(target, existed, backup)
                self._staged = [(t, g) for t, g in self._staged if os.path.exists(t)]
                self.discard()
                raise
            for _, _, backup in done:
                if backup is not None:
                    _remove(backup)
            self.written = [target for _, target in self._staged]
            self._staged = []
            self._folders = []
            self.state = "committed"

    def discard(self) -> None:
        """Remove every staged file and every folder the set created (when empty)."""
        if self.state == "committed":
            return
        with _hold_signals():
            for tmp, _ in self._staged:
                if not _remove(tmp):
                    self.left_behind.append(Path(tmp))
            self._staged = []
            for folder in reversed(self._folders):
                try:
                    folder.rmdir()
                except FileNotFoundError:
                    pass
                except OSError:
                    self.left_behind.append(folder)
            self._folders = []
            self.state = "discarded"


def make_folder(path) -> Path:
    """Create an output folder (with missing parents); inside an :class:`OutputSet`, as part of it.

    Parameters
    ----------
    path : str or os.PathLike
        The folder.

    Returns
    -------
    Path
        The folder, now existing. Inside an open set, the folders created
        are removed again should the set discard.

    Raises
    ------
    InputError
        When ``path`` exists and is not a folder, or cannot be created.
    """
    outputs = _CURRENT.get()
    if outputs is not None:
        return outputs.folder(path)
    scratch = OutputSet()
    p = scratch.folder(path)
    scratch.state = "committed"
    return p


def _same(a: Path, b: Path) -> bool:
    return os.path.abspath(a) == os.path.abspath(b)


def _backup(target: Path) -> str | None:
    """A hard link to the old target, to put it back should a later rename fail."""
    for _ in range(100):
        name = os.path.join(target.parent, f".{target.name}.{secrets.token_hex(4)}.old")
        try:
            os.link(target, name)
        except FileExistsError:
            continue
        except OSError:  # a file system without hard links: no undo for this one
            return None
        return name
    return None


def _restore(target: Path, existed: bool, backup: str | None) -> None:
    """Put the old target back, or remove the new one when there was none.

    Without a backup (a file system with no hard links) an old target stays
    replaced by its complete new version.
    """
    with contextlib.suppress(OSError):
        if backup is not None:
            os.replace(backup, target)
        elif not existed:
            os.unlink(target)


# --------------------------------------------------------------------------
# The writers' entry points


@contextlib.contextmanager
def atomic_write(path, mode: str = "w"):
    """Open a temporary file beside ``path``; rename it onto ``path`` when complete.

    On any exception (or interruption) the temporary file is removed and
    ``path`` is left as it was: the old file, or none. The data are flushed
    to the disk (``fsync``) before the rename. Inside an :class:`OutputSet`
    the rename waits for the set to commit. An existing ``path`` keeps its
    permission bits.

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
        When the folder does not exist, ``path`` ends in ``/``, is a folder,
        is not a regular file (a device, a named pipe), is read-only, or
        the folder cannot be written.
    RoadFRFError
        When the disk fails while writing (the old file, if any, is kept).
    """
    if mode not in ("w", "wb"):
        raise InputError(f"mode = {mode!r}; allowed: 'w', 'wb'.", parameter="mode")
    target = _target(path)
    outputs = _CURRENT.get()
    if outputs is not None:
        fd, tmp = outputs._stage(target, ".tmp")
    else:
        with _hold_signals():
            fd, tmp = _temporary_beside(target)
    try:
        if "b" in mode:
            handle = os.fdopen(fd, mode)
        else:
            handle = os.fdopen(fd, mode, encoding="utf-8", newline="\n")
        with handle:
            yield handle
            _sync(handle, target)
        if outputs is None:
            _replace(tmp, target)
    except BaseException:
        if outputs is not None:
            outputs._unstage(tmp)
        else:
            _remove(tmp)
        raise


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".tmp"):
    """A temporary file name beside ``path`` for a writer that opens files itself.

    The name does not exist when yielded; what the writer leaves under it is
    renamed onto ``path`` on success (inside an :class:`OutputSet`, when the
    set commits) and removed on any exception.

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
    outputs = _CURRENT.get()
    if outputs is not None:
        fd, tmp = outputs._stage(target, suffix)
    else:
        with _hold_signals():
            fd, tmp = _temporary_beside(target, suffix=suffix)
    os.close(fd)
    os.unlink(tmp)
    try:
        yield tmp
        if os.path.exists(tmp):  # what the writer left, flushed to the disk like the rest
            with open(tmp, "rb") as handle:
                _sync(handle, target)
        if outputs is None:
            _replace(tmp, target)
    except BaseException:
        if outputs is not None:
            outputs._unstage(tmp)
        else:
            _remove(tmp)
        raise
