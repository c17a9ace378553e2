"""The live window (``mirosot-sim watch``) under a real X server (Xvfb): it draws the robots
where the match has them, and pause and step advance exactly one tick; without a display the
command says so in one line (exit 2)."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
KICKOFF = ROOT / "scenarios" / "kickoff_3v3.yaml"
PROBE = Path(__file__).with_name("window_probe.py")


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("SDL_VIDEODRIVER", None)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    env["PYGAME_HIDE_SUPPORT_PROMPT"] = "1"
    return {**env, **extra}


@pytest.fixture(scope="module")
def display() -> Iterator[str]:
    exe = shutil.which("Xvfb")
    if exe is None:
        pytest.skip("no Xvfb on this machine (.ci/run installs Debian's xvfb)")
    read, write = os.pipe()
    proc = subprocess.Popen(
        [exe, "-displayfd", str(write), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    if not number:
        proc.kill()
        pytest.skip("Xvfb did not start")
    try:
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_the_window_shows_the_match_and_steps_one_tick(display: str, tmp_path: Path) -> None:
    pytest.importorskip("pygame")
    image = pytest.importorskip("PIL.Image")
    shot = tmp_path / "window.png"
    done = subprocess.run(
        [sys.executable, str(PROBE), str(KICKOFF), str(shot), "7"],
        capture_output=True,
        text=True,
        timeout=120,
        env=_env(DISPLAY=display),
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["driver"] == "x11"
    assert out["start"] == 0
    assert out["after_right"] == 7  # one tick a press
    assert out["after_shift_right"] == 7 + 60  # one second at 60 Hz
    assert out["after_waiting_paused"] == 67
    pixels = image.open(shot).convert("RGB")
    for rid, u, v, theta in out["robots"]:
        want = out["colours"]["home" if rid.startswith("home") else "away"]
        # a point behind the centre, clear of the front stripe (and no ids drawn)
        pu, pv = u - 8 * math.cos(theta), v + 8 * math.sin(theta)
        got = pixels.getpixel((int(pu), int(pv)))
        assert max(abs(a - b) for a, b in zip(got, want, strict=True)) <= 30, (rid, got, want)
    # the drag: a script line, and the ball where it was dropped at the next tick
    assert len(out["script_lines"]) == 1
    assert "ball: true, command: place" in out["script_lines"][0]
    dx = out["ball_after_drop"][0] - out["drop"][0]
    dy = out["ball_after_drop"][1] - out["drop"][1]
    assert math.hypot(dx, dy) < 0.005


def test_watch_without_a_display_is_one_line_exit_2() -> None:
    pytest.importorskip("pygame")
    done = subprocess.run(
        [sys.executable, "-m", "mirosot_sim.cli", "watch", str(KICKOFF), "--duration", "1"],
        capture_output=True,
        text=True,
        timeout=60,
        env=_env(),
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.strip() == "mirosot-sim: error: DISPLAY: no display: use --video or --replay"
