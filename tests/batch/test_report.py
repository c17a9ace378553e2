"""The HTML report of a batch: its figures are summary.json's, it needs nothing from the network,
it is written atomically and fast, and a real browser draws its charts where the page puts them."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import time
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from mirosot_sim.batch.baseline import compare
from mirosot_sim.batch.report import (
    BASE_COLOUR,
    CURRENT_COLOUR,
    ReportData,
    chosen_matches,
    render_report,
    write_report,
)
from mirosot_sim.batch.summary import summarize

pytest.importorskip("scipy")

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def record(
    scenario: str, seed: int, home: int, away: int, passed: bool, *, failed: bool = False
) -> dict[str, Any]:
    return {
        "scenario": scenario,
        "source": str(SCENARIOS / "defend.yaml"),
        "seed": seed,
        "fingerprint": "0123456789abcdef",
        "status": "failed" if failed else "ok",
        "error": "RuntimeError: deliberate <failure> & more" if failed else None,
        "score": None if failed else {"home": home, "away": away},
        "events": [],
        "event_counts": {},
        "expectations": [] if failed else [{"name": "holds", "passed": passed, "detail": ""}],
        "metrics": {} if failed else {"wheel_skid_time_s": 0.5, "robot_collisions": 2},
        "digest": None,
        "sim_time_s": 10.0,
        "wall_time_s": 0.1 + 0.01 * seed,
        "real_time_factor": 50.0,
    }


def document(records: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "kind": "mirosot-sim batch summary",
        "version": 1,
        "batch": {"seeds": [0, 10], "backend": "local, 2 processes", "matches": len(records)},
        "scenarios": summarize(records),
    }


def two_runs(n: int = 10) -> tuple[dict[str, Any], dict[str, Any], list[dict[str, Any]]]:
    """A baseline and a current run of two scenarios: ``attack`` a goal worse on most seeds and
    failing more expectations, ``hold`` unchanged but for one failed match."""
    base_recs, cur_recs = [], []
    for s in range(n):
        g = [3, 0, 1, 4, 2, 0, 2, 1, 1, 3][s % 10]
        base_recs.append(record("attack", s, g, 1, passed=s % 5 != 0))
        cur_recs.append(record("attack", s, max(g - 1, 0), 1, passed=s % 2 == 0))
        base_recs.append(record("hold", s, 0, 0, passed=True))
        cur_recs.append(record("hold", s, 0, 0, passed=True, failed=s == 3))
    return document(base_recs), document(cur_recs), cur_recs


def report_data(n: int = 10) -> tuple[ReportData, dict[str, Any], dict[str, Any]]:
    base_doc, cur_doc, cur_recs = two_runs(n)
    baseline = {s["scenario"]: s["per_match"] for s in base_doc["scenarios"]}
    current = {s["scenario"]: s["per_match"] for s in cur_doc["scenarios"]}
    data = ReportData(
        summary=cur_doc,
        records=cur_recs,
        baseline=baseline,
        comparison=compare(baseline, current, alpha=0.01, detect=0.5),
        command=["mirosot-sim", "batch", "a.yaml", "--report", "r.html"],
        videos={("hold", 3): "videos/hold-seed3.mp4"},
    )
    return data, base_doc, cur_doc


class Figures(HTMLParser):
    """The report's machine-readable figures, by scenario section."""

    def __init__(self) -> None:
        super().__init__()
        self.scenario = ""
        self.cells: dict[tuple[str, str, str], str] = {}
        self.dots: dict[tuple[str, str], dict[int, float]] = {}
        self.verdicts: dict[str, str] = {}
        self.links: list[str] = []
        self.tags: set[str] = set()
        self.sources: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        self.tags.add(tag)
        self.sources += [a[k] for k in ("src", "href") if k in a]
        if tag == "section":
            self.scenario = a.get("data-scenario", "")
        if "data-verdict" in a:
            self.verdicts[self.scenario] = a["data-verdict"]
        if tag == "td" and "data-field" in a and "data-side" in a:
            self.cells[(self.scenario, a["data-side"], a["data-field"])] = a["data-value"]
        if tag == "circle" and "data-seed" in a:
            side = self.dots.setdefault((self.scenario, a["data-side"]), {})
            side[int(a["data-seed"])] = float(a["data-gd"])
        if tag == "a":
            self.links.append(a.get("href", ""))


def parse(text: str) -> Figures:
    f = Figures()
    f.feed(text)
    return f


