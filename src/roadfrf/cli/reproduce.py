"""``roadfrf reproduce``: the paper's study, or the study's readings, into a folder."""

from __future__ import annotations

from ..errors import InputError
from ..io.targets import check_folder

__all__ = ["run_reproduce"]


def run_reproduce(args) -> int:
    """``roadfrf reproduce``: the paper's study, or the study's readings.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status, 0 (bad input raises
        :class:`~roadfrf.errors.InputError`, which :func:`roadfrf.cli.main`
        turns into exit status 2).
    """
    from ..study import reproduce, reproduce_readings

    if args.readings:
        reproduce_readings(check_folder(args.out_dir), readings=args.reading, cases=args.case)
        return 0
    if args.reading or args.case:
        raise InputError("--reading and --case need --readings.", parameter="reading")
    reproduce(check_folder(args.out_dir), figures=not args.no_figures)
    return 0
