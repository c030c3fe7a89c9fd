"""Files: recording and profile CSVs, FRF files, UFF export, atomic writes (io, frffile)."""

from __future__ import annotations

import json
import os
import warnings

import numpy as np
import pytest

pytest.importorskip("hypothesis", reason="property tests need hypothesis (the test extra)")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from numpy.testing import assert_allclose  # noqa: E402

from roadfrf.assessment.roughness import iri  # noqa: E402
from roadfrf.errors import FileFormatError, InputError, RoadFRFError  # noqa: E402
from roadfrf.io.atomic import atomic_write  # noqa: E402
from roadfrf.io.frffile import FRF_VERSION, export_uff, frf_to_json, load_frf, save_frf  # noqa: E402
from roadfrf.io.tables import (  # noqa: E402
    TIME_TOLERANCE,
    read_profile,
    read_recording,
    write_iri,
    write_profile,
    write_recording,
    write_table,
)
from roadfrf.model.frf import FRF, HermiteResponse, ModalResponse, ModelResponse, TabulatedResponse  # noqa: E402
from roadfrf.model.vehicle import HalfCar  # noqa: E402
from roadfrf.records import Profile, Recording  # noqa: E402

# --------------------------------------------------------------------------
# Small objects to write and read back


def _recording(n: int = 64, *, speed: bool = True, seed: int = 0) -> Recording:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 400.0
    channels = {"body": rng.normal(0, 0.3, n), "rear_axle": rng.normal(0, 2.0, n) * 1e3}
    v = np.full(n, -7.25) if speed else None
    return Recording(t, channels, v, source="test")


def _complex(rng, shape) -> np.ndarray:
    return rng.normal(size=shape) + 1j * rng.normal(size=shape)


def _frfs() -> dict[str, FRF]:
    """One small FRF per model kind, with values that need all 17 significant digits."""
    rng = np.random.default_rng(42)
    sensors = ("body", "rear_axle")
    f = np.linspace(0.0, 50.0, 11) + rng.uniform(0, 1e-3, 11)
    nodes = np.linspace(0.0, 40.0, 9)
    poles = np.array([-0.9 + 7.1j, -1.3 + 10.2j, -9.0 + 60.3j]) * (1 + rng.uniform(0, 1e-3, 3))
    common = dict(
        wheelbase_m=3.2 + 1e-15,
        quality_freq_hz=f,
        quality=rng.uniform(0, 1, f.size),
        info={"speeds_m_s": [20.0, -3.0], "note": "test", "n_fft": 4096},
    )
    # Random responses carry neutral sensor names: under an axle's name a row
    # must follow that axle's contact, which load_frf checks.
    names = {kind: ("s1", "s2") for kind in ("tabulated", "hermite", "modal")}
    names["model"] = sensors
    models = {
        "tabulated": TabulatedResponse(f, _complex(rng, (2, 2, f.size))),
        "hermite": HermiteResponse(nodes, _complex(rng, (2, 2, 2 * nodes.size))),
        "modal": ModalResponse(poles, _complex(rng, (2, 2, poles.size)), 2),
        "model": ModelResponse(HalfCar.paper().matrices(), sensors),
    }
    bands = {
        "tabulated": (0.0, 50.0),
        "hermite": (0.0, 40.0),
        "modal": (0.05, 50.0),
        "model": (0.0, np.inf),
    }
    return {
        kind: FRF(
            sensors=names[kind],
            method=kind,
            band_hz=bands[kind],
            model=model,
            noise_std_m_s2=dict(zip(names[kind], (0.01 / 3, 0.1 / 7), strict=True)),
            **common,
        )
        for kind, model in models.items()
    }


FRFS = _frfs()


