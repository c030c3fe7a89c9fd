"""Estimation: the road under the wheels from a drive's recording and the car's FRF.

:func:`~roadfrf.estimation.pipeline.estimate` checks the options once
(:mod:`~roadfrf.estimation.options`) and dispatches.
The per-frequency kernel: :mod:`~roadfrf.estimation.kernel`
(one track; :mod:`~roadfrf.estimation.blocks` prepares a block of
accelerations for it) and :mod:`~roadfrf.estimation.tracks` (``q`` sensors, ``p``
wheel paths); around it :mod:`~roadfrf.estimation.noise` (noise and road
spectrum from the data), :mod:`~roadfrf.estimation.ends` (cut records),
:mod:`~roadfrf.estimation.windows` and :mod:`~roadfrf.estimation.spatial`
(varying speed), :mod:`~roadfrf.estimation.stretches` (stops),
:mod:`~roadfrf.estimation.wheel_paths` (a full car),
:mod:`~roadfrf.estimation.posterior` and
:mod:`~roadfrf.estimation.posterior_paths` (how sure the estimate is), and
:mod:`~roadfrf.estimation.online` (the streaming filter).
"""

from .options import ONLINE_METHODS
from .pipeline import estimate

__all__ = ["ONLINE_METHODS", "estimate"]
