"""The Ray backend: each match is a Ray task (``--backend ray``, the ``ray`` extra).

``--ray-address auto`` (or ``ray://host:10001``, ``host:6379``) joins a running cluster; no
address starts a local Ray for the batch (``--jobs`` CPUs, no dashboard) and shuts it down at
the end. When the calling process has already called ``ray.init`` that Ray is used as it is and
left running. Tasks run :func:`mirosot_sim.batch.worker.play_job` with one CPU each and no
retries by Ray: a task whose worker process died (killed from outside, a node lost) is submitted
again once by the driver, as the local backend plays such a match again; when it dies again it
is recorded as failed with Ray's error and marked ``lost``, so that ``--resume`` plays it again.
``--jobs`` also caps the tasks in flight. An address given with ``--ray-address`` is tried
first (a TCP connection within ``CONNECT_TIMEOUT_S``): nothing listening there is bad input,
named, at once, where ``ray.init`` would wait for ever.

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

import contextlib
import logging
import signal
import socket
import threading
from collections.abc import Iterable, Iterator, Mapping, Sized
from typing import Any

from mirosot_sim.batch.jobs import Job
from mirosot_sim.batch.results import Record, failed_record
from mirosot_sim.batch.worker import play_job
from mirosot_sim.errors import InputError

INSTALL_HINT = "pip install 'mirosot-sim[ray]'"
#: How often (s) the driver looks up from waiting for tasks (a stop signal is handled then).
POLL_S = 0.25
#: How long (s) an address given with ``--ray-address`` may take to accept a TCP connection.
CONNECT_TIMEOUT_S = 5.0
#: Ray's default ports of a cluster's head: the GCS (``host``) and the Ray client (``ray://``).
DEFAULT_GCS_PORT, DEFAULT_CLIENT_PORT = 6379, 10001


def check_reachable(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """InputError naming ``address`` when nothing accepts a TCP connection there (``auto``,
    which Ray looks up itself, is not tried)."""
    if address == "auto":
        return
    client = address.startswith("ray://")
    rest = address.removeprefix("ray://")
    host, _, port_text = rest.rpartition(":") if ":" in rest else (rest, "", "")
    try:
        port = (
            int(port_text) if port_text else (DEFAULT_CLIENT_PORT if client else DEFAULT_GCS_PORT)
        )
    except ValueError:
        raise InputError(
            f"{address!r} is not HOST:PORT, ray://HOST:PORT or auto",
            source="<command line>",
            key="--ray-address",
        ) from None
    try:
        with socket.create_connection((host.strip("[]") or "127.0.0.1", port), timeout_s):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise InputError(
            f"nothing answers at {address} ({reason} within {timeout_s:g} s): is the Ray "
            "cluster up there? (ray start --head)",
            source="<command line>",
            key="--ray-address",
        ) from None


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
        if self.address:
            check_reachable(self.address)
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
        tried_again: set[tuple[str, int]] = set()
        try:
            task = ray.remote(num_cpus=1, max_retries=0)(play_job)
            queue = iter(jobs)
            if isinstance(jobs, Sized):
                cap = self.max_in_flight or max(1, len(jobs))
            else:
                cap = self.max_in_flight or 2 * int(ray.cluster_resources().get("CPU", 1))
            again: list[Job] = []  # jobs whose worker died, tried once more before new ones
            more = True
            while more or again or in_flight:
                while (more or again) and len(in_flight) < cap:
                    job = again.pop() if again else next(queue, None)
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
                        if job.key not in tried_again:  # once more, as the local backend does
                            tried_again.add(job.key)
                            again.append(job)
                            continue
                        text = str(exc).strip().splitlines()
                        detail = text[0] if text else ""
                        error = f"ray: {type(exc).__name__}: {detail}"
                        record = failed_record(job, error, lost=True)
                    yield record
        finally:
            _stop(ray, in_flight, started_here)


def _stop(ray: Any, in_flight: Mapping[Any, Job], started_here: bool) -> None:
    """Cancel the tasks nobody will read and shut down the Ray this batch started; whatever
    Ray raises here is not the batch's (its results are written already)."""
    for ref in in_flight:
        with contextlib.suppress(Exception):  # a task that ended meanwhile, a Ray going down
            ray.cancel(ref, force=True)
    if started_here:
        with contextlib.suppress(Exception):  # Ray failing to stop cleanly loses nothing of ours
            ray.shutdown()
