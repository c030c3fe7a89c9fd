"""A survey: many drives over one road, one answer per segment of it.

:func:`run_survey` checks the drives and their FRFs (an FRF its
calibration's verdict refused only with ``force``,
:func:`roadfrf.survey.frfs.check_frfs`), makes the reference
line and the reference pass from the first drive
(:func:`roadfrf.survey.passes.reference_pass`), runs every other drive on
the engine (:func:`roadfrf.survey.engine.map_drives` with
:func:`roadfrf.survey.passes.survey_pass`), gathers the passes in the order
the drives were given, and aggregates them per segment
(:mod:`roadfrf.survey.aggregate`). The result is the same bits whichever
scheduler ran the drives.

A pass's IRI is the IRI of its one track, or of a full car's pass the MRI,
the mean of its two wheel paths' IRI (:mod:`roadfrf.survey.passes`); the
survey's ``iri`` per segment is the mean of those, whatever mix of cars
drove it. When full cars drove some passes, each segment also has the
statistics of the left and the right path's IRI and of the MRI over those
passes alone (:data:`WHEEL_PATH_COLUMNS`).
"""

from __future__ import annotations

import csv
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from .aggregate import (
    few_passes_warning,
    iri_agreement,
    passes_needed,
    repeatability,
    segment_statistics,
)
from .frfs import check_frfs
from .lanes import Reference
from .passes import DriveJob, DriveResult, adopt_references, reference_drive, survey_drive

__all__ = ["WHEEL_PATH_COLUMNS", "SurveyResult", "drive_labels", "read_frf_map", "run_survey"]

#: The segments' columns of a survey with full cars' passes, over those passes alone:
#: each wheel path's IRI and the MRI with their 95 % intervals (m/km), as ``iri``,
#: ``iri_low`` and ``iri_high`` are over every pass.
WHEEL_PATH_COLUMNS = (
    "iri_left",
    "iri_left_low",
    "iri_left_high",
    "iri_right",
    "iri_right_low",
    "iri_right_high",
    "mri",
    "mri_low",
    "mri_high",
)


@dataclass(frozen=True, eq=False)
class SurveyResult:
    """A road surveyed by several passes.

    Attributes
    ----------
    reference : Reference
        Reference line, segment edges and reference pass.
    passes : list of PassResult
        Every pass (a part of a drive on one lane), in the order the drives
        were given and then driven.
    segments : dict
        Per segment row (every segment of each lane some pass drives, lane
        after lane): ``road``, ``direction``, ``segment`` (its index along
        the road as drawn), ``start_m``, ``end_m`` (chainage as drawn) and what
        :func:`roadfrf.survey.aggregate.segment_statistics` gives over
        every pass (``iri`` the mean of the passes' IRI: a one-track pass's
        IRI, a full car's pass's MRI); with full cars' passes also
        :data:`WHEEL_PATH_COLUMNS` over those alone.
    pairs : list of dict
        ``road``, ``direction``, ``pass_a``, ``pass_b`` (pass names),
        ``overlap_m``, ``rho`` (ProVAL cross-correlation), ``segments``
        (both rate) and ``iri_diff_pct`` (their IRI's RMS relative
        difference, :func:`roadfrf.survey.aggregate.iri_agreement`) for each
        pair of passes of one lane.
    segment_m : float
        Nominal segment length (m).
    warnings : tuple of str
        Everything the user should know, one sentence each.
    drives : list of DriveResult
        Every drive, in the order given: its passes, what was left out of
        it, or why it was skipped.
    lanes : list of dict
        Per lane driven: ``road``, ``direction``, ``spread`` (the standard
        deviation of ``ln IRI`` between passes, pooled over its segments),
        ``precision`` and ``passes_needed`` for it
        (:func:`roadfrf.survey.aggregate.passes_needed`).
    """

    reference: Reference
    passes: list
    segments: dict
    pairs: list
    segment_m: float
    warnings: tuple = ()
    drives: list = field(default_factory=list)
    lanes: list = field(default_factory=list)

    @property
    def iri_matrix(self) -> np.ndarray:
        """IRI of every pass in every segment (m/km; a full car's MRI), (n_pass, n_segment)."""
        return np.array([p.iri_m_km for p in self.passes])


