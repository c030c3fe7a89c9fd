"""A calibration's progress on stderr: which stage it is in, and for how long.

A calibration takes from seconds to minutes (the modal fit's starts, the
half car's, the checks); inside :func:`shown` each stage names itself with
:func:`stage`, which moves a ``tqdm`` line on stderr (``calibrate: half car
fit, start 2 of 4 (0:12)``). Outside it, or without ``tqdm`` (an extra:
``pip install 'roadfrf[progress]'``), :func:`stage` does nothing. The line
is every command's (:mod:`roadfrf.progress`).
"""

from __future__ import annotations

from ..progress import shown, stage

__all__ = ["shown", "stage"]
