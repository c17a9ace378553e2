"""Executors: where a batch's matches are played. Each yields records as matches finish.

- :class:`LocalExecutor`: ``--jobs N`` worker processes on this machine
  (``concurrent.futures.ProcessPoolExecutor``, ``spawn`` start method: a fresh interpreter that
  inherits no threads, locks or pymunk spaces from the parent; each worker loads the scenario
  from its path). Every match runs in a worker, with ``--jobs 1`` too, so a match that brings
  its process down (a segfault, ``os._exit``) is caught like any other failure: the matches
  that were running when a worker died are played again one at a time, in a pool of their own,
  and the one that kills its worker again is recorded as failed; the batch goes on. When the
  batch is interrupted (a signal, an exception in the caller) the worker processes are ended
  at once (SIGTERM, then SIGKILL after ``STOP_GRACE_S``) rather than left to finish matches
  nobody will read; a worker whose parent died ends by itself (see :mod:`.worker`).
- :class:`~mirosot_sim.batch.ray_backend.RayExecutor`: tasks on a Ray cluster (the ``ray``
  extra, imported only there).

Results depend only on (scenario, seed): not on the executor, the number of workers or the
order in which matches finish.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
from collections.abc import Generator, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from mirosot_sim.batch.jobs import Job
from mirosot_sim.batch.results import Record, failed_record
from mirosot_sim.batch.worker import init_worker, play_job

#: How often (s) the parent drains the workers' "started" queue while it waits for results.
POLL_S = 0.25
#: Jobs in flight per worker process (the one playing and the next ones queued).
QUEUED_PER_WORKER = 2
#: How long (s) a worker may take to end after SIGTERM before it is killed.
STOP_GRACE_S = 1.0
WORKER_DIED = (
    "worker process died while playing this match (a crash in the strategy or the simulator; "
    "played again alone, it died again)"
)

WORKER_NO_START = (
    "worker process died before the match started (a script that runs a batch needs "
    "`if __name__ == '__main__':` around it: spawned workers import the main module again)"
)


class Executor(Protocol):
    """Plays jobs and yields one record per job, in the order they finish."""

    name: str

    def run(self, jobs: Iterable[Job]) -> Iterator[Record]: ...

    def describe(self) -> str: ...


class LocalExecutor:
    """``workers`` processes on this machine; see the module docstring."""

    name = "local"

    def __init__(self, workers: int, start_method: str = "spawn") -> None:
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self.context = multiprocessing.get_context(start_method)

    def describe(self) -> str:
        return f"local, {self.workers} process{'es' if self.workers != 1 else ''}"

    def run(self, jobs: Iterable[Job]) -> Iterator[Record]:
        """Records as matches finish. Jobs are taken from ``jobs`` as workers free up (a few
        queued ahead of each), so a lazy iterable can stop giving jobs once its caller knows
        enough; the matches already given are finished."""
        pending: Iterator[Job] = iter(jobs)
        while True:
            unfinished, started = yield from self._pool_pass(pending, self.workers)
            if not unfinished:
                return
            suspects = [j for j in unfinished if j.key in started]
            if not suspects:  # the pool broke before any of them started
                for job in itertools.chain(unfinished, pending):
                    yield failed_record(job, WORKER_NO_START)
                return
            for job in suspects:  # alone, so that a crash names its match
                again, _ = yield from self._pool_pass(iter([job]), 1)
                if again:
                    yield failed_record(job, WORKER_DIED)
            pending = itertools.chain([j for j in unfinished if j.key not in started], pending)

    def _pool_pass(
        self, jobs: Iterator[Job], workers: int
    ) -> Generator[Record, None, tuple[list[Job], set[tuple[str, int]]]]:
        """Play ``jobs`` in one pool, ``QUEUED_PER_WORKER`` per worker in flight; returns the
        jobs a dead worker left unfinished (the rest of ``jobs`` is not taken), and the keys of
        the jobs that had started (a match that killed its worker is among them)."""
        first = next(jobs, None)
        if first is None:
            return [], set()
        started_queue = self.context.SimpleQueue()
        started: set[tuple[str, int]] = set()
        unfinished: list[Job] = []
        finished = False
        pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=self.context,
            initializer=init_worker,
            initargs=(started_queue, os.getpid()),
        )
        window = QUEUED_PER_WORKER * workers
        futures: dict[Future[Record], Job] = {}
        not_done: set[Future[Record]] = set()
        broken = False

        def give(job: Job) -> None:
            nonlocal broken
            try:
                future = pool.submit(play_job, job)
            except BrokenProcessPool:  # a worker died before any of its futures said so
                unfinished.append(job)
                broken = True
                return
            futures[future] = job
            not_done.add(future)

        def refill() -> None:
            while not broken and len(not_done) < window:
                job = next(jobs, None)
                if job is None:
                    return
                give(job)

        try:
            give(first)
            refill()
            while not_done:
                done, not_done = wait(not_done, timeout=POLL_S, return_when=FIRST_COMPLETED)
                _drain(started_queue, started)
                for future in done:
                    job = futures.pop(future)
                    try:
                        record = future.result()
                    except BrokenProcessPool:
                        unfinished.append(job)
                        broken = True
                        continue
                    except Exception as exc:  # e.g. a record that does not pickle
                        record = failed_record(job, f"worker: {type(exc).__name__}: {exc}")
                    yield record
                refill()
            _drain(started_queue, started)
            finished = True
        finally:
            if not finished:  # interrupted: stop the matches nobody will read
                _stop_workers(pool)
            pool.shutdown(wait=finished and not unfinished, cancel_futures=True)
            started_queue.close()
        return unfinished, started


def _drain(queue: Any, started: set[tuple[str, int]]) -> None:
    while not queue.empty():
        _pid, scenario, seed = queue.get()
        started.add((scenario, seed))


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End the pool's worker processes now: SIGTERM, then SIGKILL for any still alive."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(STOP_GRACE_S)
        if p.is_alive():
            p.kill()
            p.join(STOP_GRACE_S)