def read_frf_map(path) -> dict[str, str]:
    """A fleet's FRF map: which FRF file belongs to which drive.

    A CSV with a header naming columns ``drive`` and ``frf``; relative
    paths are relative to the map's folder. A drive named twice is refused.

    Parameters
    ----------
    path : str or os.PathLike
        The map.

    Returns
    -------
    dict of str to str
        Resolved drive path to FRF path, in the map's order.
    """
    p = Path(path)
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        why = getattr(exc, "strerror", None) or "it is not UTF-8 CSV text"
        raise InputError(f"frf_map {p}: cannot be read ({why}).", parameter="frf_map") from None
    if not rows or not {"drive", "frf"} <= set(rows[0]):
        raise InputError(
            f"frf_map {p}: a CSV with columns drive and frf (one row per drive) is required.",
            parameter="frf_map",
        )
    out = {}
    for row in rows:
        drive, frf = (row.get("drive") or "").strip(), (row.get("frf") or "").strip()
        if not drive or not frf:
            raise InputError(f"frf_map {p}: a row has an empty drive or frf.", parameter="frf_map")
        key = str((p.parent / drive).resolve())
        if key in out:
            raise InputError(
                f"frf_map {p}: drive {drive} has two rows; give each drive one FRF.",
                parameter="frf_map",
            )
        out[key] = str(p.parent / frf)
    return out


def drive_labels(paths) -> list[str]:
    """Names that tell a survey's drives apart: the shortest ends of their paths that differ.

    A drive's label is its file name, or, where two drives share it, as
    many of its folders before it as it takes to tell them apart
    (``north/d.csv`` and ``south/d.csv``), ``/``-separated on every
    system; only the drives' own paths decide it, so the same files give
    the same labels wherever the survey runs.

    Parameters
    ----------
    paths : sequence of str or os.PathLike
        The drives, each given once.

    Returns
    -------
    list of str
        One label per drive, all different.
    """
    parts = [Path(p).resolve().parts for p in paths]
    depth = [1] * len(parts)
    while True:
        labels = ["/".join(q[-k:]) for q, k in zip(parts, depth, strict=True)]
        seen: dict[str, list[int]] = {}
        for i, label in enumerate(labels):
            seen.setdefault(label, []).append(i)
        clash = [i for same in seen.values() if len(same) > 1 for i in same]
        grow = [i for i in clash if depth[i] < len(parts[i])]
        if not grow:
            return labels
        for i in grow:  # one folder more for the drives that share a label
            depth[i] += 1


def _jobs(drives, frf, frf_map) -> list[DriveJob]:
    if not drives:
        raise InputError(
            "no drives given; a survey needs at least one DRIVE.csv.", parameter="drives"
        )
    if frf is not None and frf_map is not None:
        raise InputError(
            "frf and frf_map both given; give frf for one car, or frf_map naming every drive's.",
            parameter="frf_map",
        )
    mapped = read_frf_map(frf_map) if frf_map is not None else {}
    seen = set()
    for drive in drives:
        key = str(Path(drive).resolve())
        if key in seen:
            raise InputError(f"{drive}: given twice; name each drive once.", parameter="drives")
        seen.add(key)
        if not Path(drive).is_file():
            raise InputError(f"{drive}: no such file.", parameter="drives")
        if frf_map is not None and key not in mapped:
            raise InputError(
                f"{drive}: frf_map {frf_map} has no row for it; name every drive's FRF there.",
                parameter="frf_map",
            )
    unused = [d for d in mapped if d not in seen]
    if unused:
        raise InputError(
            f"frf_map {frf_map}: its row for {unused[0]} matches no drive given "
            f"({len(unused)} such row{'s' if len(unused) > 1 else ''}); a typo, or a drive "
            "left out of the survey.",
            parameter="frf_map",
        )
    jobs = []
    for k, (drive, label) in enumerate(zip(drives, drive_labels(drives), strict=True)):
        car = mapped.get(str(Path(drive).resolve()), frf)
        if car is None:
            raise InputError(f"{drive}: no FRF for it; give frf or frf_map.", parameter="frf")
        if not Path(car).is_file():
            raise InputError(f"{car}: no such FRF file (for {drive}).", parameter="frf")
        jobs.append(DriveJob(index=k, drive=str(drive), frf=str(car), name=label))
    return jobs


