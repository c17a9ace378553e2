"""Fault injection: what users bring in (batches, files, output paths, signals, their teams'
code and scenario files) meets a wall.

Every case runs the real command (``python -m mirosot_sim.cli`` in a subprocess, or
``mirosot_sim.cli.main`` in this process where neither the import path nor the process is the
point) and asserts the exit status (2 bad input, 1 a failing match or strategy, 128 + n a stop
signal), the one-line message naming the file, the key or the line (or the team, the strategy,
the robot and the tick), that no traceback was printed in it, and that nothing was lost:
results.jsonl parses, one row per (scenario, seed), digests equal to an undisturbed run.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.cli import main
from mirosot_sim.config import default_config
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.physics.world import NonFiniteError, World
from mirosot_sim.strategy.commands import GoToPose, HitBall, WheelSpeeds

ROOT = Path(__file__).resolve().parents[1]

#: Strategies for the faults: Driver drives straight on (a deterministic, healthy match);
#: Sleeper is a Driver that takes ``sleep_s`` of wall time per decision; the others end their
#: match after 0.1 s of play in their own way.
TEAMS = """
import os
import sys
import time

from mirosot_sim.strategy.commands import WheelSpeeds

VERSION = 1


class Driver:
    def __init__(self, team, params, rng):
        self.speed = float(params.get("speed_mps", 1.0)) + float(rng.normal(0.0, 0.1))
        self.sleep_s = float(params.get("sleep_s", 0.0))

    def decide(self, view):
        if self.sleep_s:
            time.sleep(self.sleep_s)
        return {r.id: WheelSpeeds(self.speed, self.speed * 0.9) for r in view.own}


class Exiter(Driver):
    def decide(self, view):
        if view.t_s > 0.1:
            sys.exit(3)
        return super().decide(view)


class HardExiter(Driver):
    def decide(self, view):
        if view.t_s > 0.1:
            os._exit(3)
        return super().decide(view)


class CtrlC(Driver):
    def decide(self, view):
        if view.t_s > 0.1:
            raise KeyboardInterrupt
        return super().decide(view)
"""

SCENARIO = """\
name: {name}
duration_s: {duration}
teams:
  home: {{strategy: "fault_teams:{team}", params: {params}}}
  away: {{strategy: idle}}
placement:
  home2: {{x: 0.05, y: 0.0, heading_deg: 0}}
  ball: {{x: 0.15, y: 0.0}}
"""


class Env:
    """A tmp_path with the fault strategies and scenario files; runs the command."""

    def __init__(self, root: Path) -> None:
        self.root = root
        (root / "fault_teams.py").write_text(TEAMS, encoding="utf-8")
        self.env = dict(os.environ)
        self.env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(root)])

    def scenario(
        self, name: str, team: str = "Driver", params: str = "{}", duration: float = 1.0
    ) -> str:
        path = self.root / f"{name}.yaml"
        text = SCENARIO.format(name=name, team=team, params=params, duration=duration)
        path.write_text(text, encoding="utf-8")
        return str(path)

    def argv(self, *args: str) -> list[str]:
        return [sys.executable, "-m", "mirosot_sim.cli", *args]

    def run(self, *args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            self.argv(*args),
            env=self.env,
            cwd=self.root,
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    def popen(self, *args: str) -> subprocess.Popen[str]:
        return subprocess.Popen(
            self.argv(*args),
            env=self.env,
            cwd=self.root,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=_default_stop_signals,
        )


def _default_stop_signals() -> None:
    """In the child: the stop signals as a terminal gives them (a test runner started in the
    background has SIGINT ignored, which the command rightly keeps ignoring)."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


@pytest.fixture
def env(tmp_path: Path) -> Env:
    return Env(tmp_path)


def one_error_line(proc: subprocess.CompletedProcess[str], *parts: str) -> str:
    """The command failed with one line on stderr naming every one of ``parts``."""
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    for part in parts:
        assert part in lines[0], (part, lines[0])
    assert len(lines[0]) < 400
    return lines[0]


def results(out: Path) -> dict[tuple[str, int], dict[str, Any]]:
    """results.jsonl parsed, checked to hold one row per (scenario, seed)."""
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    keys = [(r["scenario"], r["seed"]) for r in rows]
    assert len(keys) == len(set(keys)), "two rows for one (scenario, seed)"
    return {(r["scenario"], r["seed"]): r for r in rows}


def digests(rows: dict[tuple[str, int], dict[str, Any]]) -> dict[tuple[str, int], str]:
    return {k: r["digest"] for k, r in rows.items()}


