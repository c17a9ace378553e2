"""One robot's pilot: carries out its current command each camera tick and returns the robot's
wheel set-points (field frame; m, m/s, rad).

- ``PlanTo``: a Bezier plan (the paper's planner; Section 6's avoidance of the other robots and
  the walls on top) followed by the tracking controller through its v(t), omega(t) and pose
  references, the feed-forward a tick ahead. The plan is kept while it stays good; it is
  re-planned when the target moves beyond a tolerance, the robot strays from the reference, a
  re-check against fresh estimates finds it unsafe, the plan runs out, or the command changes.
  Planning every tick for every robot would be too slow, and needless.
- ``GoToPose``: the pose controller, stopping at the pose.
- ``FollowWaypoints``: a plan to each point in turn, passing through at the cruise speed, with a
  stop at the last.
- ``WheelSpeeds`` / ``Hold``: straight to the wheel loops (a hold brakes within traction).

Tracking commands are shaped to what the friction allows in one tick (a_tMax along, a_rMax
across, the wheels' differential traction in yaw): the controller never asks for a skid. The
pose controller, the tracking controller, the shaping and the wheel limit run in plain floats
(:mod:`mirosot_sim.control.tracking`): for a handful of robots numpy's per-call overhead would
cost more than the arithmetic.
Each kind of command has its executor, with its own state: :class:`PoseExecutor` (``GoToPose``:
backing off a wall), :class:`PlanFollower` (``PlanTo``: the plan, when it was made and for
what), :class:`WaypointExecutor` (``FollowWaypoints``: the point it is on), :class:`StrikeExecutor`
(``PlanTo.strike``: the strike's run-in phases, :class:`mirosot_sim.strike.phases.RunIn`);
``Hold`` and ``WheelSpeeds`` have none.
All of them drive through the robot's :class:`Motion` (what it was last asked for, the start of
the next tick's shaping). Plan wall time is metered here for the match's metrics only: nothing
in the simulation reads it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

from mirosot_sim.config import Config
from mirosot_sim.control.tracking import (
    PoseControl,
    Traction,
    go_to_pose_one,
    limit_change,
    track_one,
    wheels_one,
    within_traction,
)
from mirosot_sim.field import Field
from mirosot_sim.geometry import angle_diff
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.planning import (
    AvoidanceSettings,
    AvoidedPlan,
    Limits,
    Obstacle,
    Plan,
    plan_avoiding,
    plan_path,
)
from mirosot_sim.planning.trajectory import ReferencePoint
from mirosot_sim.strategy.commands import (
    Command,
    FollowWaypoints,
    GoToPose,
    Hold,
    PlanTo,
    WheelSpeeds,
)
from mirosot_sim.strike import Phase, RunIn, facing_a_wall

#: Re-plan when the target moved more than this (m) or turned more than this (rad).
REPLAN_TARGET_M = 0.03
REPLAN_SPEED_MPS = 0.1
#: In the last COMMIT_S (s) of a plan the robot keeps it unless the target jumped this far (m).
COMMIT_S = 0.35
COMMITTED_REPLAN_TARGET_M = 0.08
REPLAN_TARGET_RAD = math.radians(8.0)
#: Re-plan when the robot is further than this from its reference (m).
REPLAN_DEVIATION_M = 0.04
#: Never re-plan more often than this (camera ticks), unless the command changed.
MIN_REPLAN_TICKS = 3
#: After the plan ends the robot keeps going along the target heading at the hit speed for this
#: long (s) before it holds: it is striking the ball.
FOLLOW_THROUGH_S = 0.25
#: Avoidance: candidates at most per re-plan (the search cost), and how often (camera ticks) a
#: kept plan is re-tested against fresh estimates of the other robots.
AVOIDANCE_EVALUATIONS = 12
RECHECK_TICKS = 6
#: Robots this close (m) to the plan's target are not avoided: the target is the ball, and a
#: robot going for the ball contests it rather than waiting for the others to leave.
CONTEST_M = 0.25
#: Feed-forward look-ahead of the tracking references (camera ticks).
LOOKAHEAD_TICKS = 1.0
#: Distance gain of the pose controller (1/s): v = gain * distance before the speed limits.
POSE_DISTANCE_GAIN_1_S = 5.0
#: Share of a hop's straight-line acceleration room that a plan's hit speed may use.
REACHABLE_SHARE = 0.8
#: A robot whose corner is on a wall and which faces into it (``strike.facing_a_wall``: a pose
#: controller pushing it there pins it, it cannot turn either) backs off at this speed (m/s),
#: for WALL_BACK_OFF_TICKS camera ticks.
WALL_BACK_OFF_MPS = 0.2
WALL_BACK_OFF_TICKS = 12
#: A waypoint counts as passed within this distance (m).
WAYPOINT_REACHED_M = 0.05


class RobotScene:
    """Every robot as an obstacle for the others at one tick (field frame; m, m/s), built on
    first use: on most ticks no pilot re-plans or re-checks a plan, and none needs it."""

    def __init__(
        self,
        poses: Sequence[Sequence[float]],
        velocities: Sequence[Sequence[float]],
        radius_m: float,
    ) -> None:
        self._poses, self._velocities, self._radius = poses, velocities, radius_m
        self._all: list[Obstacle] | None = None

    def others(self, index: int) -> list[Obstacle]:
        """Every robot but the one in row ``index``."""
        if self._all is None:
            r = self._radius
            self._all = [
                Obstacle(x, y, vx, vy, r)
                for (x, y, _), (vx, vy, _) in zip(self._poses, self._velocities, strict=True)
            ]
        return self._all[:index] + self._all[index + 1 :]


@dataclass
class PilotStats:
    """Counters for the match metrics."""

    plans: int = 0
    avoided: int = 0  # plans that the avoidance of Section 6 changed
    plan_wall_s: float = 0.0
    tracking_error_sum_m: float = 0.0
    tracking_samples: int = 0


class Motion:
    """What one robot's wheels were last asked for, as body speeds (``last_v`` m/s,
    ``last_omega`` rad/s): the start of the next tick's shaping; and the wheel set-points for
    new body speeds within the wheel limit."""

    def __init__(self, config: Config) -> None:
        self.track_m = config.robot.wheel_track_m
        self.max_wheel_mps = config.robot.max_wheel_speed_mps
        self.traction = Traction.of(config)
        self.last_v = 0.0
        self.last_omega = 0.0
        self.fresh = True  # start the shaping from how the robot really moves

    def start(self, pose: Sequence[float], velocity: Sequence[float]) -> None:
        """After a placement or at the start: the shaping starts from the robot's motion."""
        c, s = math.cos(pose[2]), math.sin(pose[2])
        self.last_v = float(c * velocity[0] + s * velocity[1])
        self.last_omega = float(velocity[2])
        self.fresh = False

    def wheels(self, v: float, omega: float) -> tuple[float, float]:
        """Wheel set-points for body speeds (m/s, rad/s) within the wheel limit; what the robot
        is then asked for is the start of next tick's shaping."""
        left, right, self.last_v, self.last_omega = wheels_one(
            v, omega, self.track_m, self.max_wheel_mps
        )
        return left, right

    def within_traction(self, v: float, omega: float) -> tuple[float, float]:
        """A tracking command shaped to what the wheels' friction allows in one tick from what
        the robot was last asked for (:func:`~mirosot_sim.control.tracking.within_traction`)."""
        return within_traction(v, omega, self.last_v, self.last_omega, self.traction)

    def stop(self) -> tuple[float, float]:
        """Brake within traction (rather than locking the wheels)."""
        if self.last_v == 0.0 and self.last_omega == 0.0:
            # at rest already (a held robot, most ticks): the shaping and the wheel limit would
            # give exact zeros, whatever the limits
            self.last_v = self.last_omega = 0.0
            return 0.0, 0.0
        v, omega = self.within_traction(0.0, 0.0)
        return self.wheels(v, omega)

    def set_wheels(self, left: float, right: float) -> tuple[float, float]:
        """Wheel speeds given as they are (``WheelSpeeds``)."""
        self.last_v, self.last_omega = 0.5 * (left + right), (right - left) / self.track_m
        return left, right


