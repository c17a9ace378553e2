"""Commands a strategy gives its robots each camera tick (team-relative frame, SI units).

A team's strategy sees the field from its own side: its own goal at -x, the goal it attacks at +x.
The match loop turns these commands into field-frame motion (mirroring them for the away team)
and a :class:`~mirosot_sim.match.pilot.Pilot` per robot executes them: plans, tracks, drives.

Every command that enters a match (a strategy's ``decide``, ``Match.step``, a scenario's script)
is checked first by :func:`command_problem`: the type, finiteness and range of each field
against the :class:`CommandLimits` of the match's config, a few float comparisons per command.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from mirosot_sim.config.schema import PLANNER_METHODS
from mirosot_sim.errors import quote
from mirosot_sim.records import record_maker

if TYPE_CHECKING:
    from mirosot_sim.config import Config


@dataclass(frozen=True, slots=True)
class Hold:
    """Stop: both wheel set-points zero."""


@dataclass(frozen=True, slots=True)
class WheelSpeeds:
    """Raw wheel surface speed set-points (m/s), left and right."""

    left_mps: float
    right_mps: float


@dataclass(frozen=True, slots=True)
class GoToPose:
    """Drive to (x, y) and stop there, facing ``theta`` (rad) if given."""

    x: float
    y: float
    theta: float | None = None
    speed_mps: float | None = None  # cruising speed limit; None: the planner's vmax


@dataclass(frozen=True, slots=True)
class PlanTo:
    """Follow a Bezier plan that reaches (x, y) heading ``theta`` at ``speed_mps`` (the hit).

    This is the paper's problem: S = (x, y), theta2 = ``theta``, vs = ``speed_mps``.
    ``strike``: (x, y) is where the robot's centre meets the ball; the pilot's plan ends on a
    straight run-in along ``theta`` at ``speed_mps`` through it (its final approach).
    ``planned``: a strike by the planned approach (``strike.approach.hit_pose``'s): its run-in is
    ``strike.approach.PLANNED_RUN_IN_M`` long and entered only from behind the contact point.
    """

    x: float
    y: float
    theta: float
    speed_mps: float
    method: str | None = None  # paper | min-time | fast; None: the config's planner.method
    strike: bool = False
    planned: bool = False


@dataclass(frozen=True, slots=True)
class FollowWaypoints:
    """Pass through the points in turn at ``speed_mps`` and stop at the last one."""

    points: tuple[tuple[float, float], ...]
    speed_mps: float = 0.8


@dataclass(frozen=True, slots=True)
class HitBall:
    """Strike the (moving) ball towards ``target`` or along ``direction`` (rad), one of them,
    so that it leaves at ``ball_speed_mps``; re-aimed every tick at the intercept point."""

    target: tuple[float, float] | None = None
    direction: float | None = None
    ball_speed_mps: float = 1.5

    def __post_init__(self) -> None:
        if (self.target is None) == (self.direction is None):
            raise ValueError("a HitBall needs a target or a direction (one of them)")


Command = Hold | WheelSpeeds | GoToPose | PlanTo | FollowWaypoints | HitBall
#: The command classes themselves: a class test cheaper than ``isinstance(x, Command)``.
COMMAND_TYPES = frozenset((Hold, WheelSpeeds, GoToPose, PlanTo, FollowWaypoints, HitBall))


#: ``GoToPose(...)`` and ``PlanTo(...)`` with every field given, without their frozen ``__init__``
#: (the away team's commands are mirrored at every tick; a mirrored command needs no check).
_new_go_to = record_maker(GoToPose)
_new_plan_to = record_maker(PlanTo)


def mirrored(command: Command) -> Command:
    """The same command seen from the other end of the field (rotation by pi about the centre)."""
    if command.__class__ is WheelSpeeds or command.__class__ is Hold:
        return command  # the usual commands of a tick do not depend on the frame
    if isinstance(command, GoToPose):
        theta = None if command.theta is None else command.theta + math.pi
        go_to = _new_go_to if command.__class__ is GoToPose else GoToPose
        return go_to(-command.x, -command.y, theta, command.speed_mps)
    if isinstance(command, PlanTo):
        plan_to = _new_plan_to if command.__class__ is PlanTo else PlanTo
        return plan_to(
            -command.x,
            -command.y,
            command.theta + math.pi,
            command.speed_mps,
            command.method,
            command.strike,
            command.planned,
        )
    if isinstance(command, FollowWaypoints):
        return FollowWaypoints(tuple((-x, -y) for x, y in command.points), command.speed_mps)
    if isinstance(command, HitBall):
        target = None if command.target is None else (-command.target[0], -command.target[1])
        direction = None if command.direction is None else command.direction + math.pi
        return HitBall(target, direction, command.ball_speed_mps)
    return command  # Hold and WheelSpeeds do not depend on the frame


# --- checks ------------------------------------------------------------------------------------
class CommandLimits(NamedTuple):
    """The ranges of command fields on one field with one kind of robot (m, m/s)."""

    reach_m: float  # |x| and |y| of a target: within the field's length of its centre
    wheel_mps: float  # |a wheel speed set-point|: the robot's maximum wheel speed
    speed_mps: float  # a robot's cruising or arrival speed: its maximum wheel speed
    ball_speed_mps: float  # a hit's ball speed: what a robot at full speed can give the ball

    @classmethod
    def of(cls, config: Config) -> CommandLimits:
        """The limits of ``config``: a robot at its maximum wheel speed v gives a ball at rest
        at most (1 + e) v <= 2 v (restitution e <= 1)."""
        wheel = config.robot.max_wheel_speed_mps
        return cls(config.field.length_m, wheel, wheel, 2.0 * wheel)


_COMMANDS = "Hold, WheelSpeeds, GoToPose, PlanTo, FollowWaypoints, HitBall"


def _number(what: str, value: object, lo: float, hi: float, unit: str = "") -> str | None:
    """None when ``value`` is a real number in [lo, hi] (a NaN fails the comparison), else the
    problem."""
    if value.__class__ is float or value.__class__ is int:
        if lo <= value <= hi:
            return None
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        return f"{what} must be a number, got {type(value).__name__} {quote(value)}"
    elif lo <= float(value) <= hi:
        return None
    return f"{what} must be a finite number within [{lo:g}, {hi:g}]{unit}, got {quote(value)}"


def _point(what: str, value: object, reach: float) -> str | None:
    if value.__class__ is not tuple and (not isinstance(value, Sequence) or isinstance(value, str)):
        return f"{what} must be a point (x, y), got {quote(value)}"
    if len(value) != 2:
        return f"{what} must be a point (x, y), got {quote(value)}"
    return _number(f"{what}[0]", value[0], -reach, reach, " m") or _number(
        f"{what}[1]", value[1], -reach, reach, " m"
    )


def _angle(what: str, value: object) -> str | None:
    """None when ``value`` is a finite real number (rad), else the problem."""
    if value.__class__ is float or value.__class__ is int:
        if -math.inf < value < math.inf:
            return None
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        return f"{what} must be a number, got {type(value).__name__} {quote(value)}"
    elif math.isfinite(value):
        return None
    return f"{what} must be a finite number, got {quote(value)}"


def _check_hold(cmd: Hold, lim: CommandLimits) -> str | None:
    return None


def _in(value: object, lo: float, hi: float) -> bool:
    """The checks' fast path: ``value`` is a float in [lo, hi] (a NaN fails the comparison).
    Anything else goes to the full check, which also says what is wrong."""
    return value.__class__ is float and lo <= value <= hi


def _finite(value: object) -> bool:
    """The angle checks' fast path: ``value`` is a finite float."""
    return value.__class__ is float and -math.inf < value < math.inf


def _check_wheels(cmd: WheelSpeeds, lim: CommandLimits) -> str | None:
    w = lim.wheel_mps
    if _in(cmd.left_mps, -w, w) and _in(cmd.right_mps, -w, w):
        return None
    return _number("WheelSpeeds.left_mps", cmd.left_mps, -w, w, " m/s") or _number(
        "WheelSpeeds.right_mps", cmd.right_mps, -w, w, " m/s"
    )


def _check_go_to(cmd: GoToPose, lim: CommandLimits) -> str | None:
    r = lim.reach_m
    theta, speed = cmd.theta, cmd.speed_mps
    if (
        _in(cmd.x, -r, r)
        and _in(cmd.y, -r, r)
        and (theta is None or _finite(theta))
        and (speed is None or _in(speed, 0.0, lim.speed_mps))
    ):
        return None
    return (
        _number("GoToPose.x", cmd.x, -r, r, " m")
        or _number("GoToPose.y", cmd.y, -r, r, " m")
        or (None if cmd.theta is None else _angle("GoToPose.theta", cmd.theta))
        or (
            None
            if cmd.speed_mps is None
            else _number("GoToPose.speed_mps", cmd.speed_mps, 0.0, lim.speed_mps, " m/s")
        )
    )


def _check_plan(cmd: PlanTo, lim: CommandLimits) -> str | None:
    r = lim.reach_m
    if (
        _in(cmd.x, -r, r)
        and _in(cmd.y, -r, r)
        and _finite(cmd.theta)
        and _in(cmd.speed_mps, 0.0, lim.speed_mps)
        and cmd.method is None
    ):
        return None
    problem = (
        _number("PlanTo.x", cmd.x, -r, r, " m")
        or _number("PlanTo.y", cmd.y, -r, r, " m")
        or _angle("PlanTo.theta", cmd.theta)
        or _number("PlanTo.speed_mps", cmd.speed_mps, 0.0, lim.speed_mps, " m/s")
    )
    if problem is None and cmd.method is not None and cmd.method not in PLANNER_METHODS:
        problem = (
            f"PlanTo.method must be one of {', '.join(PLANNER_METHODS)}, got {quote(cmd.method)}"
        )
    return problem


def _check_waypoints(cmd: FollowWaypoints, lim: CommandLimits) -> str | None:
    points = cmd.points
    if (
        points.__class__ is not tuple
        and (not isinstance(points, Sequence) or isinstance(points, str))
    ) or not points:
        return f"FollowWaypoints.points must be a non-empty sequence of (x, y), got {quote(points)}"
    for i, p in enumerate(points):
        problem = _point(f"FollowWaypoints.points[{i}]", p, lim.reach_m)
        if problem:
            return problem
    return _number("FollowWaypoints.speed_mps", cmd.speed_mps, 0.0, lim.speed_mps, " m/s")


def _check_hit(cmd: HitBall, lim: CommandLimits) -> str | None:
    target, direction, r = cmd.target, cmd.direction, lim.reach_m
    if (target is None) == (direction is None):
        return "HitBall needs a target or a direction (one of them)"
    if _in(cmd.ball_speed_mps, 0.0, lim.ball_speed_mps) and (
        _finite(direction)
        if target is None
        else target.__class__ is tuple
        and len(target) == 2
        and _in(target[0], -r, r)
        and _in(target[1], -r, r)
    ):
        return None
    return (
        (None if cmd.target is None else _point("HitBall.target", cmd.target, lim.reach_m))
        or (None if cmd.direction is None else _angle("HitBall.direction", cmd.direction))
        or _number("HitBall.ball_speed_mps", cmd.ball_speed_mps, 0.0, lim.ball_speed_mps, " m/s")
    )


_CHECKS: dict[type, Callable[[object, CommandLimits], str | None]] = {
    Hold: _check_hold,  # type: ignore[dict-item]
    WheelSpeeds: _check_wheels,  # type: ignore[dict-item]
    GoToPose: _check_go_to,  # type: ignore[dict-item]
    PlanTo: _check_plan,  # type: ignore[dict-item]
    FollowWaypoints: _check_waypoints,  # type: ignore[dict-item]
    HitBall: _check_hit,  # type: ignore[dict-item]
}


def command_problem(command: object, limits: CommandLimits) -> str | None:
    """None when ``command`` is a command whose every field has a type, a finite value and a
    range the pilot can execute within ``limits``; else what is wrong, as one phrase naming the
    field and the bad value."""
    check = _CHECKS.get(command.__class__)
    if check is None:
        kind = next((k for k in _CHECKS if isinstance(command, k)), None)
        if kind is None:
            return (
                f"{type(command).__name__} {quote(command)} is not a command "
                f"(one of {_COMMANDS} from mirosot_sim.strategy.commands)"
            )
        check = _CHECKS[kind]
    return check(command, limits)
