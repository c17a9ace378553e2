"""Action selection (paper Section 2): the ball speeds of the default team's hits, the shot's aim
at the open part of the goal, the clearance's, whether a line is clear; and :class:`Striker`,
the one way a team's hits are carried out (team-relative frame, own goal at -x; metres, m/s,
radians).

The hit itself (the collision model, the approach round the ball, the meeting point of a
moving ball, the strike's phases) is :mod:`mirosot_sim.strike`'s: ``Striker`` turns its poses
into commands (the contact pose into ``PlanTo.strike``, a detour into ``GoToPose``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import GoToPose, HitBall, PlanTo
from mirosot_sim.strike import Contact, Detour, Strike, hit_pose
from mirosot_sim.strike.model import ball_velocity_at

#: Ball speeds wanted for each action (m/s).
SHOT_SPEED_MPS = 2.0
PASS_SPEED_MPS = 1.1
CLEAR_SPEED_MPS = 1.8
DRIBBLE_SPEED_MPS = 0.6


@dataclass(frozen=True, slots=True)
class Action:
    """What the robot at the ball does: a named hit (``PlanTo``) and why."""

    name: str  # shoot | pass | clear | dribble | block
    command: PlanTo
    aim: tuple[float, float]


def line_is_clear(
    a: tuple[float, float], b: tuple[float, float], others: Iterable[RobotView], width: float
) -> bool:
    """Whether no robot's centre lies within ``width`` of the segment a-b."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    width2 = width * width
    for r in others:
        rx, ry = r.x - ax, r.y - ay
        t = 0.0 if length2 == 0 else (rx * dx + ry * dy) / length2
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        ex, ey = t * dx - rx, t * dy - ry
        if ex * ex + ey * ey < width2:
            return False
    return True


def shot_aim(
    view: TeamView, ball: tuple[float, float], shooter: str, last_y: float | None = None
) -> tuple[tuple[float, float], bool]:
    """The open part of the opponents' goal (away from their keeper) and whether the line to it
    is clear of every robot but the shooter.

    ``last_y``: the y of the shooter's last aim. Between two sides about as open (a keeper in
    the middle, as at a penalty kick, whose y vision noise flips from tick to tick) the last
    side wins: an aim's distance from it costs up to :data:`AIM_KEEP_M` of gap, so the choice
    holds instead of flipping sides every tick (and a carried ball going straight at him)."""
    hl = view.field.half_length
    ball_d = view.config.ball.diameter_m
    gw = view.field.goal_half_width - ball_d
    keeper_y, nearest = None, math.inf  # their robot nearest the goal's centre
    for r in view.opponents:
        d = (hl - r.x) ** 2 + r.y * r.y
        if d < nearest:
            keeper_y, nearest = r.y, d
    width = view.config.robot.size_m / 2.0 + ball_d / 2.0
    aim_x = hl + 0.02
    blockers = [r for robots in (view.opponents, view.own) for r in robots if r.id != shooter]

    best, best_score, best_clear = (aim_x, -0.6 * gw), -math.inf, False
    for aim_y in (-0.6 * gw, 0.0, 0.6 * gw):  # a clear line first, then the widest gap to
        gap = abs(aim_y - keeper_y) if keeper_y is not None else 1.0  # their keeper
        if last_y is not None:
            gap -= AIM_KEEP_M * min(abs(aim_y - last_y) / gw, 1.0)
        if 1.0 + gap <= best_score:
            continue  # it would not win even with a clear line: no need to look
        clear = line_is_clear(ball, (aim_x, aim_y), blockers, width)
        score = (1.0 if clear else 0.0) + gap
        if score > best_score:
            best, best_score, best_clear = (aim_x, aim_y), score, clear
    return best, best_clear


#: How much of a gap to their keeper (m) keeping the last aim's side is worth (shot_aim).
AIM_KEEP_M = 0.03


def clear_aim(view: TeamView, ball: tuple[float, float]) -> tuple[float, float]:
    """Away from the own goal, towards the wing the ball is on."""
    side = 1.0 if ball[1] >= 0.0 else -1.0
    return (ball[0] + 0.6, side * (view.field.half_width - 0.1))