def _model_arrays(model) -> dict[str, np.ndarray]:
    if isinstance(model, TabulatedResponse):
        return {"freq_hz": model.freq_hz, "values": model.values}
    if isinstance(model, HermiteResponse):
        return {"nodes_hz": model.nodes_hz, "coefficients": model.coefficients}
    if isinstance(model, ModalResponse):
        return {
            "poles_rad_s": model.poles_rad_s,
            "residues": model.residues,
            "derivative_order": np.array(model.derivative_order),
        }
    m = model.matrices
    rows = {f"row {k}": v for k, v in m.sensors.items()}
    return {"M": m.M, "C": m.C, "K": m.K, "Kt": m.Kt, "Ct": m.Ct, **rows}


# --------------------------------------------------------------------------
# Recording CSV


def test_recording_round_trip_to_printed_precision(tmp_path):
    rec = _recording()
    path = tmp_path / "rec.csv"
    write_recording(path, rec, comments=["a comment", "another"])
    back = read_recording(path)
    assert back.sensors == rec.sensors
    assert back.source == str(path)
    # Written with %.10g: ten significant digits, a relative error below 5e-10.
    assert_allclose(back.time_s, rec.time_s, rtol=5e-10, atol=0)
    for s in rec.sensors:
        assert_allclose(back.channels[s], rec.channels[s], rtol=5e-10, atol=0)
    assert_allclose(back.speed_m_s, rec.speed_m_s, rtol=0, atol=0)
    assert back.fs_hz == pytest.approx(400.0, rel=1e-9)


def test_recording_without_speed_round_trips(tmp_path):
    path = tmp_path / "rec.csv"
    write_recording(path, _recording(speed=False))
    back = read_recording(path)
    assert back.speed_m_s is None
    assert back.sensors == ("body", "rear_axle")


def test_recording_reader_tolerates_comments_bom_crlf_blank_lines(tmp_path):
    text = (
        "\ufeff# made by hand\r\n\r\n# second comment\r\n"
        "time, body ,speed\r\n0,1,5\r\n\r\n0.5,2,5\r\n1,3,5\r\n"
    )
    path = tmp_path / "hand.csv"
    path.write_bytes(text.encode("utf-8"))
    rec = read_recording(path)
    assert rec.sensors == ("body",)
    assert_allclose(rec.time_s, [0.0, 0.5, 1.0], rtol=0, atol=0)
    assert_allclose(rec.channels["body"], [1.0, 2.0, 3.0], rtol=0, atol=0)


