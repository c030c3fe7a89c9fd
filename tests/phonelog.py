"""Phone-like raw logs of a simulated drive, for the tests of ``roadfrf import``.

The paper's half car (method.md section 2) drives an ISO 8608 road at a
speed that changes smoothly (and stops, if asked); its body acceleration is
simulated by roadfrf's own simulator at 400 Hz (first-order hold, from
rest). A phone fixed in the car, tilted, samples the specific force in its
own axes: ``f = (dv/dt, v^2 / R_curve, g + a_body)`` in the car's frame
(forward, left, up), rotated into the phone's, with white noise, at 100 Hz
with jittered sampling instants and time stamps in whole milliseconds, a
few dropped samples and two samples out of order. A GPS receiver gives 1 Hz
fixes with 3 m of noise in each horizontal coordinate, and a Doppler speed
with 0.1 m/s of noise, on the same clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from roadfrf.model.roads import iso8608_road, level_ends
from roadfrf.model.vehicle import HalfCar, PhoneCar
from roadfrf.simulation.response import simulate_response

G = 9.80665
FS_SIM_HZ = 400.0
#: Time of the first phone sample, in ms since 1970 (2024-05-04 10:00:00 UTC).
EPOCH_MS = 1_714_816_800_000
START = (48.137, 11.575)  # lat, lon (degrees)


@dataclass
class PhoneDrive:
    """The truth of a simulated drive and the phone's raw samples of it."""

    time_s: np.ndarray  # simulation grid (s)
    speed_m_s: np.ndarray
    travel_m: np.ndarray  # rear wheel's distance (m)
    body_m_s2: np.ndarray  # clean vertical body acceleration (m/s^2)
    road_m: np.ndarray  # road under the rear wheel (m)
    phone_t_ms: np.ndarray  # time stamps as written (ms since EPOCH_MS's epoch), file order
    phone_true_s: np.ndarray  # the instants they were sampled at (s since the drive's start)
    specific_force: np.ndarray  # (3, n) in the phone's axes, m/s^2, with gravity and noise
    gravity_phone: np.ndarray  # (3,) gravity's reading in the phone's axes (m/s^2)
    gps_t_ms: np.ndarray
    gps_lat: np.ndarray
    gps_lon: np.ndarray
    gps_speed_m_s: np.ndarray
    rotation: Rotation
    gyro_rad_s: np.ndarray  # (3, n) the phone's angular rate in its own axes, file order
    pitch_rate_rad_s: np.ndarray | None = None  # the body's pitch rate (PhoneCar), sim grid


def _ramp(t, t0, t1, v0, v1):
    """Speed easing from v0 at t0 to v1 at t1 (raised cosine)."""
    x = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return v0 + (v1 - v0) * 0.5 * (1 - np.cos(np.pi * x))


def speed_profile(t: np.ndarray, plan) -> np.ndarray:
    """Speed from a plan of (duration_s, end_speed_m_s) phases, eased between."""
    v = np.full(t.shape, float(plan[0][1]) if plan[0][0] == 0 else 0.0)
    start, v_start = 0.0, v[0]
    for duration, v_end in plan:
        if duration == 0:
            continue
        inside = t >= start
        v[inside] = _ramp(t[inside], start, start + duration, v_start, v_end)
        start, v_start = start + duration, v_end
    return v


#: Two stops: away from rest, cruise, stop for 15 s, twice, then on and stop.
STOPS_PLAN = [(8, 12), (45, 12), (8, 0), (15, 0), (7, 10), (45, 11), (7, 0), (15, 0),
              (8, 13), (45, 13), (8, 0)]  # fmt: skip
#: Moving throughout, as on an open road: 11 to 12.5 m/s, no stop.
MOVING_PLAN = [(0, 11), (60, 12.5), (60, 11.5), (40, 12)]
#: Moving throughout, in traffic: 11 to 13 m/s and back within 50 s.
TRAFFIC_PLAN = [(0, 11), (50, 13), (50, 11), (50, 12)]


