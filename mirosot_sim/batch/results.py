"""Match records and ``results.jsonl``: one JSON object per line, one line per match.

A record holds what a match produced (``MatchResult.to_dict()`` plus the batch's own fields):

- ``scenario`` (name), ``source`` (file), ``seed``, ``fingerprint`` and ``fingerprint_parts``
  (see :mod:`.jobs`);
- ``status``: ``"ok"`` or ``"failed"``, and ``error`` (the error text, or null);
- ``score`` ``{home, away}``, ``events`` (the match's events, ``{t, kind, team, ...}``),
  ``event_counts`` (kind -> number), ``expectations`` ``[{name, passed, detail}]``, ``metrics``
  (planner calls, mean plan time in ms, tracking error in m, skid time in s, collisions, ticks),
  ``digest`` (hash of every snapshot), ``sim_time_s``;
- ``wall_time_s``, ``real_time_factor``: how long the match took on the machine.

Lines are written as matches finish, each flushed and synced to disk (a stop signal waits
for the line's end), so a killed batch loses no finished result and never leaves half a line but the
last. Reading checks every line (:func:`check_record`) and tolerates a truncated last line (a
kill in the middle of a write).

Wall-clock figures (``wall_time_s``, ``real_time_factor``, ``metrics.mean_plan_time_ms``)
differ from run to run; :func:`deterministic_view` drops them, and what is left depends only on
(scenario, seed).
"""

from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import IO, Any

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch.jobs import Job
from mirosot_sim.errors import InputError, interruptions_deferred, quote

RESULTS_NAME = "results.jsonl"
SUMMARY_NAME = "summary.json"
OK, FAILED = "ok", "failed"
#: Fields measured with the wall clock: they differ between runs of the same match.
WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
WALL_CLOCK_METRICS = ("mean_plan_time_ms",)

Record = dict[str, Any]


def record_from_result(job: Job, result: Mapping[str, Any]) -> Record:
    """A record from ``MatchResult.to_dict()``; a match with ``error`` set is failed."""
    error = result.get("error")
    events = list(result.get("events", []))
    return {
        "scenario": job.scenario,
        "source": job.path,
        "seed": job.seed,
        "fingerprint": job.fingerprint,
        "fingerprint_parts": dict(job.fingerprint_parts),
        "status": FAILED if error else OK,
        "error": error,
        "score": dict(result["score"]),
        "events": events,
        "event_counts": dict(Counter(str(e.get("kind")) for e in events)),
        "expectations": list(result.get("expectations", [])),
        "metrics": dict(result.get("metrics", {})),
        "digest": result.get("digest"),
        "sim_time_s": result.get("sim_time_s"),
        "wall_time_s": result.get("wall_time_s"),
        "real_time_factor": result.get("real_time_factor"),
    }


def failed_record(job: Job, error: str, wall_time_s: float = 0.0, *, lost: bool = False) -> Record:
    """A record for a match that produced no result (it raised, or its worker died);
    ``lost``: the process playing it was lost (killed from outside, a Ray node gone), not
    ended by the match, so ``--resume`` plays it again (field ``lost``, absent otherwise)."""
    extra: Record = {"lost": True} if lost else {}
    return {
        "scenario": job.scenario,
        "source": job.path,
        "seed": job.seed,
        "fingerprint": job.fingerprint,
        "fingerprint_parts": dict(job.fingerprint_parts),
        "status": FAILED,
        "error": error.replace("\n", " "),
        "score": None,
        "events": [],
        "event_counts": {},
        "expectations": [],
        "metrics": {},
        "digest": None,
        "sim_time_s": None,
        "wall_time_s": round(wall_time_s, 4),
        "real_time_factor": None,
        **extra,
    }


def record_key(record: Mapping[str, Any]) -> tuple[str, int]:
    return (str(record["scenario"]), int(record["seed"]))


def deterministic_view(record: Mapping[str, Any]) -> Record:
    """The record without its wall-clock fields: equal for equal (scenario, seed)."""
    out = {k: v for k, v in record.items() if k not in WALL_CLOCK_FIELDS}
    if isinstance(out.get("metrics"), dict):
        out["metrics"] = {k: v for k, v in out["metrics"].items() if k not in WALL_CLOCK_METRICS}
    return out


class ResultsWriter:
    """Appends records to ``results.jsonl``, one complete, synced line per record."""

    def __init__(self, path: Path, *, append: bool) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[str] = path.open("a" if append else "w", encoding="utf-8")

    def write(self, record: Mapping[str, Any]) -> None:
        line = json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
        with signals_held():
            self._file.write(line)
            self._file.flush()
            os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


#: A block in which a stop signal waits for the block's end (a record is written whole).
signals_held = interruptions_deferred


