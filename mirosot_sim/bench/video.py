"""Benchmark of match recording: how many times faster than real time a match is played and
recorded to an MP4 on one core (simulation, drawing and H.264 encoding all included).

``mirosot-sim bench video`` (or ``tools/bench_video.py``) prints one JSON object:

- ``frame``: drawing and encoding alone, on hand-placed snapshots (robots circling, the ball
  rolling, every overlay on): ``draw_ms`` and ``encode_ms`` per frame (encode: the copy into the
  encoder, the yuv420p conversion and x264), and ``real_time_factor``, simulated seconds per
  wall second of drawing and encoding at ``fps``; needs no physics.
- ``match``: ``--seconds`` of the scenario (default: the shipped default 3v3 match) played once
  without and once with the recorder at ``fps`` and ``width``: ``sim_real_time_factor`` and
  ``recording_real_time_factor`` (simulated seconds over the wall seconds of ``Match.run``,
  finalising the file included), ``recorder_ms_per_frame`` (the recorder's share per frame), the
  file's frames and size, and whether the two digests agree (the recorder only reads).
- ``passed``: ``recording_real_time_factor >= 2`` (the issue's floor).

The process is pinned to one CPU (``os.sched_setaffinity``, where the system has it) so that
x264's threads cannot borrow a second core; ``cpus`` says how many it ran on.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from mirosot_sim.config import default_config
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import robot_ids

REAL_TIME_FACTOR_FLOOR = 2.0
"""The issue's target: recording at 60 fps and 800 px runs at least 2x real time on one core."""
DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"
CAMERA_HZ = 60
"""Rate (Hz) of the hand-placed snapshots of the frame benchmark (the default camera rate)."""


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="mirosot-sim bench video",
        description="Recording speed: a match played and recorded to MP4, on one core.",
    )
    p.add_argument("--scenario", default=str(DEFAULT_SCENARIO), help="scenario YAML")
    p.add_argument("--seconds", type=float, default=30.0, help="simulated seconds (30)")
    p.add_argument("--fps", type=int, default=60, help="video frame rate (60)")
    p.add_argument("--width", type=int, default=800, help="frame width in pixels (800)")
    p.add_argument("--seed", type=int, default=None, help="match seed (the scenario's)")
    p.add_argument("--preset", default="ultrafast", help="x264 preset (ultrafast)")
    p.add_argument("--threads", type=int, default=1, help="x264 threads (1)")
    p.add_argument("--frame-only", action="store_true", help="skip the match runs")
    p.add_argument("--all-cpus", action="store_true", help="do not pin to one CPU")
    p.add_argument("--keep", metavar="FILE.mp4", help="keep the recording here")
    p.add_argument("--check", action="store_true", help="exit 1 below 2x real time")
    args = p.parse_args(argv)
    if args.seconds <= 0 or args.fps <= 0 or args.width <= 0 or args.width % 2:
        p.error("--seconds and --fps must be positive, --width positive and even")
    if args.keep:  # checked before the benchmark runs, as every command's outputs are
        from mirosot_sim.cli.outputs import Output, check_outputs

        check_outputs([Output("--keep", args.keep)], [("--scenario", args.scenario)])
    return args


def pin_one_cpu() -> int:
    """Pin this process (and the threads it starts) to one CPU; returns the CPUs it may use."""
    if not hasattr(os, "sched_setaffinity"):
        return os.cpu_count() or 1
    cpus = sorted(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpus[-1]})
    return len(os.sched_getaffinity(0))


def _snapshot(t: float) -> Snapshot:
    """Robots circling in their halves, the ball rolling on a loop: a busy, moving picture."""
    ids = robot_ids(3)
    n = len(ids)
    k = np.arange(n)
    phase = t * (0.8 + 0.1 * k) + k
    cx = np.where(k < 3, -0.35, 0.35)
    cy = (k % 3 - 1) * 0.35
    pose = np.stack([cx + 0.15 * np.cos(phase), cy + 0.15 * np.sin(phase), phase + np.pi / 2], 1)
    ball = np.array([0.5 * math.cos(0.7 * t), 0.3 * math.sin(1.1 * t)])
    zeros = np.zeros((n, 3))
    wheels = np.zeros((n, 2, 2))
    return Snapshot(t, ids, pose, zeros, np.zeros((n, 2)), wheels, wheels, ball, np.zeros(2))


def _overlays(snap: Snapshot) -> list[PathOverlay]:
    out = []
    s = np.linspace(0.0, 1.0, 64)[:, None]
    for i, rid in enumerate(snap.robot_ids[:4]):
        p0 = snap.robot_pose[i, :2]
        ball = snap.ball_position
        poly = np.array([p0, p0 + np.array([0.2, 0.1]), ball - np.array([0.1, 0.0]), ball])
        path = (
            (1 - s) ** 3 * poly[0]
            + 3 * (1 - s) ** 2 * s * poly[1]
            + 3 * (1 - s) * s**2 * poly[2]
            + s**3 * poly[3]
        )
        margins = ((float(poly[1, 0]), float(poly[1, 1]), 0.06),) if i == 0 else ()
        out.append(PathOverlay(rid, path, (poly,), margins))
    return out


