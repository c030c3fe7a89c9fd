"""The model: the car (its matrices, modes and contacts), its FRF, roads and hump shapes.

Modules: :mod:`~roadfrf.model.vehicle` (quarter, half and full car and
their matrices), :mod:`~roadfrf.model.state_space` (the first-order form
and the modes), :mod:`~roadfrf.model.frf` (analytic FRFs and the FRF
object every stage passes on), :mod:`~roadfrf.model.roads` (the hump of
method.md Eq. 18, ISO 8608 roads, profile PSD and class) and
:mod:`~roadfrf.model.hump_shapes` (cosine, trapezoid and measured humps).
Nothing here depends on a later stage.
"""

from .frf import FRF, model_frf
from .state_space import modes
from .vehicle import FullCar, HalfCar, QuarterCar, VehicleMatrices

__all__ = ["FRF", "FullCar", "HalfCar", "QuarterCar", "VehicleMatrices", "model_frf", "modes"]
