"""Benchmark of ``compare``: its throughput with N jobs against one, the statistics' share of a
run, and the sequential test's error rates on simulated pairs.

``mirosot-sim bench compare`` (or ``tools/bench_compare.py``) plays the same head-to-head
(``--pairs`` seeds, each twice with the sides swapped: the built-in kick-off scenario of
``bench batch``, ``--new`` against ``--old``, ``--duration`` simulated seconds a match) with
``--jobs 1`` and with ``--jobs N`` (default 2) and prints one JSON object:

- ``speedup``: throughput (matches per wall second) with N jobs over one job, the whole run as
  the command runs it (worker start-up, playing, results.jsonl, compare.json); the issue asks
  for >= 1.7 with 2 jobs on 2 cores, the batch's own figure (``bench batch``);
- ``stats_share``: the time the pairs' figures, the test and the verdict took (``stats_time_s``
  of compare.json) over the run's wall time; the issue asks for under 1 %;
- ``same_verdict``: both runs gave the same document (all but the wall-clock fields);
- ``sprt_simulation``: for ``--sprt`` (default 0,-0.5) at alpha = beta = 0.05, the false-positive
  and false-negative rates and the mean pairs of ``--tests`` simulated SPRTs on pairs drawn
  from overdispersed scores (as ``tests/batch/test_sprt.py``), and the seconds they took.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from mirosot_sim.batch.executors import LocalExecutor
from mirosot_sim.batch.headtohead import run_compare
from mirosot_sim.batch.sprt import simulate
from mirosot_sim.bench.batch import BENCH_SCENARIO, SPEEDUP_FLOOR

#: The statistics' share of a run the issue allows.
STATS_SHARE_CEILING = 0.01
_WALL_FIELDS = ("wall_time_s", "stats_time_s", "backend")


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="mirosot-sim bench compare",
        description="compare throughput with N jobs against one, statistics' share, SPRT rates.",
    )
    p.add_argument("--pairs", type=int, default=6, help="seeds, each played twice (6)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes to compare with 1 (2)")
    p.add_argument("--duration", type=float, default=30.0, help="simulated s per match (30)")
    p.add_argument("--new", default="strikers", help="the new team (strikers)")
    p.add_argument("--old", default="default", help="the old team (default)")
    p.add_argument("--tests", type=int, default=4000, help="simulated SPRTs per hypothesis (4000)")
    p.add_argument("--sprt", default="0,-0.5", help="D0,D1 of the simulated SPRTs (0,-0.5)")
    p.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = p.parse_args(argv)
    if args.pairs < 1 or args.jobs < 2 or not args.duration > 0 or args.tests < 1:
        p.error("--pairs and --tests must be >= 1, --jobs >= 2, --duration > 0")
    return args


def _simulated_pairs(rng: np.random.Generator, shift: float, tests: int, pairs: int) -> Any:
    mu, r = 1.5, 1.5

    def goals(mean: float) -> Any:
        return rng.negative_binomial(r, r / (r + mean), (tests, pairs, 2))

    return (goals(mu + shift / 2) - goals(mu - shift / 2)).mean(axis=2).astype(float)


def sprt_rates(d0: float, d1: float, tests: int, max_pairs: int = 600) -> dict[str, Any]:
    """Error rates and mean pairs of ``tests`` simulated SPRTs each way (seeded)."""
    rng = np.random.default_rng(25)
    t0 = time.perf_counter()
    fp, fp_n = simulate(_simulated_pairs(rng, d0, tests, max_pairs), d0, d1)
    fn, fn_n = simulate(_simulated_pairs(rng, d1, tests, max_pairs), d0, d1)
    return {
        "d0": d0,
        "d1": d1,
        "alpha": 0.05,
        "beta": 0.05,
        "tests_each": tests,
        "false_positive_rate": round(float(np.mean(fp == 1)), 4),
        "false_negative_rate": round(float(np.mean(fn == 0)), 4),
        "undecided_at_600_pairs": round(float(np.mean(fp < 0) + np.mean(fn < 0)) / 2, 4),
        "mean_pairs_d0_true": round(float(fp_n.mean()), 1),
        "mean_pairs_d1_true": round(float(fn_n.mean()), 1),
        "seconds": round(time.perf_counter() - t0, 3),
    }


def _run(scenario: str, args: argparse.Namespace, jobs: int, out: Path) -> tuple[float, Any]:
    t0 = time.perf_counter()
    report = run_compare(
        scenario,
        new=args.new,
        old=args.old,
        seeds=range(args.pairs),
        executor=LocalExecutor(jobs),
        out_dir=out,
        duration_s=args.duration,
        progress=False,
    )
    return time.perf_counter() - t0, report


def main(argv: list[str] | None = None) -> int:
    args = parse_args(list(sys.argv[1:] if argv is None else argv))
    d0, d1 = (float(v) for v in args.sprt.split(","))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    with tempfile.TemporaryDirectory(prefix="mirosot-bench-compare-") as tmp:
        scenario = str(Path(tmp) / "bench_kickoff.yaml")
        Path(scenario).write_text(BENCH_SCENARIO, encoding="utf-8")
        wall_one, one = _run(scenario, args, 1, Path(tmp) / "one")
        wall_many, many = _run(scenario, args, args.jobs, Path(tmp) / "many")
    matches = 2 * args.pairs
    speedup = wall_one / wall_many
    share = max(one.document["stats_time_s"] / wall_one, many.document["stats_time_s"] / wall_many)

    def view(doc: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in doc.items() if k not in _WALL_FIELDS}

    same = view(one.document) == view(many.document)
    out = {
        "benchmark": "compare",
        "new": args.new,
        "old": args.old,
        "pairs": args.pairs,
        "matches": matches,
        "sim_time_s_per_match": args.duration,
        "jobs": args.jobs,
        "wall_s_1_job": round(wall_one, 3),
        f"wall_s_{args.jobs}_jobs": round(wall_many, 3),
        "throughput_1_job_matches_per_s": round(matches / wall_one, 3),
        f"throughput_{args.jobs}_jobs_matches_per_s": round(matches / wall_many, 3),
        "speedup": round(speedup, 3),
        "speedup_floor": SPEEDUP_FLOOR,
        "stats_time_s": [one.document["stats_time_s"], many.document["stats_time_s"]],
        "stats_share": round(share, 5),
        "stats_share_ceiling": STATS_SHARE_CEILING,
        "same_verdict": same,
        "verdict": many.document["verdict"],
        "sprt_simulation": sprt_rates(d0, d1, args.tests),
        "load_average_1min": None if load is None else round(load, 2),
        "python": platform.python_version(),
    }
    print(json.dumps(out))
    if not same:
        return 1
    missed = speedup < SPEEDUP_FLOOR or share >= STATS_SHARE_CEILING
    return 1 if args.check and missed else 0
