"""The batch report: one self-contained HTML file to look at (``batch ... --report FILE``).

No network and no script: styles inline, charts as inline SVG, so the file opens offline in any
browser and can be mailed or archived as it is. At the top: the command line, the versions
(mirosot-sim, Python, NumPy, SciPy, the platform), each scenario's config fingerprint (the hash
of its scenario and config files and ``--duration``, as results.jsonl has it) and its strategies'
source hash (the ``.py`` files of each strategy's package). Then per scenario:

- the verdict against the baseline (regressed, with the metrics; or ``no regression found (this
  run could have seen a drop of 1.1 goals)``, the goal-difference drop its test finds with 80 %
  probability; or no baseline);
- a table of the figures (matches, failures, W/D/L, goal difference mean and sd, expectation pass
  rate with its 95 % Wilson interval), baseline beside current, and this run's penalties and free
  balls per match (a baseline file holds no events);
- a chart of the pass rate with its interval, baseline above current;
- the per-seed goal difference as paired dots: baseline and current of one seed side by side,
  joined by a line that is red when the seed got worse and green when it got better;
- the comparison's checks, the metrics that moved first (p-value, test, the smallest change the
  run could see, and for the goal difference the seeds that would find ``--detect`` goals);
- the slowest matches (wall time) and the failed ones with their error, and every match in a
  folded table, with a link to its MP4 when ``--videos-of`` recorded it and to its HTML replay
  when ``--replays-of`` did.

Figures carry ``data-field`` / ``data-value`` (tables) and ``data-seed`` / ``data-gd``
(chart dots) attributes with the unrounded numbers, so a program can check the report against
summary.json. The file is written atomically (a temporary file beside it, then a rename).
Goals per match, wall time in s.
"""

from __future__ import annotations

import hashlib
import html
import math
import platform
import shlex
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch.baseline import Comparison, MetricCheck
from mirosot_sim.batch.results import FAILED
from mirosot_sim.batch.stats import mean_std, wilson_interval

PerMatch = Sequence[Mapping[str, Any]]
#: Slowest matches listed per scenario.
SLOWEST = 5
#: Colours of the charts: baseline, current, a seed that got worse / better / stayed.
BASE_COLOUR = "#8c8c8c"
CURRENT_COLOUR = "#1f5fbf"
WORSE_COLOUR = "#d62728"
BETTER_COLOUR = "#2ca02c"
SAME_COLOUR = "#c8c8c8"
#: Where ``--videos-of`` puts the MP4s, beside the report.
VIDEOS_DIR = "videos"
#: Where ``--replays-of`` puts the HTML replays, beside the report.
REPLAYS_DIR = "replays"
VIDEO_CHOICES = ("none", "failed", "all")