def run_survey(
    drives,
    *,
    frf=None,
    frf_map=None,
    segment_m: float = 100.0,
    scheduler="local",
    centreline=None,
    window: int | None = None,
    progress: bool = False,
    scheduler_timeout_s: float = 30.0,
    strict: bool = False,
    precision: float = 0.05,
    force: bool = False,
) -> SurveyResult:
    """Survey one road with many drives.

    Parameters
    ----------
    drives : sequence of str or os.PathLike
        Recording CSVs with ``lat`` and ``lon``, each cut into the parts
        that follow the road either way; the first that can be used gives
        the reference line (without ``centreline``) and each lane's first
        reference pass. A drive that cannot be used is skipped with a
        warning (``strict``: refused).
    frf : str or os.PathLike, optional
        FRF file of the car that drove every drive.
    frf_map : str or os.PathLike, optional
        CSV ``drive,frf`` naming each drive's FRF (a fleet of cars), instead
        of ``frf``: every drive needs a row, and every row a drive.
    segment_m : float
        Segment length along the reference line (m).
    scheduler : str or distributed.Client
        Where the drives are estimated (:func:`roadfrf.survey.engine.map_drives`).
    centreline : str or os.PathLike, optional
        GeoJSON or GPX of the road's centreline, the reference line; or of
        a network of roads (:func:`roadfrf.survey.network.read_roads`),
        each drive split road by road. The first drive's track by default.
    window : int, optional
        Drives in flight at most.
    progress : bool
        A progress bar on stderr.
    scheduler_timeout_s : float
        Seconds a scheduler given by its address has to answer and to
        have a worker (:func:`roadfrf.survey.engine.connect`).
    strict : bool
        Stop at the first drive that cannot be used, instead of skipping it
        with a warning.
    precision : float
        Relative half-width of a segment's 95 % interval for which the
        passes needed are counted (``passes_needed``).
    force : bool
        Use an FRF its calibration's verdict refused, with one
        :class:`~roadfrf.calibration.verdict.RefusedFRFWarning` per such
        file (:func:`roadfrf.survey.frfs.check_frfs`); such an FRF stops
        the survey otherwise.

    Returns
    -------
    SurveyResult
        Passes, segments and repeatability.
    """
    from ..calibration.verdict import RefusedFRFWarning
    from .engine import SCHEDULERS, connect
    from .network import read_roads

    if not (np.isfinite(segment_m) and segment_m >= 1.0):
        raise InputError(
            f"segment_m={segment_m!r}: a segment of at least 1 m is required.",
            parameter="segment_m",
        )
    jobs = _jobs([str(d) for d in drives], None if frf is None else str(frf), frf_map)
    forced = check_frfs([job.frf for job in jobs], force=force)  # before any drive is read
    for sentence in forced.values():
        warnings.warn(sentence, RefusedFRFWarning, stacklevel=2)
    jobs = [replace(job, force=job.frf in forced) for job in jobs]
    line = None
    if centreline is not None:
        roads = read_roads(centreline)
        if len(roads) == 1:
            line = (roads[0][1], roads[0][2], str(centreline))
        else:  # a network
            line = [(name, lat, lon, str(centreline)) for name, lat, lon in roads]
    client = None
    if isinstance(scheduler, str) and scheduler not in SCHEDULERS:
        client = connect(scheduler, timeout_s=scheduler_timeout_s)  # refused before any work
    try:
        with warnings.catch_warnings():
            if forced:  # said once above, not once per drive
                warnings.simplefilter("ignore", RefusedFRFWarning)
            reference, results = _first_usable(jobs, segment_m, line, strict)
            rest = jobs[len(results) :]
            run = {
                "scheduler": scheduler if client is None else client,
                "window": window,
                "progress": progress,
            }
            results += _in_batches(jobs, rest, reference, run, strict)
    finally:
        if client is not None:
            client.close()
    return aggregate_passes(reference, results, segment_m, precision=precision)


#: Drives in the first batch after the first drive. A batch that gives some lane
#: its first pass is followed by one twice as large; after one that gives none,
#: the rest run at once (the batches depend on the drives alone, not on the
#: scheduler, so every scheduler gives the same survey).
FIRST_BATCH = 8


