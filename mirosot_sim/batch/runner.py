"""A batch from start to end: jobs, resume, executor, results.jsonl, summary.json.

:func:`run_batch` plays every scenario with every seed on an executor, appending each record to
``OUT/results.jsonl`` as its match finishes, then writes ``OUT/summary.json`` (see
:mod:`.summary`; the same document serves as a baseline). With ``resume`` the records already in
``results.jsonl`` for the wanted (scenario, seed) pairs are kept (when the scenario's fingerprint
is unchanged; failed matches included: a match is deterministic, it would fail again; but not a
match whose worker was lost, killed from outside: ``lost``) and only
the missing pairs are played; the file is checked line by line before any match is played, and
a truncated last line from a killed batch and the stale rows (a changed fingerprint: they are
played again) are dropped first, so the file never holds two rows for one (scenario, seed).
Without ``resume`` ``results.jsonl`` starts empty. Records of pairs not asked for stay in the
file but not in the summary. Interrupted, a batch stops its workers and writes summary.json of
the matches that finished (``batch.interrupted`` true).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Generator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch.baseline import KIND, VERSION
from mirosot_sim.batch.executors import Executor
from mirosot_sim.batch.jobs import (
    FINGERPRINT_PARTS,
    Job,
    ScenarioEntry,
    make_jobs,
    scenario_entries,
)
from mirosot_sim.batch.progress import Progress
from mirosot_sim.batch.results import (
    FAILED,
    RESULTS_NAME,
    SUMMARY_NAME,
    Record,
    ResultsWriter,
    failed_record,
    read_results,
    record_key,
    rewrite,
    signals_held,
)
from mirosot_sim.batch.summary import summarize
from mirosot_sim.errors import InputError


@dataclass
class BatchReport:
    """What a batch did: its records in job order (kept and new), the summary document."""

    records: list[Record]
    summary: dict[str, Any]
    played: int  # matches played by this call
    kept: int  # results taken over from an earlier run (resume)
    dropped_truncated_line: bool
    results_path: Path
    summary_path: Path
    jobs: list[Job] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what --resume found stale

    @property
    def failures(self) -> list[Record]:
        return [r for r in self.records if r["status"] == FAILED]


@dataclass
class _Resumed:
    """What ``--resume`` takes over: the records kept, whether a cut-short line was dropped,
    and one note per scenario whose results are stale (what changed, how many replayed)."""

    kept: dict[tuple[str, int], Record]
    truncated: bool = False
    notes: list[str] = field(default_factory=list)


def _changed(rec: Record, job: Job) -> str:
    """What differs between the fingerprint of an old record and the job's, in words."""
    old = rec.get("fingerprint_parts")
    if not isinstance(old, dict) or not old:
        return "made by an older version of mirosot-sim"
    parts = [FINGERPRINT_PARTS[k] for k, v in job.fingerprint_parts if old.get(k) != v]
    return (" and ".join(parts) or "the fingerprint") + " changed"


def _resume_records(path: Path, jobs: Sequence[Job]) -> _Resumed:
    """Records of ``path`` that answer one of ``jobs`` with the same fingerprint (last one
    wins). The file is checked line by line first (bad input: exit 2 before any match), then
    rewritten, when needed, with one row per (scenario, seed): stale rows of the wanted pairs
    go (they are played again and appended), and so does a cut-short last line."""
    if not path.exists():
        return _Resumed({})
    records, truncated = read_results(path)
    wanted = {j.key: j for j in jobs}
    last: dict[tuple[str, int], Record] = {}
    for rec in records:
        last[record_key(rec)] = rec
    resumed = _Resumed({}, truncated)
    stale: dict[str, tuple[str, int]] = {}
    lost: dict[str, int] = {}
    rows: list[Record] = []
    for key, rec in last.items():
        job = wanted.get(key)
        if job is None:
            rows.append(rec)  # not asked for: stays in the file
        elif rec.get("fingerprint") == job.fingerprint and not rec.get("lost"):
            resumed.kept[key] = rec
            rows.append(rec)
        elif rec.get("lost"):
            lost[job.scenario] = lost.get(job.scenario, 0) + 1
        else:
            what, n = stale.get(job.scenario, (_changed(rec, job), 0))
            stale[job.scenario] = (what, n + 1)
    resumed.notes = [
        f"resume: {name}: {what} since {n} result(s) were made; playing them again"
        for name, (what, n) in stale.items()
    ] + [
        f"resume: {name}: {n} match(es) lost their worker; playing them again"
        for name, n in lost.items()
    ]
    data = path.read_bytes()
    if truncated or (data and not data.endswith(b"\n")) or len(rows) != len(records):
        rewrite(path, rows)  # appending must start on a line of its own
    return resumed


def check_out_dir(out: Path) -> None:
    """``--out`` can hold results.jsonl and summary.json: a directory (made when missing) that
    is writable; else bad input, before any match is played."""
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", source=str(out), key="--out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create: {exc.strerror}", source=str(out), key="--out") from None
    probe = out / f".mirosot-sim-probe.{os.getpid()}"
    try:  # tried, not asked: access() says yes to root on a read-only file system
        probe.open("wb").close()
        probe.unlink()
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", source=str(out), key="--out") from None
    for name in (RESULTS_NAME, SUMMARY_NAME):
        target = out / name
        if target.exists() and not target.is_file():
            raise InputError(
                "exists and is not a regular file (it is never replaced)",
                source=str(target),
                key="--out",
            )