def read_results(path: Path) -> tuple[list[Record], bool]:
    """The records of a ``results.jsonl`` and whether a truncated last line was dropped.

    Every line is checked before it is trusted (:func:`check_record`): bytes that are not
    UTF-8, a line that is not JSON, NaN or infinity, a field of the wrong type or out of range
    is bad input naming the file, the line and the key, except a cut-short last line (no
    newline at its end: a kill in the middle of a write), which is dropped.
    """
    source = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", source=source) from None
    lines = data.split(b"\n")
    last = lines.pop()  # b"" when the file ends with a complete line
    records: list[Record] = []
    for n, raw in enumerate(lines, start=1):
        if raw.strip():
            records.append(_parse_line(raw, source, n))
    truncated = False
    if last.strip():
        try:  # a last line without its newline: kept when it is whole, else dropped
            records.append(_parse_line(last, source, len(lines) + 1))
        except InputError:
            truncated = True
    return records, truncated


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number a result can hold")


def _parse_line(raw: bytes, source: str, n: int) -> Record:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 (byte {exc.start + 1} of the line); --resume needs a batch's results",
            source=source,
            line=n,
        ) from None
    try:
        rec = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"not a JSON result line ({exc.msg}); --resume needs a batch's results",
            source=source,
            line=n,
        ) from None
    except ValueError as exc:  # NaN, Infinity
        raise InputError(str(exc), source=source, line=n) from None
    if not isinstance(rec, dict):
        raise InputError("not a match record (a JSON object)", source=source, line=n)
    problem = check_record(rec)
    if problem is not None:
        key, message = problem
        raise InputError(message, source=source, key=key, line=n)
    return rec


def _whole(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 0


def _optional_number(v: Any) -> bool:
    return v is None or _number(v)


def _expected(what: str, value: Any) -> str:
    return f"expected {what}, got {quote(value)}"


#: Top-level fields of a record: (key, required, check, what it must be).
_FIELDS: tuple[tuple[str, bool, Any, str], ...] = (
    ("scenario", True, lambda v: isinstance(v, str) and v != "", "a scenario name"),
    ("seed", True, _whole, "a whole number >= 0"),
    ("status", True, lambda v: v in (OK, FAILED), f"{OK!r} or {FAILED!r}"),
    ("fingerprint", False, lambda v: isinstance(v, str), "a string"),
    (
        "fingerprint_parts",
        False,
        lambda v: isinstance(v, dict) and all(isinstance(x, str) for x in v.values()),
        "a mapping of hashes",
    ),
    ("error", False, lambda v: v is None or isinstance(v, str), "a string or null"),
    ("digest", False, lambda v: v is None or isinstance(v, str), "a string or null"),
    ("events", False, lambda v: isinstance(v, list), "a list"),
    ("sim_time_s", False, _optional_number, "a number >= 0 or null"),
    ("wall_time_s", False, _optional_number, "a number >= 0 or null"),
    ("real_time_factor", False, _optional_number, "a number >= 0 or null"),
)


def check_record(rec: Mapping[str, Any]) -> tuple[str, str] | None:
    """The first problem of a record as (key, message), or None when it can be trusted."""
    for key, required, ok, what in _FIELDS:
        if key not in rec:
            if required:
                return key, "missing (a match record has scenario, seed and status)"
            continue
        if not ok(rec[key]):
            return key, _expected(what, rec[key])
    return _check_score(rec) or _check_expectations(rec) or _check_counts(rec)


def _check_score(rec: Mapping[str, Any]) -> tuple[str, str] | None:
    score = rec.get("score")
    if score is None and rec["status"] == FAILED:
        return None
    if not isinstance(score, dict):
        return "score", _expected("{home, away} goals", score)
    for side in ("home", "away"):
        if not _whole(score.get(side)):
            return f"score.{side}", _expected("a whole number of goals >= 0", score.get(side))
    return None


def _check_expectations(rec: Mapping[str, Any]) -> tuple[str, str] | None:
    expectations = rec.get("expectations", [])
    if not isinstance(expectations, list):
        return "expectations", _expected("a list", expectations)
    for i, x in enumerate(expectations):
        if not isinstance(x, dict) or not isinstance(x.get("passed"), bool):
            return f"expectations[{i}].passed", _expected("true or false", x)
    metrics = rec.get("metrics", {})
    if not isinstance(metrics, dict):
        return "metrics", _expected("a mapping", metrics)
    for name, value in metrics.items():
        if not _optional_number(value):
            return f"metrics.{name}", _expected("a number >= 0", value)
    return None


def _check_counts(rec: Mapping[str, Any]) -> tuple[str, str] | None:
    counts = rec.get("event_counts", {})
    if not isinstance(counts, dict):
        return "event_counts", _expected("a mapping", counts)
    n = len(rec.get("events", []))
    for kind, count in counts.items():
        if not _whole(count) or count > n:
            return f"event_counts.{kind}", _expected(f"a count from 0 to {n} (events)", count)
    return None


def rewrite(path: Path, records: Iterable[Mapping[str, Any]]) -> None:
    """Replace ``path`` with these records (atomically: a temporary file, then a rename)."""
    write_text_atomic(path, (json.dumps(rec, separators=(",", ":")) + "\n" for rec in records))