def test_time_jitter_within_tolerance_is_accepted(tmp_path):
    t = np.arange(50) * 0.01
    t[10] += 0.4 * TIME_TOLERANCE * 0.01
    path = tmp_path / "jitter.csv"
    write_table(path, {"time": t, "body": np.sin(t)}, fmt="%.17g")
    assert read_recording(path).time_s.size == 50


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "empty"),
        ("# only a comment\n\n", "empty"),
        ("time,body\n", "no data rows"),
        ("t,body\n0,1\n1,2\n", "'time'"),
        ("time,speed\n0,1\n1,1\n", "no sensor column"),
        ("time,body\n0,1\n1,nan\n", "line 3, column 'body' holds nan"),
        ("time,body\n0,1\n1,-inf\n", "line 3, column 'body' holds -inf"),
        ("time,body\n0,1\n1,1e999\n", "holds inf"),
        ("time,body\n0,1\n1,abc\n", "line 3, column 'body' holds 'abc'"),
        ("time,body\n0,1\n1,\n", "line 3, column 'body' holds ''"),
        ("time,body\n0,1\n1,2,3\n", "line 3 has 3 fields"),
        ("time,body\n0,1\n0,2\n", "does not increase at line 3"),
        ("time,body\n0,1\n1,2\n0.5,3\n", "does not increase at line 4"),
        ("time,body\n0,1\n1,2\n2.5,3\n3,4\n", "unevenly sampled"),
        ("time,body\n0,1\n", "1 data row"),
        ("time,body,body\n0,1,2\n1,2,3\n", "appears twice"),
        ("time,,body\n0,1,2\n1,2,3\n", "empty column name"),
        ("time,body\n-1.7e308,1\n1.7e308,2\n", "'time'"),
        ("time,body\n0,1\n1e-320,2\n2e-320,3\n", "'time'"),
    ],
)
def test_bad_recording_names_file_and_problem(tmp_path, text, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        read_recording(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    assert needle in message
    assert message.count(". ") == 0 and message.endswith(".")


@pytest.mark.parametrize(
    ("content", "needle"),
    [(b"\xff\xfe\x00t\x00i", "UTF-8"), (b"time,body\n0,\x001\n", "binary"), (None, "no such file")],
)
def test_unreadable_recording(tmp_path, content, needle):
    path = tmp_path / "bad.csv"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=needle):
        read_recording(path)


def test_folder_is_not_a_recording(tmp_path):
    with pytest.raises(InputError, match="folder"):
        read_recording(tmp_path)


_CSV_ALPHABET = "0123456789.,-+eE \t\n\r#naiftimebodyspd\ufeff"


@st.composite
def _near_valid_csv(draw) -> bytes:
    """A recording CSV that is valid unless one of its times or values is drawn off."""
    n = draw(st.integers(2, 30))
    dt = draw(st.floats(1e-6, 1e3))
    t = np.arange(n) * dt
    k = draw(st.integers(0, n - 1))
    t[k] += draw(st.sampled_from([0.0, 0.0, 0.005, 0.02, -1.0, 1.0])) * dt
    values = draw(st.lists(st.floats(-1e6, 1e6), min_size=n, max_size=n))
    lines = ["# comment", "time,body,speed"]
    lines += [f"{float(ti)!r},{vi!r},10" for ti, vi in zip(t, values, strict=True)]
    if draw(st.booleans()):
        i = draw(st.integers(2, len(lines) - 1))
        lines[i] = draw(st.text(alphabet=_CSV_ALPHABET, max_size=20))
    return ("\n".join(lines) + "\n").encode()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=st.one_of(
        st.binary(max_size=600),
        _near_valid_csv(),
        st.text(alphabet=_CSV_ALPHABET, max_size=300).map(str.encode),
        st.text(alphabet=_CSV_ALPHABET, max_size=300).map(
            lambda s: ("time,body,speed\n" + s).encode()
        ),
        st.lists(
            st.tuples(st.floats(allow_nan=True), st.floats(allow_nan=True), st.floats(-5, 5)),
            max_size=12,
        ).map(
            lambda rows: (
                "time,body,speed\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in rows)
            ).encode()
        ),
    )
)
def test_arbitrary_bytes_give_a_recording_or_an_input_error(tmp_path_factory, data):
    path = tmp_path_factory.getbasetemp() / "fuzz_recording.csv"
    path.write_bytes(data)
    try:
        rec = read_recording(path)
    except InputError as exc:
        assert str(exc).startswith(str(path))
        assert "\n" not in str(exc)
        return
    assert isinstance(rec, Recording)
    assert rec.time_s.size >= 2 and np.all(np.diff(rec.time_s) > 0)
    assert np.isfinite(rec.fs_hz) and rec.fs_hz > 0
    assert all(
        np.all(np.isfinite(v)) and v.shape == rec.time_s.shape for v in rec.channels.values()
    )


# --------------------------------------------------------------------------
# Profile CSV


def _profile() -> Profile:
    t = np.arange(200) / 100.0
    return Profile(t, 10.0 * t, 1e-3 * np.sin(t))


def test_profile_round_trip(tmp_path):
    profile = _profile()
    path = tmp_path / "profile.csv"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_profile(path, profile)
    d, z = read_profile(path)
    assert_allclose(d, profile.distance_m, rtol=5e-10, atol=0)
    assert_allclose(z, profile.elevation_m, rtol=5e-10, atol=0)