def _in_batches(jobs, rest, reference, run: dict, strict: bool) -> list:
    """Every drive of ``rest`` on the lanes, each estimated once unless its lane came late.

    A lane without a reference pass takes the first pass in it, in the
    drives' order (:func:`~roadfrf.survey.passes.adopt_references`); the
    other drives of its batch in that lane then run again, aligned by it.
    Taking the lanes' first passes from small batches first leaves the
    bulk of the drives to run once, with every lane's reference known.
    """
    from .engine import map_drives

    results = []
    size = FIRST_BATCH
    while rest:
        batch, rest = rest[:size], rest[size:]
        done = map_drives(survey_drive, batch, reference, **run)
        _stop_if_strict(done, strict)
        adopted = adopt_references(reference, done)
        if adopted:  # lanes whose first pass came in this batch: its drives in them again
            sources = {reference.lane(*key).source for key in adopted}
            again = [
                jobs[r.index]
                for r in done
                if r.name not in sources
                and any((p.road, p.direction) in adopted for p in r.passes)
            ]
            redone = {r.index: r for r in map_drives(survey_drive, again, reference, **run)}
            done = [redone.get(r.index, r) for r in done]
        results += done
        size = 2 * size if adopted else len(rest)
    return results


def _stop_if_strict(results, strict: bool) -> None:
    if strict:
        for r in results:
            if r.skipped:
                raise InputError(
                    f"{r.skipped} (strict: the survey stops here).", parameter="drives"
                )


def _first_usable(jobs, segment_m, line, strict) -> tuple:
    """The reference from the first drive that can give one; the drives before it skipped."""
    results = []
    for job in jobs:
        try:
            reference, first = reference_drive(job, segment_m=segment_m, centreline=line)
        except InputError as exc:
            if strict:
                raise InputError(
                    f"{exc} (strict: the survey stops here).", parameter="drives"
                ) from None
            results.append(
                DriveResult(
                    index=job.index, name=job.name, drive=job.drive, frf=job.frf, skipped=str(exc)
                )
            )
            continue
        return reference, [*results, first]
    raise InputError(
        f"no drive could be used ({results[0].skipped}"
        + (f"; and {len(results) - 1} more" if len(results) > 1 else "")
        + ").",
        parameter="drives",
    )


def _wheel_paths(passes) -> dict:
    """:data:`WHEEL_PATH_COLUMNS` over the full cars' passes; none without such passes."""
    full = [p for p in passes if p.paths_iri_m_km is not None]
    if not full:
        return {}
    gd = np.array([p.gd_n0_m3 for p in full])
    rows = {
        "iri_left": [p.paths_iri_m_km["left"] for p in full],
        "iri_right": [p.paths_iri_m_km["right"] for p in full],
        "mri": [p.iri_m_km for p in full],
    }
    out = {}
    for name, iri in rows.items():
        stats = segment_statistics(np.array(iri), gd)
        out[name], out[f"{name}_low"], out[f"{name}_high"] = (
            stats["iri"],
            stats["iri_low"],
            stats["iri_high"],
        )
    return {name: out[name] for name in WHEEL_PATH_COLUMNS}


def _kept_rows(reference: Reference, passes) -> tuple[np.ndarray, list]:
    """The rows of the lanes some pass drives, and those lanes, in the reference's order."""
    driven = {(p.road, p.direction) for p in passes}
    lanes = [lane for lane in reference.lanes if lane.key in driven]
    rows = np.concatenate(
        [np.arange(reference.n_rows)[lane.rows] for lane in lanes] or [np.zeros(0, int)]
    )
    return rows, lanes


def _compacted(reference: Reference, lanes, rows) -> Reference:
    """The reference with only the lanes driven, their rows renumbered as the result's."""
    kept, start = [], 0
    for lane in lanes:
        n = lane.rows.stop - lane.rows.start
        kept.append(replace(lane, rows=slice(start, start + n)))
        start += n
    return replace(reference, lanes=kept, n_rows=int(rows.size))


