"""The work of one drive of a survey: estimate, split by the road, put on it, rate per segment.

:func:`reference_drive` makes the road's reference line (a centreline, or
the survey's first drive's own track up to where it turns back,
:func:`~roadfrf.survey.lanes.first_leg`) and its lanes, and does the first
drive's work; :func:`survey_drive` does any other drive's, given that
reference. A drive is cut into the parts that follow the line one way or
the other (:func:`~roadfrf.survey.split.split_drive`), each a pass of its
lane; the rest is left out with its reason, and a drive that cannot be used
(no positions, no part on the road, an estimate that fails) is returned as
skipped with the reason, not raised, so a survey goes on without it. Each
is a pure function of its arguments (files read, numbers returned), so it
gives the same bits whichever process or machine runs it; what it returns
is small (a row of segment IRIs and a profile at 0.25 m per pass), so a
survey holds no more than that per drive.

A full car's FRF (:func:`roadfrf.estimation.tracks.is_full_car`) gives a
two-track profile, a left and a right wheel path. Such a pass is aligned
on the mean of the two paths (the road under the middle of the rear axle,
what a half car's one track stands for), and its repeatability is that
mean's too; but it is rated per path: each path, trimmed like the mean,
is put on the grid with the same alignment and rated on its own, and the
pass's IRI per segment is their mean, the Mean Roughness Index
``MRI = (IRI_left + IRI_right) / 2`` (ASTM E1926), its ``Gd(n0)`` the mean
of the paths' (as :func:`roadfrf.assessment.iri_paths.iri_wheel_paths`
does). The IRI of the mean profile would be neither path's IRI nor the MRI:
the golden car is linear, so its response to the mean of the paths is the
mean of its responses to each, whose rectified value is at most the mean of
theirs; that IRI falls short of the MRI by what the two paths do not share.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from .aggregate import iri_filtered, pass_segment_iri, segment_edges
from .align import GRID_STEP_M, REFINE_ROUNDS, Alignment, band_pass, on_grid, refine_by_profile
from .geometry import LocalPlane, reference_from_centreline, reference_from_pass
from .lanes import Lane, Reference, lanes_of, track_roads
from .split import MAX_SCALE_ERROR, MIN_PART_M, LeftOut, split_drive

__all__ = [
    "MAX_OFFSET_M",
    "MAX_SCALE_ERROR",
    "DriveJob",
    "DriveResult",
    "PassResult",
    "Reference",
    "drive_name",
    "reference_drive",
    "survey_drive",
    "trusted_elevation",
]

#: Farthest a position may lie from the reference line to count as on the road (m).
MAX_OFFSET_M = 30.0


@dataclass(frozen=True)
class DriveJob:
    """One drive of a survey: its place in the list, its recording and its car's FRF.

    Attributes
    ----------
    index : int
        Position in the survey's list of drives.
    drive : str
        Recording CSV with ``lat`` and ``lon``.
    frf : str
        FRF file of the car that drove it.
    name : str
        Its name in the outputs, unique in the survey
        (:func:`roadfrf.survey.core.drive_labels`); its file name when empty.
    force : bool
        Its FRF's verdict refused it and the survey uses it anyway, as said
        once for the survey (:func:`roadfrf.survey.frfs.check_frfs`).
    """

    index: int
    drive: str
    frf: str
    name: str = ""
    force: bool = False


@dataclass(frozen=True, eq=False)
class PassResult:
    """One pass on the reference line.

    Attributes
    ----------
    index : int
        The drive's place in the survey.
    drive : str
        Its file.
    frf : str
        Its FRF file.
    name : str
        Its name in the outputs, unique in the survey: the drive's, or
        with ``#k`` the drive's ``k``-th part when it has several.
    alignment : Alignment
        Its distance mapped to chainage.
    start_m, end_m : float
        Chainage covered (m).
    iri_m_km : ndarray, shape (n_segment,)
        IRI per segment row of the survey (m/km), NaN where not covered
        whole and outside the pass's lane: the IRI of a one-track pass's
        profile, the MRI ``(IRI_left + IRI_right) / 2`` of a full car's pass.
    gd_n0_m3 : ndarray, shape (n_segment,)
        Fitted ``Gd(n0)`` per segment (m^3); of a full car's pass, the
        mean of its two paths'.
    filtered : (int, ndarray)
        IRI-filtered profile at 0.25 m (:func:`roadfrf.survey.aggregate.iri_filtered`),
        of a full car's pass that of the mean of its paths.
    warnings : tuple of str
        What the user should know, one sentence each.
    estimate_s, total_s : float
        Seconds spent estimating the profile, and on the whole drive (never
        written to an output: they differ from run to run).
    paths_iri_m_km : dict of str to ndarray, or None
        A full car's pass: the IRI per segment of each wheel path, keys
        ``"left"`` and ``"right"`` (m/km, shape (n_segment,), NaN where the
        path does not cover the segment whole); ``None`` for one track.
    road : str
        The road it drives.
    direction : str
        ``"forward"`` along the road's line as drawn, ``"backward"`` against it.
    part : int
        Which part of its drive it is (1 for the first).
    distance_m : (float, float)
        The stretch of the drive's distance it is (m).
    """

    index: int
    drive: str
    frf: str
    name: str
    alignment: Alignment
    start_m: float
    end_m: float
    iri_m_km: np.ndarray
    gd_n0_m3: np.ndarray
    filtered: tuple
    warnings: tuple = ()
    estimate_s: float = 0.0
    total_s: float = 0.0
    paths_iri_m_km: dict | None = None
    road: str = ""
    direction: str = "forward"
    part: int = 1
    distance_m: tuple = (0.0, 0.0)


@dataclass(frozen=True, eq=False)
class DriveResult:
    """What one drive gave a survey: its passes, what was left out, or why it was skipped.

    Attributes
    ----------
    index : int
        The drive's place in the survey.
    name : str
        Its name in the outputs.
    drive : str
        Its file.
    frf : str
        Its FRF file.
    passes : tuple of PassResult
        Its parts that follow a road, in the order driven.
    left_out : tuple of LeftOut
        Its stretches in no pass, with their reasons.
    skipped : str
        Why the whole drive could not be used; empty when it was.
    warnings : tuple of str
        What the user should know, one sentence each.
    lane_grids : dict
        For each lane without a reference pass yet, the first of the
        drive's passes in it as a reference: ``(first, band_passed)``.
    """

    index: int
    name: str
    drive: str = ""
    frf: str = ""
    passes: tuple = ()
    left_out: tuple = ()
    skipped: str = ""
    warnings: tuple = ()
    lane_grids: dict = field(default_factory=dict)


def _estimated(job: DriveJob):
    """The drive's recording and estimated profile, and the seconds the estimate took."""
    from ..calibration.verdict import RefusedFRFWarning
    from ..estimation.pipeline import estimate
    from ..io.frffile import load_frf
    from ..io.tables import read_recording

    rec = read_recording(job.drive)
    if rec.lat_deg is None or rec.lon_deg is None:
        raise InputError(
            f"{job.drive}: no 'lat' and 'lon' columns; a survey needs each drive's positions "
            "(roadfrf import --gps adds them).",
            parameter="drives",
        )
    ok = np.isfinite(rec.lat_deg) & np.isfinite(rec.lon_deg)
    if ok.sum() < 2:
        raise InputError(
            f"{job.drive}: its 'lat' and 'lon' columns hold fewer than two positions.",
            parameter="drives",
        )
    frf = load_frf(job.frf)
    t0 = time.perf_counter()
    if job.force:  # said once for the survey, not once per drive
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RefusedFRFWarning)
            profile = estimate(rec, frf, force=True)
    else:
        profile = estimate(rec, frf)
    elapsed = time.perf_counter() - t0
    # Each track (a full car's wheel paths) trimmed alike.
    trusted = np.stack([trusted_elevation(profile.time_s, z) for z in profile.tracks_m])
    return rec, replace(profile, tracks_m=trusted), elapsed


