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


def test_options_are_resolved_once_into_one_frozen_value():
    import dataclasses

    from roadfrf.estimation.options import EstimateOptions, resolve_options

    options = resolve_options("tsvd", online=True, online_method="paper", settings={"step_s": 2.0})
    assert isinstance(options, EstimateOptions)
    assert (options.regularization, options.parameter_choice) == ("tsvd", "gcv")
    assert dict(options.settings) == {"step_s": 2.0}
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.form = "two-track"
    with pytest.raises(TypeError):
        options.settings["step_s"] = 1.0  # read-only
    assert resolve_options(form="two-track").regularization == "tikhonov"
    # Given resolved, they come back as they are, and nothing else may be given beside them.
    assert resolve_options(resolved=options) is options
    with pytest.raises(roadfrf.InputError, match="beside options="):
        resolve_options("wiener", resolved=options)
    # Resolved for one path, checked again for a full car's two.
    with pytest.raises(roadfrf.InputError, match="offline only"):
        options.for_tracks(2)
    assert resolve_options().for_tracks(2).tracks == 2


@pytest.fixture(scope="module")
def fast_drive():
    from roadfrf.model.frf import model_frf
    from roadfrf.model.roads import iso8608_road
    from roadfrf.model.vehicle import HalfCar
    from roadfrf.simulation.recordings import simulate_drive

    car = HalfCar()
    road = iso8608_road("B", road_length_m=320.0, seed=1)
    rec, _ = simulate_drive(car, road, road_length_m=300.0, speed_m_s=10.0, fs_hz=200.0, seed=2)
    return rec, model_frf(car.matrices(), car.wheelbase_m)


def test_estimate_takes_its_options_resolved_as_one_by_one(fast_drive):
    # roadfrf.estimate(options=...) is roadfrf.estimate(regularization=...), bit for bit.
    from roadfrf.estimation.options import resolve_options

    rec, frf = fast_drive
    a = roadfrf.estimate(rec, frf, regularization="tikhonov")
    b = roadfrf.estimate(rec, frf, options=resolve_options("tikhonov"))
    assert (a.elevation_m == b.elevation_m).all()
    assert b.diagnostics.regularization == "tikhonov"
    with pytest.raises(roadfrf.InputError, match="beside options="):
        roadfrf.estimate(rec, frf, form="two-track", options=resolve_options())