def _lane_columns(reference: Reference, lanes) -> dict:
    """``road``, ``direction``, ``segment`` (index as drawn), ``start_m`` and ``end_m`` per row."""
    cols = {"road": [], "direction": [], "segment": [], "start_m": [], "end_m": []}
    for lane in lanes:
        e = reference.road_edges[lane.road]
        n = e.size - 1
        cols["road"] += [lane.road] * n
        cols["direction"] += [lane.direction] * n
        cols["segment"].append(np.arange(n))
        cols["start_m"].append(e[:-1])
        cols["end_m"].append(e[1:])
    for name in ("segment", "start_m", "end_m"):
        cols[name] = np.concatenate(cols[name]) if cols[name] else np.zeros(0)
    cols["road"] = np.array(cols["road"], dtype=object)
    cols["direction"] = np.array(cols["direction"], dtype=object)
    return cols


def aggregate_passes(
    reference: Reference, drives, segment_m: float, *, precision: float = 0.05
) -> SurveyResult:
    """The survey's segments and pairs from its drives' passes.

    Parameters
    ----------
    reference : Reference
        The reference lines, lanes and segments.
    drives : list of DriveResult or PassResult
        In the survey's order; a PassResult stands for a drive of that one
        pass (a survey's own passes aggregated again give the same survey).
    segment_m : float
        Nominal segment length (m).
    precision : float
        Relative half-width of a segment's interval the passes needed are
        counted for (0.05: 5 %).

    Returns
    -------
    SurveyResult
        Its reference holds the lanes some pass drives alone, their rows
        those of the result. With per-segment statistics of every such lane and
        pairwise repeatability within each lane; with
        :data:`WHEEL_PATH_COLUMNS` when any pass is a full car's.
    """
    passes = [p for d in drives for p in (d.passes if isinstance(d, DriveResult) else [d])]
    drives = [d for d in drives if isinstance(d, DriveResult)]
    rows, lanes = _kept_rows(reference, passes)
    reference = _compacted(reference, lanes, rows)
    passes = [
        replace(
            p,
            iri_m_km=p.iri_m_km[rows],
            gd_n0_m3=p.gd_n0_m3[rows],
            paths_iri_m_km=None
            if p.paths_iri_m_km is None
            else {k: v[rows] for k, v in p.paths_iri_m_km.items()},
        )
        for p in passes
    ]
    if passes:
        stats = segment_statistics(
            np.array([p.iri_m_km for p in passes]), np.array([p.gd_n0_m3 for p in passes])
        )
    else:
        stats = segment_statistics(np.zeros((1, 0)), np.zeros((1, 0)))
    segments = {**_lane_columns(reference, lanes), **stats, **_wheel_paths(passes)}
    iri = np.array([p.iri_m_km for p in passes]).reshape(len(passes), rows.size)
    needed = np.zeros(rows.size, dtype=int)
    spread = []
    for lane in reference.lanes:  # the spread between passes pooled over each lane
        n, s = passes_needed(iri[:, lane.rows], precision)
        needed[lane.rows] = n
        spread.append(
            {
                "road": lane.road,
                "direction": lane.direction,
                "spread": s,
                "precision": float(precision),
                "passes_needed": n,
            }
        )
    segments["passes_needed"] = needed
    pairs = []
    for i, a in enumerate(passes):
        for b in passes[i + 1 :]:
            if (a.road, a.direction) != (b.road, b.direction):
                continue  # another lane: another wheel track
            rho, overlap = repeatability(a.filtered, b.filtered)
            difference, common = iri_agreement(a.iri_m_km, b.iri_m_km)
            pairs.append(
                {
                    "road": a.road,
                    "direction": a.direction,
                    "pass_a": a.name,
                    "pass_b": b.name,
                    "overlap_m": overlap,
                    "rho": rho,
                    "segments": common,
                    "iri_diff_pct": difference,
                }
            )
    warnings = tuple(w for p in passes for w in p.warnings)
    warnings += few_passes_warning(stats["passes"], stats["iri_low"], stats["iri_high"])
    warnings += tuple(f"skipped {d.skipped}" for d in drives if d.skipped)
    if not np.any(stats["passes"] > 0):
        warnings += ("no pass covers a whole segment; the survey has no IRI.",)
    return SurveyResult(
        reference=reference,
        passes=passes,
        segments=segments,
        pairs=pairs,
        segment_m=float(segment_m),
        warnings=warnings,
        drives=list(drives),
        lanes=spread,
    )
