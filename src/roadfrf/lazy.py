"""A package's public names loaded when first used (PEP 562).

A package whose modules hold numerics names them in its ``__init__``
without importing them: the command line, or a later stage that needs one
module of it, then pays only for what it uses.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

__all__ = ["lazy_names"]


def lazy_names(
    package: str, table: dict[str, str], namespace: dict
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of a package whose names ``table`` lists.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    table : dict of str to str
        Public name -> the module under ``package`` that defines it.
    namespace : dict
        The package's ``globals()``: a name, once loaded, is kept there.

    Returns
    -------
    __getattr__ : callable
        Loads a name of ``table`` from its module; ``AttributeError`` for
        any other.
    __dir__ : callable
        The package's names, the lazily loaded ones included.
    """

    def __getattr__(name: str):
        if name in table:
            value = getattr(importlib.import_module(f".{table[name]}", package), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(table))

    return __getattr__, __dir__
