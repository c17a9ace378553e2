"""Strike benchmark: how well a scripted ``hit`` sends the ball where it is aimed, at the speed
asked.

``mirosot-sim bench strikes [--n N] [--seed S] [--vision on|off|both] [--moving-speeds ...]``
(or ``python tools/bench_strikes.py``). N seeded random situations per group: one robot
(``home1``) 0.3-0.6 m from the ball, all round it, any heading; the ball at rest or rolling at
a few speeds in any direction (its path kept inside the field); an aim within
``--aim-spread-deg`` of the away goal's centre; the ball speed asked ``--speed`` (m/s). Each
strike is one short match (the ``scripted`` strategy, the default config unless ``--vision``
says otherwise) whose physics is stepped substep by substep around the first contact.

Per strike, measured at the substep the ball leaves the robot's body (the truth):

- ``direction_error_deg``: the ball's direction against the aim (from the ball at contact to the
  target), signed, counter-clockwise positive;
- ``speed_ratio``: the ball's speed over the speed asked;
- ``contact_s`` and ``planned_contact_s``: when the ball was struck, and when the strike's plan
  said it would be (the pilot's plan start plus its duration, at the strike's first tick);
- where the error comes from: ``heading_error_deg`` (the body's heading against the aim),
  ``velocity_direction_error_deg`` (the body's velocity direction against the aim),
  ``face_offset_m`` (where on the front face the ball touched, from its centre line; beyond
  half a side it met the corner), ``deflection_deg`` (the ball's direction against the body's
  heading: what the contact itself added), ``estimate_heading_error_deg`` (the estimate the
  pilot steered by against the truth, at the tick of contact), ``robot_speed_mps`` against the
  ``hit_speed_mps`` asked of the plan;
- ``min_time_s``: the lower bound of ``contact_s``, the planner's minimum-time plan to the
  contact pose at the hit speed (:func:`min_time_s`; the ball is not an obstacle to it);
- ``missed``: no contact within ``--timeout`` s; ``brushed``: the first contact came while the
  robot was still going round the ball (not striking).

Prints one JSON object per group (``rest`` / ``moving``, vision on / off) with the
distribution: median and 90th percentile of the time to contact and of its ratio to
``min_time_s``, of the absolute direction error, the shares within 5 and 10 degrees, the share
within 10% of the speed asked, misses, the median of each error source, and the wall time per
strike. Floors (vision on, default config): time to contact median <= 1.5 s and 90th
percentile <= 2.2 s, >= 90% within 5 degrees (resting and rolling up to 0.5 m/s), >= 80%
within 10% of the speed, no miss. Field frame, SI units (degrees in the output).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mirosot_sim.config import Config, default_config
from mirosot_sim.geometry import angle_diff
from mirosot_sim.match.loop import Match
from mirosot_sim.match.pilot import Pilot
from mirosot_sim.match.scenario import Scenario, StartState, TeamSpec
from mirosot_sim.match.script import Hit, ScriptCommand
from mirosot_sim.planning import Limits, plan_path
from mirosot_sim.strategy.commands import PlanTo
from mirosot_sim.strike.approach import PLANNED_RUN_IN_M, RUN_IN_M
from mirosot_sim.strike.model import contact_offset, hit_speed_for
from mirosot_sim.teams import team_of

ROBOT = "home1"
#: Floors of the issue (vision on, default config): shares of strikes.
FLOOR_REST_WITHIN_5_DEG = 0.90
FLOOR_MOVING_WITHIN_5_DEG = 0.90
FLOOR_SPEED_WITHIN_10_PCT = 0.80
#: ... and the time to contact (s): median and 90th percentile.
FLOOR_CONTACT_MEDIAN_S = 1.5
FLOOR_CONTACT_P90_S = 2.2
#: Where situations are drawn: the ball within these half-extents of the centre (m), the robot
#: this far from it (m), a moving ball's path kept this far inside the walls for PATH_S (s).
BALL_HALF_EXTENT_M = (0.40, 0.35)
ROBOT_DISTANCE_M = (0.30, 0.60)
WALL_MARGIN_M = 0.12
PATH_S = 2.0
#: Default moving-ball speeds (m/s): rolling speeds.
MOVING_SPEEDS_MPS = (0.2, 0.35, 0.5)


@dataclass(frozen=True, slots=True)
class Situation:
    """One strike to make (field frame): the robot's pose, the ball's position and velocity,
    the aim point and the ball speed asked."""

    robot: tuple[float, float, float]
    ball: tuple[float, float]
    ball_velocity: tuple[float, float]
    aim: tuple[float, float]
    speed_mps: float
    vision: bool
    seed: int


@dataclass(slots=True)
class Strike:
    """What happened to one :class:`Situation` (see the module docstring)."""

    missed: bool = True
    brushed: bool = False
    direction_error_deg: float = math.nan
    speed_ratio: float = math.nan
    contact_s: float = math.nan
    planned_contact_s: float = math.nan
    heading_error_deg: float = math.nan
    velocity_direction_error_deg: float = math.nan
    deflection_deg: float = math.nan
    face_offset_m: float = math.nan
    estimate_heading_error_deg: float = math.nan
    robot_speed_mps: float = math.nan
    hit_speed_mps: float = math.nan
    min_time_s: float = math.nan
    yaw_rate_rad_s: float = math.nan
    ball_over_robot_speed: float = math.nan
    wall_s: float = 0.0


def _inside(x: float, y: float, margin: float, config: Config) -> bool:
    hl, hw = 0.5 * config.field.length_m - margin, 0.5 * config.field.width_m - margin
    return abs(x) <= hl and abs(y) <= hw


def _rolling_path_inside(
    ball: tuple[float, float], velocity: tuple[float, float], config: Config
) -> bool:
    """Whether a ball rolling from ``ball`` at ``velocity`` stays WALL_MARGIN_M inside the walls
    for PATH_S."""
    speed = math.hypot(*velocity)
    decel = config.ball.rolling_friction * config.physics.gravity_mps2
    t = min(PATH_S, speed / decel) if decel > 0 else PATH_S
    travel = speed * t - 0.5 * decel * t * t
    ux, uy = velocity[0] / speed, velocity[1] / speed
    return _inside(ball[0] + ux * travel, ball[1] + uy * travel, WALL_MARGIN_M, config)


def situations(
    n: int,
    seed: int,
    ball_speeds: Sequence[float],
    vision: bool,
    config: Config,
    aim_spread_deg: float = 30.0,
    speed_mps: float = 1.0,
) -> list[Situation]:
    """``n`` seeded random situations, the ball's speed cycling through ``ball_speeds`` (0: at
    rest); the same ``seed`` gives the same situations."""
    rng = np.random.default_rng(seed)
    goal = (0.5 * config.field.length_m, 0.0)
    out: list[Situation] = []
    while len(out) < n:
        bx = float(rng.uniform(-BALL_HALF_EXTENT_M[0], BALL_HALF_EXTENT_M[0]))
        by = float(rng.uniform(-BALL_HALF_EXTENT_M[1], BALL_HALF_EXTENT_M[1]))
        around = float(rng.uniform(-math.pi, math.pi))
        distance = float(rng.uniform(*ROBOT_DISTANCE_M))
        rx, ry = bx + distance * math.cos(around), by + distance * math.sin(around)
        heading = float(rng.uniform(-math.pi, math.pi))
        spread = math.radians(float(rng.uniform(-aim_spread_deg, aim_spread_deg)))
        direction = math.atan2(goal[1] - by, goal[0] - bx) + spread
        speed = ball_speeds[len(out) % len(ball_speeds)]
        course = float(rng.uniform(-math.pi, math.pi))
        velocity = (speed * math.cos(course), speed * math.sin(course))
        if not _inside(rx, ry, 0.5 * config.robot.size_m + 0.03, config):
            continue
        if speed > 0.0 and not _rolling_path_inside((bx, by), velocity, config):
            continue
        aim = (bx + math.cos(direction), by + math.sin(direction))
        robot = (rx, ry, heading)
        out.append(Situation(robot, (bx, by), velocity, aim, speed_mps, vision, seed + len(out)))
    return out


def bench_config(vision: bool, base: Config | None = None) -> Config:
    """The default config (or ``base``) with vision on or off and no referee stoppages."""
    config = base or default_config()
    rules = dataclasses.replace(
        config.rules, free_ball=False, goal_kick=False, penalty_kick=False, goals=False
    )
    return dataclasses.replace(
        config, vision=dataclasses.replace(config.vision, enabled=vision), rules=rules
    )


def scenario_for(situation: Situation, config: Config, timeout_s: float) -> Scenario:
    """The one-robot scenario of a situation: the robot's script is the hit."""
    rx, ry, heading = situation.robot
    bx, by = situation.ball
    # a placed moving ball slides first (as if just hit): start it faster so that it rolls at
    # the speed asked (5/7 of it, :data:`mirosot_sim.physics.ball.ROLLING_SPEED_FRACTION`)
    vx, vy = (7.0 / 5.0 * v for v in situation.ball_velocity)
    hit = Hit(target=situation.aim, speed_mps=situation.speed_mps)
    return Scenario(
        name="strike",
        source="bench strikes",
        config=config,
        seed=situation.seed,
        duration_s=timeout_s,
        teams={"home": TeamSpec("scripted", "yellow"), "away": TeamSpec("idle", "blue")},
        placement={ROBOT: StartState(rx, ry, heading), "ball": StartState(bx, by, 0.0, vx, vy)},
        script=(ScriptCommand(0.0, ROBOT, hit),),
        robot_ids=(ROBOT,),
    )