class PoseExecutor:
    """``GoToPose``: the pose controller, within its acceleration limits; a robot with a corner
    on a wall and its front into it backs off for a moment (``backing``: ticks left)."""

    def __init__(self, config: Config, field: Field, motion: Motion) -> None:
        self.field, self.motion = field, motion
        self.control = PoseControl(
            max_speed_mps=config.planner.vmax_mps,
            max_accel_mps2=config.planner.at_max_mps2,
            distance_gain_1_s=POSE_DISTANCE_GAIN_1_S,
        )
        dt = 1.0 / config.physics.camera_rate_hz
        # the pose controller's acceleration limits, per tick (m/s, rad/s)
        self.dv = self.control.max_accel_mps2 * dt
        self.dw = self.control.max_angular_accel_rad_s2 * dt
        self.half_diagonal = config.robot.size_m * math.sqrt(2.0) / 2.0
        self.backing = 0

    def drive(self, pose: Sequence[float], cmd: GoToPose) -> tuple[float, float]:
        """The pose controller towards ``cmd``, within its acceleration limits."""
        control = self.control
        theta = cmd.theta
        if theta is None:  # heading free: straight at the point, forwards or backwards
            theta = math.atan2(cmd.y - pose[1], cmd.x - pose[0])
            if control.allow_reverse and abs(angle_diff(theta, pose[2])) > 0.5 * math.pi:
                # backing up to it: the back faces it and the goal heading is the front's (the
                # pose controller turns it round for a reversal), or it would swing the robot
                # half a turn on the way
                theta += math.pi
        speed = control.max_speed_mps if cmd.speed_mps is None else cmd.speed_mps
        v, omega = go_to_pose_one(pose, (cmd.x, cmd.y, theta), control, speed)
        if v > 0.0 and self.into_wall(pose):
            self.backing = WALL_BACK_OFF_TICKS
        if self.backing > 0:
            # a corner on the wall and the front into it: it can neither drive on nor turn
            # (the corner would go into the wall), so it backs off for a moment, turning
            # towards the pose's heading as it goes (the pose controller would drive it back in)
            self.backing -= 1
            v = -WALL_BACK_OFF_MPS
            turn = control.turn_gain_1_s * angle_diff(theta, pose[2])
            cap = control.max_omega_rad_s
            omega = min(max(turn, -cap), cap)
        motion = self.motion
        v = limit_change(v, motion.last_v, self.dv)
        omega = limit_change(omega, motion.last_omega, self.dw)
        return motion.wheels(v, omega)

    def into_wall(self, pose: Sequence[float]) -> bool:
        """Whether the robot at ``pose`` may have a corner on a wall, faces into it and can back
        away from it (:func:`~mirosot_sim.strike.approach.facing_a_wall`)."""
        return facing_a_wall(self.field, pose[0], pose[1], pose[2], self.half_diagonal, True)


