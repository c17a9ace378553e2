"""Benchmark of the vision batch: the camera's and the estimator's cost per slot and tick.

``mirosot-sim bench vision [--sizes 1,8,64] [--ticks T] [--repeat N] [--seed S]`` (or
``tools/bench_vision.py``) runs a :class:`~mirosot_sim.vision.batch.CameraBatch` and an
:class:`~mirosot_sim.vision.batch.EstimatorBatch` of B slots (3v3, the default vision: 1 mm,
1 degree, 2 frames of latency, 1 % dropouts) over ``--ticks`` camera ticks of precomputed truths
(each slot's robots and ball moving on their own, the ball kicked now and then) and prints one
JSON object: per B, the microseconds per slot and tick of ``CameraBatch.observe`` and of
``EstimatorBatch.update`` (only the calls are timed), the fastest of ``--repeat`` runs. At
B = 1 ``single`` times a lone ``Camera``/``Estimator`` too (the match's path: the same code as a
batch of one). ``numpy_call_ns`` (one small numpy call, timed before and after) tells how fast
the machine was: on a shared machine the same code runs up to 1.5 times slower from one minute
to the next.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from typing import Any

import numpy as np

from mirosot_sim.config import default_config
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import robot_ids
from mirosot_sim.vision import Camera, Detections, Estimator
from mirosot_sim.vision.batch import CameraBatch, EstimatorBatch


def truths(seed: int, ticks: int, dt_s: float, ids: tuple[str, ...]) -> list[Snapshot]:
    """One slot's snapshots: robots at constant velocities, the ball kicked now and then."""
    rng = np.random.default_rng(seed)
    n = len(ids)
    pose = rng.uniform(-0.8, 0.8, (n, 3))
    velocity = rng.uniform(-1.0, 1.0, (n, 3))
    ball, ball_velocity = rng.uniform(-0.5, 0.5, 2), rng.uniform(-2.0, 2.0, 2)
    zeros2, zeros22 = np.zeros((n, 2)), np.zeros((n, 2, 2))
    out = []
    for k in range(ticks):
        if rng.random() < 0.02:
            ball_velocity = rng.uniform(-3.0, 3.0, 2)
        at = pose + velocity * (k * dt_s)
        at[:, 2] = (at[:, 2] + np.pi) % (2.0 * np.pi) - np.pi
        ball = ball + ball_velocity * dt_s
        out.append(
            Snapshot(
                t_s=k * dt_s,
                robot_ids=ids,
                robot_pose=at,
                robot_velocity=velocity,
                wheel_speed=zeros2,
                wheel_slip=zeros22,
                wheel_force_xy=zeros22,
                ball_position=ball,
                ball_velocity=ball_velocity,
            )
        )
    return out


def numpy_call_ns() -> float:
    a = np.ones(20)
    best = float("inf")
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(2000):
            np.add(a, a)
        best = min(best, (time.perf_counter() - t) / 2000 * 1e9)
    return round(best, 1)


def run_batch(size: int, ticks: int, seed: int) -> tuple[float, float]:
    """Seconds inside ``observe`` and inside ``update`` for ``ticks`` ticks of ``size`` slots."""
    config = default_config()
    dt, ids = config.physics.camera_dt_s, robot_ids(3)
    cameras = CameraBatch(config.vision, size)
    estimators = EstimatorBatch(config.vision, dt, ids, size)
    for b in range(size):
        cameras.renew(b, np.random.default_rng(seed + b))
        estimators.renew(b)
    slots = [truths(seed + b, ticks, dt, ids) for b in range(size)]
    camera_s = estimator_s = 0.0
    clock = time.perf_counter
    for k in range(ticks):
        snapshots = [slot[k] for slot in slots]
        t0 = clock()
        frames = cameras.observe(snapshots)
        t1 = clock()
        estimators.update(frames)
        t2 = clock()
        camera_s += t1 - t0
        estimator_s += t2 - t1
    return camera_s, estimator_s


def run_single(ticks: int, seed: int) -> tuple[float, float]:
    """The same for one lone ``Camera`` and ``Estimator``."""
    config = default_config()
    dt, ids = config.physics.camera_dt_s, robot_ids(3)
    camera = Camera(config.vision, np.random.default_rng(seed))
    estimator = Estimator(config.vision, dt, robot_ids=ids)
    camera_s = estimator_s = 0.0
    clock = time.perf_counter
    frame: Detections
    for snapshot in truths(seed, ticks, dt, ids):
        t0 = clock()
        frame = camera.observe(snapshot)
        t1 = clock()
        estimator.update(frame)
        t2 = clock()
        camera_s += t1 - t0
        estimator_s += t2 - t1
    return camera_s, estimator_s


def per_slot_tick_us(seconds: float, ticks: int, size: int) -> float:
    return round(seconds / (ticks * size) * 1e6, 3)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mirosot-sim bench vision", description=__doc__)
    parser.add_argument("--sizes", default="1,8,64", help="batch sizes, comma-separated")
    parser.add_argument("--ticks", type=int, default=300, help="camera ticks per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per size; the fastest counts")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        parser.error(f"--sizes: comma-separated integers, not {args.sizes!r}")
    if any(s < 1 for s in sizes) or args.ticks < 1 or args.repeat < 1:
        parser.error("--sizes, --ticks and --repeat must be positive")
    before = numpy_call_ns()
    results: dict[str, Any] = {}
    for size in sizes:
        runs = [run_batch(size, args.ticks, args.seed) for _ in range(args.repeat)]
        results[str(size)] = {
            "camera_us_per_slot_tick": per_slot_tick_us(min(r[0] for r in runs), args.ticks, size),
            "estimator_us_per_slot_tick": per_slot_tick_us(
                min(r[1] for r in runs), args.ticks, size
            ),
        }
    singles = [run_single(args.ticks, args.seed) for _ in range(args.repeat)]
    out = {
        "benchmark": "vision",
        "ticks": args.ticks,
        "repeat": args.repeat,
        "batch": results,
        "single": {
            "camera_us_per_tick": per_slot_tick_us(min(r[0] for r in singles), args.ticks, 1),
            "estimator_us_per_tick": per_slot_tick_us(min(r[1] for r in singles), args.ticks, 1),
        },
        "numpy_call_ns": [before, numpy_call_ns()],
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0
