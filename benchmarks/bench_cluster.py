"""A fleet on a cluster: a network survey of 500 drives, serially and on 1, 2 and 4 dask workers.

The network (:func:`roadfrf.survey.synthetic_routes.network_road`): five
roads of 700-1000 m in one plane with junctions (B leaves A at its 500 m,
D crosses A at its 300 m, C leaves from A's start, E from A's end), each
with its own ISO 8608 class B profile and an other lane of its own. The
drives, 0.5-1.5 km each at 100 Hz (a phone's rate), cycle through four
kinds: along a road as drawn, against it on the other lane, out and back
(the turn half-way to near the end), and from one road onto another at a
junction (A onto B, D onto A, A onto E); the roads in turn, the three cars
of :func:`roadfrf.survey.synthetic.fleet` in turn, cruising speeds drawn
from 8-16 m/s wobbling by 3 %, one drive in three stopping for 10 s on the
way, 3 m of GPS error per coordinate wandering with a 20 s correlation
time, 5 % sensor noise. Each car's FRF is its exact model, named per drive
by an FRF map. The drives are simulated once into a temporary folder (not
timed, on every core).

The survey (:func:`roadfrf.survey.run_survey` with the network's GeoJSON as
``centreline``) runs serially (no dask), then on a ``dask.distributed``
scheduler with 1, 2 and 4 worker processes, each started with the ``dask``
command (``dask scheduler`` on a free local port the operating system
picks, ``dask worker tcp://... --nworkers 1 --nthreads 1`` once per worker)
as subprocesses this benchmark starts and stops; the survey is given the
scheduler's address, as ``roadfrf survey --scheduler tcp://HOST:PORT`` is.
Figures:

- drives per second serially, and per worker at 1, 2 and 4 workers; the
  scaling efficiency, drives per second per worker against one worker's
  (goal: at least 0.8 with as many workers as the machine has cores; with
  more workers than cores the workers share them, and it is reported, not
  judged);
- every output file of each cluster run against the serial one's, byte
  for byte (goal: all equal at 1, 2 and 4 workers);
- each worker's peak resident memory (``getrusage`` in the worker, through
  ``client.run``) against its resident memory once warmed up, before the
  survey: the engine's window (:func:`roadfrf.survey.engine.map_drives`)
  keeps two drives per worker in flight, and each worker's nanny holds it
  to :data:`MEMORY_LIMIT`; the peak still grows with the drives a worker
  has run, which is reported, not judged;
- every pass on the road and in the direction its drive drove.

The load average (``os.getloadavg``) before and after the runs is printed,
and the cores (``os.cpu_count()``); the efficiency means something only
on a machine otherwise idle.

``python benchmarks/bench_cluster.py --drives 40`` checks it end to end in
a minute or two; ``python benchmarks/run.py cluster`` runs the 500 drives
(about 15-20 minutes on two cores).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from functools import cache
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _scenario import table  # noqa: E402

DRIVES = 500
SEED = 2027
FS_HZ = 100.0
SEGMENT_M = 100.0
WORKERS = (1, 2, 4)
#: name: (start east, north (m), heading (degrees), length (m))
ROADS = {
    "A": ((0.0, 0.0), 90.0, 1000.0),
    "B": ((500.0, 0.0), 0.0, 800.0),
    "C": ((0.0, 0.0), 200.0, 700.0),
    "D": ((300.0, -400.0), 0.0, 800.0),
    "E": ((1000.0, 0.0), 135.0, 700.0),
}
#: junctions driven through: (first road, its chainage, second road, its chainage)
TURNS = (("A", 500.0, "B", 0.0), ("D", 400.0, "A", 300.0), ("A", 1000.0, "E", 0.0))
KINDS = ("out and back", "forward", "backward", "turn")
START_TIMEOUT_S = 60.0
#: Each worker's memory limit: its nanny pauses it at 80 % and restarts it at 95 %.
MEMORY_LIMIT = "2GiB"
#: dask's nanny starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which turns
#: every freed array of a drive's estimate back into pages to be faulted in again: a
#: drive takes two to four times as long. The C library's default instead (null).
WORKER_CONFIG = "distributed: {nanny: {pre-spawn-environ: {MALLOC_TRIM_THRESHOLD_: null}}}\n"


@cache
def _roads() -> tuple[dict, dict]:
    """The network's roads and each road's other lane (the same in every process)."""
    from roadfrf.survey.synthetic_routes import network_road, other_lane

    roads = {
        name: network_road(length, start_m=start, heading_deg=heading, seed=k + 1)
        for k, (name, (start, heading, length)) in enumerate(ROADS.items())
    }
    backs = {name: other_lane(road, seed=k + 11) for k, (name, road) in enumerate(roads.items())}
    return roads, backs


def _plan(k: int, rng: np.random.Generator) -> dict:
    """Drive ``k``: its route, stretch of it, car, speed, stops and the lanes it drives."""
    from roadfrf.survey.synthetic_routes import TURN_LENGTH_M, Route, Turn

    roads, backs = _roads()
    kind = KINDS[k % len(KINDS)]
    name = list(ROADS)[(k // len(KINDS)) % len(ROADS)]
    road, length = roads[name], ROADS[name][2]
    start = float(rng.uniform(5.0, 30.0))
    end_gap = float(rng.uniform(5.0, 30.0))
    if kind == "forward":
        route, span, lanes = road, length - start - end_gap, [(name, "forward")]
    elif kind == "backward":
        route = Route(road, backs[name], backward_from_m=length)
        span, lanes = length - start - end_gap, [(name, "backward")]
    elif kind == "out and back":
        turn = float(rng.uniform(0.5, 0.7)) * length
        route = Route(road, backs[name], turn_m=turn)
        span = 2.0 * turn + TURN_LENGTH_M - start - max(start, 0.25 * length)
        lanes = [(name, "forward"), (name, "backward")]
    else:
        first, at, second, onto = TURNS[(k // len(KINDS)) % len(TURNS)]
        route = Turn(roads[first], roads[second], at_m=at, onto_m=onto)
        span = at - start + float(rng.uniform(0.6, 0.9)) * (ROADS[second][2] - onto)
        lanes = [(first, "forward"), (second, "forward")]
    stops = ()
    if k % 3 == 2:
        stops = ((start + float(rng.uniform(0.3, 0.7)) * span, 10.0),)
    cars = ("paper", "heavy", "light")
    return {
        "route": route,
        "start_m": start,
        "length_m": span,
        "car": cars[k % len(cars)],
        "speed_m_s": float(rng.uniform(8.0, 16.0)),
        "stops": stops,
        "lanes": lanes,
    }


def _simulate_drive(task) -> tuple[str, str, list]:
    """Simulate drive ``k`` and write it: its file name, car and lanes."""
    from roadfrf.io.tables import write_recording
    from roadfrf.survey.synthetic import fleet, simulate_pass

    k, seed, folder = task
    rng = np.random.default_rng(seed)
    plan = _plan(k, rng)
    sp = simulate_pass(
        plan["route"],
        fleet()[plan["car"]],
        start_m=plan["start_m"],
        length_m=plan["length_m"],
        speed_m_s=plan["speed_m_s"],
        stops=plan["stops"],
        car_name=plan["car"],
        fs_hz=FS_HZ,
        speed_wobble=0.03,
        seed=rng,
        source=f"drive {k + 1}",
    )
    name = f"drive_{k + 1:04d}.csv"
    write_recording(Path(folder) / name, sp.recording)
    return name, plan["car"], plan["lanes"]


def simulate_fleet(folder: Path, drives: int) -> dict:
    """The drives, FRFs, FRF map and network of the benchmark, written into ``folder``."""
    from roadfrf.io.frffile import save_frf
    from roadfrf.model.frf import model_frf
    from roadfrf.survey.synthetic import fleet

    for name, car in fleet().items():
        save_frf(folder / f"{name}.frf", model_frf(car.matrices(), car.wheelbase_m))
    seeds = np.random.SeedSequence(SEED).spawn(drives)
    tasks = [(k, seeds[k], str(folder)) for k in range(drives)]
    with ProcessPoolExecutor(os.cpu_count() or 1) as pool:
        made = list(pool.map(_simulate_drive, tasks, chunksize=8))
    rows = ["drive,frf", *(f"{name},{car}.frf" for name, car, _ in made)]
    (folder / "frf_map.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    features = []
    for name, road in _roads()[0].items():
        feature = road.centreline_geojson()
        feature["properties"] = {"name": name}
        features.append(feature)
    network = folder / "roads.geojson"
    network.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return {
        "drives": [folder / name for name, _, _ in made],
        "lanes": {name: lanes for name, _, lanes in made},
        "frf_map": folder / "frf_map.csv",
        "network": network,
    }


def _dask_command() -> str:
    """The ``dask`` command of this Python's environment."""
    beside = Path(sys.executable).parent / "dask"
    found = str(beside) if beside.is_file() else shutil.which("dask")
    if found is None:
        raise RuntimeError("the dask command is not installed (pip install 'roadfrf[survey]')")
    return found


