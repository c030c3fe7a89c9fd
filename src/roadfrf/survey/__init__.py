"""A road network survey: many drives, one map, on one machine or a cluster.

Each drive (a recording with ``lat``/``lon``) is estimated with its car's
FRF, put on the road's reference line by its positions and refined by its
profile, and rated per segment; the passes are then aggregated per
segment: IRI per pass (a full car's pass: each wheel path's IRI and their
mean, the MRI, which stands for its IRI), their mean, spread and interval,
the ISO 8608 class, and the repeatability of each pair of passes. The per-drive work runs on
dask (threads, processes or a ``dask.distributed`` cluster) with the same
result bit for bit.

Modules, one concern each: :mod:`~roadfrf.survey.geometry` (projection,
reference line, chainage), :mod:`~roadfrf.survey.align` (distance to
chainage, refinement), :mod:`~roadfrf.survey.aggregate` (per segment and
per pair), :mod:`~roadfrf.survey.passes` (one drive's work),
:mod:`~roadfrf.survey.engine` (where it runs), :mod:`~roadfrf.survey.core`
(the survey), :mod:`~roadfrf.survey.outputs` (files),
:mod:`~roadfrf.survey.webmap` and :mod:`~roadfrf.survey.mapplot` (maps),
:mod:`~roadfrf.survey.synthetic_road` (a simulated road) and
:mod:`~roadfrf.survey.synthetic` (simulated passes and surveys).

Needs the ``survey`` extra (dask, distributed, folium, tqdm, pyproj,
pandas, pyarrow); each is imported where it is used.
"""

from .core import SurveyResult, read_frf_map, run_survey
from .outputs import write_survey_files

__all__ = ["SurveyResult", "read_frf_map", "run_survey", "write_survey_files"]