def trusted_elevation(time_s, elevation_m) -> np.ndarray:
    """The profile less :data:`~roadfrf.estimation.ends.EDGE_TAPER_S` at each stretch's ends.

    An estimate tapers a record's channels where it starts or ends in
    motion, and a drive with stops is estimated stretch by stretch, each
    tapered likewise; there the profile is damped, and its IRI too low.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Sample times (s).
    elevation_m : ndarray, shape (n,)
        The estimated profile (m), NaN where the car stood.

    Returns
    -------
    ndarray, shape (n,)
        The same, NaN within the taper of each stretch's ends.
    """
    from ..estimation.ends import EDGE_TAPER_S

    t = np.asarray(time_s, dtype=float)
    y = np.array(elevation_m, dtype=float)
    known = np.concatenate([[False], np.isfinite(y), [False]])
    edges = np.flatnonzero(np.diff(known.astype(np.int8)))
    for lo, hi in zip(edges[::2], edges[1::2], strict=True):  # stretches between stops
        inside = slice(lo, hi)
        tapered = (t[inside] < t[lo] + EDGE_TAPER_S) | (t[inside] > t[hi - 1] - EDGE_TAPER_S)
        y[inside][tapered] = np.nan
    return y


def _rated_paths(profile, alignment, lane: Lane) -> tuple:
    """A two-track pass's MRI and mean ``Gd(n0)`` per segment, and each path's IRI."""
    rated = {}
    for side, elevation in (("left", profile.left_m), ("right", profile.right_m)):
        first, grid = on_grid(profile.distance_m, elevation, alignment)
        rated[side] = pass_segment_iri(first, grid, lane.edges_m)
    paths = {side: iri for side, (iri, _) in rated.items()}
    mri = 0.5 * (paths["left"] + paths["right"])
    gd = 0.5 * (rated["left"][1] + rated["right"][1])
    return mri, gd, paths


