"""What a worker process (or Ray task) does with a :class:`~mirosot_sim.batch.jobs.Job`.

``play_job`` loads the scenario from the job's path (once per process: scenarios are cached by
path, overrides and fingerprint), plays the match headless and returns a plain record (see
:mod:`.results`). It never raises for a match's own failure: a strategy error, a scenario that
does not build, and also ``SystemExit`` (``sys.exit`` in a strategy) or ``KeyboardInterrupt``
raised by a strategy become a failed record with the error text, so one bad match never stops
a batch. (A match that ends its process, ``os._exit`` or a crash, is caught by the executor.)
A failing strategy's record names the team, the strategy, the tick and the author's
``file:line`` (as ``run`` prints it); a ``decide`` over its budget is ended by the match
(``timeout``: worker processes and Ray tasks run matches in their main thread, where the
budget's watchdog can interrupt a call). Own teams import from the scenario's directory and the
directory the batch was started in (``Job.cwd``), on this machine or a Ray node alike.

Local workers are started by :func:`init_worker`: they ignore SIGINT (Ctrl-C reaches the whole
process group; the parent stops the workers itself), and a watchdog thread ends the worker
within ``WATCHDOG_S`` seconds once its parent process is gone (a parent killed by SIGKILL
cannot stop its workers). Nothing in here reads the wall clock except for ``wall_time_s``.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from typing import Any

from mirosot_sim.batch.jobs import Job
from mirosot_sim.batch.results import Record, failed_record, record_from_result
from mirosot_sim.errors import InputError

#: How often (s) a local worker checks that its parent process is still alive.
WATCHDOG_S = 0.5
#: Exit status of a worker whose parent died (128 + SIGKILL, as if killed with it).
ORPHAN_EXIT = 128 + 9

_scenarios: dict[tuple[str, tuple[str, ...], str, tuple[tuple[str, str], ...]], Any] = {}
#: Set by :func:`init_worker`: a queue to which each job's key is put when it starts, so the
#: parent knows which matches were running when a worker process died.
_started: Any = None


def init_worker(started: Any, parent_pid: int | None = None) -> None:
    """Process-pool initializer: remember the parent's "started" queue, ignore Ctrl-C, and
    watch the parent (``parent_pid``) so that an orphaned worker ends by itself."""
    global _started
    _started = started
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is not None:
        threading.Thread(
            target=_watch_parent, args=(parent_pid,), name="parent-watchdog", daemon=True
        ).start()


def _watch_parent(parent_pid: int) -> None:
    """End this process as soon as it is no longer the child of ``parent_pid``."""
    while os.getppid() == parent_pid:
        time.sleep(WATCHDOG_S)
    os._exit(ORPHAN_EXIT)


def _scenario(job: Job) -> Any:
    from mirosot_sim.match.scenario import load_scenario

    cache_key = (job.path, job.config, job.fingerprint, job.teams)
    if cache_key not in _scenarios:
        scenario = load_scenario(job.path, config_overrides=job.config)
        if job.teams:
            scenario = with_teams(scenario, dict(job.teams))
        _scenarios[cache_key] = scenario
    return _scenarios[cache_key]


def with_teams(scenario: Any, strategies: dict[str, str]) -> Any:
    """The scenario with the strategies of some sides replaced (side -> strategy name); a side
    keeps its colour and drops the parameters given for its old strategy."""
    import dataclasses

    from mirosot_sim.match.scenario import TeamSpec

    teams = dict(scenario.teams)
    for side, strategy in strategies.items():
        teams[side] = TeamSpec(strategy, teams[side].colour)
    return dataclasses.replace(scenario, teams=teams)


def play_job(job: Job) -> Record:
    """Play one match; always returns a record (failed when anything raised)."""
    if _started is not None:
        _started.put((os.getpid(), job.scenario, job.seed))
    from mirosot_sim.match.loop import run_match
    from mirosot_sim.strategy.faults import StrategyError
    from mirosot_sim.strategy.registry import add_import_dirs

    wall0 = time.perf_counter()
    try:
        if job.cwd:
            add_import_dirs((job.cwd,))
        scenario = _scenario(job)
        result = run_match(scenario, seed=job.seed, duration_s=job.duration_s)
    except InputError as exc:  # e.g. a strategy that cannot be imported or built
        if not exc.source:
            exc = InputError(exc.message, source=job.path, key="teams")
        return failed_record(job, exc.one_line(), time.perf_counter() - wall0)
    except StrategyError as exc:  # a strategy's constructor (or its module) raised
        return failed_record(job, str(exc), time.perf_counter() - wall0)
    except (SystemExit, KeyboardInterrupt) as exc:  # raised by a strategy: this match fails
        return failed_record(job, _describe_exit(exc), time.perf_counter() - wall0)
    except Exception as exc:  # anything else a match can raise: report it, go on
        return failed_record(job, f"{type(exc).__name__}: {exc}", time.perf_counter() - wall0)
    return record_from_result(job, result.to_dict())


def _describe_exit(exc: BaseException) -> str:
    if isinstance(exc, SystemExit):
        return f"the match called sys.exit({exc.code!r}) (SystemExit in a strategy)"
    return "KeyboardInterrupt raised inside the match (by a strategy)"