def _summary_document(
    entries: Sequence[ScenarioEntry],
    records: Sequence[Record],
    info: dict[str, Any],
) -> dict[str, Any]:
    summaries = summarize(records, order=[e.name for e in entries])
    batch = {
        "scenarios": [e.source for e in entries],
        **info,
        "matches": len(records),
        "failures": sum(1 for r in records if r["status"] == FAILED),
    }
    return {"kind": KIND, "version": VERSION, "batch": batch, "scenarios": summaries}


def _write_summary(path: Path, document: Mapping[str, Any]) -> None:
    """summary.json, replaced atomically (a stop in the middle leaves the old one)."""
    write_text_atomic(path, json.dumps(document, indent=2, allow_nan=False) + "\n")


def _play(
    todo: Sequence[Job],
    load_errors: Mapping[str, str],
    executor: Executor,
    writer: ResultsWriter,
    bar: Progress,
    new: dict[tuple[str, int], Record],
) -> Generator[Record, None, None]:
    """Every job of ``todo``: recorded as failed without a worker when its scenario does not
    load, else played on the executor; each record written to the file and put in ``new`` as
    it comes (both, or neither when a stop signal comes)."""
    for job in todo:
        if job.scenario in load_errors:
            rec = failed_record(job, str(load_errors[job.scenario]))
            with signals_held():  # in the file and in memory, or in neither
                writer.write(rec)
                new[job.key] = rec
            bar.update(failed=True)
    played = executor.run([j for j in todo if j.scenario not in load_errors])
    try:
        for rec in played:
            with signals_held():
                writer.write(rec)
                new[record_key(rec)] = rec
            bar.update(failed=rec["status"] == FAILED)
            yield rec
    finally:  # stopped early: the executor's clean-up (its workers) runs now, not at exit
        close = getattr(played, "close", None)
        if close is not None:
            close()


def run_batch(
    scenarios: Sequence[str],
    seeds: range,
    *,
    executor: Executor,
    out_dir: str | Path,
    config: Sequence[str] = (),
    duration_s: float | None = None,
    resume: bool = False,
    progress_stream: TextIO | None = None,
    progress: bool | None = None,
    notes: Callable[[str], None] | None = None,
    progress_every: int | None = None,
) -> BatchReport:
    """Play ``scenarios`` x ``seeds``; see the module docstring. ``progress``: draw the bar
    (None: when ``progress_stream``, default stderr, is a terminal; else a plain line per
    ``progress_every`` matches when that is set); ``notes``: called with
    each remark on resumed results (what changed) before any match is played.

    Interrupted (``KeyboardInterrupt``, or :class:`~mirosot_sim.errors.Interrupted` for a
    stop signal), it stops the executor's workers, writes summary.json of the matches that
    finished and re-raises, with a note saying what was kept."""
    wall0 = time.perf_counter()
    out = Path(out_dir)
    check_out_dir(out)
    entries = scenario_entries(scenarios, config, duration_s)
    jobs = make_jobs(entries, seeds, config, duration_s)
    results_path = out / RESULTS_NAME
    resumed = _resume_records(results_path, jobs) if resume else _Resumed({})
    for note in resumed.notes:
        if notes is not None:
            notes(note)
    kept = resumed.kept
    load_errors = {e.name: e.load_error for e in entries if e.load_error}
    todo = [j for j in jobs if j.key not in kept]
    new: dict[tuple[str, int], Record] = {}
    try:
        writer = ResultsWriter(results_path, append=resume)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", source=str(results_path)) from None
    bar = Progress(len(todo), progress_stream, enabled=progress, every=progress_every)
    summary_path = out / SUMMARY_NAME
    info: dict[str, Any] = {
        "seeds": [seeds.start, seeds.stop],
        "config": list(config),
        "duration_s": duration_s,
        "backend": executor.describe(),
    }
    stream = _play(todo, load_errors, executor, writer, bar, new)
    try:
        for _ in stream:
            pass
    except KeyboardInterrupt as exc:  # summary.json first: whatever the executor's clean-up does
        bar.close()
        done = [r for j in jobs if (r := kept.get(j.key) or new.get(j.key)) is not None]
        info.update(played=len(new), kept=len(kept), interrupted=True)
        info["wall_time_s"] = round(time.perf_counter() - wall0, 3)
        _write_summary(summary_path, _summary_document(entries, done, info))
        exc.add_note(
            f"batch stopped: {len(done)} of {len(jobs)} matches finished, in {results_path} "
            f"(summary of them: {summary_path}); --resume plays the rest"
        )
        raise
    finally:
        stream.close()
        bar.close()
        writer.close()
    missing = [j.key for j in jobs if j.key not in kept and j.key not in new]
    if missing:  # pragma: no cover - an executor that lost a job is a bug
        raise RuntimeError(f"the executor returned no result for {missing[:3]}")
    records = [kept.get(j.key) or new[j.key] for j in jobs]
    info.update(played=len(new), kept=len(kept))
    info["wall_time_s"] = round(time.perf_counter() - wall0, 3)
    document = _summary_document(entries, records, info)
    _write_summary(summary_path, document)
    return BatchReport(
        records=records,
        summary=document,
        played=len(new),
        kept=len(kept),
        dropped_truncated_line=resumed.truncated,
        results_path=results_path,
        summary_path=summary_path,
        jobs=jobs,
        notes=resumed.notes,
    )
