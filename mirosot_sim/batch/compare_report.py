"""The compare report: one self-contained HTML file (``compare ... --report FILE.html``).

Built from the pieces of the batch report (:mod:`.report`: its styles, SVG frame, versions and
escaping), so it opens offline and carries no script. From the top: the verdict as a badge, the
command line and the versions, the estimate (goals a match with its 95 % interval, the Elo-like
score with its interval, the signed-rank tests), the totals of each team; with ``--sprt`` a
chart of the log-likelihood ratio against the number of pairs with its two bounds and the
decision; a chart of every pair's ``x`` (goals a match, by seed); every pair in a table (its
scores, ``x``, points, the LLR after it, whether it came after the decision). Cells and chart
points carry ``data-*`` attributes with the unrounded numbers. Written atomically.
"""

from __future__ import annotations

import shlex
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from mirosot_sim.atomic import write_text_atomic
from mirosot_sim.batch.report import (
    _CSS,
    BETTER_COLOUR,
    CURRENT_COLOUR,
    SAME_COLOUR,
    WORSE_COLOUR,
    _e,
    _svg,
    versions,
)


def write_compare_report(path: str | Path, doc: Mapping[str, Any], command: Sequence[str]) -> Path:
    """Write the report of a compare document to ``path`` atomically; returns the path."""
    return write_text_atomic(path, render_compare_report(doc, command))


