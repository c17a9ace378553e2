"""Benchmark of the physics world: how many times faster than real time it runs on one core.

``mirosot-sim bench physics`` (or ``tools/bench_physics.py``) drives six robots and the ball for
``--seconds`` of simulated time at the configured rates (default 240 Hz physics, 60 Hz camera)
and prints one JSON object. Every camera tick each robot gets new wheel speed set-points from a
pursuit driver that sends it to random waypoints across the field (so robots turn, accelerate,
brake, bump into walls and each other, and hit the ball); when the ball comes to rest or enters
a goal it is kicked again from where it is (or from the centre) in a random direction.

``real_time_factor`` is simulated seconds over the wall seconds spent inside the world's methods
(``set_wheel_targets``, ``step_tick``, ``snapshot``: all the physics a match pays per tick);
``us_per_step`` is the same time per physics step. ``loop_real_time_factor`` also counts the
driver. The fastest of ``--repeat`` runs is reported (each run builds a new world with the
same seed, so all runs simulate the same thing); ``runs_real_time_factor`` lists them all.
``numpy_call_ns`` (one small numpy call, timed just before and after the run) tells how fast the
machine was: on a shared machine the same code runs up to 1.5 times slower from one minute to
the next.

``--batch 1 8 64`` measures a :class:`~mirosot_sim.physics.batch.WorldBatch` instead: B worlds,
each with its own driver (seeds ``seed + b``), stepped together. Per B it prints the worlds'
substeps per second summed over the batch (``world_substeps_per_s``) and the wall time per
world-substep (``us_per_world_substep``: set-points, ``step_tick`` and ``snapshots`` together,
also split into ``step_us`` and ``snapshot_us`` per world-substep), the fastest of
``--repeat`` runs. ``pymunk_step_us`` is the ceiling: pymunk's own ``Space.step`` of
the batch's spaces, left as the run ended (robots, ball and contacts in play), stepped one
after the other as the batch steps them (the fastest of the runs); ``ceiling_fraction`` is it
over ``us_per_world_substep``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import sys
import time
from typing import Any

import numpy as np
import pymunk

from mirosot_sim.config import default_config, load_config
from mirosot_sim.config.schema import MAX_ROBOTS_PER_TEAM, Config
from mirosot_sim.physics import World
from mirosot_sim.physics.batch import WorldBatch
from mirosot_sim.teams import robot_ids

#: The target of the issue: 200x real time for six driving robots and a ball at 240 Hz physics.
REAL_TIME_FACTOR_FLOOR = 200.0

#: Pursuit driver (a scripted stand-in for strategy and tracking): cruise speed (m/s), heading
#: gain (rad/s per rad), waypoint reached radius (m), waypoints' margin from the walls (m),
#: longest time on one waypoint (s), and the speed of the ball's kicks (m/s).
DRIVER_SPEED_MPS = 1.5
DRIVER_HEADING_GAIN = 8.0
WAYPOINT_RADIUS_M = 0.08
WAYPOINT_MARGIN_M = 0.10
WAYPOINT_TIMEOUT_S = 2.0
KICK_SPEED_MPS = (0.5, 4.0)
#: Below this speed (m/s) the ball counts as stopped and is kicked again.
BALL_STOPPED_MPS = 0.02


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="mirosot-sim bench physics",
        description="Physics speed: six robots driving and a ball, simulated seconds per second.",
    )
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run (60)")
    p.add_argument("--repeat", type=int, default=3, help="runs; the fastest is reported (3)")
    p.add_argument("--robots", type=int, default=6, help="how many robots (6), home first")
    p.add_argument("--seed", type=int, default=0, help="seed of waypoints and kicks (0)")
    p.add_argument("--physics-rate", type=int, help="physics_rate_hz override")
    p.add_argument("--config", help="a YAML config instead of the default")
    p.add_argument("--check", action="store_true", help=f"exit 1 below {REAL_TIME_FACTOR_FLOOR:g}x")
    p.add_argument(
        "--batch",
        type=int,
        nargs="+",
        metavar="B",
        help="batch sizes: B worlds stepped together (e.g. 1 8 64), instead of one world",
    )
    args = p.parse_args(argv)
    if args.batch and min(args.batch) < 1:
        p.error("--batch sizes must be at least 1")
    if not 0 <= args.robots <= 2 * MAX_ROBOTS_PER_TEAM:
        p.error(f"--robots must be 0..{2 * MAX_ROBOTS_PER_TEAM}")
    if args.seconds <= 0 or args.repeat < 1:
        p.error("--seconds must be positive and --repeat at least 1")
    return args


def bench_config(args: argparse.Namespace) -> Config:
    config = load_config(args.config) if args.config else default_config()
    if args.physics_rate:
        physics = dataclasses.replace(config.physics, physics_rate_hz=args.physics_rate)
        config = dataclasses.replace(config, physics=physics)
    return config


class Driver:
    """Sends each robot to random waypoints; kicks the ball when it stops or scores."""

    def __init__(self, world: World, rng: np.random.Generator) -> None:
        self.world, self.rng = world, rng
        self.n = len(world.robot_ids)
        hl, hw = world.field.half_length, world.field.half_width
        self.low = np.array([-hl + WAYPOINT_MARGIN_M, -hw + WAYPOINT_MARGIN_M])
        self.high = -self.low
        self.waypoints = rng.uniform(self.low, self.high, size=(self.n, 2))
        self.deadline = np.full(self.n, WAYPOINT_TIMEOUT_S)
        self.half_track = world.config.robot.wheel_track_m / 2.0
        self.max_wheel = world.config.robot.max_wheel_speed_mps

    def targets(self, pose: np.ndarray, t: float) -> np.ndarray:
        """Wheel speed set-points (N, 2) toward each robot's waypoint."""
        d = self.waypoints - pose[:, :2]
        new = (np.hypot(d[:, 0], d[:, 1]) < WAYPOINT_RADIUS_M) | (t > self.deadline)
        if new.any():
            k = int(new.sum())
            self.waypoints[new] = self.rng.uniform(self.low, self.high, size=(k, 2))
            self.deadline[new] = t + WAYPOINT_TIMEOUT_S
            d = self.waypoints - pose[:, :2]
        err = np.arctan2(d[:, 1], d[:, 0]) - pose[:, 2]
        err = (err + math.pi) % (2.0 * math.pi) - math.pi
        v = DRIVER_SPEED_MPS * np.maximum(np.cos(err), 0.0)
        omega = DRIVER_HEADING_GAIN * err
        wheels = np.column_stack([v - omega * self.half_track, v + omega * self.half_track])
        clipped: np.ndarray = np.clip(wheels, -self.max_wheel, self.max_wheel)
        return clipped

    def kick(self, position: np.ndarray, scored: bool) -> None:
        speed = self.rng.uniform(*KICK_SPEED_MPS)
        angle = self.rng.uniform(-math.pi, math.pi)
        x, y = (0.0, 0.0) if scored else (float(position[0]), float(position[1]))
        self.world.place_ball(x, y, speed * math.cos(angle), speed * math.sin(angle))


