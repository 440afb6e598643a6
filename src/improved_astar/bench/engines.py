"""Where jobs run: in this process, in local worker processes (the default), or on a Dask
cluster. Every engine takes plain-data jobs and yields ``(job, record)`` pairs as runs finish,
in completion order; the sweep puts them back in job order, so the database is the same
whichever engine ran them.

A worker process that dies (a crash inside a compiled library) does not stop the sweep: the
local engine knows which jobs were running at that moment (each worker marks its current job
in shared memory), runs each of them again alone, records the one that kills its worker again
as failed, and resubmits the jobs that never started.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .jobs import Job

__all__ = ["DaskEngine", "InProcessEngine", "ProcessEngine", "make_engine"]

Result = tuple[Job, dict[str, Any]]


def _failure(job: Job, message: str) -> dict[str, Any]:
    from .runner import base_record

    return base_record(job, message)


def _run(job_dict: dict[str, Any]) -> dict[str, Any]:
    from .runner import run_job

    return run_job(job_dict)


class InProcessEngine:
    """Runs jobs one after the other in this process (debugging, tiny sweeps)."""

    workers = 1

    def __init__(self, fn: Callable[[dict], dict] = _run):
        self._fn = fn

    def run(self, jobs: Iterable[Job]) -> Iterator[Result]:
        for job in jobs:
            yield job, self._fn(job.to_dict())

    def close(self) -> None:
        pass


# -- local worker processes ----------------------------------------------------------------
# Each worker owns one slot of a shared array and writes there the index of the job it is
# running (-1 when idle): plain shared memory, so the notice is there even if the worker dies
# in the middle of the job, and nothing can block (a pipe of notices would fill up unless
# drained).
_slots: Any = None
_slot = -1
_job_fn: Callable[[dict], dict] = _run


def _init_worker(slots, counter, fn) -> None:
    global _slots, _slot, _job_fn
    with counter.get_lock():
        _slot = counter.value
        counter.value += 1
    _slots, _job_fn = slots, fn
    # import and compile the search kernels now; run_job warms each new planner configuration
    # and pipeline set before its first timed run (runner.warm_up)
    from .runner import warm_up

    warm_up()


def _announced(index: int, job_dict: dict[str, Any]) -> dict[str, Any]:
    _slots[_slot] = index
    record = _job_fn(job_dict)
    _slots[_slot] = -1
    return record


# Each worker is one process per core: a BLAS/OpenMP thread pool in every worker would
# oversubscribe the cores (OpenBLAS threads spin after each call and steal the other worker's
# CPU). Spawned children read these at start; values the user set are kept.
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    added = [v for v in _THREAD_VARS if v not in os.environ]
    for v in added:
        os.environ[v] = "1"
    try:
        yield
    finally:
        for v in added:
            os.environ.pop(v, None)


class ProcessEngine:
    """A pool of ``workers`` spawned processes (spawn: OMPL and numba are not fork-safe).
    ``fn`` (a module-level function of a job dict) runs each job; default :func:`run_job`."""

    def __init__(self, workers: int | None = None, fn: Callable[[dict], dict] = _run):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._fn = fn
        self._ctx = mp.get_context("spawn")
        self._pool: ProcessPoolExecutor | None = None

    def _batch(self, jobs: list[Job], workers: int) -> Iterator[tuple[Job, dict | None, bool]]:
        """Yield ``(job, record, False)`` for finished jobs and ``(job, None, was_running)``
        for jobs lost to a dead worker."""
        slots = self._ctx.Array("q", [-1] * workers, lock=False)
        counter = self._ctx.Value("i", 0)
        pool = ProcessPoolExecutor(workers, mp_context=self._ctx, initializer=_init_worker,
                                   initargs=(slots, counter, self._fn))
        self._pool = pool
        try:
            with _single_threaded_children():  # workers spawn while jobs are submitted
                futures = {pool.submit(_announced, i, j.to_dict()): (i, j)
                           for i, j in enumerate(jobs)}
            lost: list[tuple[int, Job]] = []
            for fut in as_completed(futures):
                index, job = futures[fut]
                try:
                    record = fut.result()
                except BrokenProcessPool:
                    lost.append((index, job))
                    continue
                yield job, record, False
            running = {v for v in slots if v >= 0}
            for index, job in lost:
                yield job, None, index in running
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def run(self, jobs: Iterable[Job]) -> Iterator[Result]:
        todo = list(jobs)
        while todo:
            suspects, unstarted = [], []
            for job, record, was_running in self._batch(todo, self.workers):
                if record is not None:
                    yield job, record
                elif was_running:
                    suspects.append(job)
                else:
                    unstarted.append(job)
            if len(unstarted) == len(todo):  # no progress at all: isolate every job
                suspects, unstarted = unstarted, []
            for job in suspects:  # alone, so a second death names the culprit
                for j, record, _ in self._batch([job], 1):
                    yield j, record if record is not None else _failure(
                        j, "worker process died while running this job (twice)")
            todo = unstarted

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None


# -- Dask -----------------------------------------------------------------------------------
class DaskEngine:
    """Jobs as tasks on a Dask cluster: ``DaskEngine("tcp://host:8786")`` or an existing
    ``distributed.Client``. Workers need this package installed (and, for map files, the same
    paths: ``paper:`` and ``movingai:`` problems are read where the job runs)."""

    def __init__(self, address_or_client):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - optional extra
            raise RuntimeError("--dask needs the 'dask' extra: pip install "
                               "'improved_astar[dask]'") from None
        if isinstance(address_or_client, Client):
            self._client, self._own = address_or_client, False
        else:
            self._client, self._own = Client(address_or_client, timeout="20s"), True
        self.workers = max(1, sum(self._client.nthreads().values()))
        self._futures: list = []

    def run(self, jobs: Iterable[Job]) -> Iterator[Result]:
        from distributed import as_completed

        by_key = {}
        futures = []
        for job in jobs:
            fut = self._client.submit(_run, job.to_dict(), key=f"bench-{job.job_id}",
                                      pure=False)
            by_key[fut.key] = job
            futures.append(fut)
        self._futures = futures
        for fut in as_completed(futures):
            job = by_key[fut.key]
            try:
                record = fut.result()
            except Exception as exc:  # e.g. KilledWorker after repeated worker deaths
                record = _failure(job, f"dask: {type(exc).__name__}: {exc}")
            fut.release()
            yield job, record

    def close(self) -> None:
        for fut in self._futures:
            fut.cancel()
        self._futures = []
        if self._own:
            self._client.close()


def make_engine(workers: int | None = None, dask: str | None = None):
    """``dask`` address -> :class:`DaskEngine`; ``workers == 0`` -> in-process; else local
    worker processes (``None`` = one per CPU)."""
    if dask:
        return DaskEngine(dask)
    if workers == 0:
        return InProcessEngine()
    return ProcessEngine(workers)
