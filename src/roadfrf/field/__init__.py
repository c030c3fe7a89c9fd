"""Field data: phone and logger logs, GPS, orientation and resampling (``roadfrf import``).

Modules: :mod:`~roadfrf.field.rawlog` (raw tables and their times),
:mod:`~roadfrf.field.accel` (accelerometer and gyroscope columns and units),
:mod:`~roadfrf.field.orientation` (the vertical, gravity removed),
:mod:`~roadfrf.field.resampling` (uneven times made uniform),
:mod:`~roadfrf.field.gps` (tracks, speed and positions),
:mod:`~roadfrf.field.plausibility` (warnings on units and rates) and
:mod:`~roadfrf.field.logimport` (the whole import).
"""

from .logimport import ImportedLog, import_log

__all__ = ["ImportedLog", "import_log"]
