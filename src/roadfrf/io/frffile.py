"""The FRF file (``.frf``) and its UFF export.

No numerics here beyond checking what a file holds. :func:`load_frf` raises
:class:`~roadfrf.errors.InputError` (or its subclass
:class:`~roadfrf.errors.FileFormatError`) with one sentence naming the file
and what is wrong; :func:`save_frf` and :func:`export_uff` write to a
temporary file in the target folder and rename it, so a failure leaves
either the old file or the complete new one.

FRF file: UTF-8 JSON, ``{"format": "roadfrf-frf", "version": 1, ...}``; a
full car's FRF (four contacts) is version 2, which adds ``"contacts"`` (the
names of the FRF's road inputs, ``rear_left, rear_right, front_left,
front_right``) and is otherwise the same: a half car's file stays version 1,
and a roadfrf that reads version 1 only says it needs an upgrade for a full
car's;
complex arrays as ``{"real": [...], "imag": [...]}``; floats are written
with their shortest exact repr, so a load returns the same bits.

Optional in either version, ``"calibration_covariance"``: the calibrated
model's parameters and their covariance (:mod:`roadfrf.calibration.uncertainty`),
``{"parametrisation": "halfcar", "theta": [...], "covariance": {"shape":
[12, 12], "values": [...]}}``. A file without it (an exact model, an older
file) reads as before; a reader that does not know it may ignore it.
"""

from __future__ import annotations

import json

import numpy as np

from ..errors import FileFormatError, InputError, RoadFRFError
from ..limits import ACCELERATION_MAX_M_S2, float_array
from ..model.frf import FRF, HermiteResponse, ModalResponse, ModelResponse, TabulatedResponse
from ..model.vehicle import VehicleMatrices
from .atomic import atomic_path, atomic_write
from .text import _read_text, _require

__all__ = ["save_frf", "load_frf", "frf_to_json", "export_uff", "FRF_FORMAT", "FRF_VERSION"]

#: The ``format`` field of an FRF file.
FRF_FORMAT = "roadfrf-frf"
#: The newest FRF file version this roadfrf reads (and writes for a full car).
FRF_VERSION = 2
#: The contacts of an FRF file without a ``contacts`` field (version 1).
HALF_CAR_CONTACTS = ("rear", "front")
#: What building an FRF from malformed JSON fields can raise.
_MALFORMED = (
    TypeError,
    ValueError,
    IndexError,
    AttributeError,
    OverflowError,
    np.linalg.LinAlgError,
)


def _complex_to_json(a) -> dict:
    a = np.asarray(a, dtype=complex)
    return {
        "shape": list(a.shape),
        "real": a.real.ravel().tolist(),
        "imag": a.imag.ravel().tolist(),
    }


def _complex_from_json(d) -> np.ndarray:
    shape = tuple(int(s) for s in d["shape"])
    re = np.asarray(d["real"], dtype=float)
    im = np.asarray(d["imag"], dtype=float)
    return (re + 1j * im).reshape(shape)


def _real_to_json(a) -> dict:
    a = np.asarray(a, dtype=float)
    return {"shape": list(a.shape), "values": a.ravel().tolist()}


def _real_from_json(d) -> np.ndarray:
    return np.asarray(d["values"], dtype=float).reshape(tuple(int(s) for s in d["shape"]))


def _model_to_json(model) -> dict:
    if isinstance(model, ModalResponse):
        return {
            "kind": "modal",
            "poles_rad_s": _complex_to_json(model.poles_rad_s),
            "residues": _complex_to_json(model.residues),
            "derivative_order": int(model.derivative_order),
        }
    if isinstance(model, HermiteResponse):
        return {
            "kind": "hermite",
            "nodes_hz": _real_to_json(model.nodes_hz),
            "coefficients": _complex_to_json(model.coefficients),
        }
    if isinstance(model, TabulatedResponse):
        return {
            "kind": "tabulated",
            "freq_hz": _real_to_json(model.freq_hz),
            "values": _complex_to_json(model.values),
        }
    if isinstance(model, ModelResponse):
        m = model.matrices
        return {
            "kind": "model",
            "sensors": list(model.sensors),
            "matrices": {
                key: _real_to_json(getattr(m, key)) for key in ("M", "C", "K", "Kt", "Ct")
            },
            "dof_names": list(m.dof_names),
            "contact_names": list(m.contact_names),
            "sensor_rows": {k: list(map(float, v)) for k, v in m.sensors.items()},
            **({"sensor_quantities": dict(m.quantities)} if m.quantities else {}),
        }
    raise InputError(f"Cannot save an FRF represented by {type(model).__name__}.")


