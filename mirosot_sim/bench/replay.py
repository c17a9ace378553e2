"""Benchmark of replays and of the live window.

``mirosot-sim bench replay`` (or ``tools/bench_replay.py``) prints one JSON object:

- ``write``: ``--seconds`` (default 600: a full match) of the scenario (default the shipped
  default 3v3 match) played once with the recording observer: ``ticks``, the capture's share of
  the match (``capture_ms_per_tick``), the HTML replay's and the bare JSON recording's sizes
  (``html_bytes``, ``json_bytes``) and the wall time to write each (``html_write_s``,
  ``json_write_s``: building the page and writing it, the match already played), the time to
  read the page back (``load_s``);
- ``window`` (with ``--window``, where a display exists): the live window at each of
  ``--speeds`` (default 1 and 4) for ``--wall-seconds`` of wall time: simulated seconds played
  over the wall seconds of play (``pace``: 1.0 at x1 is real time), frames drawn per second and
  the largest lag behind the due time (``max_lag_s``);
- ``passed``: the page at most ``MAX_BYTES`` and written in under ``MAX_WRITE_S``.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

from mirosot_sim.bench.video import _Timed

MAX_BYTES = 8_000_000
"""The issue's ceiling for a full 10-minute match's replay."""
MAX_WRITE_S = 2.0
"""The issue's ceiling for writing it."""
DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="mirosot-sim bench replay",
        description="Replay size and write time for a match; the live window's pace.",
    )
    p.add_argument("--scenario", default=str(DEFAULT_SCENARIO), help="scenario YAML")
    p.add_argument("--seconds", type=float, default=600.0, help="simulated seconds (600)")
    p.add_argument("--seed", type=int, default=None, help="match seed (the scenario's)")
    p.add_argument("--window", action="store_true", help="also pace the live window")
    p.add_argument("--speeds", default="1,4", help="window speeds (1,4)")
    p.add_argument("--wall-seconds", type=float, default=15.0, help="wall s per speed (15)")
    p.add_argument("--no-write", action="store_true", help="skip the replay figures")
    args = p.parse_args(argv)
    if args.seconds <= 0 or args.wall_seconds <= 0:
        p.error("--seconds and --wall-seconds must be positive")
    return args


def bench_write(args: argparse.Namespace, directory: Path) -> dict[str, Any]:
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.render.recording import Capture, load

    scenario = load_scenario(args.scenario)
    capture = Capture()
    timed = _Timed(capture)
    result = Match(scenario, seed=args.seed, duration_s=args.seconds, observers=[timed]).run()
    recording = capture.recording()
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "sim_time_s": round(result.sim_time_s, 3),
        "ticks": recording.ticks,
        "paths": len(recording.paths),
        "events": len(recording.events),
        "capture_ms_per_tick": round(1e3 * timed.wall_s / max(recording.ticks, 1), 4),
    }
    for kind in ("html", "json"):
        path = directory / f"replay.{kind}"
        t0 = time.perf_counter()
        recording.save(path)
        out[f"{kind}_write_s"] = round(time.perf_counter() - t0, 4)
        out[f"{kind}_bytes"] = path.stat().st_size
    t0 = time.perf_counter()
    load(directory / "replay.html")
    out["load_s"] = round(time.perf_counter() - t0, 4)
    return out


def bench_window(args: argparse.Namespace) -> dict[str, Any]:
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.render.backend import has_display
    from mirosot_sim.render.sources import LiveSource
    from mirosot_sim.render.window import Window

    if not has_display():
        return {"error": "no display (run under xvfb-run or with DISPLAY set)"}
    scenario = load_scenario(args.scenario)
    out: dict[str, Any] = {}
    for text in args.speeds.split(","):
        speed = float(text)
        duration = args.wall_seconds * speed

        def make(seed: int | None, d: float = duration) -> Match:
            return Match(scenario, seed=seed, duration_s=d)

        window = Window(LiveSource(make, args.seed), speed=speed)
        t0 = time.perf_counter()
        try:
            window.run()
        finally:
            window.close()
        pace = window.pace()
        wall = time.perf_counter() - t0
        pace["frames_per_s"] = round(pace["frames_drawn"] / wall, 1) if wall > 0 else 0.0
        out[f"x{speed:g}"] = pace
    return out


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    out: dict[str, Any] = {"benchmark": "replay", "python": platform.python_version()}
    if not args.no_write:
        with tempfile.TemporaryDirectory(prefix="mirosot-bench-replay-") as tmp:
            out["write"] = bench_write(args, Path(tmp))
    if args.window:
        out["window"] = bench_window(args)
    w = out.get("write", {})
    out["passed"] = bool(w) and w["html_bytes"] <= MAX_BYTES and w["html_write_s"] < MAX_WRITE_S
    print(json.dumps(out))
    return 0
