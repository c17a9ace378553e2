"""Baselines: a saved summary, and the comparison that says which metrics got worse.

A baseline file is a batch's ``summary.json`` (``--save-baseline FILE`` writes the same
document; any earlier ``summary.json`` serves as a baseline too): the per-scenario summary with
its per-match numbers, from which the noise of each metric is estimated.

Baseline and current play the same scenario x seed pairs, and a match depends only on its
(scenario, seed), so the comparison goes seed by seed: what the seed does to a match (the
kick-off that happens to go in, the noise that happens to trip a robot) cancels out. For every
scenario present in both, each metric is tested one-sided, "worse than the baseline" against
"the same", at significance ``alpha`` (default 0.01 per metric and scenario):

=====================  ===================  ==============================  ====================
metric                 worse when           test on the seeds in both       unpaired fallback
=====================  ===================  ==============================  ====================
expectation pass rate  lower                exact sign test (McNemar) on    Fisher exact on
                                            the seeds whose passes changed  passed / total
goal difference        lower (home - away)  Wilcoxon signed-rank on the     Mann-Whitney U
                                            per-seed changes
completed matches      lower (more fail)    exact sign test (McNemar)       Fisher exact
wheel skid time        higher (s / match)   paired t on per-seed changes    Welch t
robot collisions       higher (per match)   Wilcoxon signed-rank            Mann-Whitney U
=====================  ===================  ==============================  ====================

Goal differences and collisions are counts with heavy tails (a worse team loses some seeds by
one goal and others by nine), so they are ranked rather than averaged: see
:mod:`.signed_rank` (zero changes left out, tied sizes on their mean rank, exact p-values for
small runs). Skid time is a duration and keeps the paired t-test.

Pairs are the seeds played in both runs (both matches played, for the per-match numbers); the
unpaired test is used only when fewer than two seeds (one, for the sign tests) match, and seeds
found on one side only are left out of a paired test (the detail says how many).

A metric regressed when the test's p-value is below ``alpha``: the drop is beyond what the
runs' own spread explains, i.e. the one-sided (1 - alpha) confidence bound of the change lies
wholly on the worse side. A lower number within the noise is no regression, and neither is a
noisier run whose mean did not move. A metric with zero spread (a noise-free scenario) regresses
on any change for the worse. Plan time is measured with the wall clock, so it depends on the
machine and is never compared.

What the run could have seen: for each metric ``min_detectable`` is the smallest worsening (in
the metric's units) that this test, on this many seeds with this spread, finds with 80 %
probability at ``alpha``: simulated for the signed-rank test (its changes' own spread, shifted;
see :mod:`.signed_rank`), the noncentral t for the t-test, the arcsine approximation (unpaired
and so conservative) for the rates. For the goal difference ``seeds_needed`` is the number of
seeds at which a drop of ``detect`` goals per match (default 0.5, ``--detect``) is found with 80
% probability by the same test and spread; when no seed changed at all (the same code run again)
that spread says nothing about a change to come, and the figures use the seed-to-seed spread
instead (as for unpaired runs, whose figures are those of the t-test: an upper bound).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch import signed_rank
from mirosot_sim.batch.stats import (
    DEFAULT_POWER,
    TTest,
    fisher_less,
    mann_whitney_less,
    mean_std,
    min_detectable_drop,
    min_detectable_rate_drop,
    paired_less,
    seeds_needed,
    sign_less,
    welch_less,
)
from mirosot_sim.errors import InputError, quote

#: What a summary document says it is (``kind``) and its layout version.
KIND = "mirosot-sim batch summary"
VERSION = 1
#: Significance of each one-sided test (per metric and scenario).
DEFAULT_ALPHA = 0.01
#: The drop in goal difference per match (goals) the comparison says how many seeds would find.
DEFAULT_DETECT_GOALS = 0.5
_PER_MATCH_KEYS = (
    "seed",
    "failed",
    "goals_for",
    "goals_against",
    "expectations_passed",
    "expectations_total",
    "skid_time_s",
    "collisions",
)


@dataclass(frozen=True, slots=True)
class MetricCheck:
    """One metric of one scenario: the baseline's and the current value (means over the played
    matches), the test's p-value (None when there is too little to test), whether it regressed,
    the test used and the seeds it paired, and what the run could have seen (see the module
    docstring: ``min_detectable`` in the metric's units, ``seeds_needed`` for goal difference)."""

    scenario: str
    metric: str
    baseline: float | None
    current: float | None
    p_value: float | None
    regressed: bool
    detail: str = ""
    test: str = ""
    pairs: int = 0
    unmatched: int = 0
    min_detectable: float | None = None
    seeds_needed: int | None = None


@dataclass(frozen=True, slots=True)
class Comparison:
    """All checks, the scenarios found on one side only, the significance used and the goal
    drop that ``seeds_needed`` is for."""

    checks: tuple[MetricCheck, ...]
    only_in_baseline: tuple[str, ...]
    only_in_current: tuple[str, ...]
    alpha: float
    detect: float = DEFAULT_DETECT_GOALS

    @property
    def regressions(self) -> tuple[MetricCheck, ...]:
        return tuple(c for c in self.checks if c.regressed)

    def for_scenario(self, name: str) -> list[MetricCheck]:
        return [c for c in self.checks if c.scenario == name]


def save_baseline(path: Path, document: Mapping[str, Any]) -> None:
    """Write ``document`` to ``path`` atomically (beside it, then renamed): a stop in the
    middle leaves the old file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(document, indent=2, allow_nan=False) + "\n")


def load_baseline(path: str | Path) -> dict[str, list[dict[str, Any]]]:
    """Per-match numbers by scenario name, from a baseline (or summary.json) file.

    The file is checked before it is trusted: JSON, the kind and version, and every per-match
    number of the right type, finite and in range (see :func:`check_per_match`); anything else
    is an InputError naming the file, the line and the key (exit status 2 before any match).
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("baseline file not found", source=source, key="--baseline") from None
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 (byte {exc.start + 1})", source=source, key="--baseline"
        ) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", source=source, key="--baseline") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"not JSON ({exc.msg})", source=source, key="--baseline", line=exc.lineno
        ) from None
    except RecursionError:
        raise InputError("JSON nested too deeply", source=source, key="--baseline") from None
    problem = _check_document(doc)
    if problem is not None:
        keys, message = problem
        raise InputError(
            message, source=source, key=_dotted(keys), line=_line_of(text, keys)
        ) from None
    return {str(s["scenario"]): s["per_match"] for s in doc["scenarios"]}