def simulate_phone_drive(
    plan=MOVING_PLAN,
    *,
    seed: int = 5,
    road_class: str = "C",
    noise: float = 0.05,
    tilt_deg=(25.0, -40.0, 70.0),
    fs_phone_hz: float = 100.0,
    jitter_ms: float = 1.0,
    gps_noise_m: float = 3.0,
    curve_radius_m: float = 600.0,
    dropouts: int = 3,
    turn_deg_s: float = 0.0,
    car=None,
    gyro_bias_rad_s=(0.0, 0.0, 0.0),
    moved=None,
) -> PhoneDrive:
    """Simulate the drive and the phone's samples of it.

    ``turn_deg_s``: the phone turns in its holder at this rate about a fixed
    axis of its own, swinging back and forth (a sine of 6 s period), so
    that gravity's low-pass lags its true direction; its gyroscope reads
    that rate plus the car's yaw along the curve, in the phone's axes.
    ``car``: the paper's half car by default; a
    :class:`~roadfrf.model.vehicle.PhoneCar` also pitches, and its gyroscope
    reads the body's pitch rate about the car's left axis (nose down
    positive), plus ``gyro_bias_rad_s`` in the phone's axes.
    ``moved``: ``(time_s, handling_s, tilt_deg)``, the phone picked up at
    ``time_s`` and put back ``handling_s`` later at the tilt ``tilt_deg``;
    in between it turns from one tilt to the other, shaken by the hand
    (1.5 m/s^2 of specific force in each axis).
    """
    rng = np.random.default_rng(seed)
    car = HalfCar.paper() if car is None else car
    pitching = isinstance(car, PhoneCar)
    L = car.wheelbase_m
    duration = sum(d for d, _ in plan)
    t = np.arange(int(duration * FS_SIM_HZ) + 1) / FS_SIM_HZ
    v = speed_profile(t, plan)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    length = s[-1]
    # The paper's doubled PSD (Eq. 31): the roads these logs were measured on.
    road = iso8608_road(
        road_class, road_length_m=length + L + 20.0, seed=rng, psd_convention="paper"
    )
    spacing = 0.05
    grid = np.arange(int(np.ceil((length + L + 10) / spacing)) + 1) * spacing
    # as roadfrf's simulate_drive: level where the car starts and ends, ramps of 10 m
    x_rear = s
    level = road.sample(0.0, spacing, grid.size) * level_ends(grid, length, L, 10.0)
    spline = CubicSpline(grid, level)
    contacts = spline(np.vstack([x_rear, x_rear + L]))
    rates = spline(np.vstack([x_rear, x_rear + L]), 1) * v
    response = simulate_response(
        car.matrices(),
        contacts,
        FS_SIM_HZ,
        sensors=["body", "pitch_rate"] if pitching else ["body"],
        road_rate_m_s=rates,
    )
    body = response[0]

    # the phone: jittered sampling instants, a few dropouts, ms stamps, two swapped rows
    n = int(duration * fs_phone_hz)
    tau = np.arange(n) / fs_phone_hz + rng.normal(0, jitter_ms * 1e-3 / 2, n)
    tau = np.sort(np.clip(tau, 0, duration))
    keep = np.ones(n, bool)
    for start in rng.integers(int(0.1 * n), int(0.9 * n), dropouts):
        keep[start : start + int(rng.integers(5, 30))] = False  # 50 to 300 ms missing
    tau = tau[keep]
    accel = np.gradient(v, t)
    a_body = CubicSpline(t, body)(tau)
    v_tau = np.interp(tau, t, v)
    f_car = np.vstack([np.interp(tau, t, accel), v_tau**2 / curve_radius_m, G + a_body])
    rot = Rotation.from_euler("xyz", tilt_deg, degrees=True)
    axis = np.array([0.6, 0.8, 0.0])
    period_s = 6.0
    # phone -> car: rot * R(axis, angle(t)), angle = A sin(2 pi t / P), rate = turn_deg_s peak
    amplitude = np.radians(turn_deg_s) * period_s / (2 * np.pi)
    angle = amplitude * np.sin(2 * np.pi * tau / period_s)
    rate = np.radians(turn_deg_s) * np.cos(2 * np.pi * tau / period_s)
    held = np.zeros(tau.size, bool)
    if moved is None:
        mount = rot
    else:
        from scipy.spatial.transform import Slerp

        t_move, handling_s, tilt_after = moved
        ends = Rotation.concatenate([rot, Rotation.from_euler("xyz", tilt_after, degrees=True)])
        share = np.clip((tau - t_move) / handling_s, 0.0, 1.0)
        mount = Slerp([0.0, 1.0], ends)(share)
        held = (share > 0) & (share < 1)
    phone = mount * Rotation.from_rotvec(angle[:, None] * axis)
    f_phone = phone.inv().apply(f_car.T).T
    f_phone[:, held] += 1.5 * rng.standard_normal((3, int(held.sum())))  # the hand
    f_phone += noise * np.std(body) * rng.standard_normal(f_phone.shape)
    yaw = np.zeros((tau.size, 3))
    yaw[:, 2] = v_tau / curve_radius_m  # the car turning along the curve, in its frame
    if pitching:  # about the car's left axis, nose down positive
        yaw[:, 1] = CubicSpline(t, response[1])(tau)
    gyro = (rate[:, None] * axis + phone.inv().apply(yaw)).T
    gyro += 0.002 * rng.standard_normal(gyro.shape)  # rad/s of sensor noise
    if pitching:
        gyro += np.asarray(gyro_bias_rad_s, dtype=float)[:, None]
    stamps = np.round(tau * 1000.0)
    i = len(stamps) // 3
    order = np.arange(len(stamps))
    order[[i, i + 1]] = order[[i + 1, i]]
    order[[2 * i, 2 * i + 2]] = order[[2 * i + 2, 2 * i]]

    # GPS: 1 Hz fixes along a gentle curve, 3 m noise per coordinate, Doppler speed
    t_gps = np.arange(0.0, duration + 1e-9, 1.0)
    s_gps = np.interp(t_gps, t, s)
    heading = np.radians(60.0) + s_gps / curve_radius_m
    ds = np.diff(s_gps, prepend=0.0)
    east = np.cumsum(ds * np.sin(heading))
    north = np.cumsum(ds * np.cos(heading))
    east += rng.normal(0, gps_noise_m, east.shape)
    north += rng.normal(0, gps_noise_m, north.shape)
    pyproj = pytest.importorskip("pyproj", reason="a GPS track needs pyproj (the field extra)")
    geod = pyproj.Geod(ellps="WGS84")
    lon, lat, _ = geod.fwd(
        np.full(t_gps.size, START[1]),
        np.full(t_gps.size, START[0]),
        np.degrees(np.arctan2(east, north)),
        np.hypot(east, north),
    )
    gps_speed = np.maximum(np.interp(t_gps, t, v) + rng.normal(0, 0.1, t_gps.size), 0.0)
    return PhoneDrive(
        time_s=t,
        speed_m_s=v,
        travel_m=s,
        body_m_s2=body,
        road_m=contacts[0],
        phone_t_ms=EPOCH_MS + stamps[order],
        phone_true_s=tau[order],
        specific_force=f_phone[:, order],
        gravity_phone=rot.inv().apply([0.0, 0.0, G]),
        gps_t_ms=EPOCH_MS + t_gps * 1000.0,
        gps_lat=np.asarray(lat),
        gps_lon=np.asarray(lon),
        gps_speed_m_s=gps_speed,
        rotation=rot,
        gyro_rad_s=gyro[:, order],
        pitch_rate_rad_s=response[1] if pitching else None,
    )


