"""The ``roadfrf`` command line: thin wrappers around the library.

``main(argv=None)`` returns the exit status: 0 on success, 2 on bad input
with one sentence on stderr and nothing written, 1 on an unexpected error.
Here: running a command as one transaction, and what it prints. The
options are :mod:`roadfrf.cli.parser`; what each command does,
a module of its own per command (:mod:`roadfrf.cli.estimate`, ...).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import warnings
from io import StringIO

from ..errors import InputError, RoadFRFError
from ..io.atomic import OutputSet, handle_signals
from ..io.signals import Interrupted, _raised_signal
from .common import in_flags
from .parser import PROG, build_parser

__all__ = ["main"]

#: Commands shown a progress line (:mod:`roadfrf.progress`) when stderr is a terminal.
LONG_COMMANDS = ("estimate", "simulate", "reproduce")


def _run(argv: list[str]) -> int:
    """Parse ``argv`` and run the command it names; its exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help printed its text; bad options raise InputError instead
        return exc.code if isinstance(exc.code, int) else 0
    args.argv = list(argv)  # the command line, for the provenance of what it writes
    if getattr(args, "run", None) is None:
        if getattr(args, "command", None) == "simulate":
            raise InputError(
                "simulate: say what to simulate, hump or drive (see 'roadfrf simulate --help')."
            )
        raise InputError(
            "no command given; use simulate, import, calibrate, estimate, iri or reproduce "
            "(see 'roadfrf --help')."
        )
    import numpy as np  # the command's numerics: --help and a bad option need none

    from .allocator import keep_freed_memory

    keep_freed_memory()
    from ..progress import shown

    # A progress line on a terminal for the commands that may run long (calibrate
    # shows its own, survey its bar of drives); none in a pipe, a log or a file.
    line = getattr(args, "command", None) in LONG_COMMANDS and sys.stderr.isatty()
    with shown(line, str(getattr(args, "command", PROG))):
        with np.errstate(over="warn", invalid="warn", divide="warn", under="ignore"):
            return int(args.run(args) or 0)


@contextlib.contextmanager
def _warnings_kept(caught: list):
    """Python and numpy warnings of the command collected in ``caught``, none printed.

    numpy's own (overflow, invalid, division) are turned into warnings by
    :func:`_run` around the command.
    """
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            yield
        finally:
            caught.extend(seen)


def _warning_lines(caught: list) -> list[str]:
    """One ``roadfrf: warning:`` line per distinct warning; numerical ones in a single line."""
    numerical, other = [], []
    for w in caught:
        text = str(w.message).strip().rstrip(".")
        kind = numerical if issubclass(w.category, RuntimeWarning) else other
        if text and text not in kind:
            kind.append(text)
    lines = [f"{PROG}: warning: {text}." for text in other]
    if numerical:
        lines.append(
            f"{PROG}: warning: the computation met {'; '.join(numerical[:3])}"
            f"{' and more' if len(numerical) > 3 else ''}; check the inputs and the result."
        )
    return lines


def _interrupted(exc: KeyboardInterrupt, outputs) -> tuple[str, int]:
    """The true final message of an interrupted command, and its exit status."""
    signum = int(getattr(exc, "signum", signal.SIGINT))
    name = signal.Signals(signum).name
    if outputs.state == "committed":
        written = ", ".join(str(p) for p in outputs.written) or "nothing"
        message = f"interrupted ({name}) after its outputs were written: {written}."
    else:
        message = f"interrupted ({name}); nothing was written."
        if outputs.left_behind:
            message = (
                f"interrupted ({name}); nothing was written, but "
                f"{', '.join(map(str, outputs.left_behind))} could not be removed."
            )
    return message, 128 + signum


def _report_interrupted(exc: KeyboardInterrupt, outputs, stdout: StringIO) -> int:
    """What an interrupted command prints (its stdout if its outputs are in place); its status."""
    if outputs.state == "committed":
        sys.stdout.write(stdout.getvalue())
    message, status = _interrupted(exc, outputs)
    print(f"{PROG}: {message}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    """Run ``roadfrf`` with ``argv``; return the exit status.

    The command runs as one transaction (:class:`roadfrf.io.atomic.OutputSet`):
    its outputs appear together when it succeeds, and none of them (the old
    files kept) when it fails or is interrupted by SIGINT or SIGTERM. What
    it prints on stdout is released once its outputs are in place; Python
    and numpy warnings become ``roadfrf: warning:`` lines on stderr.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 2 on bad input (one sentence on stderr), 1 on another
        roadfrf error, 128 + the signal's number when interrupted (130 for
        SIGINT, 143 for SIGTERM).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    outputs = OutputSet()
    stdout = StringIO()
    caught: list = []
    _raised_signal()  # a signal of an earlier command in this process is not this one's
    try:
        with handle_signals():
            with _warnings_kept(caught), outputs, contextlib.redirect_stdout(stdout):
                status = _run(argv)
    except InputError as exc:
        print(f"{PROG}: error: {in_flags(exc)}", file=sys.stderr)
        return 2
    except RoadFRFError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        return _report_interrupted(exc, outputs, stdout)
    except MemoryError:
        print(f"{PROG}: error: out of memory; nothing was written.", file=sys.stderr)
        return 1
    except OSError as exc:  # a system failure no check foresaw: still one sentence
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{PROG}: error: {where}{exc.strerror or exc}; nothing was written.", file=sys.stderr)
        return 1
    except Exception as exc:
        signum = _raised_signal()
        if signum is not None:  # the import it came in replaced the interruption by an error
            return _report_interrupted(Interrupted(signum), outputs, stdout)
        if os.environ.get("ROADFRF_DEBUG"):
            raise
        print(
            f"{PROG}: error: internal error ({type(exc).__name__}: {exc}); nothing was written; "
            "please report it (ROADFRF_DEBUG=1 shows the traceback).",
            file=sys.stderr,
        )
        return 1
    sys.stdout.write(stdout.getvalue())
    for line in _warning_lines(caught):
        print(line, file=sys.stderr)
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
