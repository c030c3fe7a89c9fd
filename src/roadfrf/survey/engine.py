"""Running the per-drive work of a survey: in this process, on local workers, or on a cluster.

:func:`map_drives` calls ``work(job, common)`` for every job and returns
the results in the jobs' order, whatever ran them and whenever each
finished, so a survey's result does not depend on its scheduler (given the
same versions of numpy and scipy on every worker, each drive's numbers are
the same bits wherever it runs). Every drive's work runs with the BLAS
library on one thread (:func:`threadpoolctl.threadpool_limits`): its
reductions split over more threads sum in another order, and dask's
workers run on one, so a serial survey had differed from a cluster's in a
pass's IRI's last digit. The drives themselves are the parallel work:

- ``"serial"``: one after the other in this process (no dask);
- ``"local"`` (the default): dask's threaded scheduler in this process,
  no set-up (numpy and scipy release the GIL in their kernels);
- ``"processes"``: dask's process scheduler, one pool of worker processes
  for the whole survey;
- ``"tcp://HOST:PORT"`` (any address a ``dask.distributed`` scheduler
  listens on) or a ``distributed.Client``: the cluster's workers, which
  must be able to read the drive and FRF files.

Memory is bounded by the drives in flight, not by the survey: dask's
local schedulers get the jobs in batches of ``window`` (by default two per
worker), a cluster gets ``window`` jobs at first and one more as each
finishes (``distributed.as_completed``). Progress goes to stderr through
tqdm when asked for.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence

from ..errors import InputError

__all__ = ["SCHEDULERS", "SCHEDULER_TIMEOUT_S", "connect", "map_drives", "scheduler_label"]

#: Schedulers named by a word; anything else must be a dask.distributed address.
SCHEDULERS = ("serial", "local", "processes")


def _optional(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(
            f"the survey's scheduler needs the optional package {module.split('.')[0]} "
            "(pip install 'roadfrf[survey]').",
            parameter="scheduler",
        ) from None


def scheduler_label(scheduler) -> str:
    """A scheduler as a short text, for messages.

    Parameters
    ----------
    scheduler : str or distributed.Client
        As :func:`map_drives` takes it.

    Returns
    -------
    str
        Its name or address.
    """
    if isinstance(scheduler, str):
        return scheduler
    return str(getattr(getattr(scheduler, "scheduler", None), "address", "a dask client"))


def _progress(total: int, show: bool):
    tqdm = _optional("tqdm").tqdm
    return tqdm(total=total, file=sys.stderr, disable=not show, unit="drive", desc="survey")


def _one_blas_thread(work: Callable, job, common):
    """``work(job, common)`` in a worker process, its BLAS library on one thread from then on."""
    _optional("threadpoolctl").threadpool_limits(1)
    return work(job, common)


def _batched(jobs, size):
    for start in range(0, len(jobs), size):
        yield jobs[start : start + size]


def _local(work, jobs, common, *, processes: bool, window: int | None, bar) -> list:
    dask = _optional("dask")
    workers = os.cpu_count() or 1
    size = window or 2 * workers
    results = []
    if processes:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
        options = {"scheduler": "processes", "pool": pool}
    else:
        pool = None
        options = {"scheduler": "threads", "num_workers": workers}
    try:
        shared = dask.delayed(common, pure=True)
        for batch in _batched(list(jobs), size):  # memory: one batch of drives in flight
            tasks = [dask.delayed(_one_blas_thread, pure=True)(work, job, shared) for job in batch]
            results.extend(dask.compute(*tasks, **options))
            bar.update(len(batch))
    finally:
        if pool is not None:
            pool.shutdown()
    return results


#: Seconds a dask scheduler has to answer and to have a worker, by default.
SCHEDULER_TIMEOUT_S = 30.0


def _within(seconds: float, call: Callable):
    """``call()`` in a thread of its own, or TimeoutError when it has not returned in time.

    A scheduler that accepts the connection and never speaks holds
    ``distributed.Client`` past its own ``timeout``; the thread it hangs
    in is a daemon, so it does not keep the process alive.
    """
    import threading

    box: dict = {}

    def _run():
        try:
            box["value"] = call()
        except BaseException as exc:  # handed back to the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=_run, name="roadfrf-connect", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        raise TimeoutError(f"no answer within {seconds:g} s")
    if "error" in box:
        raise box["error"]
    return box["value"]


def connect(address: str, *, timeout_s: float = SCHEDULER_TIMEOUT_S):
    """A client of the dask.distributed scheduler at an address, with a worker.

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` or any address dask understands.
    timeout_s : float
        Seconds the scheduler has to answer and to have at least one
        worker; beyond them it is refused.

    Returns
    -------
    distributed.Client
        Connected; close it when done.
    """
    if "://" not in address:
        raise InputError(
            f"scheduler {address}: unknown; use local, processes or the address of a "
            "dask scheduler such as tcp://HOST:8786.",
            parameter="scheduler",
        )
    if not (timeout_s > 0 and timeout_s < float("inf")):
        raise InputError(
            f"scheduler_timeout={timeout_s!r}: a positive number of seconds is required.",
            parameter="scheduler",
        )
    distributed = _optional("distributed")
    try:
        client = _within(
            timeout_s,
            lambda: distributed.Client(address, timeout=f"{timeout_s}s", set_as_default=False),
        )
    except (OSError, TimeoutError) as exc:
        raise InputError(
            f"scheduler {address}: no dask scheduler answers there within {timeout_s:g} s "
            f"({type(exc).__name__}); start one (dask scheduler) or use local or processes.",
            parameter="scheduler",
        ) from None
    try:
        client.wait_for_workers(1, timeout=timeout_s)
    except (OSError, TimeoutError):
        client.close()
        raise InputError(
            f"scheduler {address}: it has no worker after {timeout_s:g} s; start some "
            "(dask worker ADDRESS) or use local or processes.",
            parameter="scheduler",
        ) from None
    return client


#: Times ``common`` is sent to the workers again after they lost it, in one call.
MAX_RESCATTERS = 3


def _cluster(work, jobs, common, client, *, window: int | None, bar) -> list:
    """``work(job, common)`` on a cluster, ``window`` in flight (module docstring).

    ``common`` is scattered under a key of its own (``hash=False``): a key
    taken from its contents would be shared with an earlier call's scatter
    of the same data, whose release then takes it from under this call's
    drives. A drive whose ``common`` was lost with the workers that held it
    is sent again with ``common`` scattered anew, at most
    :data:`MAX_RESCATTERS` times.
    """
    distributed = _optional("distributed")
    workers = sum(client.nthreads().values()) or 1
    size = window or 2 * workers
    shared = [client.scatter(common, broadcast=True, hash=False)]
    pending = list(enumerate(jobs))
    results: dict[int, object] = {}
    order = {}
    rescattered = 0

    def _submit(k, job):
        future = client.submit(_one_blas_thread, work, job, shared[0], pure=False)
        order[future.key] = k
        return future

    running = distributed.as_completed(
        [_submit(*pending.pop(0)) for _ in range(min(size, len(pending)))], loop=client.loop
    )
    for future in running:  # one more drive as each finishes
        k = order.pop(future.key)
        try:
            results[k] = future.result()
        except distributed.client.FutureCancelledError:
            if rescattered == MAX_RESCATTERS:
                raise InputError(
                    f"the cluster lost the survey's common data {MAX_RESCATTERS + 1} times "
                    "(its workers died or left); see the workers' logs."
                ) from None
            rescattered += 1
            if shared[0].status != "finished":
                shared[0] = client.scatter(common, broadcast=True, hash=False)
            running.add(_submit(k, jobs[k]))
            continue
        future.release()
        bar.update(1)
        if pending:
            running.add(_submit(*pending.pop(0)))
    shared[0].release()
    return [results[k] for k in range(len(jobs))]


def map_drives(
    work: Callable,
    jobs: Sequence,
    common,
    *,
    scheduler="local",
    window: int | None = None,
    progress: bool = False,
    timeout_s: float = SCHEDULER_TIMEOUT_S,
) -> list:
    """``[work(job, common) for job in jobs]``, run by the scheduler asked for.

    Parameters
    ----------
    work : callable
        A module-level function (a cluster imports it by name).
    jobs : sequence
        One argument per call, picklable.
    common : object
        The second argument of every call (sent to each worker once).
    scheduler : {"serial", "local", "processes"}, str or distributed.Client
        Where the work runs; a string other than those three is the
        address of a ``dask.distributed`` scheduler (``tcp://HOST:PORT``).
    window : int, optional
        Drives in flight at most; two per worker by default.
    progress : bool
        Show a progress bar on stderr.
    timeout_s : float
        Seconds a scheduler given by its address has to answer
        (:func:`connect`).

    Returns
    -------
    list
        The results, in the order of ``jobs``.
    """
    jobs = list(jobs)
    if window is not None and window < 1:
        raise InputError(f"window={window!r}: at least 1 drive in flight.", parameter="window")
    if isinstance(scheduler, str) and scheduler in ("serial", "local"):
        # this process's threads: one limit for all of them, lifted when done
        with _optional("threadpoolctl").threadpool_limits(1):
            return _map_here(work, jobs, common, scheduler, window, progress)
    return _map_elsewhere(work, jobs, common, scheduler, window, progress, timeout_s)


def _map_here(work, jobs, common, scheduler, window, progress) -> list:
    """:func:`map_drives` in this process: one after the other, or dask's threads."""
    if scheduler == "serial":
        out = []
        with _progress(len(jobs), progress) as bar:
            for job in jobs:  # one drive at a time, in this process
                out.append(work(job, common))
                bar.update(1)
        return out
    with _progress(len(jobs), progress) as bar:
        return _local(work, jobs, common, processes=False, window=window, bar=bar)


def _map_elsewhere(work, jobs, common, scheduler, window, progress, timeout_s) -> list:
    """:func:`map_drives` in other processes: dask's process pool or a cluster."""
    if isinstance(scheduler, str) and scheduler == "processes":
        with _progress(len(jobs), progress) as bar:
            return _local(work, jobs, common, processes=True, window=window, bar=bar)
    if isinstance(scheduler, str):
        client = connect(scheduler, timeout_s=timeout_s)
        try:
            with _progress(len(jobs), progress) as bar:
                return _cluster(work, jobs, common, client, window=window, bar=bar)
        finally:
            client.close()
    if not hasattr(scheduler, "submit"):
        raise InputError(
            f"scheduler={scheduler!r}: a name ({', '.join(SCHEDULERS)}), an address or a "
            "distributed.Client is required.",
            parameter="scheduler",
        )
    with _progress(len(jobs), progress) as bar:
        return _cluster(work, jobs, common, scheduler, window=window, bar=bar)