# --- checking a baseline file (apart from the comparison below) -------------------------------
#: A key path into a JSON document: names and list indices.
KeyPath = tuple[str | int, ...]


def _dotted(keys: KeyPath) -> str:
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else k)
    return out


def _whole(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0


#: Per-match numbers: key -> (check, what it must be).
_PER_MATCH_CHECKS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "seed": (_whole, "a whole number >= 0"),
    "failed": (lambda v: isinstance(v, bool), "true or false"),
    "goals_for": (_whole, "a whole number >= 0"),
    "goals_against": (_whole, "a whole number >= 0"),
    "expectations_passed": (_whole, "a whole number >= 0"),
    "expectations_total": (_whole, "a whole number >= 0"),
    "skid_time_s": (_finite, "a finite number >= 0"),
    "collisions": (_whole, "a whole number >= 0"),
}
_OPTIONAL_CHECKS: dict[str, tuple[Callable[[Any], bool], str]] = {
    "plan_time_ms": (_finite, "a finite number >= 0"),
}


def check_per_match(m: Any) -> tuple[KeyPath, str] | None:
    """The first problem of one per-match entry as (key path in it, message), or None."""
    if not isinstance(m, dict):
        return (), f"expected a mapping of per-match numbers, got {quote(m)}"
    missing = [k for k in _PER_MATCH_KEYS if k not in m]
    if missing:
        return (), f"missing {', '.join(missing)}"
    for key, (ok, what) in (*_PER_MATCH_CHECKS.items(), *_OPTIONAL_CHECKS.items()):
        if key in m and not ok(m[key]):
            return (key,), f"expected {what}, got {quote(m[key])}"
    if m["expectations_passed"] > m["expectations_total"]:
        n = m["expectations_total"]
        return ("expectations_passed",), f"{m['expectations_passed']} passed of {n} checks"
    return None