class _ContactWatch:
    """Watches a match's physics substep by substep (:meth:`World.add_substep_hook`) and keeps
    the truth just before the robot's first touch of the ball and when the ball left the body."""

    def __init__(self, match: Match) -> None:
        self.world = world = match.world
        self.touch: Any = None  # the snapshot just before the substep of the first touch
        self.left: Any = None  # ... and of the first substep after it with no contact
        self.touch_t_s = math.nan
        self._before = world.snapshot()  # the truth before the next substep
        world.add_substep_hook(self._substep)

    def _substep(self) -> None:
        world = self.world
        if self.touch is None:
            if world.last_touch == ROBOT:
                self.touch, self.touch_t_s = self._before, world.time_s
            else:
                self._before = world.snapshot()
                return
        if self.left is None and world.ball.contacts == 0:
            self.left = world.snapshot()


#: Fixed-point iterations of the minimum-time plan's meeting with a rolling ball.
MIN_TIME_ITERATIONS = 6


def min_time_s(situation: Situation, config: Config) -> float:
    """The lower bound of a situation's time to contact (s): the planner's minimum-time plan
    (``plan_path(..., method="min-time")``, the config's limits, the ball ignored as an
    obstacle) from the robot's start at rest to the contact pose at the hit speed asked
    (heading along the aim from where the ball is met); for a rolling ball the meeting point
    and the plan's duration solved together (fixed-point iterations of tau = duration to the
    ball's position at tau, rolling with its deceleration, no wall)."""
    rx, ry, heading = situation.robot
    bx, by = situation.ball
    vx, vy = situation.ball_velocity
    speed = math.hypot(vx, vy)
    decel = config.ball.rolling_friction * config.physics.gravity_mps2
    limits = Limits.from_config(config.planner)
    d = contact_offset(config)
    vs = hit_speed_for(situation.speed_mps, config)
    tau = 0.0
    for _ in range(MIN_TIME_ITERATIONS if speed > 0.0 else 1):
        t = min(tau, speed / decel) if decel > 0 else tau
        travel = speed * t - 0.5 * decel * t * t
        px, py = (bx + vx / speed * travel, by + vy / speed * travel) if speed > 0 else (bx, by)
        aim = math.atan2(situation.aim[1] - py, situation.aim[0] - px)
        target = (px - d * math.cos(aim), py - d * math.sin(aim), aim)
        plan = plan_path((rx, ry, heading), 0.0, target, vs, limits, method="min-time")
        tau = plan.duration
    return tau


