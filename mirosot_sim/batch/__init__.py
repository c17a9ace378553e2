"""Batches of headless matches: every scenario x every seed, on local processes or on Ray.

``mirosot-sim batch`` (:mod:`mirosot_sim.cli.batch`) is the command; from Python::

    from mirosot_sim.batch import LocalExecutor, run_batch

    report = run_batch(["scenarios/defend.yaml"], range(0, 20), executor=LocalExecutor(2),
                       out_dir="batch-out")
    report.summary["scenarios"][0]["expectations"]["pass_rate"]

Modules: :mod:`.jobs` (what to play), :mod:`.worker` (one match in a worker), :mod:`.executors`
(local processes) and :mod:`.ray_backend` (Ray tasks), :mod:`.results` (results.jsonl),
:mod:`.summary` (per-scenario figures), :mod:`.baseline`, :mod:`.stats` and :mod:`.signed_rank`
(regression check), :mod:`.progress` (the bar), :mod:`.runner` (all of it together),
:mod:`.report` (the HTML report); ``mirosot-sim compare``: :mod:`.headtohead` (pairs with the
sides swapped, their figures, the run), :mod:`.sprt` (the sequential test) and
:mod:`.compare_report`. Simulated time in s, wall time
in s, plan time in ms.
"""

from mirosot_sim.batch.baseline import Comparison, compare, load_baseline
from mirosot_sim.batch.executors import Executor, LocalExecutor
from mirosot_sim.batch.jobs import Job, parse_seeds
from mirosot_sim.batch.results import deterministic_view, read_results
from mirosot_sim.batch.runner import BatchReport, run_batch

__all__ = [
    "BatchReport",
    "Comparison",
    "Executor",
    "Job",
    "LocalExecutor",
    "compare",
    "deterministic_view",
    "load_baseline",
    "parse_seeds",
    "read_results",
    "run_batch",
]