class DaskCluster:
    """A scheduler and ``n`` single-threaded workers, each a ``dask`` command of its own.

    The scheduler listens on a port of 127.0.0.1 that the operating system
    picks (``--port 0``) and writes its address into a scheduler file; the
    workers are given that ``tcp://`` address. No dashboards.
    """

    def __init__(self, workers: int, folder: Path):
        self.workers = workers
        self.folder = folder
        self.procs: list[subprocess.Popen] = []
        self.address = ""

    def _start(self, *args: str, log: str) -> subprocess.Popen:
        env = dict(os.environ)
        src = str(Path(__import__("roadfrf").__file__).resolve().parents[1])
        here = str(Path(__file__).resolve().parent)  # this module, for client.run
        env["PYTHONPATH"] = os.pathsep.join([src, here, *filter(None, [env.get("PYTHONPATH")])])
        env["DASK_CONFIG"] = str(self._config())
        out = open(self.folder / log, "w", encoding="utf-8")  # noqa: SIM115 (closed with the process)
        proc = subprocess.Popen(
            [_dask_command(), *args], stdout=out, stderr=subprocess.STDOUT, env=env
        )
        out.close()
        self.procs.append(proc)
        return proc

    def _config(self) -> Path:
        """A dask config folder that starts workers with the C library's own memory handling."""
        folder = self.folder / "dask-config"
        folder.mkdir(exist_ok=True)
        (folder / "roadfrf.yaml").write_text(WORKER_CONFIG, encoding="utf-8")
        return folder

    def __enter__(self) -> DaskCluster:
        file = self.folder / "scheduler.json"
        file.unlink(missing_ok=True)
        self._start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                    "--scheduler-file", str(file), log="scheduler.log")  # fmt: skip
        deadline = time.monotonic() + START_TIMEOUT_S
        while not file.is_file() or not file.read_text(encoding="utf-8").strip():
            if time.monotonic() > deadline or self.procs[0].poll() is not None:
                self.__exit__(None, None, None)
                raise RuntimeError(f"dask scheduler did not start; see {self.folder}/scheduler.log")
            time.sleep(0.1)
        time.sleep(0.2)  # the file written whole
        self.address = json.loads(file.read_text(encoding="utf-8"))["address"]
        for w in range(self.workers):
            self._start("worker", self.address, "--nworkers", "1", "--nthreads", "1",
                        "--host", "127.0.0.1", "--no-dashboard", "--name", f"w{w}",
                        "--memory-limit", MEMORY_LIMIT,
                        log=f"worker{w}.log")  # fmt: skip
        return self

    def __exit__(self, *exc) -> None:
        for proc in reversed(self.procs):  # workers first, the scheduler last
            if proc.poll() is None:
                proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        self.procs = []


