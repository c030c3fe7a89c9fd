"""Files: recording, profile and IRI tables, FRF and hump files, Parquet, atomic writes.

Modules: :mod:`~roadfrf.io.tables` (the CSVs of method.md section 9),
:mod:`~roadfrf.io.frffile` (the ``.frf`` file and its UFF export),
:mod:`~roadfrf.io.humpfile` (a measured hump's shape),
:mod:`~roadfrf.io.formats` (Parquet and provenance),
:mod:`~roadfrf.io.text` (text files read with their checks),
:mod:`~roadfrf.io.atomic` (writes that leave nothing half-written),
:mod:`~roadfrf.io.targets` (output targets checked before any work) and
:mod:`~roadfrf.io.signals` (SIGINT and SIGTERM held back while files move).
"""

import importlib

#: The public names, loaded when first used (PEP 562) so that the modules that
#: need only atomic writes or output targets (the command line) import no numerics.
_LAZY = {
    "load_frf": "frffile",
    "save_frf": "frffile",
    **dict.fromkeys(
        (
            "IRI_POSITION_COLUMNS",
            "RECORDING_COLUMNS",
            "TIME_TOLERANCE",
            "iri_columns",
            "profile_columns",
            "read_profile",
            "read_recording",
            "read_wheel_paths",
            "write_iri",
            "write_profile",
            "write_recording",
            "write_table",
        ),
        "tables",
    ),
}


def __getattr__(name: str):
    """The lazily loaded public names (:data:`_LAZY`)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'roadfrf.io' has no attribute {name!r}")


def __dir__():
    """The module's names, the lazily loaded ones included."""
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "IRI_POSITION_COLUMNS",
    "RECORDING_COLUMNS",
    "TIME_TOLERANCE",
    "iri_columns",
    "load_frf",
    "profile_columns",
    "read_profile",
    "read_recording",
    "read_wheel_paths",
    "save_frf",
    "write_iri",
    "write_profile",
    "write_recording",
    "write_table",
]