def _check_document(doc: Any) -> tuple[KeyPath, str] | None:
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        return ("kind",), f"not a batch summary (kind {KIND!r})"
    if doc.get("version") != VERSION:
        return (
            "version",
        ), f"summary version {quote(doc.get('version'))}, this build reads {VERSION}"
    scenarios = doc.get("scenarios")
    if not isinstance(scenarios, list):
        return ("scenarios",), "expected a list"
    for i, s in enumerate(scenarios):
        if not isinstance(s, dict) or not isinstance(s.get("per_match"), list):
            return ("scenarios", i), "expected a scenario with per_match numbers"
        if not isinstance(s.get("scenario"), str):
            return ("scenarios", i, "scenario"), f"expected a name, got {quote(s.get('scenario'))}"
        for j, m in enumerate(s["per_match"]):
            problem = check_per_match(m)
            if problem is not None:
                return ("scenarios", i, "per_match", j, *problem[0]), problem[1]
    return None


def _line_of(text: str, keys: KeyPath) -> int | None:
    """The line of the value at ``keys`` in the JSON ``text`` (parsed again, by the pure
    Python scanner, with the start of every object and array recorded); None if not found."""
    starts: dict[int, int] = {}
    decoder = json.JSONDecoder()

    def parse_object(s_and_end: Any, *args: Any) -> Any:
        obj, end = json.decoder.JSONObject(s_and_end, *args)  # type: ignore[attr-defined]
        starts[id(obj)] = s_and_end[1] - 1
        return obj, end

    def parse_array(s_and_end: Any, scan_once: Any) -> Any:
        arr, end = json.decoder.JSONArray(s_and_end, scan_once)  # type: ignore[attr-defined]
        starts[id(arr)] = s_and_end[1] - 1
        return arr, end

    decoder.parse_object = parse_object  # type: ignore[attr-defined]
    decoder.parse_array = parse_array  # type: ignore[attr-defined]
    decoder.scan_once = json.scanner.py_make_scanner(decoder)  # type: ignore[attr-defined]
    try:
        node: Any = decoder.decode(text)
    except (ValueError, RecursionError):
        return None
    offset = starts.get(id(node), 0)
    for k in keys:
        try:
            child = node[k]
        except (KeyError, IndexError, TypeError):
            break
        if isinstance(k, str):  # the key's own text, after the object's start
            found = text.find(json.dumps(k), offset)
            offset = found if found >= 0 else offset
        if isinstance(child, (dict, list)):
            offset = starts.get(id(child), offset)
        node = child
    return text.count("\n", 0, offset) + 1


# --- the checks --------------------------------------------------------------------------------
PerMatch = Sequence[Mapping[str, Any]]


def _played(per_match: PerMatch) -> list[Mapping[str, Any]]:
    return [m for m in per_match if not m["failed"]]


def _matched(base: PerMatch, cur: PerMatch) -> list[tuple[Mapping[str, Any], Mapping[str, Any]]]:
    """(baseline, current) numbers of every seed in both runs, in seed order."""
    by_seed = {int(m["seed"]): m for m in base}
    return [
        (by_seed[int(c["seed"])], c)
        for c in sorted(cur, key=lambda m: int(m["seed"]))
        if int(c["seed"]) in by_seed
    ]


def _rate(passed: int, total: int) -> float:
    return passed / total if total else 1.0


def _proportion_check(
    scenario: str,
    metric: str,
    base: tuple[int, int],
    cur: tuple[int, int],
    changed: tuple[int, int] | None,
    alpha: float,
) -> MetricCheck:
    """A rate: ``base`` and ``cur`` (successes, trials) over all matches; ``changed``: the paired
    seeds that got (worse, better), None when no seed is in both runs (then Fisher)."""
    (kb, nb), (kc, nc) = base, cur
    if nb == 0 or nc == 0:
        return MetricCheck(scenario, metric, None, None, None, False, "nothing to compare")
    rb, rc = kb / nb, kc / nc
    mde = min_detectable_rate_drop(rb, nb, nc, alpha)
    reach = "-" if mde is None else f"{mde:.3g}"
    if changed is not None:
        worse, better = changed
        p = sign_less(worse, better)
        regressed = worse > better and p < alpha
        detail = (
            f"{kb}/{nb} -> {kc}/{nc}; seeds worse {worse}, better {better}: exact sign "
            f"(McNemar) one-sided p = {p:.3g}; detectable drop {reach}"
        )
        test = "sign (McNemar exact)"
    else:
        p = fisher_less(kb, nb, kc, nc)
        regressed = rc < rb and p < alpha
        detail = (
            f"{kb}/{nb} -> {kc}/{nc}, Fisher exact one-sided p = {p:.3g}; detectable drop {reach}"
        )
        test = "Fisher exact"
    return MetricCheck(scenario, metric, rb, rc, p, regressed, detail, test, min_detectable=mde)