_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1200px}
h1{font-size:22px;margin:0 0 8px}h2{font-size:18px;margin:28px 0 8px}
table{border-collapse:collapse;margin:6px 0}td,th{padding:2px 8px;border-bottom:1px solid #ddd;
text-align:right}th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}
code{background:#f3f3f3;padding:1px 4px}.verdict{font-size:13px;padding:2px 8px;
border-radius:4px;color:#fff;margin-left:8px}.regressed{background:#d62728}.ok{background:#2ca02c}
.none{background:#8c8c8c}tr.bad td{color:#b00}tr.moved td{font-weight:600}
.charts{display:flex;flex-wrap:wrap;gap:24px;align-items:flex-start}
.meta td{text-align:left}.err{font-family:monospace;font-size:12px;text-align:left}
svg text{font:11px system-ui,sans-serif;fill:#333}
"""


@dataclass(frozen=True, slots=True)
class ReportData:
    """What the report shows: the summary document, the records, and the baseline (its
    per-match numbers by scenario) with the comparison when there was one."""

    summary: Mapping[str, Any]
    records: Sequence[Mapping[str, Any]]
    baseline: Mapping[str, PerMatch] | None = None
    comparison: Comparison | None = None
    command: Sequence[str] = ()
    videos: Mapping[tuple[str, int], str | Sequence[str]] | None = None


def write_report(path: str | Path, data: ReportData) -> Path:
    """Write the report to ``path`` atomically; returns the path."""
    return write_text_atomic(path, render_report(data))


def render_report(data: ReportData) -> str:
    """The report as one HTML document."""
    sources = _sources(data.records)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>mirosot-sim batch report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>mirosot-sim batch report</h1>",
        _header(data, sources),
    ]
    for s in data.summary.get("scenarios", []):
        parts.append(_scenario_section(data, s))
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


# --- the header --------------------------------------------------------------------------------
def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def versions() -> dict[str, str]:
    """Versions of what a batch's figures depend on."""
    import numpy as np

    from mirosot_sim import __version__

    got = {"mirosot-sim": __version__, "python": platform.python_version(), "numpy": np.__version__}
    scipy = sys.modules.get("scipy")
    if scipy is not None:
        got["scipy"] = str(scipy.__version__)
    got["platform"] = platform.platform(terse=True)
    return got


def strategy_hash(source: str) -> str:
    """A short hash of the source of the strategies a scenario file names (every ``.py`` file
    in each strategy's package); ``"-"`` when the scenario or a strategy does not load."""
    import inspect

    from mirosot_sim.errors import InputError
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.strategy.registry import resolve

    try:
        scenario = load_scenario(source)
        folders = {
            Path(inspect.getfile(resolve(t.strategy))).parent for t in scenario.teams.values()
        }
    except (InputError, OSError, TypeError):
        return "-"
    h = hashlib.blake2b(digest_size=8)
    for folder in sorted(folders):
        for f in sorted(folder.glob("*.py")):
            h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _sources(records: Sequence[Mapping[str, Any]]) -> dict[str, tuple[str, str]]:
    """Scenario name -> (source file, config fingerprint), from its first record."""
    out: dict[str, tuple[str, str]] = {}
    for r in records:
        out.setdefault(str(r["scenario"]), (str(r.get("source", "")), str(r.get("fingerprint"))))
    return out


def _header(data: ReportData, sources: Mapping[str, tuple[str, str]]) -> str:
    batch = data.summary.get("batch", {})
    command = shlex.join(data.command) if data.command else "-"
    rows = [f"<tr><th>command</th><td><code>{_e(command)}</code></td></tr>"]
    rows.append(
        "<tr><th>versions</th><td>"
        + ", ".join(f"{_e(k)} {_e(v)}" for k, v in versions().items())
        + "</td></tr>"
    )
    if batch:
        seeds = batch.get("seeds", ["?", "?"])
        rows.append(
            f"<tr><th>batch</th><td>{_e(batch.get('matches'))} matches, seeds "
            f"{_e(seeds[0])}:{_e(seeds[1])}, {_e(batch.get('backend'))}"
            + (f", {batch['wall_time_s']} s" if batch.get("wall_time_s") is not None else "")
            + "</td></tr>"
        )
    for name, (source, fp) in sources.items():
        rows.append(
            f"<tr><th>{_e(name)}</th><td>config fingerprint <code>{_e(fp)}</code>, strategies' "
            f"source hash <code>{_e(strategy_hash(source))}</code> ({_e(source)})</td></tr>"
        )
    if data.comparison is not None:
        c = data.comparison
        verdict = (
            "REGRESSION: " + "; ".join(f"{x.scenario}: {x.metric}" for x in c.regressions)
            if c.regressions
            else "no regression"
        )
        rows.append(
            f"<tr><th>baseline</th><td>{_e(verdict)} (one-sided tests paired by seed, alpha "
            f"{c.alpha:g} per metric; seeds needed for a drop of {c.detect:g} goals per match "
            "at 80 % power)</td></tr>"
        )
    return '<table class="meta">' + "".join(rows) + "</table>"


# --- one scenario ------------------------------------------------------------------------------
def _scenario_section(data: ReportData, s: Mapping[str, Any]) -> str:
    name = str(s["scenario"])
    base = data.baseline.get(name) if data.baseline is not None else None
    checks = data.comparison.for_scenario(name) if data.comparison is not None else []
    records = [r for r in data.records if str(r["scenario"]) == name]
    return "\n".join(
        [
            f'<section class="scenario" data-scenario="{_e(name)}">',
            f"<h2>{_e(name)}{_verdict(checks, base is not None)}</h2>",
            _figures_table(s, base, records),
            '<div class="charts">',
            _pass_rate_chart(s, base),
            _goal_difference_chart(s, base),
            "</div>",
            _checks_table(checks),
            _matches_tables(records, data.videos or {}),
            "</section>",
        ]
    )


def _verdict(checks: Sequence[MetricCheck], has_baseline: bool) -> str:
    if not has_baseline:
        return '<span class="verdict none" data-verdict="none">no baseline</span>'
    bad = [c.metric for c in checks if c.regressed]
    if bad:
        text = "REGRESSED: " + ", ".join(bad)
        return f'<span class="verdict regressed" data-verdict="regressed">{_e(text)}</span>'
    return f'<span class="verdict ok" data-verdict="ok">{_e(badge_text(checks))}</span>'


def badge_text(checks: Sequence[MetricCheck]) -> str:
    """What an ok verdict means: no regression found, and the goal-difference drop the run
    could have seen (80 % power at its alpha)."""
    gd = next((c for c in checks if c.metric == "goal difference"), None)
    if gd is None or gd.p_value is None:
        return "no regression found (too few matches to test the goal difference)"
    if gd.min_detectable is None:
        return f"no regression found (with {gd.pairs or 'these'} seeds no goal drop could be seen)"
    return f"no regression found (this run could have seen a drop of {gd.min_detectable:.2g} goals)"


@dataclass(frozen=True, slots=True)
class _Side:
    """The figures of one run of one scenario, from its per-match numbers."""

    matches: int
    failures: int
    wins: int
    draws: int
    losses: int
    gd_mean: float
    gd_std: float
    passed: int
    total: int

    @classmethod
    def of(cls, per_match: PerMatch) -> _Side:
        played = [m for m in per_match if not m["failed"]]
        gd = [float(m["goals_for"]) - float(m["goals_against"]) for m in played]
        mean, std = mean_std(gd)
        return cls(
            matches=len(per_match),
            failures=len(per_match) - len(played),
            wins=sum(d > 0 for d in gd),
            draws=sum(d == 0 for d in gd),
            losses=sum(d < 0 for d in gd),
            gd_mean=mean,
            gd_std=std,
            passed=sum(int(m["expectations_passed"]) for m in played),
            total=sum(int(m["expectations_total"]) for m in played),
        )

    @property
    def rate(self) -> float | None:
        return self.passed / self.total if self.total else None


def _cell(field: str, value: Any, text: str) -> str:
    return f'<td data-field="{field}" data-value="{_e(value)}">{_e(text)}</td>'


def _side_cells(side: _Side | None) -> dict[str, str]:
    if side is None:
        return {k: "<td>-</td>" for k in ("matches", "failures", "wdl", "gd", "rate")}
    rate = side.rate
    if rate is None:
        rate_cell = _cell("pass_rate", "", "-")
    else:
        lo, hi = wilson_interval(side.passed, side.total)
        rate_cell = _cell(
            "pass_rate",
            f"{rate:.6g}",
            f"{100 * rate:.0f}% ({side.passed}/{side.total}), 95% {100 * lo:.0f}-{100 * hi:.0f}%",
        )
    return {
        "matches": _cell("matches", side.matches, str(side.matches)),
        "failures": _cell("failures", side.failures, str(side.failures)),
        "wdl": _cell(
            "wdl",
            f"{side.wins}/{side.draws}/{side.losses}",
            f"{side.wins}/{side.draws}/{side.losses}",
        ),
        "gd": _cell(
            "goal_difference", f"{side.gd_mean:.6g}", f"{side.gd_mean:+.2f} ({side.gd_std:.2f})"
        ),
        "rate": rate_cell,
    }


#: Referee decisions counted per match in the figures: event kind -> label.
COUNTED_EVENTS = {"penalty": "penalties per match", "free_ball": "free balls per match"}


def _event_cells(records: Sequence[Mapping[str, Any]]) -> dict[str, str]:
    """Per match (played matches of this run), the mean count of each of COUNTED_EVENTS."""
    played = [r for r in records if r.get("status") != FAILED]
    out = {}
    for kind in COUNTED_EVENTS:
        counts = [int((r.get("event_counts") or {}).get(kind, 0)) for r in played]
        mean = sum(counts) / len(counts) if counts else 0.0
        out[kind] = (
            f'<td data-side="current" data-field="{kind}_per_match" data-value="{mean:.6g}">'
            f"{mean:.2f} ({sum(counts)} in {len(counts)})</td>"
        )
    return out


def _figures_table(
    s: Mapping[str, Any], base: PerMatch | None, records: Sequence[Mapping[str, Any]] = ()
) -> str:
    cur = _side_cells(_Side.of(s["per_match"]))
    old = _side_cells(_Side.of(base)) if base is not None else None
    labels = {
        "matches": "matches",
        "failures": "failed",
        "wdl": "W/D/L (home)",
        "gd": "goal difference per match (sd)",
        "rate": "expectation pass rate",
    }
    rows = ["<tr><th>figure</th><th>baseline</th><th>current</th></tr>"]
    for key, label in labels.items():
        b = (
            old[key].replace("<td data-field", '<td data-side="baseline" data-field')
            if old
            else "<td>-</td>"
        )
        c = cur[key].replace("<td data-field", '<td data-side="current" data-field')
        rows.append(f"<tr><td>{_e(label)}</td>{b}{c}</tr>")
    events = _event_cells(records)
    for kind, label in COUNTED_EVENTS.items():  # a baseline file holds no events
        rows.append(f"<tr><td>{_e(label)}</td><td>-</td>{events[kind]}</tr>")
    return '<table class="figures">' + "".join(rows) + "</table>"


# --- charts ------------------------------------------------------------------------------------
def _svg(width: int, height: int, kind: str, body: Sequence[str]) -> str:
    return (
        f'<svg class="chart" data-chart="{kind}" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" xmlns="http://www.w3.org/2000/svg" role="img">'
        + "".join(body)
        + "</svg>"
    )


def _pass_rate_chart(s: Mapping[str, Any], base: PerMatch | None) -> str:
    """Pass rate (dot) and its 95 % Wilson interval (bar), baseline above current, on 0-100 %."""
    w, h, left, right = 360, 96, 70, 20
    span = w - left - right

    def x(p: float) -> float:
        return left + span * p

    body = [f'<text x="{left}" y="12">expectation pass rate, 95% interval</text>']
    for t in (0.0, 0.5, 1.0):
        body.append(
            f'<line x1="{x(t):.1f}" y1="20" x2="{x(t):.1f}" y2="{h - 16}" stroke="#ddd"/>'
            f'<text x="{x(t):.1f}" y="{h - 3}" text-anchor="middle">{100 * t:.0f}%</text>'
        )
    rows = [("current", _Side.of(s["per_match"]), CURRENT_COLOUR)]
    if base is not None:
        rows.insert(0, ("baseline", _Side.of(base), BASE_COLOUR))
    for k, (label, side, colour) in enumerate(rows):
        y = 36 + 24 * k
        body.append(f'<text x="4" y="{y + 4}">{label}</text>')
        if side.rate is None:
            body.append(f'<text x="{left}" y="{y + 4}">no expectations</text>')
            continue
        lo, hi = wilson_interval(side.passed, side.total)
        body.append(
            f'<line x1="{x(lo):.1f}" y1="{y}" x2="{x(hi):.1f}" y2="{y}" stroke="{colour}" '
            f'stroke-width="3"/><circle cx="{x(side.rate):.1f}" cy="{y}" r="5" fill="{colour}" '
            f'data-side="{label}" data-rate="{side.rate:.6g}"/>'
        )
    return _svg(w, h, "pass_rate", body)


def _gd_by_seed(per_match: PerMatch) -> dict[int, float]:
    return {
        int(m["seed"]): float(m["goals_for"]) - float(m["goals_against"])
        for m in per_match
        if not m["failed"]
    }


def _goal_difference_chart(s: Mapping[str, Any], base: PerMatch | None) -> str:
    """Per-seed goal difference: baseline (grey, left) and current (blue, right) of a seed side
    by side, joined by a line coloured by the change."""
    cur = _gd_by_seed(s["per_match"])
    old = _gd_by_seed(base) if base is not None else {}
    seeds = sorted(set(cur) | set(old))
    if not seeds:
        return _svg(360, 40, "goal_difference", ['<text x="4" y="20">no match played</text>'])
    values = [*cur.values(), *old.values(), 0.0]
    lo, hi = min(values) - 0.5, max(values) + 0.5
    step = max(10.0, min(40.0, 900.0 / len(seeds)))
    left, top, plot_h = 40, 36, 150
    w, h = max(420, int(left + step * len(seeds) + 20)), top + plot_h + 40

    def y(v: float) -> float:
        return top + plot_h * (hi - v) / (hi - lo)

    body = [
        f'<text x="{left}" y="12">goal difference per seed (home - away)</text>'
        f'<text x="{left}" y="27"><tspan fill="{BASE_COLOUR}">● baseline</tspan> '
        f'<tspan fill="{CURRENT_COLOUR}">● current</tspan> '
        f'<tspan fill="{WORSE_COLOUR}">— worse</tspan> '
        f'<tspan fill="{BETTER_COLOUR}">— better</tspan></text>'
    ]
    for v in range(math.ceil(lo), math.floor(hi) + 1):
        stroke = "#999" if v == 0 else "#eee"
        body.append(
            f'<line x1="{left}" y1="{y(v):.1f}" x2="{w - 10}" y2="{y(v):.1f}" stroke="{stroke}"/>'
            f'<text x="{left - 6}" y="{y(v) + 4:.1f}" text-anchor="end">{v:+d}</text>'
        )
    body.append(
        f'<text x="{(left + w - 10) / 2:.1f}" y="{h - 1}" text-anchor="middle">seed</text>'
        f'<text x="10" y="{top + plot_h / 2:.1f}" text-anchor="middle" '
        f'transform="rotate(-90 10 {top + plot_h / 2:.1f})">goals</text>'
    )
    label_every = max(1, len(seeds) // 20)
    for i, seed in enumerate(seeds):
        body.extend(
            _seed_marks(left + step * (i + 0.5), step, seed, old.get(seed), cur.get(seed), y)
        )
        if i % label_every == 0:
            body.append(
                f'<text x="{left + step * (i + 0.5):.1f}" y="{h - 18}" '
                f'text-anchor="middle">{seed}</text>'
            )
    return _svg(w, h, "goal_difference", body)


def _seed_marks(
    xc: float, step: float, seed: int, old: float | None, cur: float | None, y: Any
) -> list[str]:
    r = max(2.5, min(5.0, step / 5.0))
    xb, xn = xc - step / 5.0, xc + step / 5.0
    out: list[str] = []
    if old is not None and cur is not None:
        colour = WORSE_COLOUR if cur < old else BETTER_COLOUR if cur > old else SAME_COLOUR
        out.append(
            f'<line x1="{xb:.1f}" y1="{y(old):.1f}" x2="{xn:.1f}" y2="{y(cur):.1f}" '
            f'stroke="{colour}" stroke-width="2"/>'
        )
    for side, x, v, colour in (
        ("baseline", xb, old, BASE_COLOUR),
        ("current", xn, cur, CURRENT_COLOUR),
    ):
        if v is not None:
            out.append(
                f'<circle cx="{x:.1f}" cy="{y(v):.1f}" r="{r:.1f}" fill="{colour}" '
                f'data-side="{side}" data-seed="{seed}" data-gd="{v:g}"/>'
            )
    return out


# --- tables of checks and matches --------------------------------------------------------------
def _num(v: float | None, fmt: str = ".3g") -> str:
    return "-" if v is None else format(v, fmt)


def _checks_table(checks: Sequence[MetricCheck]) -> str:
    if not checks:
        return ""
    moved = sorted(checks, key=lambda c: (not c.regressed, c.baseline == c.current, c.metric))
    rows = [
        "<tr><th>metric</th><th>baseline</th><th>current</th><th>p</th><th>test</th>"
        "<th>smallest change it could see</th><th>seeds to find the --detect drop</th>"
        "<th>verdict</th></tr>"
    ]
    for c in moved:
        cls = "bad" if c.regressed else "moved" if c.baseline != c.current else ""
        rows.append(
            f'<tr class="{cls}" data-metric="{_e(c.metric)}"><td>{_e(c.metric)}</td>'
            f"<td>{_num(c.baseline)}</td><td>{_num(c.current)}</td><td>{_num(c.p_value)}</td>"
            f"<td>{_e(c.test)}</td><td>{_num(c.min_detectable)}</td>"
            f"<td>{'-' if c.seeds_needed is None else c.seeds_needed}</td>"
            f"<td>{'REGRESSED' if c.regressed else 'ok'}</td></tr>"
        )
    return '<table class="checks">' + "".join(rows) + "</table>"


def _video_cell(videos: Mapping[tuple[str, int], str | Sequence[str]], r: Mapping[str, Any]) -> str:
    got = videos.get((str(r["scenario"]), int(r["seed"]))) or ()
    links = [got] if isinstance(got, str) else list(got)
    return (
        "<td>"
        + " ".join(
            f'<a href="{_e(link)}">{"MP4" if link.endswith(".mp4") else "replay"}</a>'
            for link in links
        )
        + "</td>"
    )


def _match_row(r: Mapping[str, Any], videos: Mapping[tuple[str, int], str | Sequence[str]]) -> str:
    score = r.get("score") or {}
    wall = r.get("wall_time_s")
    status = str(r.get("status"))
    error = r.get("error") or ""
    cls = ' class="bad"' if status == FAILED else ""
    return (
        f'<tr{cls} data-seed="{_e(r["seed"])}"><td>{_e(r["seed"])}</td><td>{_e(status)}</td>'
        f"<td>{_e(score.get('home', '-'))} - {_e(score.get('away', '-'))}</td>"
        f"<td>{_num(wall, '.2f') if isinstance(wall, (int, float)) else '-'}</td>"
        f'<td class="err">{_e(error)}</td>{_video_cell(videos, r)}</tr>'
    )


_MATCH_HEAD = (
    "<tr><th>seed</th><th>status</th><th>score (home - away)</th><th>wall s</th>"
    "<th>error</th><th>video</th></tr>"
)


def _matches_tables(
    records: Sequence[Mapping[str, Any]], videos: Mapping[tuple[str, int], str | Sequence[str]]
) -> str:
    def wall(r: Mapping[str, Any]) -> float:
        w = r.get("wall_time_s")
        return float(w) if isinstance(w, (int, float)) else 0.0

    failed = [r for r in records if r.get("status") == FAILED]
    slowest = sorted(records, key=wall, reverse=True)[:SLOWEST]
    everything = sorted(records, key=lambda r: int(r["seed"]))
    parts = [
        f"<h3>slowest {len(slowest)} matches</h3>",
        '<table class="slowest">'
        + _MATCH_HEAD
        + "".join(_match_row(r, videos) for r in slowest)
        + "</table>",
    ]
    if failed:
        parts.append(f"<h3>failed matches ({len(failed)})</h3>")
        parts.append(
            '<table class="failed">'
            + _MATCH_HEAD
            + "".join(_match_row(r, videos) for r in failed)
            + "</table>"
        )
    parts.append(
        f"<details><summary>all {len(everything)} matches</summary>"
        '<table class="all">'
        + _MATCH_HEAD
        + "".join(_match_row(r, videos) for r in everything)
        + "</table></details>"
    )
    return "\n".join(parts)


# --- videos ------------------------------------------------------------------------------------
def chosen_matches(records: Sequence[Mapping[str, Any]], which: str) -> list[Mapping[str, Any]]:
    """The records whose matches ``--videos-of`` re-plays: ``failed``, ``all`` or ``none``."""
    if which not in VIDEO_CHOICES:
        raise ValueError(f"videos of {which!r}: choose from {', '.join(VIDEO_CHOICES)}")
    if which == "all":
        return list(records)
    if which == "failed":
        return [r for r in records if r.get("status") == FAILED]
    return []


def record_videos(
    records: Sequence[Mapping[str, Any]],
    report_path: str | Path,
    which: str,
    *,
    config: Sequence[str] = (),
    duration_s: float | None = None,
    replays: bool = False,
) -> dict[tuple[str, int], str]:
    """Re-play the chosen matches (a match depends only on its scenario and seed, so it plays
    the same again) with the recorder, into ``videos/`` beside the report (``replays``: HTML
    replays into ``replays/``); (scenario, seed) -> the file's path relative to the report. A
    scenario that no longer loads gets none."""
    chosen = chosen_matches(records, which)
    if not chosen:
        return {}
    from mirosot_sim.errors import InputError
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.render.recorder import Recorder
    from mirosot_sim.render.recording import ReplayWriter

    where = REPLAYS_DIR if replays else VIDEOS_DIR
    folder = Path(report_path).parent / where
    folder.mkdir(parents=True, exist_ok=True)
    out: dict[tuple[str, int], str] = {}
    for r in chosen:
        name, seed = str(r["scenario"]), int(r["seed"])
        target = folder / f"{_safe(name)}-seed{seed}.{'html' if replays else 'mp4'}"
        try:
            scenario = load_scenario(str(r["source"]), config_overrides=tuple(config))
            observer = ReplayWriter(target) if replays else Recorder(video=target)
            Match(scenario, seed=seed, duration_s=duration_s, observers=[observer]).run()
        except InputError:
            continue
        if target.exists():
            out[(name, seed)] = f"{where}/{target.name}"
    return out


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
