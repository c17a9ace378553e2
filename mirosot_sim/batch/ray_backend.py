"""The Ray backend: each match is a Ray task (``--backend ray``, the ``ray`` extra).

``--ray-address auto`` (or ``ray://host:10001``, ``host:6379``) joins a running cluster; no
address starts a local Ray for the batch (``--jobs`` CPUs, no dashboard) and shuts it down at
the end. When the calling process has already called ``ray.init`` that Ray is used as it is and
left running. Tasks run :func:`mirosot_sim.batch.worker.play_job` with one CPU each and no
retries (a retried match would play the same result again, and a crash is a result: the task is
recorded as failed with Ray's error). ``--jobs`` also caps the tasks in flight.

Workers load each scenario from its path, like local workers: on a cluster of several machines
the scenario and config files (and the strategies' packages) must be at the same paths on every
node, or be shipped with a Ray ``runtime_env``.

Stop signals: the driver waits for tasks in steps of ``POLL_S`` so that SIGINT, SIGTERM and
SIGHUP are handled like with local workers: the tasks in flight are cancelled with
``force=True`` (Ray kills their worker processes), the Ray this batch started is shut down,
and the finished results are kept. The handlers are put back after ``ray.init`` (which puts in
a SIGTERM handler of its own). A driver killed with SIGKILL cannot cancel anything: Ray's own
fate sharing ends a local Ray's processes and the driver's tasks when the driver's process is
gone (the raylet notices the dead driver); on a cluster joined with ``--ray-address`` the
running tasks of a dead driver are ended by Ray when it notices the job is gone.

Ray is imported here only, when the backend runs.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Iterable, Iterator, Sized
from typing import Any

from mirosot_sim.batch.jobs import Job
from mirosot_sim.batch.results import Record, failed_record
from mirosot_sim.batch.worker import play_job
from mirosot_sim.errors import InputError

INSTALL_HINT = "pip install 'mirosot-sim[ray]'"
#: How often (s) the driver looks up from waiting for tasks (a stop signal is handled then).
POLL_S = 0.25


def _stop_handlers() -> dict[int, Any]:
    """The handlers of the stop signals now (main thread only; else none)."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    names = ("SIGINT", "SIGTERM", "SIGHUP")
    return {s: signal.getsignal(s) for n in names if (s := getattr(signal, n, None)) is not None}


def import_ray() -> Any:
    """``import ray``, or an InputError naming the extra to install."""
    try:
        import ray
    except ModuleNotFoundError as exc:
        raise InputError(
            f"the ray backend needs Ray ({exc.name} is not installed): {INSTALL_HINT}",
            source="<command line>",
            key="--backend",
        ) from None
    return ray


class RayExecutor:
    """Matches as Ray tasks; see the module docstring."""

    name = "ray"

    def __init__(self, address: str | None = None, max_in_flight: int | None = None) -> None:
        self.address = address
        self.max_in_flight = max_in_flight

    def describe(self) -> str:
        where = f"cluster at {self.address}" if self.address else "local Ray"
        cap = f", at most {self.max_in_flight} at once" if self.max_in_flight else ""
        return f"ray, {where}{cap}"

    def _init(self, ray: Any) -> bool:
        """Start or join Ray unless it is up already; True when this call started it."""
        if ray.is_initialized():
            return False
        kwargs: dict[str, Any] = {"logging_level": logging.WARNING}
        handlers = _stop_handlers()
        try:
            if self.address:
                ray.init(address=self.address, **kwargs)
            else:
                ray.init(num_cpus=self.max_in_flight, include_dashboard=False, **kwargs)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise InputError(
                f"cannot start or join Ray: {exc}",
                source="<command line>",
                key="--ray-address",
            ) from None
        finally:  # ray.init puts in a SIGTERM handler of its own: ours stop the batch cleanly
            for signum, handler in handlers.items():
                signal.signal(signum, handler)
        return True

    def run(self, jobs: Iterable[Job]) -> Iterator[Record]:
        """Jobs are taken from ``jobs`` as tasks finish (at most ``max_in_flight`` at once), so
        a lazy iterable can stop giving jobs once its caller knows enough."""
        ray = import_ray()
        started_here = self._init(ray)
        in_flight: dict[Any, Job] = {}
        try:
            task = ray.remote(num_cpus=1, max_retries=0)(play_job)
            queue = iter(jobs)
            if isinstance(jobs, Sized):
                cap = self.max_in_flight or max(1, len(jobs))
            else:
                cap = self.max_in_flight or 2 * int(ray.cluster_resources().get("CPU", 1))
            more = True
            while more or in_flight:
                while more and len(in_flight) < cap:
                    job = next(queue, None)
                    if job is None:
                        more = False
                        break
                    in_flight[task.remote(job)] = job
                if not in_flight:
                    break
                # a timeout, so that a stop signal's handler gets to run in between
                done, _ = ray.wait(list(in_flight), num_returns=1, timeout=POLL_S)
                for ref in done:
                    job = in_flight.pop(ref)
                    try:
                        record: Record = ray.get(ref)
                    except Exception as exc:  # the task's worker died, or Ray failed it
                        text = str(exc).strip().splitlines()
                        detail = text[0] if text else ""
                        record = failed_record(job, f"ray: {type(exc).__name__}: {detail}")
                    yield record
        finally:
            for ref in in_flight:  # interrupted: nobody will read these
                ray.cancel(ref, force=True)
            if started_here:
                ray.shutdown()