def test_profile_csv_opens_with_its_header(tmp_path):
    # method.md section 9: no comment line before the header, so that
    # numpy.genfromtxt(names=True) (and pandas, spreadsheets) read it with their defaults.
    profile = _profile()
    path = tmp_path / "profile.csv"
    with pytest.warns(DeprecationWarning, match="comments"):
        write_profile(path, profile, comments=["estimate"])
    assert path.read_text(encoding="utf-8").splitlines()[0] == "time,distance,elevation"
    table = np.genfromtxt(path, delimiter=",", names=True)
    assert table.dtype.names == ("time", "distance", "elevation")
    assert_allclose(table["time"], profile.time_s, rtol=5e-10, atol=0)
    assert_allclose(table["elevation"], profile.elevation_m, rtol=5e-10, atol=0)


def test_iri_csv_opens_with_its_header(tmp_path):
    x = np.arange(0.0, 300.0, 0.25)
    report = iri(x, 2e-3 * np.sin(2 * np.pi * x / 7.0) + 1e-3 * np.sin(2 * np.pi * x / 23.0))
    path = tmp_path / "iri.csv"
    with pytest.warns(DeprecationWarning, match="source"):
        write_iri(path, report, source="profile.csv")
    assert path.read_text(encoding="utf-8").splitlines()[0] == (
        "start,end,iri,iso8608_class,iso8608_from,gd_n0,ride"
    )
    table = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert_allclose(table["start"], report.start_m, rtol=5e-10, atol=0)
    assert_allclose(table["end"], report.end_m, rtol=5e-10, atol=0)
    assert_allclose(table["iri"], report.iri_m_km, rtol=5e-10, atol=0)
    assert list(table["iso8608_class"]) == list(report.iso_class)
    assert list(table["ride"]) == list(report.ride_category)


def test_profile_as_two_column_text(tmp_path):
    path = tmp_path / "profile.txt"
    path.write_text("# distance elevation\n0 0.001\n0.25\t0.002\n0.5, 0.003\n", encoding="utf-8")
    d, z = read_profile(path)
    assert_allclose(d, [0.0, 0.25, 0.5], rtol=0, atol=0)
    assert_allclose(z, [0.001, 0.002, 0.003], rtol=0, atol=0)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "empty"),
        ("distance,elevation\n", "no data rows"),
        ("distance,height\n0,0\n1,0\n", "'elevation'"),
        ("distance,elevation\n0,0\n1,nan\n", "holds nan"),
        ("0 0\n1 nan\n", "line 2 holds 1 nan"),
        ("0 0\n1\n", "line 2 is not two numbers"),
        ("0 0\n", "1 profile row"),
    ],
)
def test_bad_profile(tmp_path, text, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError, match=needle):
        read_profile(path)


# --------------------------------------------------------------------------
# FRF files


def test_frf_info_is_typed_and_its_file_text_unchanged(tmp_path):
    # FRF.info holds one typed field per record; a record of no field is kept
    # in extra, and the file keeps the records in their order: read and
    # written again, the same text.
    frf = FRFS["modal"]
    info = frf.info
    assert info.speeds_m_s == [20.0, -3.0] and info.n_fft == 4096 and info.verdict is None
    assert dict(info.extra) == {"note": "test"}
    text = frf_to_json(frf)
    assert list(json.loads(text)["info"]) == ["speeds_m_s", "note", "n_fft"]
    path = tmp_path / "a.frf"
    path.write_text(text)
    assert frf_to_json(load_frf(path)) == text
    # Records are read-only; a new one comes last, in a new record.
    with pytest.raises(TypeError):
        info["n_fft"] = 1
    later = info.replace(verdict={"accepted": True})
    assert info.verdict is None and list(later) == ["speeds_m_s", "note", "n_fft", "verdict"]


