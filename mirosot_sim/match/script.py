"""The scenario's timeline: script commands, each kind one small class, due at camera ticks.

A script entry of a scenario file is ``{t, robot: ID | ball: true, command: NAME, ...arguments}``
(``docs/scenarios.md``). Each command NAME is a class here whose fields are its arguments (read
strictly by :func:`mirosot_sim.config.build`; ``*_rad`` fields from ``*_deg`` keys):

- a robot's command turns into a strategy command with ``command(vmax_mps)`` (field frame; the
  loop mirrors it for the away team), or None for ``release``;
- a ball's command changes the world with ``apply(world)``.

Field frame, SI units (m, m/s, rad).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, Protocol

from mirosot_sim.config.schema import PLANNER_METHODS, bounded, non_negative
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy import commands

#: Default speeds of script commands that leave them out (m/s). A ``hit`` without ``speed_mps``
#: asks for the planner's ``vmax_mps`` as its ball speed (1.5 m/s with the default config):
#: within what the config's robot can give the ball.
DEFAULT_WAYPOINT_SPEED_MPS = 0.8

Point = tuple[float, float]


class BallWorld(Protocol):
    """What a ball command needs of the world."""

    def snapshot(self) -> Snapshot: ...

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None: ...


class RobotAction:
    """A robot's script command: from its time on, the robot follows ``command()``."""

    __slots__ = ()
    NAME: ClassVar[str]

    def command(self, vmax_mps: float) -> commands.Command | None:
        """The strategy command (field frame); None hands the robot back to its strategy."""
        raise NotImplementedError


class BallAction:
    """A ball's script command, applied to the world once at its time."""

    __slots__ = ()
    NAME: ClassVar[str]

    def apply(self, world: BallWorld) -> None:
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class Wheels(RobotAction):
    """Raw wheel surface speed set-points (m/s)."""

    NAME: ClassVar[str] = "wheels"
    left_mps: float
    right_mps: float

    def command(self, vmax_mps: float) -> commands.Command:
        return commands.WheelSpeeds(self.left_mps, self.right_mps)


@dataclass(frozen=True, slots=True)
class GoTo(RobotAction):
    """Drive to the pose and stop (heading free when not given)."""

    NAME: ClassVar[str] = "go_to"
    x: float
    y: float
    heading_rad: float | None = None
    speed_mps: float | None = non_negative(default=None)

    def command(self, vmax_mps: float) -> commands.Command:
        return commands.GoToPose(self.x, self.y, self.heading_rad, self.speed_mps)


@dataclass(frozen=True, slots=True)
class Plan(RobotAction):
    """Follow a Bezier plan arriving at the pose at ``speed_mps`` (the paper's problem)."""

    NAME: ClassVar[str] = "plan"
    x: float
    y: float
    heading_rad: float
    speed_mps: float = non_negative(default=0.0)
    method: str | None = bounded(choices=PLANNER_METHODS, default=None)

    def command(self, vmax_mps: float) -> commands.Command:
        return commands.PlanTo(self.x, self.y, self.heading_rad, self.speed_mps, self.method)


@dataclass(frozen=True, slots=True)
class Waypoints(RobotAction):
    """Pass the points in turn and stop at the last (at most at the planner's vmax)."""

    NAME: ClassVar[str] = "waypoints"
    points: tuple[Point, ...]
    speed_mps: float = non_negative(default=DEFAULT_WAYPOINT_SPEED_MPS)

    def __post_init__(self) -> None:
        if not self.points:
            raise ValueError("expected a list of points [[x, y], ...]")

    def command(self, vmax_mps: float) -> commands.Command:
        return commands.FollowWaypoints(self.points, min(self.speed_mps, vmax_mps))


@dataclass(frozen=True, slots=True)
class Hit(RobotAction):
    """Strike the (moving) ball towards a direction or a point; ``speed_mps``: the ball's
    (default: the planner's ``vmax_mps``)."""

    NAME: ClassVar[str] = "hit"
    direction_rad: float | None = None
    target: Point | None = None
    speed_mps: float | None = non_negative(default=None)  # None: the planner's vmax

    def __post_init__(self) -> None:
        if (self.direction_rad is None) == (self.target is None):
            raise ValueError("a hit needs direction_deg or target (one of them)")

    def command(self, vmax_mps: float) -> commands.Command:
        speed = vmax_mps if self.speed_mps is None else self.speed_mps
        return commands.HitBall(self.target, self.direction_rad, speed)


