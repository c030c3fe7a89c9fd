"""Assessment: IRI and MRI (ASTM E1926), their intervals, ISO 8608, and accuracy.

Modules: :mod:`~roadfrf.assessment.golden_car` (the IRI's quarter car),
:mod:`~roadfrf.assessment.profile_checks` (a profile made ready for the
IRI), :mod:`~roadfrf.assessment.roughness` (:func:`iri` and its report),
:mod:`~roadfrf.assessment.iri_paths` (two wheel paths and MRI),
:mod:`~roadfrf.assessment.intervals` (IRI intervals from the estimate's
posterior) and :mod:`~roadfrf.assessment.accuracy` (errors in the road's
band and the Wiener bound).
"""

from .roughness import IRIReport, iri

__all__ = ["IRIReport", "iri"]