def _model_from_json(d):
    kind = d["kind"]
    if kind == "modal":
        return ModalResponse(
            _complex_from_json(d["poles_rad_s"]),
            _complex_from_json(d["residues"]),
            int(d["derivative_order"]),
        )
    if kind == "hermite":
        return HermiteResponse(
            _real_from_json(d["nodes_hz"]), _complex_from_json(d["coefficients"])
        )
    if kind == "tabulated":
        return TabulatedResponse(_real_from_json(d["freq_hz"]), _complex_from_json(d["values"]))
    if kind == "model":
        mats = VehicleMatrices(
            **{k: _real_from_json(v) for k, v in d["matrices"].items()},
            dof_names=tuple(d["dof_names"]),
            contact_names=tuple(d["contact_names"]),
            sensors=d["sensor_rows"],
            quantities=d.get("sensor_quantities", {}),
        )
        return ModelResponse(mats, tuple(d["sensors"]))
    raise KeyError(kind)


def _finite_or_none(x: float):
    return float(x) if np.isfinite(x) else None


def frf_to_json(frf: FRF) -> str:
    """The FRF file's text (see the module docstring).

    Parameters
    ----------
    frf : FRF
        The FRF to store; its ``info`` must hold only what JSON can.

    Returns
    -------
    str
        The JSON text, ending with a newline; every float in its shortest
        exact repr.

    Raises
    ------
    TypeError, ValueError
        When a value is not finite or ``info`` holds what JSON cannot.
    """
    half_car = tuple(frf.contacts) == HALF_CAR_CONTACTS
    doc = {
        "format": FRF_FORMAT,
        "version": 1 if half_car else FRF_VERSION,
        "sensors": list(frf.sensors),
        "wheelbase_m": float(frf.wheelbase_m),
        "method": frf.method,
        "band_hz": [_finite_or_none(b) for b in frf.band_hz],
        "model": _model_to_json(frf.model),
        "quality_freq_hz": _real_to_json(frf.quality_freq_hz),
        "quality": _real_to_json(frf.quality),
        "noise_std_m_s2": {  # in the order of the sensors, which load_frf checks
            k: float(frf.noise_std_m_s2[k])
            for k in sorted(
                frf.noise_std_m_s2,
                key=lambda s: frf.sensors.index(s) if s in frf.sensors else len(frf.sensors),
            )
        },
        "info": frf.info.as_dict(),
    }
    if not half_car:
        doc["contacts"] = list(frf.contacts)
    if frf.covariance is not None:  # optional: a reader that does not know it ignores it
        doc["calibration_covariance"] = {
            "parametrisation": frf.covariance.parametrisation,
            "theta": [float(t) for t in frf.covariance.theta],
            "covariance": _real_to_json(frf.covariance.covariance),
        }
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def save_frf(path, frf: FRF) -> None:
    """Save an FRF to a versioned JSON file, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (by convention ``.frf``).
    frf : FRF
        The FRF to store.

    Raises
    ------
    RoadFRFError
        When the FRF cannot be stored (a NaN, or an ``info`` entry JSON
        cannot hold); nothing is written.
    """
    _require(frf, FRF, "frf", "a roadfrf.FRF")
    try:
        text = frf_to_json(frf)
    except (TypeError, ValueError) as exc:  # a NaN, or an entry of info JSON cannot hold
        raise RoadFRFError(
            f"{path}: the FRF cannot be saved ({exc}); nothing was written."
        ) from None
    with atomic_write(path) as fh:
        fh.write(text)


def _no_constant(text: str):
    raise ValueError(f"{text} is not a number an FRF file may hold")


def _finite_float(text: str) -> float:
    value = float(text)
    if not np.isfinite(value):
        raise ValueError(f"{text} overflows")
    return value


#: Largest ``|H| / (2 pi f)^2`` an FRF may show: how many times the road's
#: displacement a sensor moves. A car amplifies it about 10-fold at most
#: (at resonance); 1000-fold is no car.
MAX_TRANSMISSIBILITY = 1.0e3
#: Smallest largest ``|H| / (2 pi f)^2`` over sensors and frequencies: an
#: FRF under it gives (nearly) no response at all.
MIN_TRANSMISSIBILITY = 1.0e-3