def _t_figures(
    t: TTest, sd_diff: float, alpha: float, detect: float | None
) -> tuple[float, int | None]:
    """The smallest drop this test finds (80 % power) and the seeds that would find ``detect``,
    the per-seed changes spreading by ``sd_diff``."""
    mde = min_detectable_drop(t.se, t.df, alpha)
    if detect is None:
        return mde, None
    return mde, seeds_needed(detect, sd_diff, alpha, DEFAULT_POWER)


def _mean_check(
    scenario: str,
    metric: str,
    base: PerMatch,
    cur: PerMatch,
    value: Callable[[Mapping[str, Any]], float],
    alpha: float,
    *,
    higher_is_worse: bool,
    detect: float | None = None,
) -> MetricCheck:
    """A per-match number: paired t on the seeds played in both, Welch t when fewer than two."""
    vb = [value(m) for m in _played(base)]
    vc = [value(m) for m in _played(cur)]
    mb, mc = mean_std(vb)[0], mean_std(vc)[0]
    sign = -1.0 if higher_is_worse else 1.0
    pairs = [(b, c) for b, c in _matched(base, cur) if not b["failed"] and not c["failed"]]
    unmatched = len(vb) + len(vc) - 2 * len(pairs)
    t: TTest | None
    if len(pairs) >= 2:
        t = paired_less([sign * value(b) for b, _ in pairs], [sign * value(c) for _, c in pairs])
    else:
        t, unmatched = welch_less([sign * v for v in vb], [sign * v for v in vc]), 0
    if t is None:
        return MetricCheck(
            scenario, metric, mb, mc, None, False, "too few matches to test (need 2 a side)"
        )
    figures = t
    sd_diff = t.se * len(pairs) ** 0.5 if t.paired else 0.0
    if sd_diff == 0.0:
        # unpaired, or no seed changed at all (the same code again): the spread a change would
        # bring is unknown, so the figures use the seed-to-seed spread (an upper bound of the
        # paired one when the runs' matches do not anti-correlate)
        sd_diff = (mean_std(vb)[1] ** 2 + mean_std(vc)[1] ** 2) ** 0.5
        figures = welch_less(vb, vc) or t
    mde, needed = _t_figures(figures, sd_diff, alpha, detect)
    side = "lower" if higher_is_worse else "upper"
    test = f"paired t ({len(pairs)} seeds)" if t.paired else "Welch t (unpaired)"
    left_out = f", {unmatched} unmatched left out" if unmatched else ""
    detail = (
        f"change {sign * t.diff + 0.0:+.3g}, {100 * (1 - alpha):g}% {side} bound "
        f"{sign * t.upper_bound(alpha) + 0.0:+.3g}, {test} one-sided p = {t.p_less:.3g}{left_out}; "
        f"detectable {'rise' if higher_is_worse else 'drop'} {mde:.3g}"
    )
    if needed is not None or detect is not None:
        detail += f"; {'-' if needed is None else needed} seeds find a drop of {detect:g}"
    return MetricCheck(
        scenario,
        metric,
        mb,
        mc,
        t.p_less,
        t.diff < 0 and t.p_less < alpha,
        detail,
        test,
        len(pairs) if t.paired else 0,
        unmatched,
        mde,
        needed,
    )


