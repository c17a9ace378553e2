"""``mirosot-sim batch SCENARIO.yaml...``: play scenarios x seeds headless, summarise, compare.

Writes ``OUT/results.jsonl`` (one line per match, as matches finish) and ``OUT/summary.json``
(default ``OUT`` is ``batch-out``), prints the per-scenario table, and with ``--baseline`` the
comparison (see :mod:`mirosot_sim.batch.baseline` for the tests). A progress bar goes to stderr
when it is a terminal.

Exit status: 0 when every match was played and nothing regressed; 1 when a metric regressed
against ``--baseline`` or when any match failed (a strategy raising, a scenario that does not
build, a worker that died: the batch plays the others, then reports them); 2 on bad input (a
scenario or config file that does not exist, ``--seeds`` that is not A:B with 0 <= A < B,
``--jobs`` below 1, a baseline or results.jsonl (``--resume``) that does not check, an output
path that cannot be written: all found before the first match); 130 / 143 / 129 when stopped by
SIGINT / SIGTERM / SIGHUP: the workers are stopped, the finished results are kept in
results.jsonl and summarised in summary.json, ``--resume`` continues.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from mirosot_sim.cli.argtypes import number
from mirosot_sim.errors import InputError

#: Failed matches listed one by one before the rest are only counted.
MAX_FAILURES_LISTED = 10


def register(sub: Any) -> None:
    from mirosot_sim.batch.baseline import DEFAULT_ALPHA, DEFAULT_DETECT_GOALS
    from mirosot_sim.batch.jobs import DEFAULT_OUT_DIR, DEFAULT_SEEDS
    from mirosot_sim.batch.report import VIDEO_CHOICES

    seeds = f"{DEFAULT_SEEDS.start}:{DEFAULT_SEEDS.stop}"
    p = sub.add_parser(
        "batch",
        help="play scenarios x seeds headless, summarise, compare with a baseline",
        description="Play every scenario with every seed headless (local processes or Ray), "
        "write OUT/results.jsonl and OUT/summary.json, print a table per scenario and compare "
        "with a baseline. Exit 0: all played, no regression; 1: a regression or a failed "
        "match; 2: bad input.",
    )
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO.yaml")
    p.add_argument(
        "--seeds",
        type=_seeds,
        default=DEFAULT_SEEDS,
        metavar="A:B",
        help=f"seeds A to B-1, like a Python range (default {seeds})",
    )
    p.add_argument(
        "--jobs",
        type=number("--jobs", whole=True, lo=1),
        default=None,
        metavar="N",
        help="worker processes (local; default: the CPUs available) or Ray tasks in flight "
        "(ray; default: as many as the cluster runs)",
    )
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="(default local)")
    p.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="join a running Ray cluster ('auto', 'ray://host:10001'); without it the ray "
        "backend starts a local Ray",
    )
    p.add_argument(
        "--out",
        default=DEFAULT_OUT_DIR,
        metavar="DIR",
        help=f"where results.jsonl and summary.json go (default {DEFAULT_OUT_DIR}/)",
    )
    p.add_argument(
        "--baseline", metavar="FILE", help="compare with this baseline (exit 1 if worse)"
    )
    p.add_argument(
        "--save-baseline", metavar="FILE", help="store this batch's summary as a baseline"
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the results already in OUT/results.jsonl and play only the missing ones "
        "(without it results.jsonl starts empty)",
    )
    p.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="FILE",
        help="config override file(s), applied after each scenario's own",
    )
    p.add_argument(
        "--duration",
        type=number("--duration", lo=0.0, lo_open=True),
        metavar="S",
        help="simulated seconds per match override",
    )
    p.add_argument(
        "--alpha",
        type=number("--alpha", lo=0.0, hi=0.5, lo_open=True, hi_open=True),
        default=DEFAULT_ALPHA,
        help=f"significance of each regression test, one-sided (default {DEFAULT_ALPHA:g})",
    )
    p.add_argument(
        "--detect",
        type=number("--detect", lo=0.0, lo_open=True),
        default=DEFAULT_DETECT_GOALS,
        metavar="GOALS",
        help="the drop in goal difference per match the comparison says how many seeds would "
        f"find at 80%% power (default {DEFAULT_DETECT_GOALS:g})",
    )
    p.add_argument(
        "--report",
        metavar="FILE.html",
        help="write a self-contained HTML report (charts inline, opens offline)",
    )
    p.add_argument(
        "--videos-of",
        choices=VIDEO_CHOICES,
        default="none",
        help="re-play these matches with the recorder into videos/ beside the report and link "
        "them (default none; needs the render extra)",
    )
    p.add_argument(
        "--replays-of",
        choices=VIDEO_CHOICES,
        default="none",
        help="re-play these matches into HTML replays in replays/ beside the report and link "
        "them (default none)",
    )
    add_progress_every(p)
    p.set_defaults(func=run)


def add_progress_every(p: Any) -> None:
    """``--progress-every N``: the plain progress lines when stderr is not a terminal."""
    p.add_argument(
        "--progress-every",
        type=number("--progress-every", whole=True, lo=1),
        default=10,
        metavar="N",
        help="when stderr is not a terminal, a progress line per N matches (default 10)",
    )


def _seeds(text: str) -> range:
    from mirosot_sim.batch.jobs import parse_seeds

    try:
        return parse_seeds(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def available_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def make_executor(args: argparse.Namespace) -> Any:
    if args.backend == "ray":
        from mirosot_sim.batch.ray_backend import RayExecutor, check_reachable, import_ray

        import_ray()  # fail now, with the install hint, rather than after loading scenarios
        if args.ray_address:  # nothing there: say so now, before results.jsonl is started
            check_reachable(args.ray_address)
        return RayExecutor(address=args.ray_address, max_in_flight=args.jobs)
    if args.ray_address:
        raise InputError(
            "--ray-address needs --backend ray", source="<command line>", key="--ray-address"
        )
    from mirosot_sim.batch.executors import LocalExecutor

    return LocalExecutor(args.jobs or available_cpus())


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from mirosot_sim.batch.baseline import compare, format_comparison, load_baseline, save_baseline
    from mirosot_sim.batch.runner import run_batch

    baseline = load_baseline(args.baseline) if args.baseline else None  # bad file: exit 2 now
    _check_report_args(args)
    check_outputs(args)
    executor = make_executor(args)
    report = run_batch(
        args.scenarios,
        args.seeds,
        executor=executor,
        out_dir=args.out,
        config=args.config,
        duration_s=args.duration,
        resume=args.resume,
        notes=lambda text: print(f"mirosot-sim: {text}", file=sys.stderr),
        progress_every=args.progress_every,
    )
    info = report.summary["batch"]
    resumed = f", {report.kept} kept from {report.results_path}" if args.resume else ""
    print(
        f"batch: {info['matches']} matches ({report.played} played{resumed}) on "
        f"{executor.describe()} in {info['wall_time_s']:.1f} s"
    )
    print(_table(report.summary["scenarios"]))
    failures = report.failures
    for rec in failures[:MAX_FAILURES_LISTED]:
        print(f"FAILED {rec['scenario']} seed {rec['seed']}: {rec['error']}")
    if len(failures) > MAX_FAILURES_LISTED:
        print(f"... and {len(failures) - MAX_FAILURES_LISTED} more failed matches")
    regressed = False
    comparison = None
    if baseline is not None:
        current = {s["scenario"]: s["per_match"] for s in report.summary["scenarios"]}
        comparison = compare(baseline, current, alpha=args.alpha, detect=args.detect)
        print(format_comparison(comparison))
        regressed = bool(comparison.regressions)
    if args.report:
        _write_report(args, report, baseline, comparison)
    if args.save_baseline:
        save_baseline(Path(args.save_baseline), report.summary)
        print(f"baseline saved to {args.save_baseline}")
    print(f"results: {report.results_path}  summary: {report.summary_path}")
    if failures:
        print(f"mirosot-sim: {len(failures)} match(es) failed", file=sys.stderr)
    return 1 if failures or regressed else 0


def _check_report_args(args: argparse.Namespace) -> None:
    """``--videos-of`` needs ``--report`` and the render extra; the report's folder must exist."""
    if args.videos_of != "none" and not args.report:
        raise InputError("--videos-of needs --report", source="<command line>", key="--videos-of")
    if args.replays_of != "none" and not args.report:
        raise InputError("--replays-of needs --report", source="<command line>", key="--replays-of")
    if args.videos_of != "none":
        from mirosot_sim.render import backend

        backend.pygame("--videos-of")
        backend.av("--videos-of")