def _check_loaded(name: str, frf: FRF) -> None:
    """Consistency an FRF file must have beyond its fields' types, and the physics of a car."""
    from ..limits import WHEELBASE_RANGE_M

    problem = None
    lo, hi = frf.band_hz
    noise = frf.noise_std_m_s2
    model_sensors = getattr(frf.model, "sensors", None)
    if not frf.sensors:
        problem = "it names no sensors"
    elif len(set(frf.sensors)) != len(frf.sensors):
        problem = "it names a sensor twice"
    elif not WHEELBASE_RANGE_M[0] <= frf.wheelbase_m <= WHEELBASE_RANGE_M[1]:
        problem = (
            f"its wheelbase_m of {frf.wheelbase_m:.4g} m is not a road vehicle's, "
            f"{WHEELBASE_RANGE_M[0]:g} to {WHEELBASE_RANGE_M[1]:g} m"
        )
    elif not (0.0 <= lo < hi):
        problem = f"its band {lo:g} to {hi:g} Hz is not 0 <= low < high"
    elif frf.quality.ndim != 1 or frf.quality.shape != frf.quality_freq_hz.shape:
        problem = "its quality and quality frequencies differ in shape"
    elif any(v < 0 for v in noise.values()):
        problem = "it holds a negative noise level"
    elif any(v > ACCELERATION_MAX_M_S2 for v in noise.values()):
        problem = (
            f"its noise_std_m_s2 holds {max(noise.values()):.4g} m/s^2, beyond any "
            f"accelerometer's range of {ACCELERATION_MAX_M_S2:g} m/s^2"
        )
    elif noise and set(noise) != set(frf.sensors):
        problem = (
            f"its sensors ({', '.join(frf.sensors)}) differ from those of its noise_std_m_s2 "
            f"({', '.join(noise)})"
        )
    elif noise and tuple(noise) != frf.sensors:
        problem = (
            f"its sensors are listed as {', '.join(frf.sensors)} but its noise_std_m_s2 as "
            f"{', '.join(noise)}; the list was reordered"
        )
    elif model_sensors is not None and tuple(model_sensors) != frf.sensors:
        problem = (
            f"its sensors ({', '.join(frf.sensors)}) differ from its model's "
            f"({', '.join(map(str, model_sensors))})"
        )
    if problem is None:
        problem = _implausible_response(frf)
    if problem is None and frf.covariance is not None:
        problem = _foreign_covariance(frf)
    if problem is not None:
        raise FileFormatError(f"{name}: corrupt FRF file ({problem}).")


def _implausible_response(frf: FRF) -> str | None:
    """What makes the FRF's response no car's, or ``None``.

    It must be finite (0.5 to 30 Hz, and in its band), move each sensor by
    at most :data:`MAX_TRANSMISSIBILITY` times the road (``|H| / (2 pi
    f)^2``, 0.5 to 30 Hz), respond at all, and an axle sensor
    (``rear_axle``, ``front_axle``) must follow its own contact more than
    the other (between 1 and 6 Hz, where the paper's car does so 7 to 35
    times over): a sensor list reordered against the model's rows fails it.
    """
    lo, hi = frf.band_hz
    n = len(frf.sensors)
    f = np.geomspace(0.5, 30.0, 40)  # where every car responds, whatever the band
    in_band = 0.5 * (lo + min(hi, 2 * lo + 1.0))
    try:
        with np.errstate(all="ignore"):
            H = frf.response(f)
            gain = np.abs(H) / (2 * np.pi * f) ** 2
            finite = np.all(np.isfinite(frf.response(np.array([in_band]))))
    except (InputError, *_MALFORMED):
        H, finite = None, False
    contacts = frf.contacts
    shape = (n, len(contacts), f.size)
    if H is None or H.shape != shape or not (finite and np.all(np.isfinite(gain))):
        return (
            f"its {frf.model.kind} model does not give finite values for the {n} "
            f"sensor{'s' if n != 1 else ''} it names"
        )
    i, c, k = np.unravel_index(int(np.argmax(gain)), gain.shape)
    if gain[i, c, k] > MAX_TRANSMISSIBILITY:
        return (
            f"its model moves sensor {frf.sensors[i]!r} {gain[i, c, k]:.3g} times the road under "
            f"the {contacts[c]} contact at {f[k]:.3g} Hz, where a car moves at most about "
            f"10 times, so no more than {MAX_TRANSMISSIBILITY:g} is accepted"
        )
    if gain.max() < MIN_TRANSMISSIBILITY:
        return (
            f"its model gives no response: at most {gain.max():.3g} times the road's "
            f"displacement from {f[0]:.3g} to {f[-1]:.3g} Hz"
        )
    band = (f >= 1.0) & (f <= 6.0)
    if band.any():
        for own, contact in enumerate(contacts):  # an axle sensor is named after its contact
            sensor = f"{contact}_axle"
            if sensor not in frf.sensors:
                continue
            j = frf.sensors.index(sensor)
            others = [c for c in range(len(contacts)) if c != own]
            other = others[int(np.argmax(np.median(gain[j, others][:, band], axis=-1)))]
            with np.errstate(all="ignore"):
                ratio = float(np.median(gain[j, own, band] / gain[j, other, band]))
            if not ratio >= 2.0:
                return (
                    f"its row for {sensor!r} follows the {contacts[other]} contact as much "
                    f"as the {contact} one ({ratio:.2g} times, median over 1 to "
                    "6 Hz, where an axle follows its own contact several times more): the "
                    "sensors are listed in another order than the model's rows"
                )
    return None


