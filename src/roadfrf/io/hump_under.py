"""Which wheel paths a full car's hump file's hump lies under: its ``# hump-under:`` line.

A full car's hump recording (a hump under both wheel paths, or under one)
says so in a comment line before its header, ``# hump-under: left``; the
calibration needs it to know which contacts the hump fed.
"""

from __future__ import annotations

from ..errors import InputError
from ..simulation.fullcar import HUMP_UNDER

__all__ = ["HUMP_UNDER_KEY", "hump_under"]

#: The comment key that says which wheel paths a hump lies under.
HUMP_UNDER_KEY = "hump-under:"


def hump_under(path, default: str | None = "both") -> str | None:
    """Which wheel paths a hump file's hump lies under: its ``# hump-under:`` line.

    Parameters
    ----------
    path : str or os.PathLike
        A hump recording CSV.
    default : str or None
        What a file without the line gives.

    Returns
    -------
    {"both", "left", "right"} or None
        The value of the comment line before the header; ``default`` when
        the file has none.

    Raises
    ------
    InputError
        When the line names anything else.
    """
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            text = line.strip()
            if not text.startswith("#"):
                break
            body = text.lstrip("#").strip()
            if body.lower().startswith(HUMP_UNDER_KEY):
                value = body[len(HUMP_UNDER_KEY) :].strip().lower()
                if value not in HUMP_UNDER:
                    raise InputError(
                        f"{path}: '# {HUMP_UNDER_KEY} {value}' names no wheel path; "
                        f"allowed: {', '.join(HUMP_UNDER)}."
                    )
                return value
    return default
