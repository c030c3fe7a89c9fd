"""roadfrf: road profile and roughness from a car's accelerometers.

Calibrate the car's frequency response function (FRF) on a hump of known
shape, invert it on any later drive to recover the road profile, and report
what road engineers use (IRI, ISO 8608 class).

>>> import roadfrf
>>> humps = [roadfrf.read_recording(p) for p in paths]            # doctest: +SKIP
>>> frf = roadfrf.calibrate(humps, wheelbase_m=3.2, hump_height_m=0.02,
...                         hump_length_m=0.5)                    # doctest: +SKIP
>>> profile = roadfrf.estimate(roadfrf.read_recording("drive.csv"), frf)  # doctest: +SKIP
>>> report = roadfrf.iri(profile.distance_m, profile.elevation_m)  # doctest: +SKIP
"""

from ._compat import install as _install_old_paths
from .assessment.roughness import IRIReport, iri
from .calibration.dispatch import calibrate
from .errors import FileFormatError, InputError, RoadFRFError
from .estimation.pipeline import estimate
from .io.frffile import load_frf, save_frf
from .io.tables import read_recording
from .model.frf import FRF, model_frf
from .model.vehicle import FullCar, HalfCar, QuarterCar, VehicleMatrices, modes
from .records import Profile, Recording

_install_old_paths()

__version__ = "0.1.0"

__all__ = [
    "FRF",
    "FileFormatError",
    "FullCar",
    "HalfCar",
    "IRIReport",
    "InputError",
    "Profile",
    "QuarterCar",
    "Recording",
    "RoadFRFError",
    "VehicleMatrices",
    "calibrate",
    "estimate",
    "iri",
    "load_frf",
    "model_frf",
    "modes",
    "read_recording",
    "save_frf",
]
