"""Head to head (``mirosot-sim compare``): the new team against the old one, sides swapped.

Each seed is played twice, the new team at home in one match and away in the other (the same
seed: the same noise, the same coin), so what the side and the kick-off give one team cancels
in the *pair*. With opponents (a gauntlet) the new and the old team each play that pair of
matches against every opponent on the same seeds, and a pair is then the four matches of one
seed and one opponent. Per pair:

- ``x``: the change in goal difference per match, the number every figure is about. Head to
  head: the new team's goal difference over the pair's two matches, halved (0 for equal
  teams). In a gauntlet: the new team's goal difference per match against the opponent less the
  old team's on the same seed and sides;
- points (3 a win, 1 a draw) and the score (1 a win, 1/2 a draw) of the new and the old team.

Figures over the pairs used (all, or those up to the sequential test's decision): the mean of
``x`` with its 95 % t-interval (goals a match), an Elo-like score from the points share
(``-400 log10(1/s - 1)``; in a gauntlet the new team's Elo against the field less the old
team's; a share of 0 or 1 is taken as 1/(2 matches) from the end) with its 95 % interval by the
delta method, and the Wilcoxon signed-rank test of the pairs' ``x`` (see :mod:`.signed_rank`).

Matches are played by the batch's executors and written to ``OUT/results.jsonl`` as batch
writes it (``--resume`` keeps what was played); the job of a match names the scenario and who
plays which side (``defend: new strikers v old default``), so a changed ``--new`` never takes
over old results. With a :class:`~mirosot_sim.batch.sprt.Sprt` the pairs are fed to it in seed
order as they complete and no further match is given to the executor once it decides; the
matches already running are finished and recorded (``after_decision`` in their pairs) but do not
change the verdict, so the same seeds give the same verdict for any ``--jobs`` and backend.
"""

from __future__ import annotations

import contextlib
import json
import math
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch import signed_rank
from mirosot_sim.batch.executors import Executor
from mirosot_sim.batch.jobs import Job, ScenarioEntry, scenario_entries
from mirosot_sim.batch.progress import Progress
from mirosot_sim.batch.results import (
    FAILED,
    RESULTS_NAME,
    Record,
    ResultsWriter,
    record_key,
    signals_held,
)
from mirosot_sim.batch.runner import _resume_records, check_out_dir
from mirosot_sim.batch.sprt import H1, UNDECIDED, Sprt
from mirosot_sim.batch.stats import mean_std, scipy_stats
from mirosot_sim.errors import InputError

KIND = "mirosot-sim compare"
VERSION = 1
#: Where compare writes results.jsonl and compare.json unless ``--out`` says otherwise.
DEFAULT_OUT_DIR = "compare-out"
DOCUMENT_NAME = "compare.json"
#: Significance of the fixed design's two one-sided tests (worse; better).
DEFAULT_ALPHA = 0.05
#: Matches an SPRT plays at most unless ``--max-matches`` says otherwise.
DEFAULT_MAX_MATCHES = 1000
NEW, OLD, OPPONENT = "new", "old", "opponent"
#: No further match is given once this many have failed (their pairs are left out anyway).
STOP_AFTER_FAILED = 6


@dataclass(frozen=True, slots=True)
class Pair:
    """The matches of one seed (and one opponent in a gauntlet), in the order they are given."""

    index: int
    seed: int
    opponent: str | None
    jobs: tuple[Job, ...]
    #: per job: the role at home and the role away (new / old / opponent)
    roles: tuple[tuple[str, str], ...]


def match_name(scenario: str, home: tuple[str, str], away: tuple[str, str]) -> str:
    """The results key of one match: the scenario and who plays which side."""
    return f"{scenario}: {home[0]} {home[1]} v {away[0]} {away[1]}"