def _memory() -> dict:
    """This worker's resident memory now and at its peak (bytes; run on a worker)."""
    import resource

    import psutil

    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return {"rss": psutil.Process().memory_info().rss, "peak": peak_kib * 1024}


def _warm_up() -> str | None:
    """Import what a drive's work needs, on a worker (not timed): its MALLOC_TRIM_THRESHOLD_."""
    import roadfrf.estimation.pipeline  # noqa: F401
    import roadfrf.survey.passes  # noqa: F401

    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


def _survey(fleet_files: dict, scheduler):
    from roadfrf.survey import run_survey

    start = time.perf_counter()
    result = run_survey(
        fleet_files["drives"],
        frf_map=fleet_files["frf_map"],
        centreline=fleet_files["network"],
        segment_m=SEGMENT_M,
        scheduler=scheduler,
        progress=sys.stderr.isatty(),
    )
    return result, time.perf_counter() - start


def _outputs(result, fleet_files: dict, folder: Path) -> dict:
    from roadfrf.survey import write_survey_files
    from roadfrf.survey.outputs import survey_inputs

    inputs = survey_inputs(
        result, frf_map=fleet_files["frf_map"], centreline=fleet_files["network"]
    )
    write_survey_files(result, folder, inputs=inputs)
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _on_cluster(fleet_files: dict, workers: int, folder: Path) -> dict:
    """One survey on a fresh scheduler with ``workers`` workers: its result, time and memory."""
    from distributed import Client

    logs = folder / f"dask_{workers}"
    logs.mkdir()
    with DaskCluster(workers, logs) as cluster:
        with Client(cluster.address, timeout="60s", set_as_default=False) as client:
            client.wait_for_workers(workers, timeout=START_TIMEOUT_S)
            trim = set(client.run(_warm_up).values())
            if trim != {None}:
                raise RuntimeError(f"the workers run with MALLOC_TRIM_THRESHOLD_={trim}")
            before = client.run(_memory)
            result, seconds = _survey(fleet_files, cluster.address)
            after = client.run(_memory)
    return {
        "result": result,
        "seconds": seconds,
        "before": before,
        "after": after,
    }