def write_accel(
    path,
    drive: PhoneDrive,
    *,
    units: str = "g",
    gravity: bool = True,
    sep: str = ",",
    header=("timestamp", "x", "y", "z"),
    time: str = "ms",
    decimal_comma: bool = False,
    gyro: str | None = None,
    gyro_unit_in_header: bool = True,
) -> None:
    """Write the phone's samples as a raw log: time, x, y, z (and gyro_x, ... in ``gyro`` units).

    ``units``: "g" or "m/s2" for all three axes, or a tuple of one per axis.
    """
    f = drive.specific_force.copy()
    if not gravity:
        f -= drive.gravity_phone[:, None]
    per_axis = (units,) * 3 if isinstance(units, str) else tuple(units)  # or one per axis
    f /= np.where(np.array(per_axis) == "g", G, 1.0)[:, None]
    ms = drive.phone_t_ms
    if time == "ms":
        stamps = [f"{x:.0f}" for x in ms]
    elif time == "ms_relative":
        stamps = [f"{x - EPOCH_MS:.0f}" for x in ms]
    elif time == "s":
        stamps = [f"{x / 1000:.3f}" for x in ms]
    elif time == "s_relative":
        stamps = [f"{(x - EPOCH_MS) / 1000:.3f}" for x in ms]
    elif time == "ns":
        stamps = [f"{int(x) * 1_000_000}" for x in ms]
    elif time == "iso":
        stamps = [_iso(x) for x in ms]
    else:
        raise ValueError(time)
    header = list(header)
    if gyro is not None:
        header += [f"gyro_{a}" + (f" ({gyro})" if gyro_unit_in_header else "") for a in "xyz"]
        w = drive.gyro_rad_s * (180.0 / np.pi if gyro == "deg/s" else 1.0)
        f = np.vstack([f, w])
    lines = [sep.join(header)]
    for k, stamp in enumerate(stamps):
        values = [f"{f[c, k]:.6f}" for c in range(f.shape[0])]
        if decimal_comma:
            values = [x.replace(".", ",") for x in values]
        lines.append(sep.join([stamp, *values]))
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")


