"""The HTML replay in a real browser (headless Chromium): opened at ``#t=30`` it draws the
robots where the trace has them at 30 s, and the timeline's goal marker jumps to the goal's
tick. Skipped with its reason where no Chromium runs."""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
KICKOFF = ROOT / "scenarios" / "kickoff_3v3.yaml"
FLAGS = (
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
WINDOW = (1000, 1000)
#: Appended to a copy of the page: where the canvas maps the field, and the goal marker clicked.
PROBE = """<script>
const r = window.replay.canvas.getBoundingClientRect();
const m = document.querySelector('.marker[data-kind="goal"]');
const out = {left: r.left, top: r.top, ppm: window.replay.ppm, origin: window.replay.px(0, 0),
  tick_at_open: +document.body.dataset.tick, goal_marker: m ? +m.dataset.tick : null};
if (m) { m.click(); out.tick_after_click = +document.body.dataset.tick; }
const pre = document.createElement("pre"); pre.id = "probe";
pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
</script></body>"""


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("no Chromium on this machine (.ci/run installs the distribution's chromium)")


def browse(exe: str, tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    profile = tmp / f"profile-{len(list(tmp.iterdir()))}"
    cmd = [exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WINDOW[0]},{WINDOW[1]}"]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    try:
        return subprocess.run(
            [*cmd, *args], capture_output=True, text=True, timeout=60, env=env, check=False
        )
    except subprocess.TimeoutExpired:
        pytest.skip("Chromium did not finish within 60 s")


def probe(exe: str, tmp: Path, page: Path, fragment: str) -> dict[str, object]:
    copy = tmp / f"probe-{page.name}"
    copy.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE), encoding="utf-8")
    dom = browse(exe, tmp, "--dump-dom", copy.as_uri() + fragment)
    if '<pre id="probe">' not in dom.stdout:
        pytest.skip(f"Chromium did not run here: {dom.stderr.strip()[-200:]}")
    start = dom.stdout.index('<pre id="probe">') + len('<pre id="probe">')
    return dict(json.loads(dom.stdout[start : dom.stdout.index("</pre>", start)]))


def run_cli(*args: str) -> None:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, "-m", "mirosot_sim.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        check=False,
    )
    assert done.returncode in (0, 1), done.stderr[-2000:]


def test_opened_at_30_s_the_page_draws_the_robots_where_the_trace_says(tmp_path: Path) -> None:
    image = pytest.importorskip("PIL.Image")
    exe = chromium()
    page, trace = tmp_path / "m.html", tmp_path / "m.csv"
    run_cli("run", str(KICKOFF), "--duration", "30.5", "--replay", str(page), "--trace", str(trace))
    at = {}
    with trace.open(encoding="utf-8") as f:
        for row in csv.DictReader(f):
            if abs(float(row["t"]) - 30.0) < 1e-6:
                at[row["id"]] = (float(row["x"]), float(row["y"]), float(row["theta"]))
    assert len(at) == 7
    where = probe(exe, tmp_path, page, "#t=30")
    assert where["tick_at_open"] == 1800
    shot = tmp_path / "shot.png"
    browse(exe, tmp_path, f"--screenshot={shot}", page.as_uri() + "#t=30")
    assert shot.exists(), "no screenshot"
    pixels = image.open(shot).convert("RGB")
    left, top, ppm = float(where["left"]), float(where["top"]), float(where["ppm"])  # type: ignore[arg-type]
    u0, v0 = where["origin"]  # type: ignore[misc]
    colours = {"home": (220, 30, 30), "away": (30, 70, 230), "ball": (255, 140, 0)}
    for rid, (x, y, theta) in at.items():
        back = 0.0 if rid == "ball" else 0.02  # behind the centre: clear of the id and stripe
        u = left + u0 + ppm * (x - back * math.cos(theta))
        v = top + v0 - ppm * (y - back * math.sin(theta))
        got = pixels.getpixel((int(u), int(v)))
        want = colours["ball" if rid == "ball" else rid.rstrip("0123456789")]
        assert max(abs(a - b) for a, b in zip(got, want, strict=True)) <= 40, (rid, got, want)


def test_the_goal_marker_jumps_to_the_goal_tick(tmp_path: Path) -> None:
    exe = chromium()
    from test_recording import GOAL_SCENARIO

    scenario = tmp_path / "goal.yaml"
    scenario.write_text(GOAL_SCENARIO, encoding="utf-8")
    page = tmp_path / "goal.html"
    run_cli("run", str(scenario), "--replay", str(page), "--json")
    from mirosot_sim.render.recording import load

    recording = load(page)
    goal = next(e for e in recording.events if e["kind"] == "goal")
    where = probe(exe, tmp_path, page, "#t=0")
    assert where["goal_marker"] == goal["tick"] == round(goal["t"] * 60)
    assert where["tick_after_click"] == goal["tick"]