def _rank_check(
    scenario: str,
    metric: str,
    base: PerMatch,
    cur: PerMatch,
    value: Callable[[Mapping[str, Any]], float],
    alpha: float,
    *,
    higher_is_worse: bool,
    detect: float | None = None,
) -> MetricCheck:
    """A per-match count: the signed-rank test on the seeds played in both (power simulated for
    it), Mann-Whitney U with the t-test's figures when fewer than two seeds pair."""
    vb = [value(m) for m in _played(base)]
    vc = [value(m) for m in _played(cur)]
    mb, mc = mean_std(vb)[0], mean_std(vc)[0]
    sign = -1.0 if higher_is_worse else 1.0
    pairs = [(b, c) for b, c in _matched(base, cur) if not b["failed"] and not c["failed"]]
    if len(pairs) < 2:
        return _unpaired_rank_check(scenario, metric, vb, vc, alpha, sign, detect)
    unmatched = len(vb) + len(vc) - 2 * len(pairs)
    changes = [sign * (value(c) - value(b)) for b, c in pairs]
    test = signed_rank.signed_rank_less(changes)
    assert test is not None  # two pairs or more
    spread = signed_rank.spread_of(changes)
    if not any(spread):  # no seed changed (or all by the same): the seed-to-seed spread
        spread = signed_rank.seed_to_seed_spread(vb, vc)
    mde = signed_rank.min_detectable_drop(spread, len(pairs), alpha)
    needed = signed_rank.seeds_needed(spread, detect, alpha) if detect is not None else None
    name = f"Wilcoxon signed-rank ({len(pairs)} seeds)"
    left_out = f", {unmatched} unmatched left out" if unmatched else ""
    word = "rise" if higher_is_worse else "drop"
    detail = (
        f"change {sign * test.mean + 0.0:+.3g} (centre {sign * test.shift + 0.0:+.3g}), seeds "
        f"worse {test.worse}, better {test.better}, same {test.same}; {name} one-sided "
        f"p = {test.p_less:.3g}{left_out}; detectable {word} {_fmt(mde)}"
    )
    if detect is not None:
        detail += f"; {'-' if needed is None else needed} seeds find a drop of {detect:g}"
    return MetricCheck(
        scenario,
        metric,
        mb,
        mc,
        test.p_less,
        test.p_less < alpha and test.worse > 0,
        detail,
        name,
        len(pairs),
        unmatched,
        mde,
        needed,
    )


def _unpaired_rank_check(
    scenario: str,
    metric: str,
    vb: Sequence[float],
    vc: Sequence[float],
    alpha: float,
    sign: float,
    detect: float | None,
) -> MetricCheck:
    mb, mc = mean_std(vb)[0], mean_std(vc)[0]
    t = welch_less([sign * v for v in vb], [sign * v for v in vc])
    if t is None:
        return MetricCheck(
            scenario, metric, mb, mc, None, False, "too few matches to test (need 2 a side)"
        )
    p = mann_whitney_less([sign * v for v in vb], [sign * v for v in vc])
    sd = (mean_std(vb)[1] ** 2 + mean_std(vc)[1] ** 2) ** 0.5
    mde, needed = _t_figures(t, sd, alpha, detect)
    detail = (
        f"change {sign * t.diff + 0.0:+.3g}, Mann-Whitney U (unpaired) one-sided p = {p:.3g}; "
        f"detectable {'rise' if sign < 0 else 'drop'} {mde:.3g} (t approximation)"
    )
    if detect is not None:
        detail += f"; {'-' if needed is None else needed} seeds find a drop of {detect:g}"
    moved = sign * (mc - mb) < 0
    return MetricCheck(
        scenario,
        metric,
        mb,
        mc,
        p,
        moved and p < alpha,
        detail,
        "Mann-Whitney U (unpaired)",
        0,
        0,
        mde,
        needed,
    )


def _goal_diff(m: Mapping[str, Any]) -> float:
    return float(m["goals_for"]) - float(m["goals_against"])


def _checks_total(pm: PerMatch) -> tuple[int, int]:
    played = _played(pm)
    return (
        sum(int(m["expectations_passed"]) for m in played),
        sum(int(m["expectations_total"]) for m in played),
    )


def _expectations_changed(base: PerMatch, cur: PerMatch) -> tuple[int, int] | None:
    """(worse, better): paired seeds, both played, whose share of passed expectations fell or
    rose; None when no seed was played in both."""
    pairs = [(b, c) for b, c in _matched(base, cur) if not b["failed"] and not c["failed"]]
    if not pairs:
        return None
    worse = better = 0
    for b, c in pairs:
        rb = _rate(int(b["expectations_passed"]), int(b["expectations_total"]))
        rc = _rate(int(c["expectations_passed"]), int(c["expectations_total"]))
        worse += rc < rb
        better += rc > rb
    return worse, better