def run_once(config: Config, robots: int, seconds: float, seed: int) -> dict[str, Any]:
    per_team = max(config.robots_per_team, (robots + 1) // 2)
    config = dataclasses.replace(config, robots_per_team=per_team)
    world = World(config, robot_ids(per_team)[:robots])
    driver = Driver(world, np.random.default_rng(seed))
    ticks = round(seconds * config.physics.camera_rate_hz)
    snap = world.snapshot()
    driver.kick(snap.ball_position, scored=True)
    travelled = np.zeros(robots)
    goals = kicks = 0
    in_world = 0.0
    loop_start = time.perf_counter()
    for _ in range(ticks):
        targets = driver.targets(snap.robot_pose, snap.t_s)
        t0 = time.perf_counter()
        world.set_wheel_targets(targets)
        goal = world.step_tick()
        new = world.snapshot()
        in_world += time.perf_counter() - t0
        travelled += np.hypot(*(new.robot_pose[:, :2] - snap.robot_pose[:, :2]).T)
        snap = new
        if goal or float(np.hypot(*snap.ball_velocity)) < BALL_STOPPED_MPS:
            goals += goal != 0
            kicks += 1
            driver.kick(snap.ball_position, scored=goal != 0)
    loop_wall = time.perf_counter() - loop_start
    steps = ticks * config.physics.substeps
    sim = world.time_s
    return {
        "simulated_s": sim,
        "world_wall_s": in_world,
        "loop_wall_s": loop_wall,
        "steps": steps,
        "real_time_factor": sim / in_world,
        "us_per_step": in_world / steps * 1e6,
        "loop_real_time_factor": sim / loop_wall,
        "driver_us_per_tick": (loop_wall - in_world) / ticks * 1e6,
        "robot_distance_m_mean": float(travelled.mean()) if robots else 0.0,
        "robot_collisions": world.robot_collisions,
        "goals": goals,
        "ball_kicks": kicks,
    }


def run_batch(config: Config, robots: int, size: int, seconds: float, seed: int) -> dict[str, Any]:
    """One run of ``size`` worlds stepped together, each with its own driver."""
    per_team = max(config.robots_per_team, (robots + 1) // 2)
    config = dataclasses.replace(config, robots_per_team=per_team)
    batch = WorldBatch(config, robot_ids(per_team)[:robots], size)
    drivers = [Driver(w, np.random.default_rng(seed + b)) for b, w in enumerate(batch.worlds)]
    ticks = round(seconds * config.physics.camera_rate_hz)
    snaps = [s for s in batch.snapshots() if s is not None]
    for driver, snap in zip(drivers, snaps, strict=True):
        driver.kick(snap.ball_position, scored=True)
    stepping = observing = commanding = 0.0
    for _ in range(ticks):
        targets = [d.targets(s.robot_pose, s.t_s) for d, s in zip(drivers, snaps, strict=True)]
        t0 = time.perf_counter()
        for world, t in zip(batch.worlds, targets, strict=True):
            world.set_wheel_targets(t)
        t1 = time.perf_counter()
        goals = batch.step_tick()
        t2 = time.perf_counter()
        snaps = [s for s in batch.snapshots() if s is not None]
        t3 = time.perf_counter()
        commanding += t1 - t0
        stepping += t2 - t1
        observing += t3 - t2
        for driver, snap, goal in zip(drivers, snaps, goals, strict=True):
            if goal or float(np.hypot(*snap.ball_velocity)) < BALL_STOPPED_MPS:
                driver.kick(snap.ball_position, scored=goal != 0)
    world_steps = size * ticks * config.physics.substeps
    wall = commanding + stepping + observing
    return {
        "batch": size,
        "world_substeps_per_s": world_steps / wall,
        "us_per_world_substep": wall / world_steps * 1e6,
        "step_us": stepping / world_steps * 1e6,
        "snapshot_us": observing / world_steps * 1e6,
        "set_points_us": commanding / world_steps * 1e6,
        "robot_collisions": sum(w.robot_collisions for w in batch.worlds),
        "pymunk_step_us": pymunk_step_us([w.space for w in batch.worlds], batch.dt),
    }


def pymunk_step_us(spaces: list[pymunk.Space], dt: float, steps: int = 4000) -> float:
    """Wall time (us) of pymunk's own ``Space.step`` of each of ``spaces``, stepped one after
    the other as the batch steps them (so their memory comes and goes from the caches alike),
    about ``steps`` space-steps in all; it moves the spaces (their worlds are done with)."""
    rounds = max(1, steps // len(spaces))
    t0 = time.perf_counter()
    for _ in range(rounds):
        for space in spaces:
            space.step(dt)
    return (time.perf_counter() - t0) / (rounds * len(spaces)) * 1e6


def main_batch(args: argparse.Namespace, config: Config) -> int:
    """``--batch``: the fastest of ``--repeat`` runs at each batch size, and the ceiling."""
    results = []
    calibration = numpy_call_ns()
    for size in args.batch:
        runs = [
            run_batch(config, args.robots, size, args.seconds, args.seed)
            for _ in range(args.repeat)
        ]
        best = max(runs, key=lambda r: r["world_substeps_per_s"])
        best["pymunk_step_us"] = min(r["pymunk_step_us"] for r in runs)
        best["ceiling_fraction"] = best["pymunk_step_us"] / best["us_per_world_substep"]
        best["runs_us_per_world_substep"] = [round(r["us_per_world_substep"], 3) for r in runs]
        results.append({k: round(v, 3) if isinstance(v, float) else v for k, v in best.items()})
    out = {
        "benchmark": "physics_batch",
        "robots": args.robots,
        "physics_rate_hz": config.physics.physics_rate_hz,
        "substeps": config.physics.substeps,
        "solver_iterations": config.physics.solver_iterations,
        "simulated_s_per_world": args.seconds,
        "batches": results,
        "numpy_call_ns": round((calibration + numpy_call_ns()) / 2.0, 1),
        "python": platform.python_version(),
        "pymunk": pymunk.version,
        "numpy": np.__version__,
    }
    print(json.dumps(out))
    return 0


def numpy_call_ns(calls: int = 10000, repeat: int = 3) -> float:
    """Wall time (ns) of one small numpy call here: how fast this machine is right now.

    The physics spends about half of a step in such calls, so this figure scales the result
    when comparing runs on different (or differently loaded) machines.
    """
    a, b, out = np.ones(12), np.ones(12), np.empty(12)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            np.multiply(a, b, out=out)
        best = min(best, time.perf_counter() - t0)
    return best / calls * 1e9


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    config = bench_config(args)
    if args.batch:
        return main_batch(args, config)
    runs = []
    for _ in range(args.repeat):
        calibration = numpy_call_ns()
        runs.append({**run_once(config, args.robots, args.seconds, args.seed)})
        runs[-1]["numpy_call_ns"] = round((calibration + numpy_call_ns()) / 2.0, 1)
    best = max(runs, key=lambda r: r["real_time_factor"])
    rtf = best["real_time_factor"]
    out = {
        "benchmark": "physics",
        "robots": args.robots,
        "physics_rate_hz": config.physics.physics_rate_hz,
        "camera_rate_hz": config.physics.camera_rate_hz,
        "substeps": config.physics.substeps,
        "solver_iterations": config.physics.solver_iterations,
        **{k: round(v, 4) if isinstance(v, float) else v for k, v in best.items()},
        "runs_real_time_factor": [round(r["real_time_factor"], 1) for r in runs],
        "runs_numpy_call_ns": [r["numpy_call_ns"] for r in runs],
        "floor": REAL_TIME_FACTOR_FLOOR,
        "meets_floor": rtf >= REAL_TIME_FACTOR_FLOOR,
        "python": platform.python_version(),
        "pymunk": pymunk.version,
        "numpy": np.__version__,
    }
    print(json.dumps(out))
    return 1 if args.check and rtf < REAL_TIME_FACTOR_FLOOR else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv[1:]))