def _in_rows(values, lane: Lane, n_rows: int) -> np.ndarray:
    """A lane's per-segment values in its own order placed in the survey's rows."""
    out = np.full(n_rows, np.nan)
    out[lane.rows] = lane.as_drawn(np.asarray(values, dtype=float))
    return out


def _rated(job, alignment, profile, lane, reference, warnings, timing) -> tuple:
    """The pass of one part: on the grid, rated per segment, its IRI-filtered profile."""
    first, grid = on_grid(profile.distance_m, profile.elevation_m, alignment)
    paths = None
    if profile.is_two_track:
        iri, gd, paths = _rated_paths(profile, alignment, lane)
        paths = {side: _in_rows(v, lane, reference.n_rows) for side, v in paths.items()}
    else:
        iri, gd = pass_segment_iri(first, grid, lane.edges_m)
    estimate_s, t_start = timing
    result = PassResult(
        index=job.index,
        drive=job.drive,
        frf=job.frf,
        name=job.name or drive_name(job.drive),
        alignment=alignment,
        start_m=first * GRID_STEP_M,
        end_m=(first + grid.size - 1) * GRID_STEP_M,
        iri_m_km=_in_rows(iri, lane, reference.n_rows),
        gd_n0_m3=_in_rows(gd, lane, reference.n_rows),
        filtered=iri_filtered(first, grid),
        warnings=tuple(warnings),
        estimate_s=estimate_s,
        total_s=time.perf_counter() - t_start,
        paths_iri_m_km=paths,
        road=lane.road,
        direction=lane.direction,
        distance_m=(float(profile.distance_m[0]), float(profile.distance_m[-1])),
    )
    return result, first, grid


def _refined(alignment: Alignment, correction) -> Alignment:
    """``c' = c + alpha + beta c`` with ``c = a + b d``: ``a' = alpha + (1 + beta) a``."""
    alpha, beta, windows, rho = correction
    return replace(
        alignment,
        offset_m=alpha + (1.0 + beta) * alignment.offset_m,
        scale=(1.0 + beta) * alignment.scale,
        refined=True,
        windows=windows,
        correlation=rho,
    )


def _refine(gps: Alignment, profile, lane: Lane) -> Alignment:
    """The part's alignment refined against its lane's reference pass, round by round."""
    alignment = gps
    for k, (band, max_lag_m) in enumerate(REFINE_ROUNDS):  # coarse, then fine
        first, grid = on_grid(profile.distance_m, profile.elevation_m, alignment)
        correction = refine_by_profile(
            first, band_pass(grid, band), lane.first, lane.band_passed[k], max_lag_m=max_lag_m
        )
        if correction is None:
            break
        alignment = _refined(alignment, correction)
    mid_d = 0.5 * (profile.distance_m[0] + profile.distance_m[-1])
    return replace(alignment, shift_m=float(alignment.chainage(mid_d) - gps.chainage(mid_d)))


def _part_profile(profile, start: int, stop: int):
    """The profile's samples ``start:stop`` (every per-sample array of it)."""
    n = profile.time_s.size
    cut = {"tracks_m": profile.tracks_m[:, start:stop]}
    for name in ("time_s", "distance_m", "lat_deg", "lon_deg"):
        value = getattr(profile, name, None)
        if isinstance(value, np.ndarray) and value.shape[:1] == (n,):
            cut[name] = value[start:stop]
    return replace(profile, posterior=None, **cut)


