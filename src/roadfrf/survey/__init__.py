"""A road network survey: many drives, one map, on one machine or a cluster.

Each drive (a recording with ``lat``/``lon``) is estimated with its car's
FRF, cut into the parts that follow a road's reference line either way
(each a pass of its lane: road and direction), each put on its lane by its
positions and refined by its profile, and rated per segment; the rest is
left out with its reason, and a drive that cannot be used is skipped with
it. The passes are then aggregated per segment of each lane: IRI per pass
(a full car's pass: each wheel path's IRI and their mean, the MRI, which
stands for its IRI), their mean, spread and positive interval, the passes
a precision needs, the ISO 8608 class, and the agreement of each pair of
passes. The per-drive work runs on dask (threads, processes or a
``dask.distributed`` cluster) with the same result bit for bit.

Modules, one concern each: :mod:`~roadfrf.survey.geometry` (projection,
reference line, chainage), :mod:`~roadfrf.survey.network` (many roads,
an STRtree), :mod:`~roadfrf.survey.lanes` (roads and directions),
:mod:`~roadfrf.survey.split` (a drive cut by the road),
:mod:`~roadfrf.survey.align` (distance to chainage, refinement),
:mod:`~roadfrf.survey.aggregate` (per segment and per pair),
:mod:`~roadfrf.survey.passes` (one drive's work),
:mod:`~roadfrf.survey.engine` (where it runs), :mod:`~roadfrf.survey.frfs`
(the FRFs judged by their verdicts), :mod:`~roadfrf.survey.core` (the
survey), :mod:`~roadfrf.survey.outputs` (files),
:mod:`~roadfrf.survey.gis` (KML, GeoPackage),
:mod:`~roadfrf.survey.webmap` and :mod:`~roadfrf.survey.mapplot` (maps),
:mod:`~roadfrf.survey.synthetic_road` (a simulated road),
:mod:`~roadfrf.survey.synthetic` (simulated passes and surveys) and
:mod:`~roadfrf.survey.synthetic_routes` (out and back, the other lane, a
network).

Needs the ``survey`` extra (dask, distributed, folium, tqdm, pyproj,
pandas, pyarrow, simplekml, pyogrio, shapely); each is imported where it is used.
"""

from .core import SurveyResult, read_frf_map, run_survey
from .outputs import write_survey_files

__all__ = ["SurveyResult", "read_frf_map", "run_survey", "write_survey_files"]
