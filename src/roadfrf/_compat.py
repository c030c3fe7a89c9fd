"""Keyword arguments that were renamed, still accepted for a while.

A call with an old name goes through with a :class:`DeprecationWarning`
naming the new one. Remove a decorator once no caller uses its old names.
"""

from __future__ import annotations

import functools
import warnings


def renamed_keywords(**new_by_old: str):
    """Decorator: accept the keyword ``old`` as ``new_by_old[old]``, with a warning.

    Parameters
    ----------
    **new_by_old : str
        New keyword name for each old one.

    Returns
    -------
    callable
        The decorator.
    """

    def decorate(func):
        """Wrap ``func`` so that it takes the old names too.

        Parameters
        ----------
        func : callable
            The function with the new names.

        Returns
        -------
        callable
            ``func``, taking the old names too.
        """

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            """Call ``func`` with each old keyword renamed to its new name.

            Parameters
            ----------
            *args, **kwargs
                As for ``func``, old keyword names allowed.

            Returns
            -------
            object
                What ``func`` returns.
            """
            for old, new in new_by_old.items():
                if old not in kwargs:
                    continue
                if new in kwargs:
                    raise TypeError(f"{func.__name__}() got both {old!r} and {new!r}; use {new!r}.")
                warnings.warn(
                    f"{func.__name__}({old}=...) is deprecated; use {new}=... instead.",
                    DeprecationWarning,
                    stacklevel=2,
                )
                kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return wrapper

    return decorate
