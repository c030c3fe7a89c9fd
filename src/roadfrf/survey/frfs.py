"""The FRFs of a survey judged by their calibrations' verdicts, before any drive is estimated.

``roadfrf estimate`` uses an FRF its verdict refused only with ``--force``
(:func:`roadfrf.calibration.verdict.check_refused`); a survey uses the same
check on every FRF it is given, ``--frf`` or each of ``--frf-map``'s.
"""

from __future__ import annotations

import warnings

from ..errors import InputError

__all__ = ["check_frfs"]


def check_frfs(paths, *, force: bool = False, flag: str = "force=True") -> dict[str, str]:
    """A survey's FRF files judged by their verdicts before any drive is estimated.

    Each file is judged as ``estimate`` judges its FRF
    (:func:`roadfrf.calibration.verdict.check_refused`), a half car's and a
    full car's alike: one its calibration's verdict refused stops the survey
    unless ``force``. A file that cannot be read as an FRF is left to its
    drives, which are skipped with the reason.

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        The FRF of each drive; a file named again is judged once.
    force : bool
        Use an FRF its verdict refused.
    flag : str
        How the caller forces it, for the sentences.

    Returns
    -------
    dict of str to str
        Each file used although its verdict refused it (only with
        ``force``), with the sentence that says so, in the order given.

    Raises
    ------
    roadfrf.calibration.verdict.RefusedFRF
        The first file its verdict refuses, when ``force`` is not set.
    """
    from ..calibration.verdict import RefusedFRFWarning, check_refused
    from ..io.frffile import load_frf

    said = {}
    for path in dict.fromkeys(str(p) for p in paths):
        try:
            frf = load_frf(path)
        except InputError:
            continue  # not an FRF: its drives are skipped, saying why
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always", RefusedFRFWarning)
            check_refused(frf, force, name=path, flag=flag)
        for w in seen:
            if issubclass(w.category, RefusedFRFWarning):
                said[path] = str(w.message)
    return said
