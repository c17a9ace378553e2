"""``mirosot-sim compare SCENARIO.yaml --new STRATEGY --old STRATEGY``: head to head, paired.

Every seed is played twice with the teams swapped between home and away (with ``--opponent``:
new and old each play that pair against every opponent); ``--sprt D0,D1`` plays pairs until a
sequential test decides. See :mod:`mirosot_sim.batch.headtohead` for the pairs and figures and
:mod:`mirosot_sim.batch.sprt` for the test. Writes ``OUT/results.jsonl`` (as batch does) and
``OUT/compare.json``; prints the pairs, the totals, the estimate and the verdict (``--json``:
the document instead).

Exit status: 1 when the new team is worse (the fixed design's signed-rank test at ``--alpha``;
the SPRT accepting a hypothesis below 0) or a match failed; 0 otherwise (undecided too); 2 on
bad input (a strategy that cannot be found, ``--sprt`` not two different numbers, ...); 130 /
143 / 129 when stopped by a signal (the finished matches kept; ``--resume`` continues).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mirosot_sim.cli.argtypes import number
from mirosot_sim.cli.batch import _seeds as seeds_arg
from mirosot_sim.cli.batch import add_progress_every
from mirosot_sim.errors import InputError

SOURCE = "<command line>"
#: Failed matches listed one by one.
MAX_FAILURES_LISTED = 5


def register(sub: Any) -> None:
    from mirosot_sim.batch.headtohead import DEFAULT_ALPHA, DEFAULT_MAX_MATCHES, DEFAULT_OUT_DIR

    p = sub.add_parser(
        "compare",
        help="new strategy against old, sides swapped per seed; fixed seeds or an SPRT",
        description="Play the new team against the old one (or both against --opponent "
        "teams), each seed twice with the sides swapped, and say whether the new team is "
        "worse. Exit 1: new is worse (or a match failed); 0: not worse or undecided; 2: bad "
        "input.",
    )
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    p.add_argument("--new", required=True, metavar="STRATEGY", help="the team under test")
    p.add_argument("--old", required=True, metavar="STRATEGY", help="the team it replaces")
    p.add_argument(
        "--opponent",
        action="append",
        default=[],
        metavar="STRATEGY",
        help="play a gauntlet: new and old each meet this opponent on the same seeds (repeatable)",
    )
    p.add_argument(
        "--seeds",
        type=seeds_arg,
        default=None,
        metavar="A:B",
        help="seeds A to B-1 (default 0:10; with --sprt the seeds it may draw on, from 0)",
    )
    p.add_argument(
        "--sprt",
        type=_hypotheses,
        metavar="D0,D1",
        help="sequential test of D0 against D1 goals a match (e.g. 0,-0.5: half a goal worse)",
    )
    p.add_argument(
        "--alpha",
        type=number("--alpha", lo=0.0, hi=0.5, lo_open=True, hi_open=True),
        default=DEFAULT_ALPHA,
        help="false-positive rate of the SPRT (accepting D1 when D0 holds), or the fixed "
        f"design's one-sided significance (default {DEFAULT_ALPHA:g})",
    )
    p.add_argument(
        "--beta",
        type=number("--beta", lo=0.0, hi=0.5, lo_open=True, hi_open=True),
        default=0.05,
        help="false-negative rate of the SPRT (default 0.05)",
    )
    p.add_argument(
        "--max-matches",
        type=number("--max-matches", whole=True, lo=2),
        default=DEFAULT_MAX_MATCHES,
        metavar="N",
        help=f"the SPRT stops undecided after this many matches (default {DEFAULT_MAX_MATCHES})",
    )
    p.add_argument(
        "--jobs",
        type=number("--jobs", whole=True, lo=1),
        default=None,
        metavar="N",
        help="worker processes (local; default: the CPUs available) or Ray tasks in flight",
    )
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="(default local)")
    p.add_argument("--ray-address", metavar="ADDR", help="join a running Ray cluster")
    p.add_argument(
        "--out",
        default=DEFAULT_OUT_DIR,
        metavar="DIR",
        help=f"where results.jsonl and compare.json go (default {DEFAULT_OUT_DIR}/)",
    )
    p.add_argument(
        "--resume", action="store_true", help="keep the matches already in OUT/results.jsonl"
    )
    p.add_argument(
        "--config", action="append", default=[], metavar="FILE", help="config override file(s)"
    )
    p.add_argument(
        "--duration",
        type=number("--duration", lo=0.0, lo_open=True),
        metavar="S",
        help="simulated seconds per match override",
    )
    p.add_argument("--json", action="store_true", help="print compare.json instead of the text")
    p.add_argument("--report", metavar="FILE.html", help="write a self-contained HTML report")
    add_progress_every(p)
    p.set_defaults(func=run)


def _hypotheses(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        d0, d1 = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--sprt must be D0,D1 (goals a match, e.g. 0,-0.5), got {text!r}"
        ) from None
    if not (abs(d0) < 1e6 and abs(d1) < 1e6) or d0 == d1:
        raise argparse.ArgumentTypeError(f"--sprt needs two different finite numbers, got {text!r}")
    return d0, d1


def _check_strategy(name: str, key: str, scenario: str) -> None:
    """The strategy can be found (built in, or its module imports and has the class)."""
    from pathlib import Path

    from mirosot_sim.strategy.faults import StrategyError
    from mirosot_sim.strategy.registry import resolve

    try:
        resolve(name, import_dirs=(Path(scenario).resolve().parent,))
    except InputError as exc:
        raise InputError(exc.message, source=SOURCE, key=key) from None
    except StrategyError as exc:
        raise InputError(f"importing {name!r} raised: {exc}", source=SOURCE, key=key) from None


def run(args: argparse.Namespace) -> int:
    from mirosot_sim.batch.headtohead import format_compare, run_compare
    from mirosot_sim.batch.sprt import Sprt
    from mirosot_sim.cli.batch import make_executor

    for name, key in [(args.new, "--new"), (args.old, "--old")] + [
        (o, "--opponent") for o in args.opponent
    ]:
        _check_strategy(name, key, args.scenario)
    if args.report:
        from mirosot_sim.cli.outputs import check_output_file

        check_output_file(args.report, "--report")
    test = None
    if args.sprt is not None:
        test = Sprt(args.sprt[0], args.sprt[1], alpha=args.alpha, beta=args.beta)
        seeds = args.seeds if args.seeds is not None else range(0, args.max_matches)
    else:
        seeds = args.seeds if args.seeds is not None else range(0, 10)
    executor = make_executor(args)
    report = run_compare(
        args.scenario,
        new=args.new,
        old=args.old,
        opponents=args.opponent,
        seeds=seeds,
        executor=executor,
        out_dir=args.out,
        config=args.config,
        duration_s=args.duration,
        resume=args.resume,
        test=test,
        max_matches=args.max_matches,
        alpha=args.alpha,
        progress_every=args.progress_every,
        notes=lambda text: print(f"mirosot-sim: {text}", file=sys.stderr),
    )
    doc = report.document
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        print(
            f"compare: {doc['matches']} matches ({report.played} played, {report.kept} kept) on "
            f"{executor.describe()} in {doc['wall_time_s']:.1f} s"
        )
        print(format_compare(doc))
    if args.report:
        from mirosot_sim.batch.compare_report import write_compare_report

        write_compare_report(args.report, doc, ["mirosot-sim", *sys.argv[1:]])
        if not args.json:
            print(f"report: {args.report}")
    failed = [m for o in doc["pairs"] for m in o["matches"] if m["status"] == "failed"]
    for m in failed[:MAX_FAILURES_LISTED]:
        print(f"FAILED seed {m['seed']} {m['home']} v {m['away']}: {m['error']}")
    if len(failed) > MAX_FAILURES_LISTED:
        print(f"... and {len(failed) - MAX_FAILURES_LISTED} more failed matches")
    if doc["failures"]:
        print(f"mirosot-sim: {doc['failures']} match(es) failed", file=sys.stderr)
    return 1 if report.worse or doc["failures"] else 0
