"""The package's layout: old module paths kept for one release, and options checked in one place.

roadfrf 0.1 kept its modules side by side (``roadfrf.pipeline``, ...); they
live in folders by stage now, and an old path imports the names with a
DeprecationWarning naming the new module.
"""

from __future__ import annotations

import importlib
import sys
import warnings

import pytest

import roadfrf
from roadfrf._compat import MOVED
from roadfrf.estimation.options import check_options


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_path_warns_and_finds_its_names(old):
    sys.modules.pop(f"roadfrf.{old}", None)
    with pytest.warns(DeprecationWarning, match=rf"roadfrf\.{old} is deprecated"):
        module = importlib.import_module(f"roadfrf.{old}")
    new = [importlib.import_module(f"roadfrf.{t}") for t in MOVED[old]]
    public = [n for m in new for n in getattr(m, "__all__", ())]
    assert public, old
    for name in public:  # every public name of the modules that hold the old one's
        assert getattr(module, name) is next(getattr(m, name) for m in new if hasattr(m, name))
    with pytest.raises(AttributeError):
        module.no_such_name  # noqa: B018


def test_the_old_paths_users_hold_most():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from roadfrf.pipeline import estimate
        from roadfrf.roughness import iri

        from roadfrf.io import read_recording  # a package still: no warning, no alias

    assert read_recording is roadfrf.read_recording and estimate is roadfrf.estimate
    assert iri is roadfrf.assessment.roughness.iri


@pytest.mark.parametrize(
    "options, match",
    [
        (dict(online=True), "offline only"),
        (dict(form="two-track"), "does not apply to a full car"),
        (dict(regularization="tikhonov"), "multichannel Wiener filter"),
        (dict(form="spiral"), r"form='spiral' is unknown; allowed: track, two-track"),
    ],
)
def test_what_one_wheel_path_only_has_is_refused_for_two_in_one_place(options, match):
    given = dict(regularization=None, parameter_choice=None, form="track", online=False)
    given.update(options)
    args = (*given.values(), "stream", {})
    with pytest.raises(roadfrf.InputError, match=match):
        check_options(*args, tracks=2)
    if "is unknown" not in match:
        check_options(*args, tracks=1)  # a half car takes them
