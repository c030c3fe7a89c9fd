"""The ``roadfrf`` command line: one module per command, each parsing, calling the library, writing.

:func:`main` runs a command as one transaction (:mod:`~roadfrf.cli.main`);
the options are :mod:`~roadfrf.cli.parser`.
"""

from .main import main

__all__ = ["main"]
