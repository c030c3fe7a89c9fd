"""A command's progress on stderr: which stage it is in, and for how long.

A command that may take more than a few seconds (``calibrate``,
``estimate`` of a long drive, ``simulate drive`` of a long road,
``reproduce``) runs inside :func:`shown`; its stages name themselves with
:func:`stage`, which moves one ``tqdm`` line on stderr (``estimate: IRI
intervals, draws 40 of 200 (0:12)``). Outside :func:`shown`, when it is not
enabled (a command enables it when stderr is a terminal), or without
``tqdm`` (an extra: ``pip install 'roadfrf[progress]'``), :func:`stage` does
nothing: no progress goes into a pipe, a log or a file.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys

__all__ = ["active", "shown", "stage"]

_BAR: contextvars.ContextVar = contextvars.ContextVar("roadfrf_progress_bar", default=None)


def stage(text: str) -> None:
    """Say on the progress line, when one is shown, that the command is at ``text``.

    Parameters
    ----------
    text : str
        The stage, a few words.
    """
    shown_bar = _BAR.get()
    if shown_bar is not None:
        bar, command = shown_bar
        bar.set_description_str(f"{command}: {text}", refresh=False)
        bar.update(1)


def active() -> bool:
    """Whether a progress line is shown (inside an enabled :func:`shown`, with ``tqdm``).

    Returns
    -------
    bool
        True while :func:`stage` moves a line.
    """
    return _BAR.get() is not None


@contextlib.contextmanager
def shown(enabled: bool, command: str = "calibrate"):
    """A progress line on stderr for the work run inside, when ``enabled``.

    Parameters
    ----------
    enabled : bool
        Show it (a command shows it when stderr is a terminal).
    command : str
        The command's name, which begins the line.

    Yields
    ------
    None
        While the line is shown.
    """
    bar = None
    if enabled:
        try:
            from tqdm import tqdm
        except ImportError:  # the extra is not installed: no line, no word
            tqdm = None
        if tqdm is not None:
            # every stage drawn: they are few, seconds apart at the least
            bar = tqdm(
                file=sys.stderr, desc=command, bar_format="{desc} ({elapsed})", mininterval=0
            )
    token = _BAR.set(None if bar is None else (bar, command))
    try:
        yield
    finally:
        _BAR.reset(token)
        if bar is not None:
            bar.close()