def wait_for(predicate: Callable[[], bool], timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def lines_in(path: Path) -> int:
    return path.read_text().count("\n") if path.exists() else 0


def children(pid: int) -> list[int]:
    text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    return [int(p) for p in text.split()]


def alive(pid: int) -> bool:
    """Running (a zombie, dead but not reaped by an init that does not reap, is not)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    state = status.split("State:", 1)[1].split()[0]
    return state != "Z"


# --- isolation: a match that ends its process in any way fails alone ---------------------------
def test_exit_ctrl_c_and_hard_exit_in_decide_fail_their_match_and_the_batch_goes_on(
    env: Env,
) -> None:
    ok = env.scenario("ok")
    faults = [env.scenario(t.lower(), team=t) for t in ("Exiter", "HardExiter", "CtrlC")]
    out = env.root / "out"
    proc = env.run("batch", ok, *faults, "--seeds", "0:2", "--jobs", "2", "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "6 match(es) failed" in proc.stderr
    rows = results(out)
    assert len(rows) == 8
    status = {k: r["status"] for k, r in rows.items()}
    assert status == {(s, n): "ok" if s == "ok" else "failed" for s, n in status}
    assert "sys.exit(3)" in rows[("exiter", 0)]["error"]
    assert "KeyboardInterrupt" in rows[("ctrlc", 1)]["error"]
    assert "worker process died" in rows[("hardexiter", 0)]["error"]
    summary = json.loads((out / "summary.json").read_text())
    by_name = {s["scenario"]: s for s in summary["scenarios"]}
    assert [by_name[n]["failures"] for n in ("ok", "exiter", "hardexiter", "ctrlc")] == [0, 2, 2, 2]
    # the healthy matches are those of an undisturbed batch
    alone = env.root / "alone"
    assert (
        env.run("batch", ok, "--seeds", "0:2", "--jobs", "1", "--out", str(alone)).returncode == 0
    )
    assert digests(results(alone)) == {k: v for k, v in digests(rows).items() if k[0] == "ok"}
    # and --resume does not stop at the same match: everything is already answered
    again = env.run("batch", ok, *faults, "--seeds", "0:2", "--out", str(out), "--resume")
    assert again.returncode == 1 and "8 kept" in again.stdout


# --- process hygiene: stop signals and a parent killed by SIGKILL ------------------------------
@pytest.mark.parametrize(
    ("signum", "status"),
    [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129)],
)
def test_a_stop_signal_stops_the_workers_keeps_the_results_and_resume_finishes(
    env: Env, signum: int, status: int
) -> None:
    slow = env.scenario("slow", params="{sleep_s: 0.01}")
    out = env.root / "out"
    argv = ("batch", slow, "--seeds", "0:6", "--jobs", "2", "--out", str(out))
    proc = env.popen(*argv)
    try:
        wait_for(lambda: lines_in(out / "results.jsonl") >= 1)
        workers = children(proc.pid)
        proc.send_signal(signum)
        # communicate returns once nobody holds the pipes: no worker was left running
        _, err = proc.communicate(timeout=15)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == status, err
    assert "Traceback" not in err
    assert f"interrupted ({signal.Signals(signum).name})" in err
    assert "--resume plays the rest" in err
    wait_for(lambda: not any(alive(p) for p in workers), timeout=2.0)
    done = results(out)
    assert 1 <= len(done) < 6
    summary = json.loads((out / "summary.json").read_text())
    assert summary["batch"]["interrupted"] is True
    assert summary["batch"]["matches"] == len(done)
    resumed = env.run(*argv, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(done)} kept" in resumed.stdout
    final = results(out)
    assert sorted(n for _, n in final) == list(range(6))
    assert {k: final[k]["digest"] for k in done} == digests(done)  # kept, untouched


def test_workers_of_a_parent_killed_by_sigkill_exit_within_2_s(env: Env) -> None:
    slow = env.scenario("slow", params="{sleep_s: 0.01}")
    out = env.root / "out"
    proc = env.popen("batch", slow, "--seeds", "0:6", "--jobs", "2", "--out", str(out))
    try:
        wait_for(lambda: lines_in(out / "results.jsonl") >= 1)
        workers = children(proc.pid)
        assert len(workers) >= 2
        proc.kill()
        t0 = time.monotonic()
        wait_for(lambda: not any(alive(p) for p in workers), timeout=2.0)
        assert time.monotonic() - t0 < 2.0
        proc.communicate(timeout=5)  # the output pipes are closed: nobody holds them
    finally:
        proc.kill()
        proc.wait()
    results(out)  # whole lines only


# --- YAML that cannot hurt ---------------------------------------------------------------------
BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)


@pytest.mark.parametrize(
    ("text", "parts"),
    [
        (BOMB, ["alias", ":"]),
        ("a: &x [1, *x]\n", ["recursive alias", ":1:"]),
        ("a: " + "[" * 5000 + "]" * 5000 + "\n", ["nest", ":1:"]),
        ("a:\n" + "".join("  " * i + "- \n" for i in range(1, 200)), ["nested deeper", "a["]),
        (
            "teams:\n  home:\n    strategy: idle\n"
            "    params: !!python/object/apply:os.system [ls]\n",
            ["Python objects", "teams.home.params", ":4:"],
        ),
        ("x: !!python/name:os.system ''\n", ["Python objects", "x"]),
        ("x: " + "9" * 5000 + "\n", ["x", ":1:"]),
        ("x: [" + "1, " * 600_000 + "1]\n", ["bytes"]),
        ("b: 1\nb: 2\n", ["duplicate key", ":2:"]),
    ],
    ids=[
        "alias-bomb",
        "recursive-alias",
        "deep-flow",
        "deep-block",
        "python-tag-params",
        "python-name",
        "huge-int",
        "too-big",
        "duplicate",
    ],
)
def test_yaml_that_could_hurt_is_one_line_and_exit_2_at_once(
    env: Env, text: str, parts: list[str]
) -> None:
    path = env.root / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    t0 = time.monotonic()
    proc = env.run("validate", str(path), timeout=30)
    assert proc.returncode == 2
    assert time.monotonic() - t0 < 15.0
    assert "Traceback" not in proc.stdout + proc.stderr
    (line,) = proc.stdout.splitlines()
    assert str(path) in line
    for part in parts:
        assert part in line, line
    assert len(line) < 300


def test_a_long_bad_value_is_quoted_in_about_80_characters(env: Env) -> None:
    path = env.root / "long.yaml"
    path.write_text("name: x\nduration_s: '" + "z" * 500_000 + "'\n", encoding="utf-8")
    proc = env.run("validate", str(path))
    assert proc.returncode == 2
    (line,) = proc.stdout.splitlines()
    assert "duration_s" in line and ":2:" in line
    assert 40 < line.count("z") <= 80


# --- batch files trusted only after checking ---------------------------------------------------
RESULT_OK = {"scenario": "ok", "seed": 0, "status": "ok", "score": {"home": 0, "away": 0}}


@pytest.mark.parametrize(
    ("line2", "parts"),
    [
        (b'{"scenario": "ok", "seed": 1, "status": "ok", "x": "\xff\xfe"}', ["not UTF-8"]),
        (b'{"scenario": "ok", "seed": "nine", "status": "ok"}', ["seed", "'nine'"]),
        (b'{"scenario": "ok", "seed": 1, "status": "ok", "sim_time_s": NaN}', ["NaN"]),
        (
            b'{"scenario": "ok", "seed": 1, "status": "ok", "score": {"home": 0, "away": 0},'
            b' "events": [], "event_counts": {"goal": 4}}',
            ["event_counts.goal", "0 to 0"],
        ),
        (b'{"scenario": "ok", "seed": 1, "status": "won"}', ["status", "'won'"]),
        (b"[1, 2]", ["match record"]),
    ],
    ids=["not-utf8", "seed-nine", "nan", "count-above-n", "status", "not-object"],
)
def test_a_bad_results_file_stops_resume_before_any_match(
    env: Env, line2: bytes, parts: list[str]
) -> None:
    ok = env.scenario("ok")
    out = env.root / "out"
    out.mkdir()
    data = json.dumps(RESULT_OK).encode() + b"\n" + line2 + b"\n" + json.dumps(RESULT_OK).encode()
    (out / "results.jsonl").write_bytes(data + b"\n")
    proc = env.run("batch", ok, "--seeds", "0:2", "--out", str(out), "--resume")
    assert proc.returncode == 2
    one_error_line(proc, f"{out / 'results.jsonl'}:2:", *parts)
    assert (out / "results.jsonl").read_bytes() == data + b"\n"  # untouched
    assert not (out / "summary.json").exists()  # no match played


def per_match(seed: int, **changes: Any) -> dict[str, Any]:
    m = {
        "seed": seed,
        "failed": False,
        "goals_for": 1,
        "goals_against": 0,
        "expectations_passed": 1,
        "expectations_total": 1,
        "skid_time_s": 0.5,
        "collisions": 0,
        "plan_time_ms": 0.1,
    }
    m.update(changes)
    return m


@pytest.mark.parametrize(
    ("changes", "key", "shown"),
    [
        ({"goals_for": "five"}, "goals_for", "'five'"),
        ({"skid_time_s": math.nan}, "skid_time_s", "nan"),
        ({"expectations_passed": 7}, "expectations_passed", "7 passed of 1"),
        ({"failed": "no"}, "failed", "'no'"),
    ],
)
def test_a_bad_baseline_is_exit_2_before_any_match(
    env: Env, changes: dict[str, Any], key: str, shown: str
) -> None:
    ok = env.scenario("ok")
    doc = {
        "kind": "mirosot-sim batch summary",
        "version": 1,
        "scenarios": [{"scenario": "ok", "per_match": [per_match(0), per_match(1, **changes)]}],
    }
    baseline = env.root / "base.json"
    text = json.dumps(doc, indent=2)
    baseline.write_text(text)
    out = env.root / "out"
    proc = env.run("batch", ok, "--seeds", "0:2", "--out", str(out), "--baseline", str(baseline))
    assert proc.returncode == 2
    line = one_error_line(proc, str(baseline), f"scenarios[0].per_match[1].{key}", shown)
    n = int(line.split(f"{baseline}:", 1)[1].split(":", 1)[0])
    assert f'"{key}"' in text.splitlines()[n - 1]  # the line named is the key's
    assert not out.exists()


def test_resume_replays_what_a_changed_strategy_or_duration_made_one_row_each(env: Env) -> None:
    ok = env.scenario("ok")
    out = env.root / "out"
    argv = ("batch", ok, "--seeds", "0:3", "--jobs", "2", "--out", str(out))
    assert env.run(*argv).returncode == 0
    first = results(out)
    teams = env.root / "fault_teams.py"
    teams.write_text(teams.read_text().replace("VERSION = 1", "VERSION = 2"))
    proc = env.run(*argv, "--resume")
    assert proc.returncode == 0, proc.stderr
    assert "ok: the strategies' source changed since 3 result(s) were made" in proc.stderr
    assert "(3 played, 0 kept" in proc.stdout
    assert digests(results(out)) == digests(first)  # played again, the same matches
    proc = env.run(*argv, "--resume", "--duration", "0.5")
    assert "--duration changed" in proc.stderr and "(3 played, 0 kept" in proc.stdout
    short = results(out)
    assert len(short) == 3 and digests(short) != digests(first)
    proc = env.run(*argv, "--resume", "--duration", "0.5")
    assert "(0 played, 3 kept" in proc.stdout and "changed" not in proc.stderr


# --- output paths checked before the run -------------------------------------------------------
def test_output_paths_are_checked_before_the_first_tick(env: Env) -> None:
    ok = env.scenario("ok", duration=30.0)
    fifo = env.root / "fifo.mp4"
    os.mkfifo(fifo)
    a_file = env.root / "file.txt"
    a_file.write_text("keep")
    cases = [
        (["run", ok, "--trace", "/proc/trace.csv"], "--trace"),
        (["run", ok, "--trace", str(fifo)], "FIFO"),
        (["run", ok, "--trace", str(env.root)], "is a directory"),
        (["run", ok, "--frames", str(a_file)], "--frames"),
        (["batch", ok, "--seeds", "0:1", "--out", str(a_file)], "--out"),
        (["batch", ok, "--seeds", "0:1", "--save-baseline", "/proc/b.json"], "--save-baseline"),
        (["batch", ok, "--seeds", "0:1", "--save-baseline", str(env.root)], "directory"),
        (["plan", "--start", "0,0,0", "--v0", "0", "--target", "0.5,0,0", "--vs", "1",
          "--plot", "/proc/p.png"], "--plot"),
    ]  # fmt: skip
    for argv, part in cases:
        t0 = time.monotonic()
        proc = env.run(*argv)
        assert proc.returncode == 2, (argv, proc.stderr)
        one_error_line(proc, part)
        assert time.monotonic() - t0 < 10.0  # the 30 s match was not played
    assert fifo.is_fifo() and a_file.read_text() == "keep"
    assert not (env.root / "batch-out" / "results.jsonl").exists()


def test_a_video_onto_a_fifo_is_refused_and_the_fifo_stays(env: Env) -> None:
    pytest.importorskip("av")
    pytest.importorskip("pygame")
    ok = env.scenario("ok")
    fifo = env.root / "v.mp4"
    os.mkfifo(fifo)
    proc = env.run("run", ok, "--video", str(fifo))
    assert proc.returncode == 2
    one_error_line(proc, "--video", "FIFO")
    assert fifo.is_fifo()


def test_sigterm_during_a_recording_leaves_a_valid_video_and_no_temporary_file(env: Env) -> None:
    av = pytest.importorskip("av")
    pytest.importorskip("pygame")
    ok = env.scenario("ok", duration=60.0)
    video = env.root / "match.mp4"
    proc = env.popen("run", ok, "--video", str(video))
    try:
        wait_for(lambda: any(p.name.endswith(".part.mp4") for p in env.root.iterdir()))
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 143, err
    assert "Traceback" not in err
    assert not [p for p in env.root.iterdir() if ".part" in p.name]
    with av.open(str(video)) as container:
        assert container.streams.video[0].frames >= 1


def test_ctrl_c_stops_frames_with_130(env: Env) -> None:
    pytest.importorskip("pygame")
    ok = env.scenario("ok", duration=60.0)
    frames = env.root / "frames"
    proc = env.popen("run", ok, "--frames", str(frames))
    try:
        wait_for(lambda: frames.is_dir() and len(list(frames.glob("frame_*.png"))) >= 3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert not [p for p in frames.iterdir() if ".part" in p.name]


def test_a_closed_stdout_ends_plan_quietly(env: Env) -> None:
    cmd = [
        *env.argv("plan", "--start", "0,0,0", "--v0", "0", "--target", "0.5,0.2,30"),
        *("--vs", "1", "--json"),
    ]
    proc = subprocess.Popen(
        cmd, env=env.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read()
    proc.stderr.close()
    proc.wait(timeout=30)
    assert proc.returncode in (0, 141)
    assert err == ""


@pytest.mark.parametrize(
    ("option", "value", "shown"),
    [
        ("--vmax", "1e300", "<= 100"),
        ("--samples", "100000000", "16 to 100000"),
        ("--at-max", "inf", "finite"),
        ("--d1", "1e9", "<= 100"),
    ],
)
def test_plan_limits_its_numbers(env: Env, option: str, value: str, shown: str) -> None:
    extra = ["--d2", "0.1"] if option == "--d1" else []
    proc = env.run(
        "plan", "--start", "0,0,0", "--v0", "0", "--target", "0.5,0,0", "--vs", "1",
        option, value, *extra,
    )  # fmt: skip
    assert proc.returncode == 2
    one_error_line(proc, option, shown)


# === the strategy boundary: teams' code and scenario files ===========================
#: The teams of the boundary faults: each gives its commands after ``after_s`` of play (0: at
#: once), so that a failure names a tick > 0 when asked to.
BOUNDARY_TEAMS = """
import math
import time

from mirosot_sim.strategy.commands import GoToPose, HitBall, WheelSpeeds


class Base:
    def __init__(self, team, params, rng):
        self.after_s = float(params.get("after_s", 0.0))

    def decide(self, view):
        if view.t_s < self.after_s:
            return {r.id: WheelSpeeds(0.5, 0.5) for r in view.own}
        return self.bad(view)


class NanWheels(Base):
    def bad(self, view):
        return {r.id: WheelSpeeds(math.nan, math.nan) for r in view.own}


class NanGoTo(Base):
    def bad(self, view):
        return {r.id: GoToPose(math.nan, 0.0) for r in view.own}


class NanHit(Base):
    def bad(self, view):
        return {r.id: HitBall(target=(math.nan, 0.0)) for r in view.own}


class Word(Base):
    def bad(self, view):
        return {r.id: "go" for r in view.own}


class Nothing(Base):
    def bad(self, view):
        return {r.id: None for r in view.own}


class Pair(Base):
    def bad(self, view):
        return {r.id: (1.0, 1.0) for r in view.own}


class Strings(Base):
    def bad(self, view):
        return {r.id: WheelSpeeds("1", "1") for r in view.own}


class NoTarget(Base):
    def bad(self, view):
        return {r.id: HitBall() for r in view.own}


class Stranger(Base):
    def bad(self, view):
        return {"home9": WheelSpeeds(0.5, 0.5)}


class Opponent(Base):
    def bad(self, view):
        return {"away1": WheelSpeeds(0.5, 0.5)}


class Listing(Base):
    def bad(self, view):
        return [WheelSpeeds(0.5, 0.5)]


class TooFast(Base):
    def bad(self, view):
        return {r.id: WheelSpeeds(1000.0, 1000.0) for r in view.own}


class Sleeper(Base):
    def bad(self, view):
        time.sleep(30.0)
        return {}


class Spinner(Base):
    def bad(self, view):
        while True:
            pass


class BadInit:
    def __init__(self, team, params, rng):
        raise RuntimeError("no robots for me")

    def decide(self, view):
        return {}


class NoArgs:
    def __init__(self):
        pass

    def decide(self, view):
        return {}


class Driver(Base):
    def bad(self, view):
        return {r.id: WheelSpeeds(0.8, 0.7) for r in view.own}
"""

BOUNDARY_SCENARIO = """\
name: {name}
duration_s: {duration}
config: {{strategy: {{decide_budget_s: {budget}}}, planner: {{avoid_obstacles: {avoid}}}}}
teams:
  home: {{strategy: "{module}:{team}", params: {params}}}
  away: {{strategy: idle}}
placement:
  home1: {{x: -0.6, y: 0.0}}
  home2: {{x: -0.3, y: 0.2}}
  away1: {{x: 0.6, y: 0.0, heading_deg: 180}}
  ball: {{x: 0.1, y: 0.0}}
"""


class Boundary:
    """A tmp_path with the boundary teams (as module ``module``) and scenario files."""

    def __init__(self, root: Path, module: str) -> None:
        self.root, self.module = root, module
        (root / f"{module}.py").write_text(BOUNDARY_TEAMS, encoding="utf-8")

    def scenario(
        self,
        name: str,
        team: str = "Driver",
        params: str = "{}",
        duration: float = 0.5,
        budget: float = 1.0,
        avoid: str = "true",
    ) -> str:
        path = self.root / f"{name}.yaml"
        path.write_text(
            BOUNDARY_SCENARIO.format(
                name=name,
                module=self.module,
                team=team,
                params=params,
                duration=duration,
                budget=budget,
                avoid=avoid,
            ),
            encoding="utf-8",
        )
        return str(path)

    def file(self, name: str, text: str) -> str:
        path = self.root / name
        path.write_text(text, encoding="utf-8")
        return str(path)


@pytest.fixture
def boundary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> Boundary:
    """Own teams in a module of a name of this test's own (no module cache shared between
    tests); sys.path and the working directory restored afterwards."""
    module = "bteams_" + "".join(c if c.isalnum() else "_" for c in request.node.name)
    monkeypatch.setattr(sys, "path", list(sys.path))
    monkeypatch.delitem(sys.modules, module, raising=False)
    monkeypatch.chdir(tmp_path)
    return Boundary(tmp_path, module)


def play(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def summary_line(err: str) -> str:
    """The first line on stderr: the one-line summary."""
    lines = err.strip().splitlines()
    assert lines, "nothing on stderr"
    line = lines[0]
    assert line.startswith("mirosot-sim: error: ")
    assert "Traceback" not in line
    return line


# --- bad commands: exit 1, the team, the strategy, the robot, the tick, the value ---------------
BAD_COMMANDS = [
    ("NanWheels", "home1", "WheelSpeeds.left_mps must be a finite number", "got nan"),
    ("NanGoTo", "home1", "GoToPose.x must be a finite number", "got nan"),
    ("NanHit", "home1", "HitBall.target[0] must be a finite number", "got nan"),
    ("Word", "home1", "str 'go' is not a command", "HitBall"),
    ("Nothing", "home1", "NoneType None is not a command", "WheelSpeeds"),
    ("Pair", "home1", "tuple (1.0, 1.0) is not a command", "GoToPose"),
    ("Strings", "home1", "WheelSpeeds.left_mps must be a number", "got str '1'"),
    ("TooFast", "home1", "within [-2.5, 2.5] m/s", "got 1000.0"),
]


@pytest.mark.parametrize(("team", "robot", "problem", "value"), BAD_COMMANDS)
def test_a_bad_command_ends_the_match_naming_team_strategy_robot_tick_and_value(
    boundary: Boundary,
    capsys: pytest.CaptureFixture[str],
    team: str,
    robot: str,
    problem: str,
    value: str,
) -> None:
    path = boundary.scenario(team.lower(), team, params="{after_s: 0.1}")
    code, out, err = play(capsys, "run", path, "--json")
    assert code == 1
    line = summary_line(err)
    strategy = f"{boundary.module}:{team}"
    # 0.1 s of play at 60 Hz: the bad command comes at the seventh tick (t = 0.1 s rounds up)
    assert f"home strategy '{strategy}' gave a bad command to {robot} at tick 6 " in line
    assert f"(t = 0.100 s) in {boundary.module}.py:" in line
    assert problem in line and value in line
    result = json.loads(out)  # nothing lost: the match's result up to the fault, with its error
    assert result["error"] == line.removeprefix("mirosot-sim: error: ")
    assert result["metrics"]["ticks"] == 6
    assert all(math.isfinite(v) for v in (result["sim_time_s"], result["wall_time_s"]))


@pytest.mark.parametrize(
    ("team", "problem"),
    [
        ("Stranger", "'home9' is not one of its robots (home1, home2)"),
        ("Opponent", "'away1' is not one of its robots (home1, home2)"),
        ("Listing", "decide returned list [WheelSpeeds("),
    ],
)
def test_a_command_for_a_robot_not_its_own_or_no_mapping_ends_the_match(
    boundary: Boundary, capsys: pytest.CaptureFixture[str], team: str, problem: str
) -> None:
    code, _, err = play(capsys, "run", boundary.scenario(team.lower(), team))
    assert code == 1
    line = summary_line(err)
    assert f"home strategy '{boundary.module}:{team}' gave a bad command at tick 0" in line
    assert problem in line


def test_nan_without_obstacle_avoidance_is_no_normal_result(
    boundary: Boundary, capsys: pytest.CaptureFixture[str]
) -> None:
    """Before, with ``planner.avoid_obstacles: false`` a match with NaN robots played out."""
    path = boundary.scenario("nan_free", "NanGoTo", avoid="false", duration=1.0)
    code, out, err = play(capsys, "run", path, "--json")
    assert code == 1
    assert "GoToPose.x must be a finite number" in summary_line(err)
    assert json.loads(out)["sim_time_s"] == pytest.approx(0.0)


def test_hit_ball_without_a_target_is_the_authors_error_with_their_frames(
    boundary: Boundary, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = play(capsys, "run", boundary.scenario("no_target", "NoTarget"))
    assert code == 1
    line = summary_line(err)
    assert f"home strategy '{boundary.module}:NoTarget' raised at tick 0 (t = 0.000 s)" in line
    assert f"in {boundary.module}.py:" in line
    assert "ValueError: a HitBall needs a target or a direction" in line
    frames = err.splitlines()[1:]
    assert frames[0] == "the strategy's own frames (most recent call last):"
    text = "\n".join(frames)
    assert f"{boundary.module}.py" in text and "return {r.id: HitBall() for r in view.own}" in text
    assert "mirosot_sim" not in text  # the simulator's frames are not the author's


def test_a_raising_constructor_is_reported_as_the_strategys_failure(
    boundary: Boundary, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = play(capsys, "run", boundary.scenario("bad_init", "BadInit"))
    assert code == 1
    line = summary_line(err)
    raising = BOUNDARY_TEAMS.splitlines().index('        raise RuntimeError("no robots for me")')
    assert raising + 1 == 92
    assert line == (
        f"mirosot-sim: error: home strategy '{boundary.module}:BadInit' raised in its "
        f"constructor in {boundary.module}.py:92: RuntimeError: no robots for me"
    )
    assert 'raise RuntimeError("no robots for me")' in err
    assert out == ""


# --- the time budget ------------------------------------------------------------------------------
@pytest.mark.parametrize("team", ["Sleeper", "Spinner"])
def test_a_hung_decide_ends_as_a_timeout(
    boundary: Boundary, capsys: pytest.CaptureFixture[str], team: str
) -> None:
    path = boundary.scenario(team.lower(), team, params="{after_s: 0.05}", budget=0.3)
    code, out, err = play(capsys, "run", path, "--json")
    assert code == 1
    line = summary_line(err)
    assert f"home strategy '{boundary.module}:{team}' timeout: decide at tick 3" in line
    assert "took longer than its budget of 0.3 s (strategy.decide_budget_s)" in line
    result = json.loads(out)
    assert result["metrics"]["ticks"] == 3
    assert 0.3 <= result["wall_time_s"] < 5.0  # interrupted, not waited for (30 s / forever)


def test_the_budget_times_a_decide_where_no_signal_can_interrupt_it(
    boundary: Boundary,
) -> None:
    """Match.step outside run() (or off the main thread): a slow call is found when it returns."""
    path = boundary.scenario("slow", "Sleeper", params="{after_s: 0.0}", budget=0.05)
    match = Match(load_scenario(path))
    match.strategies["home"].bad = lambda view: __import__("time").sleep(0.2) or {}  # type: ignore[attr-defined]
    with pytest.raises(Exception, match="timeout: decide at tick 0") as caught:
        match.step()
    assert type(caught.value).__name__ == "StrategyError"
    assert match.done and match.result().error == str(caught.value)


# --- the stepping API and the world's second wall--------------------------------------------------
def test_step_refuses_a_non_finite_command_naming_the_robot(boundary: Boundary) -> None:
    path = boundary.scenario("external", "Driver")
    match = Match(load_scenario(path), external_teams=("home",))
    match.step({"home1": WheelSpeeds(0.5, 0.5)})
    for bad, text in (
        (WheelSpeeds(math.inf, 0.0), "WheelSpeeds.left_mps must be a finite number"),
        (GoToPose(0.0, math.nan), "GoToPose.y must be a finite number"),
        (HitBall(direction=math.nan), "HitBall.direction must be a finite number, got nan"),
    ):
        with pytest.raises(ValueError, match=r"the command for home2 at tick 1: ") as caught:
            match.step({"home2": bad})
        assert text in str(caught.value)
    assert np.isfinite(match.snapshot.robot_pose).all()
    assert not match.done  # refused before the tick: the match goes on


def test_the_world_refuses_non_finite_set_points_and_placements() -> None:
    world = World(default_config())
    targets = np.zeros((6, 2))
    targets[4, 1] = math.nan
    with pytest.raises(NonFiniteError, match=r"wheel set-point of away2 is not finite"):
        world.set_wheel_targets(targets)
    lefts, rights = [0.0] * 6, [0.0] * 6  # the match loop's path: a list per side
    rights[4] = math.inf
    with pytest.raises(NonFiniteError, match=r"wheel set-point of away2 is not finite"):
        world.set_wheel_target_lists(lefts, rights)
    lefts[1], rights[4] = 1.0, 0.5
    world.set_wheel_target_lists(lefts, rights)  # taken: the robots' own order, per side
    world.step_tick()
    speeds = world.snapshot().wheel_speed.copy()
    assert speeds[1, 0] > 0.01 and speeds[4, 1] > 0.01
    speeds[[1, 4]] = 0.0
    assert np.abs(speeds).max() < 1e-9  # no other robot was asked to move
    world.set_wheel_target_lists([0.0] * 6, [0.0] * 6)
    with pytest.raises(NonFiniteError, match="placement of home3 is not finite"):
        world.place_robot("home3", 0.0, math.inf, 0.0)
    with pytest.raises(NonFiniteError, match="placement of the ball is not finite"):
        world.place_ball(0.0, 0.0, math.nan)
    world.step_tick()
    snap = world.snapshot()
    assert np.isfinite(snap.robot_pose).all() and np.isfinite(snap.ball_position).all()


# --- own teams import without set-up; validate imports them ---------------------------------------
def _without_pythonpath(root: Path, *argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT)  # the simulator only: never the teams' directory
    code = "import sys; from mirosot_sim.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run(
        [sys.executable, "-c", code, *argv],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_own_teams_import_from_the_scenario_directory_and_the_current_one(
    tmp_path: Path,
) -> None:
    teams = tmp_path / "teams_dir"
    teams.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    there = Boundary(teams, "near_teams")
    beside = there.scenario("beside", "Driver", duration=0.2)
    done = _without_pythonpath(tmp_path, "run", beside, "--json", cwd=elsewhere)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["error"] is None
    # a scenario elsewhere naming a team module of the current directory
    far = Path(beside).read_text(encoding="utf-8")
    (elsewhere / "far.yaml").write_text(far, encoding="utf-8")
    done = _without_pythonpath(tmp_path, "run", str(elsewhere / "far.yaml"), "--json", cwd=teams)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize(
    ("strategy", "message"),
    [
        ("nosuch_module:Team", "cannot import strategy module 'nosuch_module'"),
        ("{module}:Missing", "module '{module}' has no class 'Missing'"),
        ("{module}:NoArgs", "cannot be built as NoArgs(team, params, rng)"),
    ],
)
def test_validate_imports_each_strategy_and_checks_class_and_constructor(
    boundary: Boundary, capsys: pytest.CaptureFixture[str], strategy: str, message: str
) -> None:
    name = strategy.format(module=boundary.module)
    path = boundary.file(
        "v.yaml", f"duration_s: 1\nteams:\n  home: idle\n  away: {{strategy: '{name}'}}\n"
    )
    code, out, _ = play(capsys, "validate", path)
    assert code == 2
    line = out.strip()
    assert line.startswith(f"mirosot-sim: error: {path}:4: teams.away.strategy: ")
    assert message.format(module=boundary.module) in line
    assert "Traceback" not in out


def test_validate_says_ok_for_a_team_that_exists(
    boundary: Boundary, capsys: pytest.CaptureFixture[str]
) -> None:
    path = boundary.scenario("fine", "Driver")
    assert play(capsys, "validate", path)[:2] == (0, f"{path}: ok (scenario)\n")


# --- typed parameters------------------------------------------------------------------------------
PARAMS = [
    ("{shot_sped_mps: 2.0}", "teams.home.params.shot_sped_mps", "did you mean 'shot_speed_mps'"),
    ("{agression: 1.2}", "teams.home.params.agression", "did you mean 'aggression'"),
    ("{aggression: fast}", "teams.home.params.aggression", "expected a number, got str 'fast'"),
    ("{shot_speed_mps: -1}", "teams.home.params.shot_speed_mps", "must be > 0, got -1"),
    ("{selection_period_ticks: 2.5}", "teams.home.params.selection_period_ticks", "whole"),
]


@pytest.mark.parametrize(("params", "key", "message"), PARAMS)
@pytest.mark.parametrize("command", ["run", "validate"])
def test_the_default_teams_parameters_are_typed(
    boundary: Boundary,
    capsys: pytest.CaptureFixture[str],
    command: str,
    params: str,
    key: str,
    message: str,
) -> None:
    path = boundary.file(
        "p.yaml",
        f"duration_s: 0.2\nteams:\n  away: idle\n  home:\n    strategy: default\n"
        f"    params: {params}\n",
    )
    code, out, err = play(capsys, command, path)
    assert code == 2
    line = (err if command == "run" else out).strip()
    assert line.startswith(f"mirosot-sim: error: {path}:6: {key}: ")
    assert message in line and "Traceback" not in line


# --- scenarios mean what they say ----------------------------------------------------------------
SCENARIO_FAULTS = [
    ("placement:\n  home1: {x: 0.9, y: 0.0}\n", 3, "placement.home1", "reaches outside the walls"),
    ("placement:\n  home1: {x: 0.0, y: 0.64}\n", 3, "placement.home1", "outside the walls"),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0}\n  ball: {x: 2.0, y: 0.0}\n",
        4,
        "placement.ball",
        "not inside the walls",
    ),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0}\n  home2: {x: 0.0, y: 0.0}\n",
        4,
        "placement.home2",
        "home2's footprint overlaps home1's",
    ),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0}\n  ball: {x: 0.02, y: 0.0}\n",
        4,
        "placement.ball",
        "the ball overlaps home1's footprint",
    ),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0, speed_mps: 1000}\n",
        3,
        "placement.home1",
        "speed 1000 m/s is more than robot.max_wheel_speed_mps = 2.5 m/s",
    ),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0}\n  ball: {x: 0.3, y: 0.0, vx: 1000}\n",
        4,
        "placement.ball",
        "ball speed 1000 m/s is more than a robot can give it (5 m/s",
    ),
    (
        "script:\n  - {t: 100, robot: home1, command: hold}\n",
        3,
        "script[0].t",
        "t = 100 s is not before the end of the match (6 s)",
    ),
    (
        "script:\n  - {t: 1, robot: home1, command: wheels, left_mps: 100, right_mps: 0}\n",
        3,
        "script[0]",
        "WheelSpeeds.left_mps must be a finite number within [-2.5, 2.5] m/s, got 100.0",
    ),
    (
        "placement:\n  home1: {x: 0.0, y: 0.0}\nexpect:\n  - arrive: {robot: home2, x: 0, y: 0}\n",
        5,
        "expect[0]",
        "robot 'home2' is not in this scenario (its robots: home1)",
    ),
    ("teams:\n  home: {colour: banana}\n", 3, "teams.home.colour", "must be one of red, blue"),
    (
        "teams:\n  home: {colour: blue}\n",
        3,
        "teams.away.colour",
        "both teams are blue: give them different colours",
    ),
]


@pytest.mark.parametrize(("body", "line", "key", "message"), SCENARIO_FAULTS)
@pytest.mark.parametrize("command", ["run", "validate"])
def test_a_scenario_that_does_not_mean_what_it_says_is_bad_input(
    boundary: Boundary,
    capsys: pytest.CaptureFixture[str],
    command: str,
    body: str,
    line: int,
    key: str,
    message: str,
) -> None:
    path = boundary.file("s.yaml", "duration_s: 6\n" + body)
    code, out, err = play(capsys, command, path)
    assert code == 2
    text = (err if command == "run" else out).strip()
    assert text.startswith(f"mirosot-sim: error: {path}:{line}: {key}: "), text
    assert message in text and "Traceback" not in text


# --- the rules, for team authors: reasons beside restarts, skid per robot--------------------------
def test_run_shows_each_restarts_reason_and_every_robots_skid(
    boundary: Boundary, capsys: pytest.CaptureFixture[str]
) -> None:
    path = boundary.file(
        "r.yaml",
        "duration_s: 1.5\nconfig: {rules: {stalemate_s: 1.0}}\nteams: {home: idle, away: idle}\n",
    )
    code, out, _ = play(capsys, "run", path)
    assert code == 0
    lines = out.splitlines()
    assert "     0.00 s  kickoff home: start" in lines
    assert any(" free_ball: stalemate" in x for x in lines)  # nobody moves: 1 s of stalemate
    (skid,) = [x for x in lines if x.startswith("  wheel skid time per robot")]
    assert "(a wheel slipping > 0.05 m/s): home1 0.00 s, home2 0.00 s, home3 0.00 s" in skid


# --- a batch: the failing matches named, nothing lost----------------------------------------------
def _batch(tmp_path: Path, out: str, *paths: str) -> dict[tuple[str, int], dict[str, Any]]:
    done = _without_pythonpath(
        tmp_path, "batch", *paths, "--seeds", "0:2", "--jobs", "2", "--out", out, cwd=tmp_path
    )
    rows = [json.loads(x) for x in (tmp_path / out / "results.jsonl").read_text().splitlines()]
    keyed = {(r["scenario"], r["seed"]): r for r in rows}
    assert len(keyed) == len(rows)  # one row per (scenario, seed)
    assert done.returncode == (1 if any(r["status"] != "ok" for r in rows) else 0), done.stderr
    assert "Traceback" not in done.stderr
    return keyed


def test_a_batch_names_the_failing_strategies_and_loses_nothing(tmp_path: Path) -> None:
    teams = Boundary(tmp_path, "batch_boundary_teams")
    good = teams.scenario("good", "Driver", duration=0.3)
    nan = teams.scenario("nan", "NanWheels", params="{after_s: 0.1}", duration=0.3)
    hung = teams.scenario("hung", "Sleeper", params="{after_s: 0.05}", duration=0.3, budget=0.3)
    alone = _batch(tmp_path, "alone", good)
    mixed = _batch(tmp_path, "mixed", good, nan, hung)
    assert len(mixed) == 6
    for seed in (0, 1):
        assert mixed[("good", seed)]["status"] == "ok"
        assert mixed[("good", seed)]["digest"] == alone[("good", seed)]["digest"]
        nan_error = mixed[("nan", seed)]["error"]
        assert nan_error.startswith(
            "home strategy 'batch_boundary_teams:NanWheels' gave a bad command to home1 at "
            "tick 6 (t = 0.100 s) in batch_boundary_teams.py:"
        )
        assert "WheelSpeeds.left_mps must be a finite number" in nan_error
        hung_error = mixed[("hung", seed)]["error"]
        assert (
            "home strategy 'batch_boundary_teams:Sleeper' timeout: decide at tick 3" in hung_error
        )
        assert mixed[("hung", seed)]["wall_time_s"] < 10.0


def test_the_resume_fingerprint_sees_a_team_beside_the_scenario(
    boundary: Boundary, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Own teams not on PYTHONPATH are found for the fingerprint where the match finds them."""
    from mirosot_sim.batch.jobs import fingerprint_parts

    elsewhere = boundary.root / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # not the teams' directory
    path = Path(boundary.scenario("beside", "Driver"))
    team = f"{boundary.module}:Driver"
    before = dict(fingerprint_parts(path, [], None, [team]))
    (boundary.root / f"{boundary.module}.py").write_text(BOUNDARY_TEAMS + "\n# v2\n")
    after = dict(fingerprint_parts(path, [], None, [team]))
    assert before["strategies"] != after["strategies"]
    assert before["scenario"] == after["scenario"]