def make_pairs(
    entry: ScenarioEntry,
    seeds: range,
    new: str,
    old: str,
    opponents: Sequence[str] = (),
    config: Sequence[str] = (),
    duration_s: float | None = None,
) -> list[Pair]:
    """Every pair in seed order (in a gauntlet, the opponents in the order given)."""
    from mirosot_sim.batch.jobs import combine, fingerprint_parts

    config_abs = tuple(str(Path(c).resolve()) for c in config)
    config_paths = [Path(c) for c in config_abs]
    cache: dict[tuple[str, str], tuple[str, tuple[tuple[str, str], ...]]] = {}

    def job(seed: int, home: tuple[str, str], away: tuple[str, str]) -> Job:
        key = (home[1], away[1])
        if key not in cache:
            parts = fingerprint_parts(Path(entry.path), config_paths, duration_s, list(key))
            cache[key] = (combine(parts), parts)
        fp, parts = cache[key]
        return Job(
            match_name(entry.name, home, away),
            entry.path,
            seed,
            config_abs,
            duration_s,
            fp,
            parts,
            teams=(("home", home[1]), ("away", away[1])),
        )

    pairs: list[Pair] = []
    n, o = (NEW, new), (OLD, old)
    sides: tuple[tuple[tuple[str, str], tuple[str, str]], ...]
    for seed in seeds:
        if not opponents:
            sides = ((n, o), (o, n))
            jobs = tuple(job(seed, h, a) for h, a in sides)
            pairs.append(Pair(len(pairs), seed, None, jobs, tuple((h[0], a[0]) for h, a in sides)))
            continue
        for opp in opponents:
            x = (OPPONENT, opp)
            sides = ((n, x), (x, n), (o, x), (x, o))
            jobs = tuple(job(seed, h, a) for h, a in sides)
            pairs.append(Pair(len(pairs), seed, opp, jobs, tuple((h[0], a[0]) for h, a in sides)))
    return pairs


def _points(gd: int) -> int:
    return 3 if gd > 0 else (1 if gd == 0 else 0)


def _score(gd: int) -> float:
    return 1.0 if gd > 0 else (0.5 if gd == 0 else 0.0)


def pair_outcome(pair: Pair, records: Sequence[Record]) -> dict[str, Any]:
    """What one pair gave: its matches, ``x``, and each team's goal difference, points and
    score per match (``failed`` when a match of it failed: then no figures)."""
    matches = []
    gd: dict[str, list[int]] = {NEW: [], OLD: []}
    for (home, away), rec in zip(pair.roles, records, strict=True):
        score = rec.get("score") or None
        matches.append(
            {
                "home": home,
                "away": away,
                "seed": pair.seed,
                "score": score,
                "status": rec["status"],
                "error": rec.get("error"),
                "events": dict(rec.get("event_counts", {})),
            }
        )
        if rec["status"] == FAILED or score is None:
            continue
        d = int(score["home"]) - int(score["away"])
        if home in gd:
            gd[home].append(d)
        if away in gd:
            gd[away].append(-d)
    failed = any(m["status"] == FAILED for m in matches)
    out: dict[str, Any] = {
        "index": pair.index,
        "seed": pair.seed,
        "opponent": pair.opponent,
        "matches": matches,
        "failed": failed,
    }
    if failed:
        return out
    team: dict[str, dict[str, Any]] = {}
    for role in (NEW, OLD):
        values = gd[role]
        team[role] = {
            "goal_difference": sum(values),
            "points": sum(_points(v) for v in values),
            "score": sum(_score(v) for v in values) / len(values),
            "wins": sum(v > 0 for v in values),
            "draws": sum(v == 0 for v in values),
            "losses": sum(v < 0 for v in values),
            "matches": len(values),
        }
    head_to_head = pair.opponent is None
    if head_to_head:
        x = team[NEW]["goal_difference"] / len(gd[NEW])
    else:
        x = team[NEW]["goal_difference"] / len(gd[NEW]) - team[OLD]["goal_difference"] / len(
            gd[OLD]
        )
    out.update(x=x, new=team[NEW], old=team[OLD])
    return out


# --- figures -----------------------------------------------------------------------------------
def elo(score: float) -> float:
    """The Elo difference that expects this score share (0 < score < 1)."""
    return -400.0 * math.log10(1.0 / score - 1.0)