def test_an_older_files_info_reads_into_the_typed_fields(tmp_path):
    # A file as earlier versions wrote it (its info a free dict) reads into the
    # fields, and its mapping view still answers, with a deprecation warning.
    doc = json.loads(frf_to_json(FRFS["tabulated"]))
    doc["info"] = {
        "verdict": {"accepted": True, "reason": "fits"},
        "halfcar": {"delays_s": [0.01, -0.02]},
        "poles_hz": [1.2, 11.0],
        "written_by": "a newer version",
    }
    path = tmp_path / "old.frf"
    path.write_text(json.dumps(doc, indent=1))
    frf = load_frf(path)
    assert frf.info.verdict["accepted"] and frf.info.poles_hz == [1.2, 11.0]
    assert frf.info.halfcar["delays_s"] == [0.01, -0.02]
    assert frf.info.extra["written_by"] == "a newer version"
    with pytest.warns(DeprecationWarning, match=r"use frf\.info\.verdict"):
        assert frf.info["verdict"]["reason"] == "fits"
    assert json.loads(frf_to_json(frf))["info"] == doc["info"]


@pytest.mark.parametrize("kind", sorted(FRFS))
def test_frf_round_trip_is_bit_exact(tmp_path, kind):
    frf = FRFS[kind]
    path = tmp_path / f"{kind}.frf"
    save_frf(path, frf)
    back = load_frf(path)
    assert type(back.model) is type(frf.model)
    assert back.sensors == frf.sensors
    assert back.method == frf.method
    assert back.wheelbase_m == frf.wheelbase_m
    assert back.band_hz == frf.band_hz
    assert back.noise_std_m_s2 == frf.noise_std_m_s2
    assert back.info == frf.info
    assert np.array_equal(back.quality_freq_hz, frf.quality_freq_hz)
    assert np.array_equal(back.quality, frf.quality)
    original, loaded = _model_arrays(frf.model), _model_arrays(back.model)
    assert original.keys() == loaded.keys()
    for key, value in original.items():
        assert loaded[key].dtype == value.dtype, key
        assert np.array_equal(loaded[key], value), key
    f = np.linspace(0.1, 45.0, 37)
    assert np.array_equal(back.response(f), frf.response(f))


def test_frf_file_is_versioned_json(tmp_path):
    path = tmp_path / "car.frf"
    save_frf(path, FRFS["modal"])
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc["format"] == "roadfrf-frf"
    assert doc["version"] == 1  # a half car's file; a full car's is FRF_VERSION (2)
    assert FRF_VERSION == 2 and "contacts" not in doc


def _saved_doc(tmp_path, kind: str = "tabulated") -> dict:
    path = tmp_path / "good.frf"
    save_frf(path, FRFS[kind])
    return json.loads(path.read_text(encoding="utf-8"))


