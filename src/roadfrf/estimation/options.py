"""The options of a road estimate: their vocabularies and their one check.

Every estimator takes its options resolved here, once, into one frozen
value (:func:`resolve_options`, an :class:`EstimateOptions`): the
regularisation and its parameter choice, the form, online or not and how,
and the online estimator's settings. :func:`roadfrf.estimate` resolves them
and passes the value down to every stretch and estimator. Each vocabulary is one tuple
(:data:`~roadfrf.estimation.kernel.REGULARIZATIONS`,
:data:`~roadfrf.estimation.kernel.PARAMETER_CHOICES`,
:data:`~roadfrf.estimation.kernel.FORMS`, :data:`ONLINE_METHODS`), which
the command line's choices read too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import InputError
from ..limits import check_option
from ..vocabulary import ONLINE_METHODS, OnlineMethod  # noqa: F401 (the type, from here)
from .kernel import (
    FORMS,
    PARAMETER_CHOICES,
    REGULARIZATIONS,
    Form,
    ParameterChoice,
    Regularization,
)

__all__ = [
    "ONLINE_METHODS",
    "STREAM_SETTINGS",
    "EstimateOptions",
    "resolve_options",
    "check_options",
]

#: Settings the streaming estimator takes (:class:`roadfrf.estimation.online.StreamingEstimator`).
STREAM_SETTINGS = (
    "delay_s",
    "block_s",
    "history_s",
    "window_s",
    "update_s",
    "memory_s",
    "design",
    "speed_tolerance",
)


@dataclass(frozen=True)
class EstimateOptions:
    """The options of one estimate, resolved and checked (:func:`resolve_options`).

    Attributes
    ----------
    regularization : {"wiener", "tikhonov", "tsvd"}
        The regularisation, resolved (``"tikhonov"`` for the two-track form).
    parameter_choice : {"gcv", "discrepancy"} or None
        Its parameter choice; None for the Wiener filter.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    online : bool
        An online estimate.
    online_method : {"stream", "paper"}
        Its method.
    settings : mapping of str to object
        The online estimator's settings by name (read-only), empty offline.
    tracks : int
        Wheel paths the options were checked for (1, or 2 for a full car).
    """

    regularization: Regularization = "wiener"
    parameter_choice: ParameterChoice | None = None
    form: Form = "track"
    online: bool = False
    online_method: OnlineMethod = "stream"
    settings: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    tracks: int = 1

    def for_tracks(self, tracks: int) -> EstimateOptions:
        """These options checked for a car of ``tracks`` wheel paths.

        Parameters
        ----------
        tracks : int
            Wheel paths of the car's FRF.

        Returns
        -------
        EstimateOptions
            Itself when already checked for them; else the same options with
            ``tracks`` set, after the check of what holds for one path only.
        """
        if tracks == self.tracks or tracks <= 1:
            return self
        _check_tracks_options(self.regularization, self.form, self.online)
        return EstimateOptions(**{**self.__dict__, "tracks": int(tracks)})


def resolve_options(
    regularization=None,
    parameter_choice=None,
    form="track",
    online=False,
    online_method="stream",
    settings: dict | None = None,
    *,
    tracks: int = 1,
    resolved: EstimateOptions | None = None,
) -> EstimateOptions:
    """Every option of an estimate checked and resolved, once, into one frozen value.

    Given options already ``resolved``, they are returned (checked for
    ``tracks``) and every other option must be left at its default: the
    options come resolved or one by one, not both.

    Parameters
    ----------
    regularization : {"wiener", "tikhonov", "tsvd"} or None
        As :func:`roadfrf.estimate` takes it; None for the form's default.
    parameter_choice : {"gcv", "discrepancy"} or None
        As :func:`roadfrf.estimate` takes it; None for the default.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    online : bool
        An online estimate.
    online_method : {"stream", "paper"}
        Its method.
    settings : dict, optional
        The online estimator's settings (:func:`check_options`).
    tracks : int
        Wheel paths of the car's FRF.
    resolved : EstimateOptions, optional
        Options resolved before, such as :func:`roadfrf.estimate` passes down.

    Returns
    -------
    EstimateOptions
        The options as every estimator takes them.

    Examples
    --------
    >>> from roadfrf.estimation.options import resolve_options
    >>> options = resolve_options("tikhonov")
    >>> options.regularization, options.parameter_choice
    ('tikhonov', 'gcv')
    """
    given = dict(settings or {})
    if resolved is not None:
        _alone(regularization, parameter_choice, form, online, online_method, given)
        return resolved.for_tracks(tracks)
    reg, choice = check_options(
        regularization, parameter_choice, form, online, online_method, given, tracks=tracks
    )
    return EstimateOptions(
        regularization=reg,
        parameter_choice=choice,
        form=form,
        online=bool(online),
        online_method=online_method,
        settings=MappingProxyType(given),
        tracks=max(int(tracks), 1),
    )


def check_options(
    regularization,
    parameter_choice,
    form,
    online,
    online_method,
    settings: dict,
    *,
    tracks: int = 1,
) -> tuple[Regularization, ParameterChoice | None]:
    """Every option of an estimate and every combination of them, checked once.

    What is written for one wheel path only is refused here for more, in
    one place: a car of ``tracks > 1`` wheel paths (a full car, two) is
    estimated offline by the multichannel Wiener filter, each path with its
    time shift (:mod:`roadfrf.estimation.wheel_paths`).

    Parameters
    ----------
    regularization : {"wiener", "tikhonov", "tsvd"} or None
        As :func:`roadfrf.estimate` takes it; None for the form's default.
    parameter_choice : {"gcv", "discrepancy"} or None
        As :func:`roadfrf.estimate` takes it; None for the default.
    form : {"track", "two-track"}
        Eq. 16 with the time-shift constraint, or Eq. 11.
    online : bool
        An online estimate.
    online_method : {"stream", "paper"}
        Its method.
    settings : dict
        Further settings by name: those of the streaming estimator
        (:data:`STREAM_SETTINGS`) or the paper's ``step_s``.
    tracks : int
        Wheel paths the car's FRF has unknown roads for: 1 (one track, a
        half car), 2 (a full car).

    Returns
    -------
    regularization : str
        The regularisation resolved (``"wiener"``, or ``"tikhonov"`` for the two-track form).
    parameter_choice : str or None
        ``"gcv"`` by default for Tikhonov and TSVD; None for the Wiener filter.
    """
    if not isinstance(online, bool | np.bool_):
        raise InputError(f"online={online!r}: True or False is required.", parameter="online")
    check_option("form", form, FORMS)
    if regularization is not None:
        check_option("regularization", regularization, REGULARIZATIONS)
    if parameter_choice is not None:
        check_option("parameter_choice", parameter_choice, PARAMETER_CHOICES)
    if tracks > 1:
        _check_tracks_options(regularization, form, online)
    if form == "two-track":
        if regularization not in (None, "tikhonov"):
            raise InputError(
                f"regularization={regularization!r} does not apply to form='two-track', "
                "which is Tikhonov-regularised (Eq. 11); leave it out or pass 'tikhonov'.",
                parameter="regularization",
            )
        regularization = "tikhonov"
    regularization = regularization or "wiener"
    if regularization == "wiener" and parameter_choice is not None:
        raise InputError(
            f"parameter_choice={parameter_choice!r} does not apply to the Wiener filter, whose "
            "gain comes from the road spectrum; use it with 'tikhonov' or 'tsvd'.",
            parameter="parameter_choice",
        )
    if regularization != "wiener" and parameter_choice is None:
        parameter_choice = "gcv"
    if online:
        check_option("online_method", online_method, ONLINE_METHODS)
        if form != "track":
            raise InputError(
                "form='two-track' is offline only; online estimates use form='track'.",
                parameter="form",
            )
        if online_method == "stream" and regularization != "wiener":
            raise InputError(
                f"regularization={regularization!r}: the streaming estimator is a Wiener "
                "filter; use online_method='paper' for other regularisations, or none.",
                parameter="regularization",
            )
        allowed = STREAM_SETTINGS if online_method == "stream" else ("step_s",)
    else:
        allowed = ()
    unknown = sorted(set(settings) - set(allowed))
    if unknown:
        where = f"online_method={online_method!r}" if online else "an offline estimate"
        raise InputError(
            f"{unknown[0]!r} is not a setting of {where}; "
            f"allowed: {', '.join(allowed) if allowed else 'none'}.",
            parameter=unknown[0],
        )
    return regularization, parameter_choice


def _alone(regularization, parameter_choice, form, online, online_method, settings) -> None:
    """Refuse options given one by one beside options already resolved."""
    loose = dict(
        regularization=regularization is not None,
        parameter_choice=parameter_choice is not None,
        form=form != "track",
        online=online is not False,
        online_method=online_method != "stream",
        **dict.fromkeys(settings, True),
    )
    given = [name for name, is_set in loose.items() if is_set]
    if given:
        raise InputError(
            f"{given[0]} is given beside options=; pass the options resolved or one by one, "
            "not both.",
            parameter=given[0],
        )


def _check_tracks_options(regularization, form, online) -> None:
    """Refuse what is written for one wheel path only, for a car of several."""
    if online:
        raise InputError(
            "online=True: a full car's two wheel paths are estimated offline only.",
            parameter="online",
        )
    if form != "track":
        raise InputError(
            f"form={form!r} does not apply to a full car, whose two wheel paths are "
            "estimated jointly with their time shifts; leave it out.",
            parameter="form",
        )
    if regularization not in (None, "wiener"):
        raise InputError(
            f"regularization={regularization!r}: a full car's wheel paths are estimated by the "
            "multichannel Wiener filter; leave it out or pass 'wiener'.",
            parameter="regularization",
        )