def run_strike(
    situation: Situation, config: Config, timeout_s: float = 5.0, planned: bool = True
) -> Strike:
    """Play one situation and measure its strike (``planned``: by the planned approach,
    ``Striker.planned``; else as the matches strike)."""
    wall0 = time.perf_counter()
    match = Match(scenario_for(situation, config, timeout_s))
    watch = _ContactWatch(match)
    pilot, striker = match.pilots[ROBOT], match.teams[team_of(ROBOT)].strikers[ROBOT]
    striker.planned = planned
    out = Strike()
    planned_at = math.nan
    est_heading = math.nan
    while not match.done and watch.left is None:
        touched = watch.touch is not None
        est_heading = float(match.estimate.robot_pose[0, 2])  # what the pilot steers by now
        match.step()
        cmd = pilot.command
        if math.isnan(planned_at) and striker.striking and isinstance(cmd, PlanTo) and not touched:
            planned_at = _planned_contact(
                match.world.time_s, pilot, cmd, match.estimate.robot_pose[0].tolist()
            )
            out.hit_speed_mps = cmd.speed_mps
        if not touched and watch.touch is not None:  # the command of the touch's tick
            out.brushed = not striker.striking
    out.wall_s = time.perf_counter() - wall0
    out.min_time_s = min_time_s(situation, config)
    if watch.left is None:
        return out
    _measure(out, situation, watch, est_heading, planned_at)
    return out