def _completion_changed(base: PerMatch, cur: PerMatch) -> tuple[int, int] | None:
    """(worse, better): seeds in both runs that failed only now, or only in the baseline."""
    pairs = _matched(base, cur)
    if not pairs:
        return None
    worse = sum(1 for b, c in pairs if c["failed"] and not b["failed"])
    better = sum(1 for b, c in pairs if b["failed"] and not c["failed"])
    return worse, better


def compare_scenario(
    name: str,
    base: PerMatch,
    cur: PerMatch,
    alpha: float = DEFAULT_ALPHA,
    detect: float = DEFAULT_DETECT_GOALS,
) -> list[MetricCheck]:
    """Every metric of one scenario, baseline per-match numbers against current ones."""
    return [
        _proportion_check(
            name,
            "expectation pass rate",
            _checks_total(base),
            _checks_total(cur),
            _expectations_changed(base, cur),
            alpha,
        ),
        _rank_check(
            name,
            "goal difference",
            base,
            cur,
            _goal_diff,
            alpha,
            higher_is_worse=False,
            detect=detect,
        ),
        _proportion_check(
            name,
            "completed matches",
            (len(_played(base)), len(base)),
            (len(_played(cur)), len(cur)),
            _completion_changed(base, cur),
            alpha,
        ),
        _mean_check(
            name,
            "wheel skid time",
            base,
            cur,
            lambda m: float(m["skid_time_s"]),
            alpha,
            higher_is_worse=True,
        ),
        _rank_check(
            name,
            "robot collisions",
            base,
            cur,
            lambda m: float(m["collisions"]),
            alpha,
            higher_is_worse=True,
        ),
    ]


def compare(
    baseline: Mapping[str, PerMatch],
    current: Mapping[str, PerMatch],
    alpha: float = DEFAULT_ALPHA,
    detect: float = DEFAULT_DETECT_GOALS,
) -> Comparison:
    """Compare per-match numbers by scenario (current scenarios in their order)."""
    checks: list[MetricCheck] = []
    for name, cur in current.items():
        if name in baseline:
            checks.extend(compare_scenario(name, baseline[name], cur, alpha, detect))
    return Comparison(
        checks=tuple(checks),
        only_in_baseline=tuple(n for n in baseline if n not in current),
        only_in_current=tuple(n for n in current if n not in baseline),
        alpha=alpha,
        detect=detect,
    )


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.3g}"


def power_note(c: Comparison, check: MetricCheck) -> str:
    """What an "ok" goal-difference check could have seen, in one sentence."""
    mde = "-" if check.min_detectable is None else f"{check.min_detectable:.2g}"
    seeds = check.pairs or "unpaired"
    if check.seeds_needed is None:
        need = f"no seed count up to {100_000} finds a drop of {c.detect:g}"
    else:
        need = f"{check.seeds_needed} seeds would find a drop of {c.detect:g} goals per match"
    return (
        f"{check.scenario}: with {seeds} seeds this run finds a goal-difference drop of "
        f"{mde} or more (80% power, alpha {c.alpha:g}); {need}"
    )


def format_comparison(c: Comparison) -> str:
    """The comparison as text: one line per metric, what each run could have seen, then the
    verdict naming what regressed."""
    lines = [
        f"baseline comparison (one-sided tests, paired by seed, alpha {c.alpha:g} per metric):"
    ]
    width = max((len(x.scenario) for x in c.checks), default=0)
    mwidth = max((len(x.metric) for x in c.checks), default=0)
    for x in c.checks:
        mark = "REGRESSED" if x.regressed else "ok"
        lines.append(
            f"  {x.scenario.ljust(width)}  {x.metric.ljust(mwidth)}  "
            f"{_fmt(x.baseline):>6} -> {_fmt(x.current):<6}  {mark:9}  {x.detail}"
        )
    for n in c.only_in_baseline:
        lines.append(f"  {n}: in the baseline only (not compared)")
    for n in c.only_in_current:
        lines.append(f"  {n}: not in the baseline (not compared)")
    for x in c.checks:
        if x.metric == "goal difference" and not x.regressed and x.p_value is not None:
            lines.append("  power: " + power_note(c, x))
    if c.regressions:
        names = "; ".join(f"{x.scenario}: {x.metric}" for x in c.regressions)
        lines.append(f"REGRESSION: {names}")
    else:
        lines.append("no regression")
    return "\n".join(lines)