class PlanFollower:
    """``PlanTo``: a Bezier plan (with the avoidance of Section 6) tracked through its
    references, kept while it stays good and re-planned when it does not.

    State: ``plan`` (what the robot follows), ``avoided`` (the avoidance's answer, for
    re-checks), ``walls`` (the boundary it was checked against), ``target`` (the command it was
    planned for), ``t0`` (when, s), ``last_plan_tick`` and ``ref`` (the reference now, when
    already sampled this tick).
    """

    def __init__(
        self,
        config: Config,
        field: Field,
        stats: PilotStats,
        motion: Motion,
        pose: PoseExecutor,
    ) -> None:
        self.config, self.field, self.stats = config, field, stats
        self.motion, self.pose = motion, pose
        self.limits = Limits.from_config(config.planner)
        self.gains = config.control
        self.lookahead_s = LOOKAHEAD_TICKS * (1.0 / config.physics.camera_rate_hz)
        self.avoidance = (
            AvoidanceSettings.from_config(config) if config.planner.avoid_obstacles else None
        )
        self.plan: Plan | AvoidedPlan | None = None
        self.avoided: AvoidedPlan | None = None
        self.walls: Field | None = None
        self.target: PlanTo | None = None
        self.t0 = 0.0
        self.last_plan_tick = -(10**9)
        self.ref: ReferencePoint | None = None

    def reset(self) -> None:
        """Forget the plan (a placement, or a command of another kind)."""
        self.plan = self.avoided = None

    def track(
        self,
        pose: Sequence[float],
        reference: tuple[float, float, float],
        v_ref: float,
        omega_ref: float,
    ) -> tuple[float, float]:
        """The tracking controller onto ``reference`` with feed-forward speeds, within traction."""
        v, omega = track_one(reference, v_ref, omega_ref, pose, self.gains)
        motion = self.motion
        v, omega = motion.within_traction(v, omega)
        return motion.wheels(v, omega)

    def drive(
        self,
        tick: int,
        t_s: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        cmd: PlanTo,
        scene: RobotScene,
        row: int,
    ) -> tuple[float, float]:
        """Follow (or make) the plan to ``cmd`` at camera tick ``tick``."""
        self.ref = None
        if self.needs_plan(tick, t_s, pose, cmd, scene, row):
            self.replan(tick, t_s, pose, velocity, cmd, scene, row)
            self.ref = None
        plan = self.plan
        assert plan is not None
        tau = t_s - self.t0
        duration = plan.duration
        if tau > duration + FOLLOW_THROUGH_S:
            if cmd.speed_mps == 0:
                return self.pose.drive(pose, GoToPose(cmd.x, cmd.y, cmd.theta))
            return self.motion.stop()
        if tau > duration:  # follow through along the hit direction
            ref = plan.sample(duration)
            dt = tau - duration
            rx = ref.x + ref.v * dt * math.cos(ref.theta)
            ry = ref.y + ref.v * dt * math.sin(ref.theta)
            return self.track(pose, (rx, ry, ref.theta), ref.v, 0.0)
        ref = self.ref or plan.sample(tau)  # sampled by needs_plan when it kept the plan
        # feed-forward a tick ahead: the set-point holds for a whole tick and the wheels take a
        # moment to get there
        ff = plan.sample(min(tau + self.lookahead_s, duration))
        self.stats.tracking_error_sum_m += math.hypot(ref.x - pose[0], ref.y - pose[1])
        self.stats.tracking_samples += 1
        return self.track(pose, (ref.x, ref.y, ref.theta), ff.v, ff.omega)

    def needs_plan(
        self,
        tick: int,
        t_s: float,
        pose: Sequence[float],
        cmd: PlanTo,
        scene: RobotScene,
        row: int,
    ) -> bool:
        plan, old = self.plan, self.target
        if plan is None or old is None:
            return True
        if tick - self.last_plan_tick < MIN_REPLAN_TICKS:
            return False
        tau = t_s - self.t0
        # close to the hit, commit: a fresh plan from here could only arrive slower
        committed = plan.duration - tau < COMMIT_S
        moved = math.hypot(cmd.x - old.x, cmd.y - old.y)
        if moved > (COMMITTED_REPLAN_TARGET_M if committed else REPLAN_TARGET_M) or (
            not committed
            and (
                abs(angle_diff(cmd.theta, old.theta)) > REPLAN_TARGET_RAD
                or abs(cmd.speed_mps - old.speed_mps) > REPLAN_SPEED_MPS
            )
        ):
            return True
        if tau >= plan.duration:
            # following through; once that is over the same command means the hit did not
            # happen (the ball is still there): try again from where the robot is
            return tau > plan.duration + FOLLOW_THROUGH_S
        ref = self.ref = plan.sample(tau)
        if math.hypot(ref.x - pose[0], ref.y - pose[1]) > REPLAN_DEVIATION_M:
            return True
        if self.avoided is not None and (tick - self.last_plan_tick) % RECHECK_TICKS == 0:
            # keep a plan whose rest is still safe against the fresh estimates
            obstacles = scene.others(row)
            return bool(obstacles) and not self.avoided.recheck(tau, obstacles, self.walls).safe
        return False

    def replan(
        self,
        tick: int,
        t_s: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        cmd: PlanTo,
        scene: RobotScene,
        row: int,
    ) -> None:
        limits = self.limits
        heading = float(pose[2])
        v0 = max(0.0, math.cos(heading) * velocity[0] + math.sin(heading) * velocity[1])
        v0 = min(v0, limits.vmax)
        method = cmd.method or self.config.planner.method
        start_pose = (float(pose[0]), float(pose[1]), heading)
        target = (cmd.x, cmd.y, cmd.theta)
        # a hit speed the robot could not reach even on a straight run would only make the
        # planner loop (Eq. 13: a large end radius in a short hop): ask for what is reachable
        hop = math.hypot(cmd.x - start_pose[0], cmd.y - start_pose[1])
        reachable = math.sqrt(v0 * v0 + 2.0 * limits.at_max * REACHABLE_SHARE * hop)
        vs = min(cmd.speed_mps, limits.vmax, reachable)
        previous = self.plan.plan if isinstance(self.plan, AvoidedPlan) else self.plan
        warm = previous if previous is not None and previous.method == method else None
        clock = time.perf_counter()
        plan = self.path(start_pose, v0, target, vs, method, warm)
        if method != "paper" and not self.inside(plan):
            # a minimum-time shape that swings out of the field: the paper's compact
            # polygon instead, when that one stays inside
            compact = self.path(start_pose, v0, target, vs, "paper", None)
            if self.inside(compact):
                plan = compact
        self.avoided = None
        if self.avoidance is not None:  # Section 6: the other robots and the boundary
            # the boundary margin r_m only where the target itself keeps it: a ball by the wall
            # must be struck there, and no stop-and-turn can change that
            r_m = self.avoidance.robot_radius_m + self.avoidance.safety_factor_m  # Eq. (21a)
            walls = self.field if self.field.clear_of_walls(cmd.x, cmd.y, r_m) else None
            self.walls = walls
            avoided = plan_avoiding(
                start_pose,
                v0,
                target,
                vs,
                limits,
                [o for o in scene.others(row) if math.hypot(o.x - cmd.x, o.y - cmd.y) > CONTEST_M],
                walls,
                method=plan.method,
                settings=self.avoidance,
                samples=self.config.planner.match_samples,
                max_evaluations=AVOIDANCE_EVALUATIONS,
                first=plan,
            )
            self.avoided = avoided
            if avoided.scheme != "none":
                self.stats.avoided += 1
                self.plan = avoided
            else:  # nothing in the way: follow the plan itself (its fast sampling)
                self.plan = plan
        else:
            self.plan = plan
        self.stats.plan_wall_s += time.perf_counter() - clock
        self.target = cmd
        self.t0 = t_s
        self.last_plan_tick = tick

    def path(
        self,
        start: tuple[float, float, float],
        v0: float,
        target: tuple[float, float, float],
        vs: float,
        method: str,
        warm: Plan | None,
    ) -> Plan:
        self.stats.plans += 1
        return plan_path(
            start,
            v0,
            target,
            vs,
            self.limits,
            method=method,
            samples=self.config.planner.match_samples,
            warm_start=warm,
        )

    def inside(self, plan: Plan) -> bool:
        """Whether the whole path keeps the robot's centre half a robot inside the walls."""
        margin = 0.5 * self.config.robot.size_m
        return bool(self.field.signed_distance(plan.points[::4]).min() >= margin)