def _foreign_covariance(frf: FRF) -> str | None:
    """Why the FRF's calibration covariance is not of its model, or ``None``.

    Its parameters must give the model's response (to 1e-6 of its largest,
    0.5 to 30 Hz): a covariance copied from another car's file is refused.
    """
    cov = frf.covariance
    f = np.geomspace(0.5, 30.0, 12)
    try:
        with np.errstate(all="ignore"):
            mine = cov.response(cov.theta, f, frf.sensors, frf.wheelbase_m)
            theirs = frf.response(f)
            gap = float(np.max(np.abs(mine - theirs)) / np.max(np.abs(theirs)))
    except (InputError, *_MALFORMED):
        gap = np.inf
    if not gap <= 1e-6:
        return (
            f"its calibration_covariance's {cov.parametrisation} parameters do not give its "
            "model's response"
        )
    return None


def _bool_inside(value, where: str = "") -> str | None:
    """The place of the first true/false in a parsed JSON value, or ``None``."""
    if isinstance(value, bool):
        return where or "value"
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, list):
        items = ((f"{i}", v) for i, v in enumerate(value))
    else:
        return None
    for key, v in items:
        found = _bool_inside(v, f"{where}[{key!r}]" if where else repr(key))
        if found is not None:
            return found
    return None


def load_frf(path) -> FRF:
    """Load an FRF file written by :func:`save_frf`.

    Parameters
    ----------
    path : str or os.PathLike
        The FRF file.

    Returns
    -------
    FRF
        The FRF as saved, bit for bit.

    Raises
    ------
    InputError
        When the file cannot be read.
    FileFormatError
        Not an FRF file, corrupt, or written by a newer roadfrf.
    """
    name, text = _read_text(path, "an FRF file (JSON text) written by 'roadfrf calibrate'")
    try:
        doc = json.loads(text, parse_constant=_no_constant, parse_float=_finite_float)
    except (ValueError, RecursionError):  # JSONDecodeError, NaN, 1e999, a 5000-digit integer
        raise FileFormatError(
            f"{name}: not an FRF file (not valid JSON of finite numbers); use one written by "
            "'roadfrf calibrate'."
        ) from None
    if not isinstance(doc, dict) or doc.get("format") != FRF_FORMAT:
        raise FileFormatError(
            f"{name}: not a roadfrf FRF file (its 'format' is not {FRF_FORMAT!r})."
        )
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise FileFormatError(
            f"{name}: the FRF file has no integer 'version'; versions 1 to {FRF_VERSION} are read."
        )
    if version > FRF_VERSION:
        raise FileFormatError(
            f"{name}: FRF file version {version} is newer than this roadfrf reads "
            f"(up to {FRF_VERSION}); upgrade roadfrf."
        )
    if version < 1:
        raise FileFormatError(
            f"{name}: FRF file version {version} is not valid; "
            f"versions 1 to {FRF_VERSION} are read."
        )
    flag = _bool_inside({k: v for k, v in doc.items() if k != "info"})
    if flag is not None:
        raise FileFormatError(
            f"{name}: corrupt FRF file (its {flag} is true or false where a number or a "
            "name belongs)."
        )
    wheelbase = doc.get("wheelbase_m")
    if not isinstance(wheelbase, (int, float)):
        raise FileFormatError(
            f"{name}: corrupt FRF file (its 'wheelbase_m' is {wheelbase!r:.40}; a number of "
            "metres is required)."
        )
    try:
        band = doc["band_hz"]
        frf = FRF(
            sensors=tuple(_name(s) for s in doc["sensors"]),
            wheelbase_m=float(doc["wheelbase_m"]),
            method=_name(doc["method"]),
            band_hz=(
                float(band[0]) if band[0] is not None else 0.0,
                float(band[1]) if band[1] is not None else np.inf,
            ),
            model=_model_from_json(doc["model"]),
            quality_freq_hz=_real_from_json(doc["quality_freq_hz"]),
            quality=_real_from_json(doc["quality"]),
            noise_std_m_s2={_name(k): float(v) for k, v in doc["noise_std_m_s2"].items()},
            info=dict(doc["info"]),
            contacts=tuple(_name(c) for c in doc.get("contacts", HALF_CAR_CONTACTS)),
            covariance=_covariance_from_json(doc.get("calibration_covariance")),
        )
    except InputError as exc:
        raise FileFormatError(f"{name}: corrupt FRF file ({str(exc).rstrip('.')}).") from None
    except (KeyError, *_MALFORMED):
        raise FileFormatError(
            f"{name}: corrupt FRF file (fields missing or inconsistent)."
        ) from None
    _check_loaded(name, frf)
    return frf