@dataclass(frozen=True, slots=True)
class HoldPosition(RobotAction):
    """Stop and stay (the strategy command ``Hold``)."""

    NAME: ClassVar[str] = "hold"

    def command(self, vmax_mps: float) -> commands.Command:
        return commands.Hold()


@dataclass(frozen=True, slots=True)
class Release(RobotAction):
    """Back to the team's strategy."""

    NAME: ClassVar[str] = "release"

    def command(self, vmax_mps: float) -> None:
        return None


@dataclass(frozen=True, slots=True)
class PlaceRobot(RobotAction):
    """Put the robot at rest at (x, y) facing ``heading_rad``; its team (or its last script
    command) keeps driving it from there. Not an order: ``command`` is never asked of it."""

    NAME: ClassVar[str] = "place"
    x: float
    y: float
    heading_rad: float = 0.0

    def command(self, vmax_mps: float) -> None:
        return None


@dataclass(frozen=True, slots=True)
class Kick(BallAction):
    """Set the ball's velocity where it is: ``vx``, ``vy`` or ``speed_mps`` along
    ``direction_rad``."""

    NAME: ClassVar[str] = "kick"
    vx: float | None = None
    vy: float | None = None
    speed_mps: float | None = non_negative(default=None)
    direction_rad: float | None = None

    def __post_init__(self) -> None:
        if self.speed_mps is not None and (self.vx is not None or self.vy is not None):
            raise ValueError("give speed_mps (and direction_deg) or vx/vy, not both")

    @property
    def velocity(self) -> tuple[float, float]:
        """The ball velocity (m/s) the kick sets."""
        if self.speed_mps is not None:
            theta = self.direction_rad or 0.0
            return self.speed_mps * math.cos(theta), self.speed_mps * math.sin(theta)
        return self.vx or 0.0, self.vy or 0.0

    def apply(self, world: BallWorld) -> None:
        x, y = world.snapshot().ball_position
        world.place_ball(float(x), float(y), *self.velocity)


@dataclass(frozen=True, slots=True)
class Place(BallAction):
    """Move the ball to (x, y) with a velocity (m/s)."""

    NAME: ClassVar[str] = "place"
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0

    def apply(self, world: BallWorld) -> None:
        world.place_ball(self.x, self.y, self.vx, self.vy)


#: The commands of a scenario's script by name.
ROBOT_ACTIONS: dict[str, type[RobotAction]] = {
    c.NAME: c for c in (Wheels, GoTo, Plan, Waypoints, Hit, HoldPosition, Release, PlaceRobot)
}
BALL_ACTIONS: dict[str, type[BallAction]] = {c.NAME: c for c in (Kick, Place)}


@dataclass(frozen=True, slots=True)
class ScriptCommand:
    """A command on the timeline: from ``t_s`` on, ``target`` (a robot id or ``ball``) does
    ``action``; ``line``: where the file says so."""

    t_s: float
    target: str
    action: RobotAction | BallAction
    line: int | None = None

    @property
    def command(self) -> str:
        """The command's name in the file."""
        return self.action.NAME


class Timeline:
    """Hands out script commands as simulated time passes them, each once, in order."""

    def __init__(self, script: Sequence[ScriptCommand]) -> None:
        self.script = tuple(sorted(script, key=lambda c: c.t_s))
        self._next = 0

    def add(self, command: ScriptCommand) -> None:
        """Put a command on the timeline (after the others of its time): it is handed out at
        its time, or at the next ``due`` when that time has passed."""
        rest = [*self.script[self._next :], command]
        rest.sort(key=lambda c: c.t_s)  # stable: same-time commands keep their order
        self.script = (*self.script[: self._next], *rest)

    def due(self, t_s: float) -> list[ScriptCommand]:
        """Commands whose time has come (t <= t_s + half a microsecond)."""
        out = []
        while self._next < len(self.script) and self.script[self._next].t_s <= t_s + 5e-7:
            out.append(self.script[self._next])
            self._next += 1
        return out
