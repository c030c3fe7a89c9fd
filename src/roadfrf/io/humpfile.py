"""Reading a measured hump's shape: distance and height along the road.

A CSV with a header holding ``distance`` (m) and ``height`` (m; ``elevation``
is read the same), or plain text with two numbers per line, distance and
height (as :func:`roadfrf.io.read_profile` reads them). ``#`` lines are
skipped. The numbers are checked by :class:`roadfrf.model.hump_shapes.MeasuredHump`:
sorted, finite, starting and ending on the level road.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import FileFormatError
from ..model.hump_shapes import MeasuredHump
from .text import _is_comment, _is_float, _numeric_table, _read_lines

__all__ = ["read_hump_profile"]


def read_hump_profile(path) -> MeasuredHump:
    """The measured hump in a file (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    MeasuredHump
        The hump, its distances shifted to start at 0 (m).

    Raises
    ------
    InputError
        When the file cannot be read, holds no distance and height, or the
        shape is not a hump (see :class:`~roadfrf.model.hump_shapes.MeasuredHump`).
    """
    from .tables import read_profile

    name, lines = _read_lines(path)
    body = [ln for ln in lines if not _is_comment(ln)]
    first = re.split(r"[\s,;]+", body[0].strip()) if body else []
    if body and not all(_is_float(f) for f in first):
        _, header, data, _ = _numeric_table(path, text=(name, lines))
        height = next((h for h in ("height", "elevation") if h in header), None)
        if "distance" not in header or height is None:
            raise FileFormatError(
                f"{name}: no {'distance' if 'distance' not in header else 'height'!r} column; "
                "a hump profile needs 'distance' and 'height' (m)."
            )
        d, z = data[:, header.index("distance")], data[:, header.index(height)]
    else:
        d, z = read_profile(path)
    return MeasuredHump(d, z, source=Path(str(path)).name)