def _planned_contact(t_s: float, pilot: Pilot, cmd: PlanTo, pose: Sequence[float]) -> float:
    """When the strike's first tick says the robot's centre will reach the contact point (s):
    its plan to the run-in point and the run-in at the hit speed, or the run-in from here."""
    run_in = PLANNED_RUN_IN_M if cmd.planned else RUN_IN_M
    if pilot.plan is not None and not pilot.on_run_in:
        return pilot.plan_t0 + pilot.plan.duration + run_in / cmd.speed_mps
    gap = math.hypot(cmd.x - pose[0], cmd.y - pose[1])
    return t_s + gap / cmd.speed_mps


def _measure(
    out: Strike, situation: Situation, watch: _ContactWatch, est_heading: float, planned: float
) -> None:
    touch, left = watch.touch, watch.left
    bx, by = (float(v) for v in touch.ball_position)
    aim = math.atan2(situation.aim[1] - by, situation.aim[0] - bx)
    vx, vy = (float(v) for v in left.ball_velocity)
    x, y, heading = (float(v) for v in touch.robot_pose[0])
    rvx, rvy, omega = (float(v) for v in touch.robot_velocity[0])
    out.missed = False
    out.direction_error_deg = math.degrees(angle_diff(math.atan2(vy, vx), aim))
    out.speed_ratio = math.hypot(vx, vy) / situation.speed_mps
    out.contact_s = watch.touch_t_s
    out.planned_contact_s = planned
    out.heading_error_deg = math.degrees(angle_diff(heading, aim))
    out.velocity_direction_error_deg = math.degrees(angle_diff(math.atan2(rvy, rvx), aim))
    out.deflection_deg = math.degrees(angle_diff(math.atan2(vy, vx), heading))
    out.face_offset_m = -(bx - x) * math.sin(heading) + (by - y) * math.cos(heading)
    out.estimate_heading_error_deg = math.degrees(angle_diff(est_heading, heading))
    out.robot_speed_mps = math.hypot(rvx, rvy)
    out.yaw_rate_rad_s = omega
    ux, uy = (float(v) for v in touch.ball_velocity)
    normal = (rvx - ux) * math.cos(heading) + (rvy - uy) * math.sin(heading)
    gained = (vx - ux) * math.cos(heading) + (vy - uy) * math.sin(heading)
    out.ball_over_robot_speed = gained / normal if normal > 1e-6 else math.nan


def _rounded(row: dict[str, Any]) -> dict[str, Any]:
    return {k: round(v, 4) if isinstance(v, float) else v for k, v in row.items()}


