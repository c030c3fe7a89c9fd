"""The Examples sections of the public functions run as written (doctest).

A docstring's example is documentation a user copies: each module listed
here has examples, and every one of them must give the output it shows.
"""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = (
    "roadfrf.assessment.report",
    "roadfrf.calibration.dispatch",
    "roadfrf.calibration.sources",
    "roadfrf.estimation.options",
    "roadfrf.estimation.pipeline",
    "roadfrf.limits",
)


@pytest.mark.parametrize("name", MODULES)
def test_examples_give_what_they_show(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted > 0, f"{name} has no example"
    assert result.failed == 0