def test_newer_frf_version_is_refused_by_number(tmp_path):
    doc = _saved_doc(tmp_path)
    doc["version"] = FRF_VERSION + 1
    path = tmp_path / "future.frf"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        load_frf(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    assert f"version {FRF_VERSION + 1}" in message
    assert "newer" in message and "upgrade" in message


def _mutations():
    def drop(key):
        return lambda d: d.pop(key)

    def setter(key, value):
        def apply(d):
            d[key] = value

        return apply

    def model(key, value):
        def apply(d):
            d["model"][key] = value

        return apply

    return {
        "no model": (drop("model"), "corrupt"),
        "no sensors key": (drop("sensors"), "corrupt"),
        "unknown kind": (model("kind", "neural"), "corrupt"),
        "values shape": (
            model("values", {"shape": [2, 2, 3], "real": [0.0], "imag": [0.0]}),
            "corrupt",
        ),
        "sensor count": (setter("sensors", ["body"]), "corrupt"),
        "sensor twice": (setter("sensors", ["body", "body"]), "twice"),
        "no sensors": (setter("sensors", []), "no sensors"),
        "sensor not a string": (setter("sensors", [1, 2]), "corrupt"),
        "zero wheelbase": (setter("wheelbase_m", 0.0), "Wheelbase"),
        "inverted band": (setter("band_hz", [40.0, 1.0]), "band"),
        "negative band": (setter("band_hz", [-1.0, None]), "band"),
        "negative noise": (setter("noise_std_m_s2", {"body": -1.0}), "noise"),
        "version text": (setter("version", "1"), "integer 'version'"),
        "version zero": (setter("version", 0), "version 0"),
        "foreign format": (setter("format", "other-tool"), "not a roadfrf FRF file"),
    }


@pytest.mark.parametrize("case", sorted(_mutations()))
def test_corrupt_frf_is_refused(tmp_path, case):
    mutate, needle = _mutations()[case]
    doc = _saved_doc(tmp_path)
    mutate(doc)
    path = tmp_path / "bad.frf"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        load_frf(path)
    assert str(info.value).startswith(f"{path}: ")
    assert needle in str(info.value)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "hello",
        "[1, 2]",
        '{"format": "roadfrf-frf", "version": 1',
        "time,body\n0,1\n",
        '{"format": "roadfrf-frf", "version": ' + "9" * 5000 + "}",
        "[" * 100_000,
        '{"format": "roadfrf-frf", "version": 1, "wheelbase_m": NaN}',
        '{"format": "roadfrf-frf", "version": 1, "wheelbase_m": 1e999}',
    ],
)
def test_foreign_or_broken_frf_text(tmp_path, text):
    path = tmp_path / "bad.frf"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        load_frf(path)
    assert str(info.value).startswith(f"{path}: ")


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.floats() | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)


def _replace_somewhere(doc, path: list, value):
    """Replace the value found by following ``path`` (indices taken modulo the sizes)."""
    node = doc
    for step in path[:-1]:
        if isinstance(node, dict) and node:
            child = sorted(node)[step % len(node)]
            if not isinstance(node[child], (dict, list)) or not node[child]:
                node[child] = value
                return doc
            node = node[child]
        elif isinstance(node, list) and node:
            i = step % len(node)
            if not isinstance(node[i], (dict, list)) or not node[i]:
                node[i] = value
                return doc
            node = node[i]
    if isinstance(node, dict) and node:
        node[sorted(node)[path[-1] % len(node)]] = value
    elif isinstance(node, list) and node:
        node[path[-1] % len(node)] = value
    return doc


_GOOD_DOCS = {kind: json.loads(frf_to_json(frf)) for kind, frf in FRFS.items()}


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=st.one_of(
        st.binary(max_size=400),
        st.builds(
            lambda kind, path, value: json.dumps(
                _replace_somewhere(json.loads(json.dumps(_GOOD_DOCS[kind])), path, value)
            ).encode(),
            st.sampled_from(sorted(_GOOD_DOCS)),
            st.lists(st.integers(0, 50), min_size=1, max_size=5),
            _JSON,
        ),
    )
)
def test_arbitrary_bytes_give_an_frf_or_an_input_error(tmp_path_factory, data):
    path = tmp_path_factory.getbasetemp() / "fuzz.frf"
    path.write_bytes(data)
    try:
        frf = load_frf(path)
    except InputError as exc:
        assert str(exc).startswith(str(path))
        assert "\n" not in str(exc)
        return
    assert isinstance(frf, FRF)
    H = frf.response(np.array([1.0]))
    assert H.shape == (len(frf.sensors), 2, 1) and np.all(np.isfinite(H))


def test_frf_with_nan_is_not_saved(tmp_path):
    frf = FRFS["tabulated"]
    bad = FRF(
        sensors=frf.sensors,
        wheelbase_m=frf.wheelbase_m,
        method="direct",
        band_hz=frf.band_hz,
        model=frf.model,
        quality_freq_hz=frf.quality_freq_hz,
        quality=np.full(frf.quality.size, np.nan),
    )
    path = tmp_path / "car.frf"
    path.write_text("old", encoding="utf-8")
    with pytest.raises(RoadFRFError, match="cannot be saved"):
        save_frf(path, bad)
    assert path.read_text(encoding="utf-8") == "old"
    assert sorted(os.listdir(tmp_path)) == ["car.frf"]