def _pct(values: Sequence[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else math.nan


def _median_of(values: Sequence[float]) -> float | None:
    values = [v for v in values if not math.isnan(v)]
    return round(statistics.median(values), 3) if values else None


def _median_abs(strikes: Sequence[Strike], name: str) -> float:
    values = [abs(getattr(s, name)) for s in strikes if not s.missed]
    return round(statistics.median(values), 4) if values else math.nan


def summary(strikes: Sequence[Strike]) -> dict[str, Any]:
    """The distribution of a group's strikes (see the module docstring)."""
    hit = [s for s in strikes if not s.missed]
    n = len(strikes)
    errors = [abs(s.direction_error_deg) for s in hit]
    ratios = [s.speed_ratio for s in hit]
    late = [s.contact_s - s.planned_contact_s for s in hit if not math.isnan(s.planned_contact_s)]
    clean = [s for s in hit if not s.brushed]  # the strikes themselves: where their error is from
    corner = [s for s in clean if abs(s.face_offset_m) > 0.0375]
    times = [s.contact_s for s in hit]
    ratios_to_plan = [s.contact_s / s.min_time_s for s in hit if s.min_time_s > 0.0]
    return {
        "strikes": n,
        "contact_median_s": round(statistics.median(times), 3) if times else None,
        "contact_p90_s": round(_pct(times, 90), 3) if times else None,
        "over_min_time_median": round(statistics.median(ratios_to_plan), 3)
        if ratios_to_plan
        else None,
        "over_min_time_p90": round(_pct(ratios_to_plan, 90), 3) if ratios_to_plan else None,
        "missed": n - len(hit),
        "brushed": sum(s.brushed for s in hit),
        "direction_error_median_deg": round(statistics.median(errors), 2) if errors else None,
        "direction_error_p90_deg": round(_pct(errors, 90), 2) if errors else None,
        "within_5_deg": round(sum(e <= 5.0 for e in errors) / n, 3) if n else None,
        "within_10_deg": round(sum(e <= 10.0 for e in errors) / n, 3) if n else None,
        "speed_ratio_median": round(statistics.median(ratios), 3) if ratios else None,
        "speed_within_10pct": round(sum(abs(r - 1.0) <= 0.1 for r in ratios) / n, 3) if n else None,
        "contact_late_median_s": round(statistics.median(late), 3) if late else None,
        "contact_late_p90_s": round(_pct([abs(v) for v in late], 90), 3) if late else None,
        "strikes_within_5_deg": round(
            sum(abs(s.direction_error_deg) <= 5.0 for s in clean) / len(clean), 3
        )
        if clean
        else None,
        "sources_median_abs": {
            "heading_error_deg": _median_abs(clean, "heading_error_deg"),
            "velocity_direction_error_deg": _median_abs(clean, "velocity_direction_error_deg"),
            "deflection_deg": _median_abs(clean, "deflection_deg"),
            "face_offset_m": _median_abs(clean, "face_offset_m"),
            "estimate_heading_error_deg": _median_abs(clean, "estimate_heading_error_deg"),
            "yaw_rate_rad_s": _median_abs(clean, "yaw_rate_rad_s"),
            "corner_contacts": len(corner),
            "robot_speed_over_hit_speed": _median_of(
                [s.robot_speed_mps / s.hit_speed_mps for s in clean if s.hit_speed_mps > 0]
            ),
            "ball_over_robot_normal_speed": _median_of([s.ball_over_robot_speed for s in clean]),
        },
        "wall_ms_per_strike": round(1e3 * sum(s.wall_s for s in strikes) / max(n, 1), 1),
    }


def groups(
    n: int, seed: int, visions: Sequence[bool], moving_speeds: Sequence[float], **kw: Any
) -> Iterator[tuple[str, bool, list[Situation]]]:
    """The benchmark's groups: (kind, vision, situations)."""
    for vision in visions:
        config = bench_config(vision)
        yield "rest", vision, situations(n, seed, (0.0,), vision, config, **kw)
        if moving_speeds:
            yield "moving", vision, situations(n, seed + 1, moving_speeds, vision, config, **kw)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench strikes", description=__doc__)
    parser.add_argument("--n", type=int, default=30, help="strikes per group")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--vision", choices=("on", "off", "both"), default="both")
    parser.add_argument("--moving-speeds", type=float, nargs="*", default=list(MOVING_SPEEDS_MPS))
    parser.add_argument("--speed", type=float, default=1.0, help="ball speed asked (m/s)")
    parser.add_argument("--aim-spread-deg", type=float, default=30.0)
    parser.add_argument("--timeout", type=float, default=5.0, help="simulated s per strike")
    parser.add_argument("--details", action="store_true", help="also print every strike")
    parser.add_argument(
        "--approach",
        choices=("planned", "orbit"),
        default="planned",
        help="the planned approach (Striker.planned) or the matches' (orbit first)",
    )
    args = parser.parse_args(argv)
    visions = {"on": (True,), "off": (False,), "both": (True, False)}[args.vision]
    kw = {"aim_spread_deg": args.aim_spread_deg, "speed_mps": args.speed}
    for kind, vision, cases in groups(args.n, args.seed, visions, args.moving_speeds, **kw):
        config = bench_config(vision)
        planned = args.approach == "planned"
        strikes = [run_strike(c, config, args.timeout, planned) for c in cases]
        out: dict[str, Any] = {"benchmark": "strikes", "ball": kind, "vision": vision}
        out["approach"] = args.approach
        out["ball_speeds_mps"] = sorted({round(math.hypot(*c.ball_velocity), 3) for c in cases})
        out["speed_asked_mps"] = args.speed
        out.update(summary(strikes))
        if vision:
            floor = FLOOR_REST_WITHIN_5_DEG if kind == "rest" else FLOOR_MOVING_WITHIN_5_DEG
            out["meets_floors"] = (
                out["contact_median_s"] is not None
                and out["contact_median_s"] <= FLOOR_CONTACT_MEDIAN_S
                and out["contact_p90_s"] <= FLOOR_CONTACT_P90_S
                and out["within_5_deg"] >= floor
                and out["speed_within_10pct"] >= FLOOR_SPEED_WITHIN_10_PCT
                and out["missed"] == 0
            )
        if args.details:
            out["details"] = [_rounded(dataclasses.asdict(s)) for s in strikes]
        print(json.dumps(out))
    return 0