def _drive_parts(job, rec, profile, timing, reference: Reference, *, own_line: bool):
    """Split a drive by every road, put each part on its lane, rate it (a DriveResult)."""
    warnings = [f"{job.name or drive_name(job.drive)}: {w}" for w in profile.diagnostics.warnings]
    found, left_out, refused = [], [], []
    plane = reference.line.plane  # every road's
    x, y = plane.to_xy(rec.lat_deg, rec.lon_deg)
    finite = np.isfinite(x) & np.isfinite(y)  # a sample without a fix has no position
    names = list(reference.roads)
    if len(names) > 1:  # a network: the roads the drive comes near (an STRtree)
        from .network import RoadIndex

        names = [names[k] for k in RoadIndex(reference.roads).near(x, y, MAX_OFFSET_M)]
    for road in names:
        line = reference.roads[road]
        chainage = np.full(x.shape, np.nan)
        offset = np.full(x.shape, np.inf)
        chainage[finite], offset[finite] = line.project(x[finite], y[finite])
        parts, left, why = split_drive(
            profile.distance_m, chainage, offset, line, max_offset_m=MAX_OFFSET_M
        )
        found += [(road, part) for part in parts]
        left_out += left
        refused += why
    name = job.name or drive_name(job.drive)
    if not names:
        left_out = [LeftOut(float(profile.distance_m[0]), float(profile.distance_m[-1]),
                            "off the reference line")]  # fmt: skip
    if not found:
        reasons = sorted({x.reason for x in left_out}) + refused
        return DriveResult(
            index=job.index,
            name=name,
            drive=job.drive,
            frf=job.frf,
            skipped=f"{job.drive}: no part of it follows a reference line within "
            f"{MAX_OFFSET_M:g} m one way for {MIN_PART_M:g} m or more ({'; '.join(reasons)})",
        )
    if len(names) > 1:  # near a junction two roads' parts may share samples
        from .network import between_parts, untangled

        found, _ = untangled(found, profile.distance_m, MIN_PART_M)
        left_out = between_parts(found, left_out, profile.distance_m)
    found.sort(key=lambda rp: rp[1].start)
    passes, grids = [], {}
    for k, (road, part) in enumerate(found):
        lane = reference.lane(road, part.direction)
        piece = _part_profile(profile, part.start, part.stop)
        alignment = part.alignment
        notes = []
        if own_line and k == 0 and part.direction == "forward" and part.start == 0:
            alignment = Alignment(offset_m=0.0, scale=1.0, position_rms_m=float("nan"))
        elif lane.band_passed is not None and lane.source != name:
            alignment = _refine(alignment, piece, lane)
            if not alignment.refined:
                notes.append(
                    f"{name}: its profile matched the reference pass {lane.source} nowhere; "
                    "it is placed by its positions alone, with their error along the road."
                )
        result, first, grid = _rated(
            job, alignment, piece, lane, reference, [*warnings, *notes], timing
        )
        warnings = []  # the drive's own warnings once, with its first pass
        passes.append(replace(result, part=k + 1))
        if lane.band_passed is None and lane.key not in grids:
            grids[lane.key] = (first, tuple(band_pass(grid, band) for band, _ in REFINE_ROUNDS))
    if len(passes) > 1:
        passes = [replace(p, name=f"{name}#{p.part}") for p in passes]
    left = tuple(left_out) + tuple(refused)
    return DriveResult(
        index=job.index,
        name=name,
        drive=job.drive,
        frf=job.frf,
        passes=tuple(passes),
        left_out=left,
        lane_grids=grids,
    )


