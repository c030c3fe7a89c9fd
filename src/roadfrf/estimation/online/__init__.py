"""Online road estimation: a streaming inverse filter with a fixed delay.

- :mod:`~roadfrf.estimation.online.statistics`: the noise and the road spectrum from a
  stretch of data, in units that survive a speed change;
- :mod:`~roadfrf.estimation.online.design`: the finite-lag Wiener smoother's taps;
- :mod:`~roadfrf.estimation.online.stream`: the block schedule and overlap-add, as a
  class fed in chunks (:class:`StreamingEstimator`) and, the same loop, over
  a whole record (:func:`stream_batch`).

The paper's online scheme (Eq. 28) is a windowed offline inversion and
lives in :mod:`roadfrf.estimation.windows`; :func:`roadfrf.estimate` reaches both with
``online=True``.
"""

from .design import DESIGNS, InverseFilter, design_filter
from .statistics import RoadStatistics, road_statistics
from .stream import (
    BLOCK_S,
    DELAY_S,
    HISTORY_S,
    MEMORY_S,
    SPEED_TOLERANCE,
    UPDATE_S,
    WINDOW_S,
    StreamingEstimator,
    stream_batch,
)

__all__ = [
    "BLOCK_S",
    "DELAY_S",
    "DESIGNS",
    "HISTORY_S",
    "MEMORY_S",
    "SPEED_TOLERANCE",
    "UPDATE_S",
    "WINDOW_S",
    "InverseFilter",
    "RoadStatistics",
    "StreamingEstimator",
    "design_filter",
    "road_statistics",
    "stream_batch",
]