def _covariance_from_json(d):
    """The ``calibration_covariance`` field as a ParameterCovariance, or None when absent."""
    if d is None:
        return None
    from ..calibration.uncertainty import ParameterCovariance

    return ParameterCovariance(
        _name(d["parametrisation"]),
        np.asarray(d["theta"], dtype=float),
        _real_from_json(d["covariance"]),
    )


def _name(value) -> str:
    """A sensor or method name as stored: a non-empty string."""
    if not isinstance(value, str) or not value:
        raise TypeError("names are non-empty strings")
    return value


def export_uff(path, frf: FRF, freq_hz) -> None:
    """Export the FRF to Universal File Format dataset 58 (one record per entry).

    Each sensor x contact pair becomes one dataset 58 record: function type
    4 (frequency response function), abscissa in Hz, ordinate complex
    acceleration per displacement (s^-2), response node = sensor index + 1,
    reference node = contact (1 rear, 2 front), both in the vertical (+Z,
    direction 3). Needs the optional dependency ``pyuff``.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file to write, atomically.
    frf : FRF
        The FRF to export.
    freq_hz : array_like, shape (nf,)
        Frequencies to evaluate it at (Hz).

    Raises
    ------
    InputError
        When ``pyuff`` is not installed.
    RoadFRFError
        When the FRF is not finite on ``freq_hz``; nothing is written.
    """
    try:
        import pyuff
    except ImportError:  # pragma: no cover - depends on the installation
        raise InputError(
            "UFF export needs the optional package pyuff (pip install roadfrf[uff])."
        ) from None
    _require(frf, FRF, "frf", "a roadfrf.FRF")
    f = float_array(freq_hz, "freq_hz")
    H = frf.response(f)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(H))):
        raise RoadFRFError(
            f"{path}: the FRF is not finite on the export grid; nothing was written."
        )
    contacts = ("rear", "front")
    datasets = []
    for i, sensor in enumerate(frf.sensors):
        for c, contact in enumerate(contacts):
            datasets.append(
                pyuff.prepare_58(
                    binary=0,
                    id1=f"roadfrf {frf.method} FRF",
                    id2=f"{sensor} / {contact} contact",
                    id3="acceleration per road displacement",
                    id4=f"wheelbase {frf.wheelbase_m:g} m",
                    id5="roadfrf",
                    func_type=4,
                    rsp_node=i + 1,
                    rsp_dir=3,
                    ref_node=c + 1,
                    ref_dir=3,
                    ord_data_type=5,  # complex, single precision in ASCII
                    abscissa_spacing=1
                    if f.size > 1 and np.allclose(np.diff(f), f[1] - f[0])
                    else 0,
                    abscissa_spec_data_type=18,  # frequency
                    abscissa_axis_units_lab="Hz",
                    ordinate_spec_data_type=12,  # acceleration
                    ordinate_axis_units_lab="m/s^2",
                    orddenom_spec_data_type=8,  # displacement
                    orddenom_axis_units_lab="m",
                    data=H[i, c],
                    x=f,
                )
            )
    with atomic_path(path, suffix=".uff") as tmp:  # pyuff appends to a file; a new one here
        pyuff.UFF(tmp).write_sets(datasets, mode="overwrite")