def run(drives: int = DRIVES) -> list[dict]:
    """The cluster's figures.

    Parameters
    ----------
    drives : int
        Drives in the survey.

    Returns
    -------
    list of dict
        Rows for :func:`_scenario.table`.
    """
    cores = os.cpu_count() or 1
    load_before = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory(prefix="roadfrf-cluster-") as tmp:
        folder = Path(tmp)
        (folder / "drives").mkdir()
        t0 = time.perf_counter()
        fleet_files = simulate_fleet(folder / "drives", drives)
        simulate_s = time.perf_counter() - t0
        print(f"{drives} drives simulated in {simulate_s:.0f} s on {cores} cores", file=sys.stderr)

        serial, serial_s = _survey(fleet_files, "serial")
        reference = _outputs(serial, fleet_files, folder / "serial")
        serial_load = os.getloadavg()[0]
        print(f"serial: {serial_s:.0f} s, load average {serial_load:.2f}", file=sys.stderr)
        runs = {}
        for n in WORKERS:
            runs[n] = _on_cluster(fleet_files, n, folder)
            files = _outputs(runs[n]["result"], fleet_files, folder / f"w{n}")
            runs[n]["differ"] = sorted(
                k for k in {*files, *reference} if files.get(k) != reference.get(k)
            )
            runs[n]["load"] = os.getloadavg()[0]
            print(
                f"{n} worker(s): {runs[n]['seconds']:.0f} s, load average "
                f"{runs[n]['load']:.2f}; files that differ: {runs[n]['differ']}",
                file=sys.stderr,
            )
        load_after = os.getloadavg()

        expected = fleet_files["lanes"]
        got: dict[str, list] = {}
        for p in serial.passes:
            got.setdefault(p.name.split("#")[0], []).append((p.road, p.direction))
        misplaced = {
            name: got.get(name, [])
            for name, lanes in expected.items()
            if got.get(name, []) != lanes
        }
        for name, lanes in misplaced.items():
            print(f"{name}: drove {expected[name]}, placed on {lanes}", file=sys.stderr)
        wrong = len(misplaced)
        skipped = sum(bool(d.skipped) for d in serial.drives)

    rows.append({"name": f"cores (os.cpu_count()); load average before {load_before[0]:.2f}, "
                 f"after {load_after[0]:.2f}", "value": float(cores)})  # fmt: skip
    rows.append(
        {
            "name": f"drives per second, serial ({drives} drives, "
            f"{len(serial.passes)} passes, {len(serial.reference.roads)} roads; "
            f"load {serial_load:.1f})",
            "value": drives / serial_s,
            "unit": "1/s",
        }
    )
    one = drives / runs[1]["seconds"]
    for n in WORKERS:
        per_worker = drives / runs[n]["seconds"] / n
        judged = n == cores
        row = {
            "name": f"drives per second per worker, {n} worker(s) (vs 1 worker; "
            f"load {runs[n]['load']:.1f})",
            "value": per_worker,
            "unit": "1/s",
            "baseline": one,
            "ratio": per_worker / one,
            "goal": "scaling efficiency >= 0.8" if judged else "scaling efficiency, reported",
        }
        if judged:
            row["passed"] = bool(per_worker / one >= 0.8)
        rows.append(row)
    rows.append(
        {
            "name": "1 worker's drives per second (vs serial)",
            "value": one,
            "unit": "1/s",
            "baseline": drives / serial_s,
            "ratio": one / (drives / serial_s),
        }
    )
    for n in WORKERS:
        rows.append(
            {
                "name": f"output files == serial, byte for byte, {n} worker(s)",
                "value": float(not runs[n]["differ"]),
                "goal": f"all {len(reference)} files equal",
                "passed": not runs[n]["differ"],
            }
        )
    for n in WORKERS:
        now = max(m["rss"] for m in runs[n]["after"].values())
        warm = max(m["rss"] for m in runs[n]["before"].values())
        rows.append(
            {
                "name": f"RSS of the largest worker after the survey, {n} worker(s) "
                "(vs warmed up)",
                "value": now / 2**20,
                "unit": "MiB",
                "baseline": warm / 2**20,
                "ratio": now / warm,
                "goal": "reported: what a worker keeps once its drives are done",
            }
        )
    for n in WORKERS:
        peak = max(m["peak"] for m in runs[n]["after"].values())
        warm = max(m["rss"] for m in runs[n]["before"].values())
        rows.append(
            {
                "name": f"peak RSS of the largest worker, {n} worker(s) (vs warmed up)",
                "value": peak / 2**20,
                "unit": "MiB",
                "baseline": warm / 2**20,
                "ratio": peak / warm,
                "goal": f"reported; each worker's limit {MEMORY_LIMIT}",
            }
        )
    rows.append(
        {
            "name": "drives whose passes are not on the roads and directions driven",
            "value": float(wrong),
            "baseline": float(drives),
            "goal": "none",
            "passed": wrong == 0 and skipped == 0,
        }
    )
    return rows


def main(argv=None) -> int:
    """Run the benchmark from the command line (``--drives N``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drives", type=int, default=DRIVES, help="drives in the survey")
    args = parser.parse_args(argv)
    rows = run(args.drives)
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