def check_against(figures: Figures, doc: dict[str, Any], side: str) -> None:
    for s in doc["scenarios"]:
        name = s["scenario"]
        cell = {k[2]: v for k, v in figures.cells.items() if k[:2] == (name, side)}
        assert int(cell["matches"]) == s["matches"]
        assert int(cell["failures"]) == s["failures"]
        assert cell["wdl"] == f"{s['wins']}/{s['draws']}/{s['losses']}"
        assert float(cell["goal_difference"]) == pytest.approx(
            s["goal_difference"]["mean"], abs=1e-4
        )
        assert float(cell["pass_rate"]) == pytest.approx(s["expectations"]["pass_rate"], abs=1e-4)
        played = [m for m in s["per_match"] if not m["failed"]]
        dots = figures.dots[(name, side)]
        assert dots == {m["seed"]: m["goals_for"] - m["goals_against"] for m in played}


def text_of(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def test_the_figures_are_summary_jsons(tmp_path: Path) -> None:
    data, base_doc, cur_doc = report_data()
    summary_path = tmp_path / "summary.json"
    summary_path.write_text(json.dumps(cur_doc))
    out = write_report(tmp_path / "report.html", data)
    figures = parse(out.read_text(encoding="utf-8"))
    check_against(figures, json.loads(summary_path.read_text()), "current")
    check_against(figures, base_doc, "baseline")
    # attack: goal difference +0.7 -> -0.1 per match (a goal less on 7 of 10 seeds), pass rate
    # 80 % -> 50 %
    attack = {k[2]: v for k, v in figures.cells.items() if k[:2] == ("attack", "current")}
    assert float(attack["goal_difference"]) == pytest.approx(-0.1)
    assert float(attack["pass_rate"]) == pytest.approx(0.5)
    assert figures.verdicts == {"attack": "regressed", "hold": "ok"}  # 1 of 10 failed: p = 0.5
    # the ok badge says what it means: nothing found, and what could have been
    assert "no regression found (this run could have seen a drop of " in text_of(out)
    assert ">seed</text>" in text_of(out) and ">goals</text>" in text_of(out)  # axis labels
    events = {k[2] for k in figures.cells if k[:2] == ("hold", "current")}
    assert {"penalty_per_match", "free_ball_per_match"} <= events
    assert "videos/hold-seed3.mp4" in figures.links
    text = out.read_text(encoding="utf-8")
    assert "RuntimeError: deliberate &lt;failure&gt; &amp; more" in text  # the failed match
    assert "mirosot-sim batch a.yaml --report r.html" in text
    assert "config fingerprint <code>0123456789abcdef</code>" in text


def test_the_report_needs_no_network_and_no_script() -> None:
    data, _, _ = report_data()
    figures = parse(render_report(data))
    assert not figures.tags & {"script", "link", "img", "iframe", "object"}
    assert all(not s.startswith(("http:", "https:", "//")) for s in figures.sources)


def test_a_report_without_baseline_says_so() -> None:
    _, cur_doc, recs = two_runs()
    figures = parse(render_report(ReportData(summary=cur_doc, records=recs)))
    assert figures.verdicts == {"attack": "none", "hold": "none"}
    assert ("attack", "baseline") not in figures.dots


def test_the_report_is_written_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    data, _, _ = report_data()
    target = tmp_path / "report.html"
    target.write_text("the old report")
    write_report(target, data)
    assert target.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]

    def full_disk(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("mirosot_sim.atomic.os.fsync", full_disk)
    old = target.read_bytes()
    with pytest.raises(OSError):
        write_report(target, data)
    monkeypatch.undo()
    assert target.read_bytes() == old  # the last complete report stays
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]


def test_a_report_of_100_matches_takes_under_5_s(tmp_path: Path) -> None:
    data, _, _ = report_data(n=50)  # 2 scenarios x 50 seeds
    assert len(data.records) == 100
    t0 = time.perf_counter()
    write_report(tmp_path / "report.html", data)
    elapsed = time.perf_counter() - t0
    assert elapsed < 5.0
    figures = parse((tmp_path / "report.html").read_text(encoding="utf-8"))
    assert len(figures.dots[("attack", "current")]) == 50


def test_videos_of_chooses_failed_all_or_none() -> None:
    _, _, recs = two_runs()
    assert [(r["scenario"], r["seed"]) for r in chosen_matches(recs, "failed")] == [("hold", 3)]
    assert len(chosen_matches(recs, "all")) == 20
    assert chosen_matches(recs, "none") == []
    with pytest.raises(ValueError):
        chosen_matches(recs, "some")