class WaypointExecutor:
    """``FollowWaypoints``: a plan to each point in turn, passing through at the cruise speed,
    the pose controller to the last (``index``: the point it is on)."""

    def __init__(self, follower: PlanFollower, pose: PoseExecutor) -> None:
        self.follower, self.pose = follower, pose
        self.index = 0

    def drive(
        self,
        tick: int,
        t_s: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        cmd: FollowWaypoints,
        scene: RobotScene,
        row: int,
    ) -> tuple[float, float]:
        points = cmd.points
        while (
            self.index < len(points) - 1
            and math.hypot(points[self.index][0] - pose[0], points[self.index][1] - pose[1])
            < WAYPOINT_REACHED_M
        ):
            self.index += 1
        x, y = points[self.index]
        if self.index == len(points) - 1:
            return self.pose.drive(pose, GoToPose(x, y, None, cmd.speed_mps))
        nx, ny = points[self.index + 1]
        heading = math.atan2(ny - y, nx - x)
        return self.follower.drive(
            tick, t_s, pose, velocity, PlanTo(x, y, heading, cmd.speed_mps), scene, row
        )


class StrikeExecutor:
    """``PlanTo.strike``: the strike's :class:`~mirosot_sim.strike.phases.RunIn` carried out:
    a plan to the run-in point (``PLAN``) or to the contact point (``DIRECT``), straight along
    the line of the hit at the hit speed through the contact point (``RUN_IN``), then a stop
    (``PAST``). State: ``run_in`` (the phases)."""

    def __init__(self, follower: PlanFollower, motion: Motion) -> None:
        self.follower, self.motion = follower, motion
        self.run_in = RunIn()

    def clear(self) -> None:
        """No strike under way (the robot follows a plain plan)."""
        self.run_in.clear()

    def drive(
        self,
        tick: int,
        t_s: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        cmd: PlanTo,
        scene: RobotScene,
        row: int,
    ) -> tuple[float, float]:
        run_in = self.run_in
        phase = run_in.step(pose, cmd.x, cmd.y, cmd.theta, cmd.speed_mps, cmd.planned)
        follower = self.follower
        if phase is Phase.DIRECT:
            return follower.drive(tick, t_s, pose, velocity, replace(cmd, strike=False), scene, row)
        if phase is Phase.PLAN:
            x, y = run_in.target
            to = PlanTo(x, y, cmd.theta, cmd.speed_mps, method=cmd.method)
            return follower.drive(tick, t_s, pose, velocity, to, scene, row)
        follower.ref = None
        motion = self.motion
        if phase is Phase.PAST:
            return motion.stop()
        v, omega = motion.within_traction(*run_in.command)
        return motion.wheels(v, omega)