def _elo_slope(score: float) -> float:
    return 400.0 / (math.log(10.0) * score * (1.0 - score))


def _clip(score: float, matches: int) -> float:
    eps = 0.5 / max(matches, 1)
    return min(max(score, eps), 1.0 - eps)


def estimate(outcomes: Sequence[Mapping[str, Any]], alpha: float) -> dict[str, Any]:
    """The figures of the pairs ``outcomes`` (played, not failed): mean ``x`` and its 95 %
    interval, the Elo-like score and its interval, the signed-rank tests both ways at
    ``alpha``, and the smallest change this many pairs could see."""
    xs = [float(o["x"]) for o in outcomes]
    n = len(xs)
    if n == 0:
        return {"pairs": 0}
    st = scipy_stats()
    mean, sd = mean_std(xs)
    half = float(st.t.ppf(0.975, n - 1)) * sd / math.sqrt(n) if n > 1 else math.inf
    matches_new = sum(int(o["new"]["matches"]) for o in outcomes)
    matches_old = sum(int(o["old"]["matches"]) for o in outcomes)
    s_new = [float(o["new"]["score"]) for o in outcomes]
    s_old = [float(o["old"]["score"]) for o in outcomes]
    head_to_head = all(o["opponent"] is None for o in outcomes)
    sn = _clip(mean_std(s_new)[0], matches_new)
    so = _clip(mean_std(s_old)[0], matches_old)
    if head_to_head:
        score, score_sd = sn, mean_std(s_new)[1]
        value = elo(sn)
        se = _elo_slope(sn) * score_sd / math.sqrt(n)
    else:
        value = elo(sn) - elo(so)
        per_pair = [
            _elo_slope(sn) * a - _elo_slope(so) * b for a, b in zip(s_new, s_old, strict=True)
        ]
        se = mean_std(per_pair)[1] / math.sqrt(n)
        score = sn
    z = float(st.norm.ppf(0.975))
    value = 0.0 if abs(value) < 1e-9 else value  # equal teams: +0, not -0
    worse = signed_rank.signed_rank_less(xs)
    better = signed_rank.signed_rank_less([-v for v in xs])
    assert worse is not None and better is not None
    spread = signed_rank.spread_of(xs)
    mde = signed_rank.min_detectable_drop(spread, n, alpha)
    return {
        "pairs": n,
        "goals_per_match": mean,
        "sd": sd,
        "ci95": [mean - half, mean + half] if math.isfinite(half) else None,
        "half_width": half if math.isfinite(half) else None,
        "centre": worse.shift,
        "score": score,
        "elo": value,
        "elo_ci95": [value - z * se, value + z * se],
        "p_worse": worse.p_less,
        "p_better": better.p_less,
        "pairs_worse": worse.worse,
        "pairs_better": worse.better,
        "min_detectable": mde,
    }


def fixed_verdict(est: Mapping[str, Any], alpha: float) -> tuple[str, int]:
    """The verdict of a fixed set of pairs in words, and -1 (new worse), 0 or +1 (better)."""
    if not est.get("pairs"):
        return "no pair played: nothing to compare", 0
    mean, half = est["goals_per_match"], est["half_width"]
    pm = f"{abs(mean):.2f} +- {half:.2f}" if half is not None else f"{abs(mean):.2f}"
    if est["p_worse"] < alpha:
        return (
            f"new is worse by {pm} goals a match (signed-rank p = {est['p_worse']:.3g} "
            f"< {alpha:g}, {est['pairs']} pairs)",
            -1,
        )
    if est["p_better"] < alpha:
        return (
            f"new is better by {pm} goals a match (signed-rank p = {est['p_better']:.3g} "
            f"< {alpha:g}, {est['pairs']} pairs)",
            1,
        )
    mde = est.get("min_detectable")
    if mde is None:
        need = signed_rank.fewest_seeds(alpha)
        return (
            f"no difference found ({est['pairs']} pairs are too few to find one at alpha "
            f"{alpha:g}: the signed-rank test needs {need})",
            0,
        )
    return (
        f"no difference larger than {mde:.2g} goals a match found ({est['pairs']} pairs, 80 % "
        f"power at alpha {alpha:g})",
        0,
    )