def test_videos_of_replays_the_matches_and_links_them(tmp_path: Path) -> None:
    pytest.importorskip("pygame")
    pytest.importorskip("av")
    from mirosot_sim.batch.report import record_videos

    recs = [record("defend", 4, 0, 0, True)]
    videos = record_videos(recs, tmp_path / "report.html", "all", duration_s=0.5)
    assert videos == {("defend", 4): "videos/defend-seed4.mp4"}
    mp4 = tmp_path / "videos" / "defend-seed4.mp4"
    assert mp4.stat().st_size > 1000
    import av

    with av.open(str(mp4)) as c:
        assert sum(1 for _ in c.decode(video=0)) == 16  # 0.5 s at 30 fps, frames 0..15


# --- in a real browser -------------------------------------------------------------------------
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)
WINDOW = (1280, 1600)
#: Appended to a copy of the report: where the browser laid out each chart dot.
PROBE = """<script>
const dots = [];
for (const c of document.querySelectorAll("svg.chart circle")) {
  const r = c.getBoundingClientRect();
  dots.push([r.left + r.width / 2, r.top + r.height / 2, c.getAttribute("fill")]);
}
const pre = document.createElement("pre");
pre.id = "probe";
pre.textContent = JSON.stringify(dots);
document.body.appendChild(pre);
</script></body>"""


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("no Chromium on this machine (.ci/run installs the distribution's chromium)")


def browse(exe: str, tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    profile = tmp / f"profile-{len(list(tmp.iterdir()))}"
    cmd = [
        exe,
        *CHROMIUM_FLAGS,
        f"--user-data-dir={profile}",
        f"--window-size={WINDOW[0]},{WINDOW[1]}",
    ]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    try:
        return subprocess.run(
            [*cmd, *args], capture_output=True, text=True, timeout=30, env=env, check=False
        )
    except subprocess.TimeoutExpired:
        pytest.skip("Chromium did not finish within 30 s")


def _rgb(colour: str) -> tuple[int, int, int]:
    return (int(colour[1:3], 16), int(colour[3:5], 16), int(colour[5:7], 16))


def test_a_browser_draws_the_charts_where_the_page_puts_them(tmp_path: Path) -> None:
    image = pytest.importorskip("PIL.Image")
    exe = chromium()
    data, _, _ = report_data()
    report = write_report(tmp_path / "report.html", data)
    probe = tmp_path / "probe.html"
    probe.write_text(report.read_text(encoding="utf-8").replace("</body>", PROBE))
    dom = browse(exe, tmp_path, "--dump-dom", probe.as_uri())
    if "probe" not in dom.stdout:
        pytest.skip(f"Chromium did not run here: {dom.stderr.strip()[-200:]}")
    start = dom.stdout.index('<pre id="probe">') + len('<pre id="probe">')
    dots = json.loads(dom.stdout[start : dom.stdout.index("</pre>", start)])
    shot = tmp_path / "shot.png"
    browse(exe, tmp_path, f"--screenshot={shot}", report.as_uri())
    assert shot.exists(), "no screenshot"
    pixels = image.open(shot).convert("RGB")
    assert pixels.size == WINDOW
    seen = {BASE_COLOUR: 0, CURRENT_COLOUR: 0}
    for x, y, fill in dots:
        if not (0 <= x < WINDOW[0] and 0 <= y < WINDOW[1]):
            continue  # below the fold
        got = pixels.getpixel((int(x), int(y)))
        want = _rgb(fill)
        assert max(abs(a - b) for a, b in zip(got, want, strict=True)) <= 40, (x, y, got, want)
        seen[fill] += 1
    # both scenarios' pass-rate dots and the first scenario's per-seed dots are on screen
    assert seen[BASE_COLOUR] >= 10 and seen[CURRENT_COLOUR] >= 10, seen
    # and the page around the charts is white: the dots are not everywhere
    assert pixels.getpixel((WINDOW[0] - 5, WINDOW[1] // 2)) == (255, 255, 255)


def test_replays_of_writes_html_replays_and_links_them(tmp_path: Path) -> None:
    from mirosot_sim.batch.report import record_videos

    recs = [record("defend", 4, 0, 0, True)]
    links = record_videos(recs, tmp_path / "report.html", "all", duration_s=0.5, replays=True)
    assert links == {("defend", 4): "replays/defend-seed4.html"}
    page = tmp_path / "replays" / "defend-seed4.html"
    from mirosot_sim.render.recording import load

    assert load(page).ticks == 31  # 0.5 s at 60 Hz, ticks 0..30
    data, _, _ = report_data()
    both = {("hold", 3): ["videos/a.mp4", "replays/a.html"]}
    html = render_report(dataclasses.replace(data, videos=both))
    assert (
        '<a href="replays/a.html">replay</a>' in html and '<a href="videos/a.mp4">MP4</a>' in html
    )
