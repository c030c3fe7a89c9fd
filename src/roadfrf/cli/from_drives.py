"""``roadfrf calibrate DRIVE... --from-drives``: the car of ordinary drives, and what fixed it.

The library's :func:`roadfrf.calibration.from_drives.calibrate_from_drives`
does the numerics; here the options are checked (no hump, no profile) and
stderr says over how much driving at which speeds the car was fitted,
where the phone sits, which parameters the drives fixed and which the
prior of ``--car-class``, and how uncertain the FRF is.
"""

from __future__ import annotations

import sys

from ..errors import InputError

__all__ = ["from_drives_command"]

PROG = "roadfrf"
#: Options of the hump and profile calibrations, refused with --from-drives.
_NOT_WITH = {
    "hump_height": "--hump-height",
    "hump_length": "--hump-length",
    "hump_ramp": "--hump-ramp",
    "hump_profile": "--hump-profile",
    "find_humps": "--find-humps",
    "reference_profile": "--reference-profile",
    "speed": "--speed",
}
#: What stderr calls each parameter: the combinations the FRF depends on.
_COMBINATIONS = {
    "pitch_inertia_kg_m2": "J/m1",
    "rear_axle_mass_kg": "m3/m1",
    "front_axle_mass_kg": "m4/m1",
    "rear_spring_n_m": "k1/m1",
    "front_spring_n_m": "k2/m1",
    "rear_tyre_n_m": "k3/m1",
    "front_tyre_n_m": "k4/m1",
    "rear_damper_n_s_m": "c1/m1",
    "front_damper_n_s_m": "c2/m1",
    "rear_tyre_damping_n_s_m": "ct3/m1",
    "front_tyre_damping_n_s_m": "ct4/m1",
    "rear_distance_m": "e1/L",
    "sensor_ahead_m": "the phone's place",
}


def from_drives_command(args, recordings, sensors):
    """The FRF of ``--from-drives`` (module docstring).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``calibrate`` options.
    recordings : list of Recording
        The drives.
    sensors : list of str or None
        ``--sensors``, split.

    Returns
    -------
    FRF
        The identified car's FRF with its covariance.

    Raises
    ------
    InputError
        For hump or profile options, or drives that cannot identify the car.
    """
    from ..calibration.from_drives import calibrate_from_drives

    for name, flag in _NOT_WITH.items():
        if getattr(args, name, None) not in (None, False):
            raise InputError(f"{flag} is for hump or profile calibration; --from-drives uses none.")
    if getattr(args, "method", "halfcar") != "halfcar":
        raise InputError("--method: --from-drives fits the half car's own parameters.")
    update = None
    if args.update is not None:
        from ..io.frffile import load_frf

        update = load_frf(args.update)
    try:
        frf, s = calibrate_from_drives(
            recordings,
            wheelbase_m=args.wheelbase,
            car_class=args.car_class,
            sensors=sensors,
            update=update,
        )
    except InputError as err:
        if update is None or "FRF to update" not in str(err):
            raise
        raise InputError(f"--update {args.update}: {err}") from None
    if update is not None:
        done = s["updates"][:-1]
        print(
            f"{PROG}: {args.update} refined: {s['seconds']:.0f} s of new driving pooled with "
            f"{sum(u['seconds'] for u in done):.0f} s from {len(done)} earlier calibration"
            f"{'s' if len(done) > 1 else ''} (its {s['car_class']} prior kept).",
            file=sys.stderr,
        )
    lo, hi = s["speeds_m_s"]
    print(
        f"{PROG}: {s['seconds']:.0f} s of steady driving in {s['stretches']} stretches at "
        f"{lo:.1f}-{hi:.1f} m/s, channels {', '.join(s['sensors'])}; the phone (body sensor) "
        f"{s['sensor_ahead_m']:+.2f} m ahead of the centre of mass; the FRF uncertain by "
        f"{100 * s['frf_std']:.1f} % (1 sd).",
        file=sys.stderr,
    )
    fixed = ", ".join(_COMBINATIONS[p] for p in s["fixed_by_drives"]) or "none"
    prior = ", ".join(_COMBINATIONS[p] for p in s["from_prior"]) or "none"
    print(
        f"{PROG}: fixed by the drives: {fixed}; from the {s['car_class']} prior: {prior} "
        "(the FRF depends on stiffness, damping and mass per kg of body mass only).",
        file=sys.stderr,
    )
    return frf