# --------------------------------------------------------------------------
# UFF export


def test_uff_export_reads_back_with_pyuff(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    frf = FRFS["modal"]
    f = np.linspace(0.0, 40.0, 81)
    path = tmp_path / "car.uff"
    export_uff(path, frf, f)
    sets = pyuff.UFF(str(path)).read_sets()
    sets = sets if isinstance(sets, list) else [sets]
    H = frf.response(f)
    assert len(sets) == len(frf.sensors) * 2
    assert all(s["type"] == 58 and s["func_type"] == 4 for s in sets)
    for s in sets:
        i, c = s["rsp_node"] - 1, s["ref_node"] - 1
        assert_allclose(s["x"], f, rtol=1e-7, atol=1e-12)
        # Single precision: a relative error of 2^-24 of each value, so 1e-6 of the largest.
        assert_allclose(s["data"], H[i, c], rtol=1e-6, atol=1e-6 * np.abs(H[i, c]).max())
    assert sorted(os.listdir(tmp_path)) == ["car.uff"]


# --------------------------------------------------------------------------
# Atomic writes


def test_atomic_write_replaces_complete_file(tmp_path):
    path = tmp_path / "out.csv"
    path.write_text("old\n", encoding="utf-8")
    with atomic_write(path) as fh:
        fh.write("new\n")
        assert path.read_text(encoding="utf-8") == "old\n"  # not yet replaced
    assert path.read_text(encoding="utf-8") == "new\n"
    assert sorted(os.listdir(tmp_path)) == ["out.csv"]


@pytest.mark.parametrize("error", [KeyboardInterrupt, OSError, ValueError])
@pytest.mark.parametrize("existing", [True, False])
def test_interrupted_write_leaves_old_file_and_no_temporary(tmp_path, error, existing):
    path = tmp_path / "out.csv"
    if existing:
        path.write_text("old\n", encoding="utf-8")
    with pytest.raises(error):
        with atomic_write(path) as fh:
            fh.write("half of the new con")
            raise error("interrupted")
    assert sorted(os.listdir(tmp_path)) == (["out.csv"] if existing else [])
    if existing:
        assert path.read_text(encoding="utf-8") == "old\n"


@pytest.mark.parametrize("step", ["fsync", "replace"])
def test_failure_while_committing_leaves_old_file(tmp_path, monkeypatch, step):
    """A crash inside atomic_write itself (fsync, the rename) keeps the old file."""
    import roadfrf.io.atomic as rio

    path = tmp_path / "profile.csv"
    path.write_text("old\n", encoding="utf-8")

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(rio.os, step, fail)
    t = np.arange(10.0)
    with pytest.raises(KeyboardInterrupt):
        write_profile(path, Profile(t, t, t))
    monkeypatch.undo()
    assert path.read_text(encoding="utf-8") == "old\n"
    assert sorted(os.listdir(tmp_path)) == ["profile.csv"]


def test_write_table_refuses_non_finite_results(tmp_path):
    path = tmp_path / "out.csv"
    with pytest.raises(RoadFRFError, match="'b'"):
        write_table(path, {"a": [1.0, 2.0], "b": [1.0, np.nan]})
    assert not path.exists()
    assert os.listdir(tmp_path) == []


def test_write_into_missing_folder_or_onto_folder(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        write_table(tmp_path / "missing" / "out.csv", {"a": [1.0]})
    (tmp_path / "sub").mkdir()
    with pytest.raises(InputError, match="is a folder"):
        write_table(tmp_path / "sub", {"a": [1.0]})
    assert os.listdir(tmp_path / "sub") == []