def sprt_verdict(test: Sprt, max_matches: int, matches: int) -> tuple[str, int]:
    """The sequential test's verdict in words, and -1 (new worse), 0 or +1."""
    if test.decision == UNDECIDED:
        return (
            f"undecided after {test.n} pairs ({matches} matches, --max-matches {max_matches}): "
            f"LLR {test.llr:.2f} within ({test.lower:.2f}, {test.upper:.2f})",
            0,
        )
    accepted, other = (test.d1, test.d0) if test.decision == H1 else (test.d0, test.d1)
    sign = -1 if accepted < 0 else (1 if accepted > 0 else 0)
    what = f"{accepted:+g} accepted against {other:+g} goals a match after {test.at} pairs"
    if sign < 0:
        return f"new is worse: {what}", -1
    if sign > 0:
        return f"new is better: {what}", 1
    return f"no difference as large as {abs(other):g} goals a match found: {what}", 0


def totals(outcomes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Points, W/D/L and goal difference of each team over the pairs."""
    out: dict[str, Any] = {}
    for role in (NEW, OLD):
        keys = ("matches", "points", "wins", "draws", "losses", "goal_difference")
        out[role] = {k: sum(int(o[role][k]) for o in outcomes) for k in keys}
    return out


# --- the run -----------------------------------------------------------------------------------
@dataclass
class CompareReport:
    """What a compare did: the document (``compare.json``), its records, the test."""

    document: dict[str, Any]
    records: dict[tuple[str, int], Record]
    sprt: Sprt | None
    worse: bool
    played: int
    kept: int
    results_path: Path
    document_path: Path
    notes: list[str] = field(default_factory=list)


def load_entry(scenario: str, config: Sequence[str], duration_s: float | None) -> ScenarioEntry:
    """The scenario, checked: a scenario that does not load is bad input here (every match of a
    compare needs it)."""
    entry = scenario_entries([scenario], config, duration_s)[0]
    if entry.load_error:
        raise InputError(entry.load_error.split(": ", 1)[-1], source=scenario)
    return entry


def run_compare(
    scenario: str,
    *,
    new: str,
    old: str,
    opponents: Sequence[str] = (),
    seeds: range,
    executor: Executor,
    out_dir: str | Path = DEFAULT_OUT_DIR,
    config: Sequence[str] = (),
    duration_s: float | None = None,
    resume: bool = False,
    test: Sprt | None = None,
    max_matches: int = DEFAULT_MAX_MATCHES,
    alpha: float = DEFAULT_ALPHA,
    progress_stream: TextIO | None = None,
    progress: bool | None = None,
    progress_every: int | None = None,
    notes: Callable[[str], None] | None = None,
) -> CompareReport:
    """Play the pairs (all of ``seeds``; with ``test`` until it decides or ``max_matches``)
    and compute the figures; see the module docstring."""
    wall0 = time.perf_counter()
    out = Path(out_dir)
    check_out_dir(out)
    entry = load_entry(scenario, config, duration_s)
    pairs = make_pairs(entry, seeds, new, old, opponents, config, duration_s)
    if test is not None and pairs:
        pairs = pairs[: max(1, max_matches // len(pairs[0].jobs))]
    jobs = [j for p in pairs for j in p.jobs]
    results_path = out / RESULTS_NAME
    resumed = _resume_records(results_path, jobs) if resume else None
    kept = dict(resumed.kept) if resumed is not None else {}
    if resumed is not None and notes is not None:
        for note in resumed.notes:
            notes(note)
    play = _Collector(pairs, dict(kept), test)
    play.advance()
    todo = sum(1 for j in jobs if j.key not in play.records)
    bar = Progress(
        todo, progress_stream, enabled=progress, every=progress_every, status=play.status
    )
    try:
        writer = ResultsWriter(results_path, append=resume)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", source=str(results_path)) from None
    # SciPy (the figures' tests) is imported while the first matches play, not after them
    threading.Thread(target=_import_scipy, name="import-scipy", daemon=True).start()
    stream = executor.run(play.to_play())
    try:
        for rec in stream:
            with signals_held():
                writer.write(rec)
                play.records[record_key(rec)] = rec
            play.played += 1
            play.failed += rec["status"] == FAILED
            play.advance()
            bar.update(failed=rec["status"] == FAILED)
    except KeyboardInterrupt as exc:
        exc.add_note(
            f"compare stopped: {play.played} matches played this time are in {results_path}; "
            "--resume continues"
        )
        raise
    finally:
        close = getattr(stream, "close", None)
        if close is not None:
            close()
        bar.close()
        writer.close()
    document = _document(entry, play, new, old, opponents, seeds, alpha, max_matches)
    document.update(
        backend=executor.describe(),
        kept=len(kept),
        wall_time_s=round(time.perf_counter() - wall0, 3),
    )
    document_path = out / DOCUMENT_NAME
    write_text_atomic(document_path, json.dumps(document, indent=2, allow_nan=False) + "\n")
    return CompareReport(
        document=document,
        records=play.records,
        sprt=test,
        worse=document["direction"] < 0,
        played=play.played,
        kept=len(kept),
        results_path=results_path,
        document_path=document_path,
        notes=resumed.notes if resumed is not None else [],
    )


def _import_scipy() -> None:
    with contextlib.suppress(InputError):  # said again, with the hint, where figures need it
        scipy_stats()


class _Collector:
    """The pairs as their matches come in: each complete pair, in seed order, gets its figures
    and goes to the test until it decides; ``stats_s`` is the time spent on the statistics."""

    def __init__(
        self, pairs: Sequence[Pair], records: dict[tuple[str, int], Record], test: Sprt | None
    ) -> None:
        self.pairs = pairs
        self.records = records
        self.test = test
        self.outcomes: list[dict[str, Any]] = []
        self.played = 0
        self.failed = 0
        self.stats_s = 0.0

    def decided(self) -> bool:
        return self.test is not None and self.test.decision != UNDECIDED

    def advance(self) -> None:
        t0 = time.perf_counter()
        while len(self.outcomes) < len(self.pairs):
            pair = self.pairs[len(self.outcomes)]
            if any(j.key not in self.records for j in pair.jobs):
                break
            outcome = pair_outcome(pair, [self.records[j.key] for j in pair.jobs])
            outcome["after_decision"] = self.decided()
            if self.test is not None and not self.decided() and not outcome["failed"]:
                self.test.add(float(outcome["x"]))
                outcome["llr"] = self.test.llr
            self.outcomes.append(outcome)
        self.stats_s += time.perf_counter() - t0

    def to_play(self) -> Iterator[Job]:
        """The jobs not played yet, pair by pair, until the test decides (or STOP_AFTER_FAILED
        matches failed: a strategy that raises would fail the rest too)."""
        for pair in self.pairs:
            if self.decided() or self.failed >= STOP_AFTER_FAILED:
                return
            for job in pair.jobs:
                if job.key not in self.records:
                    yield job

    def status(self) -> str:
        if self.test is None:
            return f"{len(self.outcomes)} pairs"
        t = self.test
        return f"{t.n} pairs, LLR {t.llr:+.2f} ({t.lower:.2f}, {t.upper:.2f})"


def _document(
    entry: ScenarioEntry,
    play: _Collector,
    new: str,
    old: str,
    opponents: Sequence[str],
    seeds: range,
    alpha: float,
    max_matches: int,
) -> dict[str, Any]:
    t0 = time.perf_counter()
    test = play.test
    outcomes = play.outcomes
    used = [o for o in outcomes if not o["after_decision"] and not o["failed"]]
    est = estimate(used, alpha)
    if test is not None:
        verdict, direction = sprt_verdict(test, max_matches, 2 * test.n)
    else:
        verdict, direction = fixed_verdict(est, alpha)
    stats_s = play.stats_s + time.perf_counter() - t0
    document: dict[str, Any] = {
        "kind": KIND,
        "version": VERSION,
        "scenario": entry.name,
        "source": entry.source,
        "new": new,
        "old": old,
        "opponents": list(opponents),
        "seeds": [seeds.start, seeds.stop],
        "design": "sprt" if test is not None else "fixed",
        "alpha": alpha,
        "matches": sum(len(o["matches"]) for o in outcomes),
        "played": play.played,
        "failures": sum(m["status"] == FAILED for o in outcomes for m in o["matches"]),
        "pairs": outcomes,
        "pairs_used": len(used),
        "totals": totals(used),
        "estimate": est,
        "verdict": verdict,
        "direction": direction,
        "stats_time_s": round(stats_s, 4),
    }
    if test is not None:
        document["sprt"] = {
            "d0": test.d0,
            "d1": test.d1,
            "alpha": test.alpha,
            "beta": test.beta,
            "lower": test.lower,
            "upper": test.upper,
            "decision": test.decision,
            "at_pairs": test.at,
            "llr": list(test.history),
            "max_matches": max_matches,
        }
    return document


def format_compare(doc: Mapping[str, Any], *, max_pairs: int = 40) -> str:
    """The document as text: one line per pair (the first ``max_pairs``), totals, estimate,
    verdict."""
    lines = []
    opp = f" against {', '.join(doc['opponents'])}" if doc["opponents"] else " head to head"
    lines.append(f"compare {doc['scenario']}: new {doc['new']} v old {doc['old']}{opp}")
    shown = doc["pairs"][:max_pairs]
    for o in shown:
        scores = " ".join(
            f"{m['score']['home']}-{m['score']['away']}" if m["score"] else "failed"
            for m in o["matches"]
        )
        who = f" v {o['opponent']}" if o["opponent"] else ""
        if o["failed"]:
            lines.append(f"  seed {o['seed']}{who}: {scores}  (a match failed: left out)")
            continue
        llr = f"  LLR {o['llr']:+.2f}" if "llr" in o else ""
        late = "  (after the decision)" if o["after_decision"] else ""
        lines.append(
            f"  seed {o['seed']}{who}: {scores}  x {o['x']:+.2f}  points new {o['new']['points']}"
            f" old {o['old']['points']}{llr}{late}"
        )
    if len(doc["pairs"]) > len(shown):
        lines.append(f"  ... and {len(doc['pairs']) - len(shown)} more pairs")
    t = doc["totals"]
    for role in (NEW, OLD):
        r = t[role]
        lines.append(
            f"  {role}: {r['matches']} matches, {r['points']} points, W/D/L "
            f"{r['wins']}/{r['draws']}/{r['losses']}, goal difference {r['goal_difference']:+d}"
        )
    est = doc["estimate"]
    if est.get("pairs"):
        ci = est["ci95"]
        interval = f", 95% {ci[0]:+.2f} to {ci[1]:+.2f}" if ci else ""
        elo_ci = est["elo_ci95"]
        lines.append(
            f"  estimate: {est['goals_per_match']:+.2f} goals a match{interval}; Elo-like "
            f"{est['elo']:+.0f} (95% {elo_ci[0]:+.0f} to {elo_ci[1]:+.0f}) over "
            f"{est['pairs']} pairs"
        )
    if "sprt" in doc:
        s = doc["sprt"]
        lines.append(
            f"  SPRT D0 {s['d0']:+g}, D1 {s['d1']:+g}, alpha {s['alpha']:g}, beta {s['beta']:g}: "
            f"bounds ({s['lower']:.3f}, {s['upper']:.3f}), LLR "
            f"{(s['llr'][-1] if s['llr'] else 0.0):+.3f}"
        )
    lines.append(("REGRESSION: " if doc["direction"] < 0 else "") + doc["verdict"])
    return "\n".join(lines)