def bench_frames(args: argparse.Namespace, directory: Path) -> dict[str, Any]:
    from mirosot_sim.render.options import RenderOptions
    from mirosot_sim.render.renderer import Hud, Renderer
    from mirosot_sim.render.sinks import Mp4Sink

    config = default_config()
    renderer = Renderer.from_config(config, RenderOptions(width_px=args.width))
    n = max(1, round(min(args.seconds, 10.0) * args.fps))
    trail: list[tuple[float, float]] = []
    draw_s = encode_s = 0.0
    path = directory / "frames.mp4"
    with Mp4Sink(path, args.fps, renderer.size, preset=args.preset, threads=args.threads) as sink:
        for k in range(n):
            t = k / args.fps
            snap = _snapshot(t)
            trail = [
                *trail[-args.fps :],
                (float(snap.ball_position[0]), float(snap.ball_position[1])),
            ]
            hud = Hud({"home": k // 300, "away": 0}, t, 1, "kick-off home")
            t0 = time.perf_counter()
            surface = renderer.draw(snap, overlays=_overlays(snap), trail=np.array(trail), hud=hud)
            t1 = time.perf_counter()
            sink.write(surface, k)
            draw_s += t1 - t0
            encode_s += time.perf_counter() - t1
    per_frame_s = (draw_s + encode_s) / n
    return {
        "frames": n,
        "draw_ms": round(1e3 * draw_s / n, 3),
        "encode_ms": round(1e3 * encode_s / n, 3),
        "real_time_factor": round(1.0 / (args.fps * per_frame_s), 2),
    }


class _Timed:
    """Wraps an observer and adds up the wall time spent in it."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.wall_s = inner, 0.0

    def _call(self, name: str, *a: Any) -> None:
        t0 = time.perf_counter()
        try:
            getattr(self.inner, name)(*a)
        finally:
            self.wall_s += time.perf_counter() - t0

    def on_start(self, match: Any) -> None:
        self._call("on_start", match)

    def on_tick(self, match: Any, snapshot: Any) -> None:
        self._call("on_tick", match, snapshot)

    def on_end(self, match: Any, result: Any) -> None:
        self._call("on_end", match, result)


def bench_match(args: argparse.Namespace, directory: Path) -> dict[str, Any]:
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.render.options import RenderOptions
    from mirosot_sim.render.recorder import Recorder

    scenario = load_scenario(args.scenario)
    bare = Match(scenario, seed=args.seed, duration_s=args.seconds).run()
    video = Path(args.keep) if args.keep else directory / "match.mp4"
    recorder = Recorder(
        video=video,
        fps=args.fps,
        options=RenderOptions(width_px=args.width),
        encoder={"preset": args.preset, "threads": args.threads},
    )
    timed = _Timed(recorder)
    recorded = Match(scenario, seed=args.seed, duration_s=args.seconds, observers=[timed]).run()
    frames = recorder.frames_written
    width, height = recorder.renderer.size if recorder.renderer is not None else (0, 0)
    return {
        "scenario": scenario.name,
        "sim_time_s": round(recorded.sim_time_s, 4),
        "sim_real_time_factor": round(bare.real_time_factor, 2),
        "recording_real_time_factor": round(recorded.real_time_factor, 2),
        "recorder_ms_per_frame": round(1e3 * timed.wall_s / max(frames, 1), 3),
        "frames": frames,
        "expected_frames": math.floor(recorded.sim_time_s * args.fps + 1e-6)
        + 1
        + recorder.held_frames,
        "size": [width, height],
        "file_bytes": video.stat().st_size if video.exists() else 0,
        "digest_unchanged": bare.digest == recorded.digest,
        "error": recorded.error or bare.error,
    }


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    cpus = pin_one_cpu() if not args.all_cpus else (os.cpu_count() or 1)
    out: dict[str, Any] = {
        "benchmark": "video",
        "fps": args.fps,
        "width": args.width,
        "preset": args.preset,
        "threads": args.threads,
        "cpus": cpus,
        "python": platform.python_version(),
        "floor": REAL_TIME_FACTOR_FLOOR,
    }
    with tempfile.TemporaryDirectory(prefix="mirosot-bench-video-") as tmp:
        out["frame"] = bench_frames(args, Path(tmp))
        if not args.frame_only:
            try:
                out["match"] = bench_match(args, Path(tmp))
            except Exception as exc:  # the match is not runnable: say why, keep the frame figures
                out["match"] = {"error": f"{type(exc).__name__}: {exc}".replace("\n", " ")}
    rtf = out.get("match", {}).get("recording_real_time_factor")
    out["passed"] = rtf is not None and rtf >= REAL_TIME_FACTOR_FLOOR
    print(json.dumps(out))
    return 1 if args.check and not out["passed"] else 0