def reference_drive(job: DriveJob, *, segment_m: float, centreline=None, road: str = ""):
    """The reference lines and lanes, and the first drive's work on them.

    Without a centreline the line is the drive's own smoothed track up to
    where it first turns back (:func:`~roadfrf.survey.lanes.first_leg`),
    its chainage the drive's distance, so the drive's first part lies on it
    exactly; each later stretch of the track that goes where that line does
    not is a road of its own, named ``NAME 2``, ``NAME 3``, ...
    (:func:`~roadfrf.survey.lanes.track_roads`); with one, the line is the
    centreline and the drive is put on it by its positions. Each of the
    drive's parts becomes its lane's reference pass.

    Parameters
    ----------
    job : DriveJob
        The first drive.
    segment_m : float
        Segment length (m).
    centreline : tuple (ndarray, ndarray, str) or list of (str, ndarray, ndarray, str), optional
        Latitudes, longitudes (degrees) and name of a given centreline; or,
        a list, a network: each road's name, latitudes, longitudes and source.
    road : str
        A single road's name; the line's file name without its suffix by default.

    Returns
    -------
    Reference
        The lines, their lanes and segments, with the reference passes.
    DriveResult
        The drive's passes.
    """
    t_start = time.perf_counter()
    rec, profile, estimate_s = _estimated(job)
    if centreline is None:
        own = reference_from_pass(profile.distance_m, rec.lat_deg, rec.lon_deg, source=job.drive)
        legs = track_roads(own, near_m=MAX_OFFSET_M)
        stem = road or Path(own.source).stem or "road"
        roads = {stem if k == 0 else f"{stem} {k + 1}": leg for k, leg in enumerate(legs)}
    elif not isinstance(centreline, list):  # one road
        lat, lon, source = centreline
        line = reference_from_centreline(lat, lon, source=source)
        roads = {road or Path(line.source).stem or "road": line}
    else:  # a network: (name, lat, lon, source) per road, one plane for all
        all_lat = np.concatenate([r[1] for r in centreline])
        all_lon = np.concatenate([r[2] for r in centreline])
        plane = LocalPlane.around(all_lat, all_lon)
        roads = {
            name: reference_from_centreline(lat, lon, plane=plane, source=source)
            for name, lat, lon, source in centreline
        }
    edges = {name: segment_edges(r.length_m, segment_m) for name, r in roads.items()}
    lanes, n_rows = lanes_of(roads, edges)
    reference = Reference(
        lanes=lanes, road_edges=edges, source=job.drive, n_rows=n_rows, roads=roads
    )
    result = _drive_parts(
        job, rec, profile, (estimate_s, t_start), reference, own_line=centreline is None
    )
    if result.skipped:
        raise InputError(result.skipped, parameter="drives")
    adopt_references(reference, [result])
    return reference, result


def adopt_references(reference: Reference, results) -> list:
    """Give each lane without a reference pass the first pass in it, in the drives' order.

    Parameters
    ----------
    reference : Reference
        Its lanes are updated in place.
    results : sequence of DriveResult
        In the survey's order.

    Returns
    -------
    list of tuple
        The lanes ``(road, direction)`` that got a reference pass.
    """
    adopted = []
    for result in results:
        for key, (first, band_passed) in result.lane_grids.items():
            lane = reference.lane(*key)
            if lane.band_passed is None:
                lane.first, lane.band_passed, lane.source = first, band_passed, result.name
                adopted.append(key)
    return adopted


def survey_drive(job: DriveJob, reference: Reference) -> DriveResult:
    """A drive of the survey split by the roads, each part on its lane, rated per segment.

    Its positions cut it into parts and put each on its lane
    (:func:`~roadfrf.survey.split.split_drive`); each part's profile,
    cross-correlated with its lane's reference pass, refines that
    (:func:`~roadfrf.survey.align.refine_by_profile`, the rounds of
    :data:`~roadfrf.survey.align.REFINE_ROUNDS`: +-20 m in long waves,
    then +-2 m and +-1 m in short ones). A drive that cannot be used is
    returned skipped, with the reason.

    Parameters
    ----------
    job : DriveJob
        The drive.
    reference : Reference
        From :func:`reference_drive`.

    Returns
    -------
    DriveResult
        Its passes, each with its alignment and its IRI per segment (a full
        car's: its MRI, and each wheel path's IRI), and what was left out.
    """
    t_start = time.perf_counter()
    try:
        rec, profile, estimate_s = _estimated(job)
        return _drive_parts(job, rec, profile, (estimate_s, t_start), reference, own_line=False)
    except InputError as exc:
        return DriveResult(index=job.index, name=job.name or drive_name(job.drive),
                           drive=job.drive, frf=job.frf, skipped=str(exc))  # fmt: skip


def drive_name(path) -> str:
    """A drive's name in the outputs: its file name.

    Parameters
    ----------
    path : str or os.PathLike
        The drive's file.

    Returns
    -------
    str
        The file name without its folder.
    """
    return Path(path).name