def write_gyro(path, drive: PhoneDrive) -> None:
    """Write the gyroscope as phyphox does, its own file: ``"Time (s)","X (rad/s)",...``."""
    lines = ['"Time (s)","X (rad/s)","Y (rad/s)","Z (rad/s)"']
    for ms, w in zip(drive.phone_t_ms, drive.gyro_rad_s.T, strict=True):
        lines.append(",".join([f"{(ms - EPOCH_MS) / 1000:.3f}", *(f"{x:.6e}" for x in w)]))
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")


def _iso(ms: float) -> str:
    when = datetime.fromtimestamp(ms / 1000.0, tz=timezone.utc)
    return when.strftime("%Y-%m-%dT%H:%M:%S.") + f"{int(round(ms)) % 1000:03d}Z"


def write_gps_csv(
    path, drive: PhoneDrive, *, speed: str | None = "m/s", time: str = "ms", header=None
) -> None:
    """Write the GPS fixes: time, lat, lon and, if asked, the Doppler speed."""
    names = list(header or ("time", "latitude", "longitude"))[:3]
    cols = [drive.gps_t_ms, drive.gps_lat, drive.gps_lon]
    if time == "ms_relative":
        cols[0] = drive.gps_t_ms - EPOCH_MS
    elif time == "s_relative":
        cols[0] = (drive.gps_t_ms - EPOCH_MS) / 1000.0
    if speed is not None:
        names.append("speed" if header is None else header[3])
        cols.append(drive.gps_speed_m_s * (3.6 if speed == "km/h" else 1.0))
    lines = [",".join(names)]
    for row in zip(*cols, strict=True):
        lines.append(",".join([f"{row[0]:.3f}", f"{row[1]:.8f}", f"{row[2]:.8f}"]
                              + [f"{x:.3f}" for x in row[3:]]))  # fmt: skip
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")


def write_gpx(path, drive: PhoneDrive) -> None:
    """Write the GPS fixes as a GPX 1.1 track (times in UTC, no speed)."""
    points = "\n".join(
        f'<trkpt lat="{la:.8f}" lon="{lo:.8f}"><time>{_iso(ms)}</time></trkpt>'
        for ms, la, lo in zip(drive.gps_t_ms, drive.gps_lat, drive.gps_lon, strict=True)
    )
    text = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<gpx version="1.1" creator="roadfrf tests" xmlns="http://www.topografix.com/GPX/1/1">\n'
        f"<trk><name>drive</name><trkseg>\n{points}\n</trkseg></trk>\n</gpx>\n"
    )
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