def check_outputs(args: argparse.Namespace) -> None:
    """Every path the batch writes (OUT, its results.jsonl and summary.json, the report and its
    videos/, the saved baseline), checked before the first match: writable, none another of
    them or an input (a scenario, a config, the baseline); see :mod:`mirosot_sim.cli.outputs`."""
    from pathlib import Path

    from mirosot_sim.batch.report import REPLAYS_DIR, VIDEOS_DIR
    from mirosot_sim.batch.results import RESULTS_NAME, SUMMARY_NAME
    from mirosot_sim.cli.outputs import Output
    from mirosot_sim.cli.outputs import check_outputs as check
    from mirosot_sim.cli.run import input_files

    out = Path(args.out)
    outputs = [
        Output("--out", str(out), directory=True),
        Output("--out", str(out / RESULTS_NAME)),
        Output("--out", str(out / SUMMARY_NAME)),
        Output("--report", args.report or ""),
        Output("--save-baseline", args.save_baseline or ""),
    ]
    if args.report and args.videos_of != "none":
        folder = Path(args.report).parent / VIDEOS_DIR
        outputs.append(Output("--videos-of", str(folder), directory=True))
    if args.report and args.replays_of != "none":
        folder = Path(args.report).parent / REPLAYS_DIR
        outputs.append(Output("--replays-of", str(folder), directory=True))
    check(outputs, [*input_files(args), ("--baseline", args.baseline or "")])


def _write_report(args: argparse.Namespace, report: Any, baseline: Any, comparison: Any) -> None:
    from mirosot_sim.batch.report import ReportData, record_videos, write_report

    videos = record_videos(
        report.records, args.report, args.videos_of, config=args.config, duration_s=args.duration
    )
    replays = record_videos(
        report.records,
        args.report,
        args.replays_of,
        config=args.config,
        duration_s=args.duration,
        replays=True,
    )
    links: dict[tuple[str, int], list[str]] = {}
    for found in (videos, replays):
        for key, link in found.items():
            links.setdefault(key, []).append(link)
    data = ReportData(
        summary=report.summary,
        records=report.records,
        baseline=baseline,
        comparison=comparison,
        command=["mirosot-sim", *sys.argv[1:]],
        videos=links,
    )
    write_report(args.report, data)
    made = [f"{len(videos)} videos"] * bool(videos) + [f"{len(replays)} replays"] * bool(replays)
    print(f"report: {args.report}" + (f" ({', '.join(made)})" if made else ""))


def _table(summaries: Any) -> str:
    from mirosot_sim.batch.summary import format_table

    return format_table(summaries)
