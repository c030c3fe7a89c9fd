"""Calibration: the car's FRF from hump passes, humps found in a drive, or a profiled road.

:func:`~roadfrf.calibration.dispatch.calibrate` is the one entry for hump
tests; the sources: :mod:`~roadfrf.calibration.passes` (hump tests brought
to one grid), :mod:`~roadfrf.calibration.find_humps` (passes found in an
ordinary drive) and :mod:`~roadfrf.calibration.drive_fit` (the FRF fitted
from them), :mod:`~roadfrf.calibration.reference` (a drive over a
profiled road), :mod:`~roadfrf.calibration.drive_ratios` (a drive's
road-free channel ratios). One module per fit:
:mod:`~roadfrf.calibration.paper_fit` (the paper's Eq. 19-27),
:mod:`~roadfrf.calibration.modal_fit`, :mod:`~roadfrf.calibration.halfcar_fit`,
:mod:`~roadfrf.calibration.fullcar_fit`. Then the verdict on every FRF
(:mod:`~roadfrf.calibration.verdict`) and the fit's covariance
(:mod:`~roadfrf.calibration.uncertainty`).
"""

import importlib

#: Public names loaded when first used (PEP 562), so that a later stage
#: importing one module of this one (the verdict) does not import every fit.
_LAZY = {"METHODS": "dispatch", "SOURCES": "sources", "calibrate": "sources"}


def __getattr__(name: str):
    """The lazily loaded public names (:data:`_LAZY`)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'roadfrf.calibration' has no attribute {name!r}")


def __dir__():
    """The module's names, the lazily loaded ones included."""
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["METHODS", "SOURCES", "calibrate"]