class Pilot:
    """Executes one robot's commands: each tick, its command's executor."""

    def __init__(self, robot_id: str, config: Config, stats: PilotStats, field: Field) -> None:
        self.robot_id = robot_id
        self.config = config
        self.field = field
        self.stats = stats
        self.command: Command = Hold()
        self.tick = 0
        self.motion = Motion(config)
        self.pose = PoseExecutor(config, field, self.motion)
        self.follower = PlanFollower(config, field, stats, self.motion, self.pose)
        self.waypoints = WaypointExecutor(self.follower, self.pose)
        self.strike = StrikeExecutor(self.follower, self.motion)

    # --- what other parts read ---------------------------------------------------------------
    @property
    def plan(self) -> Plan | AvoidedPlan | None:
        """The plan the robot follows (None: none)."""
        return self.follower.plan

    @plan.setter
    def plan(self, plan: Plan | AvoidedPlan | None) -> None:
        self.follower.plan = plan

    @property
    def plan_t0(self) -> float:
        """When the plan followed was made (s)."""
        return self.follower.t0

    @property
    def waypoint(self) -> int:
        """The waypoint a ``FollowWaypoints`` command is on."""
        return self.waypoints.index

    @waypoint.setter
    def waypoint(self, index: int) -> None:
        self.waypoints.index = index

    @property
    def last_v(self) -> float:
        """The forward speed the robot was last asked for (m/s)."""
        return self.motion.last_v

    @property
    def last_omega(self) -> float:
        """The turn rate the robot was last asked for (rad/s)."""
        return self.motion.last_omega

    @property
    def on_run_in(self) -> bool:
        """Whether the robot is on a strike's final approach, straight along the line of the hit."""
        return self.strike.run_in.running

    def within_traction(self, v: float, omega: float) -> tuple[float, float]:
        """A tracking command shaped to what the wheels' friction allows in one tick."""
        return self.motion.within_traction(v, omega)

    def overlay(self) -> PathOverlay | None:
        """The plan being followed, for observers to draw (None when not following one)."""
        plan = self.follower.plan
        if plan is None or not isinstance(self.command, PlanTo | FollowWaypoints):
            return None
        if isinstance(plan, AvoidedPlan) and plan.scheme != "none":
            return PathOverlay(self.robot_id, plan.points, tuple(plan.polygons), plan.margins)
        return PathOverlay(self.robot_id, plan.points, (plan.control_points,))

    # --- orders ------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget plans (after the referee placed the robots)."""
        follower = self.follower
        follower.reset()
        follower.target = None
        self.motion.fresh = True

    def set_command(self, command: Command) -> None:
        """The robot's new order. Another kind of order drops the plan; an order of the same
        kind keeps it (the pilot re-plans when its target moves), with no field-by-field
        comparison, except waypoints, which start from the first unless the order is equal."""
        if command.__class__ is not self.command.__class__:
            self.follower.reset()
            if isinstance(command, FollowWaypoints):
                self.waypoints.index = 0
        elif isinstance(command, FollowWaypoints) and command != self.command:
            self.waypoints.index = 0
        self.command = command

    # --- per tick ---------------------------------------------------------------------------
    def drive(
        self,
        t_s: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        scene: RobotScene,
        row: int,
    ) -> tuple[float, float]:
        """This tick's (left, right) wheel set-points (m/s) for the robot estimated at ``pose``
        (x, y, theta) moving at ``velocity`` (vx, vy, omega), field frame. ``scene``: every robot
        as estimated this tick, this one in row ``row``; the others are its obstacles, read only
        when the pilot plans or re-checks a plan against them."""
        self.tick = tick = self.tick + 1
        motion = self.motion
        if motion.fresh:
            motion.start(pose, velocity)
        cmd = self.command
        if isinstance(cmd, Hold):
            return motion.stop()
        if isinstance(cmd, WheelSpeeds):
            return motion.set_wheels(cmd.left_mps, cmd.right_mps)
        if isinstance(cmd, GoToPose):
            return self.pose.drive(pose, cmd)
        if isinstance(cmd, FollowWaypoints):
            return self.waypoints.drive(tick, t_s, pose, velocity, cmd, scene, row)
        assert isinstance(cmd, PlanTo)
        if cmd.strike:
            return self.strike.drive(tick, t_s, pose, velocity, cmd, scene, row)
        self.strike.clear()
        return self.follower.drive(tick, t_s, pose, velocity, cmd, scene, row)