def render_compare_report(doc: Mapping[str, Any], command: Sequence[str] = ()) -> str:
    direction = int(doc["direction"])
    cls = "regressed" if direction < 0 else "ok" if direction > 0 else "none"
    title = f"mirosot-sim compare: {doc['scenario']}"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{_e(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
        f'<p><span class="verdict {cls}" data-verdict="{cls}" style="margin-left:0">'
        f"{_e(doc['verdict'])}</span></p>",
        _header(doc, command),
        _estimate_table(doc),
        '<div class="charts">',
        _llr_chart(doc),
        _pairs_chart(doc),
        "</div>",
        _pairs_table(doc),
        "</body></html>",
    ]
    return "\n".join(parts) + "\n"


def _header(doc: Mapping[str, Any], command: Sequence[str]) -> str:
    opponents = ", ".join(doc["opponents"]) or "- (head to head)"
    rows = [
        ("command", f"<code>{_e(shlex.join(command) if command else '-')}</code>"),
        ("versions", _e(", ".join(f"{k} {v}" for k, v in versions().items()))),
        ("new", f"<code>{_e(doc['new'])}</code>"),
        ("old", f"<code>{_e(doc['old'])}</code>"),
        ("opponents", _e(opponents)),
        (
            "design",
            _e(
                f"{doc['design']}, seeds {doc['seeds'][0]}:{doc['seeds'][1]}, {doc['matches']} "
                f"matches ({doc['played']} played, {doc['kept']} kept), {doc['failures']} failed, "
                f"{doc['backend']}, {doc['wall_time_s']} s"
            ),
        ),
    ]
    if "sprt" in doc:
        s = doc["sprt"]
        rows.append(
            (
                "SPRT",
                _e(
                    f"D0 {s['d0']:+g} against D1 {s['d1']:+g} goals a match, alpha {s['alpha']:g}, "
                    f"beta {s['beta']:g}, bounds ({s['lower']:.3f}, {s['upper']:.3f}), decision "
                    f"{s['decision']} after {s['at_pairs'] or len(s['llr'])} pairs, at most "
                    f"{s['max_matches']} matches"
                ),
            )
        )
    body = "".join(f"<tr><th>{_e(k)}</th><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="meta">{body}</table>'


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _estimate_table(doc: Mapping[str, Any]) -> str:
    est = doc["estimate"]
    if not est.get("pairs"):
        return "<p>no pair played</p>"
    ci = est.get("ci95") or [None, None]
    elo_ci = est["elo_ci95"]
    rows = [
        (
            "goals_per_match",
            est["goals_per_match"],
            "change in goal difference (goals a match)",
            f"{est['goals_per_match']:+.3f}, 95% {_fmt(ci[0], '+.3f')} to {_fmt(ci[1], '+.3f')}",
        ),
        (
            "elo",
            est["elo"],
            "Elo-like score of new over old",
            f"{est['elo']:+.0f}, 95% {elo_ci[0]:+.0f} to {elo_ci[1]:+.0f}",
        ),
        ("p_worse", est["p_worse"], "signed-rank p, new worse", f"{est['p_worse']:.3g}"),
        ("p_better", est["p_better"], "signed-rank p, new better", f"{est['p_better']:.3g}"),
        (
            "min_detectable",
            est.get("min_detectable"),
            "smallest change these pairs could see",
            _fmt(est.get("min_detectable"), ".2g"),
        ),
        (
            "pairs",
            est["pairs"],
            "pairs in the figures",
            f"{est['pairs']} ({est['pairs_worse']} worse, {est['pairs_better']} better)",
        ),
    ]
    body = "".join(
        f'<tr><td>{_e(label)}</td><td data-field="{field}" data-value="{_e(value)}">'
        f"{_e(text)}</td></tr>"
        for field, value, label, text in rows
    )
    t = doc["totals"]
    teams = "".join(
        f"<tr><td>{role}</td><td>{r['matches']}</td><td>{r['points']}</td>"
        f"<td>{r['wins']}/{r['draws']}/{r['losses']}</td><td>{r['goal_difference']:+d}</td></tr>"
        for role, r in t.items()
    )
    return (
        '<table class="estimate"><tr><th>figure</th><th>value</th></tr>' + body + "</table>"
        '<table class="totals"><tr><th>team</th><th>matches</th><th>points</th><th>W/D/L</th>'
        "<th>goal difference</th></tr>" + teams + "</table>"
    )


def _axes(
    w: int, h: int, left: int, top: int, plot_w: float, plot_h: float, x_label: str, y_label: str
) -> list[str]:
    return [
        f'<line x1="{left}" y1="{top + plot_h}" x2="{left + plot_w}" y2="{top + plot_h}" '
        'stroke="#999"/>',
        f'<line x1="{left}" y1="{top}" x2="{left}" y2="{top + plot_h}" stroke="#999"/>',
        f'<text x="{left + plot_w / 2:.1f}" y="{h - 2}" text-anchor="middle">{_e(x_label)}</text>',
        f'<text x="12" y="{top + plot_h / 2:.1f}" text-anchor="middle" '
        f'transform="rotate(-90 12 {top + plot_h / 2:.1f})">{_e(y_label)}</text>',
    ]


def _llr_chart(doc: Mapping[str, Any]) -> str:
    """The LLR after each pair, with the bounds (accept D1 above, D0 below)."""
    if "sprt" not in doc:
        return ""
    s = doc["sprt"]
    llr = list(s["llr"])
    w, h, left, top = 480, 250, 56, 24
    plot_w, plot_h = w - left - 16, h - top - 40
    n = max(len(llr), 2)
    lo = float(min([*llr, s["lower"]])) - 0.5
    hi = float(max([*llr, s["upper"]])) + 0.5

    def x(i: float) -> float:
        return left + plot_w * (i - 1) / (n - 1)

    def y(v: float) -> float:
        return top + plot_h * (hi - v) / (hi - lo)

    body = [f'<text x="{left}" y="14">log-likelihood ratio after each pair</text>']
    body += _axes(w, h, left, top, plot_w, plot_h, "pairs", "LLR")
    for value, label, colour in (
        (s["upper"], f"accept D1 ({s['d1']:+g})", WORSE_COLOUR if s["d1"] < 0 else BETTER_COLOUR),
        (s["lower"], f"accept D0 ({s['d0']:+g})", SAME_COLOUR),
        (0.0, "", "#eee"),
    ):
        body.append(
            f'<line x1="{left}" y1="{y(value):.1f}" x2="{left + plot_w}" y2="{y(value):.1f}" '
            f'stroke="{colour}" stroke-dasharray="4 3" data-bound="{value:.6g}"/>'
        )
        if label:
            body.append(
                f'<text x="{left + plot_w - 4}" y="{y(value) - 4:.1f}" text-anchor="end">'
                f"{_e(label)}</text>"
            )
        body.append(
            f'<text x="{left - 4}" y="{y(value) + 4:.1f}" text-anchor="end">{value:+.2f}</text>'
        )
    for tick in sorted({1, n // 2, n}):
        body.append(
            f'<text x="{x(tick):.1f}" y="{top + plot_h + 14:.1f}" text-anchor="middle">'
            f"{tick}</text>"
        )
    if llr:
        points = " ".join(f"{x(i + 1):.1f},{y(v):.1f}" for i, v in enumerate(llr))
        body.append(
            f'<polyline points="{points}" fill="none" stroke="{CURRENT_COLOUR}" stroke-width="2"/>'
        )
        for i, v in enumerate(llr):
            body.append(
                f'<circle cx="{x(i + 1):.1f}" cy="{y(v):.1f}" r="2" fill="{CURRENT_COLOUR}" '
                f'data-pair="{i + 1}" data-llr="{v:.6g}"/>'
            )
    return _svg(w, h, "llr", body)


def _pairs_chart(doc: Mapping[str, Any]) -> str:
    """Every pair's x (goals a match) in order; red below 0, green above."""
    pairs = [o for o in doc["pairs"] if not o["failed"]]
    if not pairs:
        return ""
    xs = [float(o["x"]) for o in pairs]
    w, h, left, top = 480, 250, 56, 24
    plot_w, plot_h = w - left - 16, h - top - 40
    lo, hi = float(min([*xs, 0.0])) - 0.5, float(max([*xs, 0.0])) + 0.5
    step = plot_w / len(pairs)

    def y(v: float) -> float:
        return top + plot_h * (hi - v) / (hi - lo)

    body = [f'<text x="{left}" y="14">change in goal difference per pair (goals a match)</text>']
    body += _axes(w, h, left, top, plot_w, plot_h, "pair (in seed order)", "goals a match")
    body.append(
        f'<line x1="{left}" y1="{y(0):.1f}" x2="{left + plot_w}" y2="{y(0):.1f}" stroke="#999"/>'
        f'<text x="{left - 4}" y="{y(0) + 4:.1f}" text-anchor="end">0</text>'
        f'<text x="{left - 4}" y="{y(hi - 0.5) + 4:.1f}" text-anchor="end">{hi - 0.5:+.1f}</text>'
        f'<text x="{left - 4}" y="{y(lo + 0.5) + 4:.1f}" text-anchor="end">{lo + 0.5:+.1f}</text>'
    )
    for i, o in enumerate(pairs):
        v = float(o["x"])
        colour = WORSE_COLOUR if v < 0 else BETTER_COLOUR if v > 0 else SAME_COLOUR
        opacity = ' fill-opacity="0.35"' if o["after_decision"] else ""
        body.append(
            f'<rect x="{left + i * step:.1f}" y="{min(y(v), y(0)):.1f}" '
            f'width="{max(step - 1, 1):.1f}" height="{max(abs(y(v) - y(0)), 1):.1f}" '
            f'fill="{colour}"{opacity} data-seed="{o["seed"]}" data-x="{v:.6g}"/>'
        )
    return _svg(w, h, "pairs", body)


def _pairs_table(doc: Mapping[str, Any]) -> str:
    head = (
        "<tr><th>pair</th><th>seed</th><th>opponent</th><th>scores (home-away)</th><th>x</th>"
        "<th>points new</th><th>points old</th><th>LLR</th><th>note</th></tr>"
    )
    rows = []
    for o in doc["pairs"]:
        scores = ", ".join(
            f"{m['home']} {m['score']['home']}-{m['score']['away']} {m['away']}"
            if m["score"]
            else f"{m['home']} v {m['away']}: failed ({m['error']})"
            for m in o["matches"]
        )
        note = (
            "failed: left out"
            if o["failed"]
            else ("after the decision" if o["after_decision"] else "")
        )
        x = "-" if o["failed"] else f"{o['x']:+.2f}"
        pn = "-" if o["failed"] else o["new"]["points"]
        po = "-" if o["failed"] else o["old"]["points"]
        llr = f"{o['llr']:+.2f}" if "llr" in o else "-"
        cls = ' class="bad"' if o["failed"] else ""
        rows.append(
            f'<tr{cls} data-seed="{o["seed"]}"><td>{o["index"] + 1}</td><td>{o["seed"]}</td>'
            f"<td>{_e(o['opponent'] or '-')}</td><td>{_e(scores)}</td>"
            f'<td data-field="x" data-value="{_e(o.get("x", ""))}">{x}</td><td>{pn}</td>'
            f"<td>{po}</td><td>{llr}</td><td>{_e(note)}</td></tr>"
        )
    return (
        f"<h2>pairs ({len(doc['pairs'])})</h2>"
        '<table class="pairs">' + head + "".join(rows) + "</table>"
    )