def command_of(pose: Contact | Detour) -> PlanTo | GoToPose:
    """The command that drives to a strike's pose: the contact pose is ``PlanTo.strike``
    (the pilot's run-in, :class:`~mirosot_sim.strike.phases.RunIn`), a detour ``GoToPose``."""
    if pose.__class__ is Contact:
        x, y, theta, speed, planned = pose
        return PlanTo(x, y, theta, speed, strike=True, planned=planned)
    return GoToPose(pose.x, pose.y, pose.theta, pose.speed_mps)


def hit_command(
    ball: tuple[float, float],
    aim: tuple[float, float],
    ball_speed: float,
    config: Config,
    field: Field | None = None,
    robot: RobotView | None = None,
    striking: bool = False,
    ball_velocity: tuple[float, float] = (0.0, 0.0),
    planned: bool = False,
) -> PlanTo | GoToPose:
    """The command of :func:`~mirosot_sim.strike.approach.hit_pose` (same arguments): a strike
    met at ``ball``, sent towards ``aim`` at ``ball_speed``, from where ``robot`` is."""
    pose = hit_pose(ball, aim, ball_speed, config, field, robot, striking, ball_velocity, planned)
    return command_of(pose)


class Striker:
    """One robot's hits, tick after tick: a :class:`~mirosot_sim.strike.phases.Strike` (its
    phases, hysteresis and meeting point) read from the team's view, its poses as commands.

    The one way hits are carried out: the built-in team's own hits and a ``HitBall`` command
    (a script's or a strategy's, which the match loop resolves) alike.
    """

    __slots__ = ("_command", "_pose", "strike")

    def __init__(self) -> None:
        self.strike = Strike()
        self._pose: Contact | Detour | None = None  # the last pose, and its command
        self._command: PlanTo | GoToPose | None = None

    @property
    def striking(self) -> bool:
        """Whether the last hit command was the strike itself (a ``PlanTo``)."""
        return self.strike.striking

    @property
    def planned(self) -> bool:
        """``HitBall`` strikes by the planned approach: off by default, as it does not yet
        hold the matches' floors (docs/design.md, the strike)."""
        return self.strike.planned

    @planned.setter
    def planned(self, on: bool) -> None:
        self.strike.planned = on

    def touched(self) -> bool:
        """The robot touched the ball: whether that was the hit (it was striking)."""
        return self.strike.touched()

    def hit(
        self,
        ball: tuple[float, float],
        aim: tuple[float, float],
        ball_speed: float,
        view: TeamView,
        robot: RobotView,
        ball_velocity: tuple[float, float] | None = None,
        planned: bool = False,
    ) -> PlanTo | GoToPose:
        """The command of :meth:`Strike.hit` on the view's field for this robot now, meeting
        the ball at ``ball`` moving at ``ball_velocity`` (None: as it will when it has rolled
        there from where the view has it); ``planned``: the planned approach."""
        if ball_velocity is None:
            ball_velocity = ball_velocity_at(view.ball, ball, view.config, view.field)
        pose = self.strike.hit(
            ball, aim, ball_speed, view.config, view.field, robot, ball_velocity, planned
        )
        return self._command_of(pose)

    def resolve(self, view: TeamView, robot: RobotView, hit: HitBall) -> PlanTo | GoToPose:
        """The command that carries out a ``HitBall`` now (:meth:`Strike.hit_ball`)."""
        pose = self.strike.hit_ball(
            view.ball,
            robot,
            view.config,
            view.field,
            hit.ball_speed_mps,
            hit.target,
            hit.direction,
        )
        return self._command_of(pose)

    def _command_of(self, pose: Contact | Detour) -> PlanTo | GoToPose:
        """:func:`command_of`, the same command again for the same (kept) pose."""
        if pose is self._pose and self._command is not None:
            return self._command
        self._pose, command = pose, command_of(pose)
        self._command = command
        return command
