"""The exceptions roadfrf raises.

A small hierarchy: everything the package raises on purpose derives from
:class:`RoadFRFError`; anything caused by what a user handed in (a file, an
argument, an option) is an :class:`InputError`, which the command line turns
into exit status 2 and one sentence on stderr.
"""

from __future__ import annotations


class RoadFRFError(Exception):
    """Base class of every error roadfrf raises deliberately."""


class InputError(RoadFRFError, ValueError):
    """A file, argument or option given by the user is unusable.

    The message is one sentence naming the file (and column, row or
    parameter) and what is allowed instead. Library functions name their
    Python parameters (``wheelbase_m``), never command-line options; a caller
    that shows the error under other names (the command line shows
    ``--wheelbase``) reads :attr:`parameter` to know which one is meant.

    Parameters
    ----------
    message : str
        The sentence; ``str(error)`` is this message.
    parameter : str, optional
        Name of the Python parameter whose value is unusable, such as
        ``"wheelbase_m"``; ``None`` (default) when the fault does not lie in
        one parameter (a file's content, several inputs that disagree).

    Attributes
    ----------
    parameter : str or None
        As given.
    """

    def __init__(self, message: str, *, parameter: str | None = None):
        super().__init__(message)
        self.parameter = parameter


class FileFormatError(InputError):
    """A file exists but its content is not what the format requires."""
