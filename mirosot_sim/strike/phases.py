"""The strike's state machines, with their named phases (metres, m/s, radians).

A strike is decided and carried out in two places, each with its own state, and these are
their phases (:class:`Phase`):

- :class:`Strike` (one per robot, in the deciding team's frame: the default team's hits and a
  ``HitBall``'s): ``IDLE`` (no hit asked yet) -> ``ORBIT`` (going round the ball through
  heading-free points) -> ``LINE_UP`` (to the pose behind the ball) -> ``STRIKE`` (the contact
  pose handed to the pilot) -> ``STRUCK`` (the robot touched the ball while striking: a
  scripted hit is done). A strike falls back to the orbit or the line-up when the robot is no
  longer behind the ball (the hysteresis of :func:`~mirosot_sim.strike.approach.approach`);
  a touch in any other phase is a brush on the way round, not the hit.
- :class:`RunIn` (one per pilot, in the field frame: how the contact pose is reached): ``PLAN``
  (a plan onto the line of the hit, to the run-in point behind the contact point), ``DIRECT``
  (a plan to the contact point itself: no room for a run-in; its follow-through strikes),
  ``RUN_IN`` (straight along the line at the hit speed, :func:`run_in_command`), ``PAST``
  (beyond the contact point by the follow-through: struck, or the ball moved on; the robot
  stops). A contact point that jumps by NEW_STRIKE_M starts a new strike.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import Enum
from typing import Final

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.geometry import angle_diff
from mirosot_sim.strike.approach import PLANNED_RUN_IN_M, RUN_IN_M, Contact, Detour, hit_pose
from mirosot_sim.strike.meeting import Meeting
from mirosot_sim.strike.model import BallState, Mover, ball_velocity_at


class Phase(Enum):
    """Where a strike is (:class:`Strike`'s and :class:`RunIn`'s phases)."""

    IDLE = "idle"
    ORBIT = "orbit"
    LINE_UP = "line-up"
    STRIKE = "strike"
    STRUCK = "struck"
    PLAN = "plan"
    DIRECT = "direct"
    RUN_IN = "run-in"
    PAST = "past"


#: A strike or a line-up pose within these (m, rad) of the one being driven to is kept: the
#: estimate's noise moves them by a centimetre or two from tick to tick (a rolling ball's
#: meeting point more), and the pilot, chasing them, would re-plan every few ticks (a strike
#: that never gets up to speed) or never settle into its turn on the spot (a line-up).
KEEP_M = 0.02
KEEP_RAD = math.radians(3.0)


class Strike:
    """One robot's hits, tick after tick: the contact pose or the detour of the moment, with
    the strike phase's hysteresis (a strike under way goes on while the robot is still behind
    the ball, rather than falling back to the orbit on a little noise) and the moving ball's
    meeting point (:class:`~mirosot_sim.strike.meeting.Meeting`).

    ``planned``: strikes by the planned approach (``hit_pose``'s ``planned``)."""

    __slots__ = ("kept", "meeting", "phase", "planned")

    def __init__(self) -> None:
        self.phase: Phase = Phase.IDLE
        self.planned = False
        self.kept: Contact | Detour | None = None  # the strike or line-up being driven to
        self.meeting = Meeting()

    @property
    def striking(self) -> bool:
        """Whether the last pose was the strike itself (struck or not yet)."""
        return self.phase is Phase.STRIKE or self.phase is Phase.STRUCK

    def hit(
        self,
        ball: tuple[float, float],
        aim: tuple[float, float],
        ball_speed: float,
        config: Config,
        field: Field,
        robot: Mover,
        ball_velocity: tuple[float, float],
        planned: bool = False,
    ) -> Contact | Detour:
        """:func:`~mirosot_sim.strike.approach.hit_pose` for this robot now, meeting the ball
        at ``ball`` moving at ``ball_velocity``, towards ``aim`` at ``ball_speed``; a pose
        within KEEP_M and KEEP_RAD of the last of its kind is the last one."""
        pose = hit_pose(
            ball, aim, ball_speed, config, field, robot, self.striking, ball_velocity, planned
        )
        theta = pose.theta
        if pose.__class__ is Contact:
            self.phase = Phase.STRIKE
        else:
            self.phase = Phase.ORBIT if theta is None else Phase.LINE_UP
        last = self.kept
        if theta is not None:  # striking, or lining up (an orbit's points are heading-free)
            if (
                last is not None
                and last.__class__ is pose.__class__
                and last.theta is not None
                and math.hypot(pose.x - last.x, pose.y - last.y) < KEEP_M
                and abs(angle_diff(theta, last.theta)) < KEEP_RAD
            ):
                return last  # the same pose: estimation noise does not move it
            self.kept = pose
        else:
            self.kept = None
        return pose

    def hit_ball(
        self,
        ball: BallState,
        robot: Mover,
        config: Config,
        field: Field,
        ball_speed: float,
        target: tuple[float, float] | None,
        direction: float | None,
    ) -> Contact | Detour:
        """A hit towards ``target`` (or along ``direction``, rad) at ``ball_speed`` of the ball
        at ``ball``, met where the robot meets it (:meth:`Meeting.at`), by the planned approach
        when ``planned`` (which also times the meeting by the strike's own approach)."""
        striking = self.striking
        if self.planned:
            at = self.meeting.at(
                ball, robot, config, field, ball_speed, striking, target, direction
            )
        else:
            at = self.meeting.at(ball, robot, config, field, ball_speed, striking)
        if target is not None:
            aim = target
        else:
            assert direction is not None  # a target or a direction
            aim = (at[0] + math.cos(direction), at[1] + math.sin(direction))
        velocity = ball_velocity_at(ball, at, config, field)
        return self.hit(at, aim, ball_speed, config, field, robot, velocity, self.planned)

    def touched(self) -> bool:
        """The robot touched the ball: whether that is the hit (it was striking: ``STRUCK``)
        rather than a brush on the way round the ball."""
        if self.striking:
            self.phase = Phase.STRUCK
            return True
        return False


#: A strike's final approach: the plan ends RUN_IN_M (m) behind the contact point, on the line
#: of the hit (PLANNED_RUN_IN_M for one by the planned approach); from there (or from
#: RUN_IN_ENTRY_M further back, once the robot is within LINE_ACROSS_M of the line) the robot
#: runs straight along the line at the hit speed, through the contact point and
#: STRIKE_FOLLOW_THROUGH_M past it. A cubic's end has the curvature its control points give it:
#: the robot would still be turning at contact, and its turning face would drag the ball
#: sideways (about 2.6 rad/s and 4 degrees before).
RUN_IN_ENTRY_M: Final = 0.03
LINE_ACROSS_M: Final = 0.04
PLANNED_LINE_ACROSS_M: Final = 0.03  # ... for a strike by the planned approach
STRIKE_FOLLOW_THROUGH_M: Final = 0.10
#: The run-in's line tracking: omega = -v (LINE_GAIN_Y e_y) - LINE_GAIN_THETA e_theta (1/m^2,
#: 1/s) with e_y the signed distance to the line and e_theta the heading error: heading first
#: (the ball leaves along the face's normal), the line second (where on the face it is hit).
LINE_GAIN_Y: Final = 40.0
LINE_GAIN_THETA: Final = 12.0
#: ... and in the last LINE_HOLD_M (m) before contact the heading only: a robot a little off
#: the line hits the ball off the face's centre (the face is 7.5 cm wide), which does not turn
#: the ball, while turning onto the line there would (a turning face drags the ball along).
LINE_HOLD_M: Final = 0.05
#: A strike is new when its contact point moved more than this (m) since the last tick; one
#: that starts less than RUN_IN_M + RUN_IN_PLAN_M (m) behind its contact point has no room for
#: a plan onto the line before the run-in: it is planned to the contact point directly.
NEW_STRIKE_M: Final = 0.08
RUN_IN_PLAN_M: Final = 0.05
#: A robot within ON_LINE_M (m) of the line of the hit and ON_LINE_RAD of its heading runs the
#: line straight from wherever it is behind the contact point.
ON_LINE_M: Final = 0.015
ON_LINE_RAD: Final = math.radians(8.0)


def run_in_command(
    speed: float, heading_error: float, along: float, across: float
) -> tuple[float, float]:
    """The run-in's body speeds (m/s, rad/s) before the traction shaping: the hit speed along
    the heading, turning onto the aim's heading (``heading_error``, rad) and, until
    LINE_HOLD_M before contact (``along``: m from the contact point, negative behind it), onto
    the line (``across``: m to its left)."""
    v = speed * math.cos(heading_error)
    omega = -LINE_GAIN_THETA * math.sin(heading_error)
    if along < -LINE_HOLD_M:  # the last stretch holds the heading only
        omega -= v * LINE_GAIN_Y * across
    return v, omega


class RunIn:
    """How one robot reaches a strike's contact pose, tick after tick (field frame): ``phase``
    (``IDLE`` when no strike is under way), ``at`` (the contact point, m), and what this tick
    asks for: ``target`` (the plan's end in ``PLAN``: the run-in point), ``command`` (the
    run-in's body speeds in ``RUN_IN``)."""

    __slots__ = ("at", "command", "phase", "target")

    def __init__(self) -> None:
        self.phase: Phase = Phase.IDLE
        self.at: tuple[float, float] | None = None
        self.target = (0.0, 0.0)
        self.command = (0.0, 0.0)

    @property
    def running(self) -> bool:
        """Whether the robot is on the final approach, straight along the line of the hit."""
        return self.phase is Phase.RUN_IN or self.phase is Phase.PAST

    def clear(self) -> None:
        """No strike under way (the robot follows a plain plan)."""
        self.phase = Phase.IDLE
        self.at = None

    def step(
        self,
        pose: Sequence[float],
        x: float,
        y: float,
        theta: float,
        speed: float,
        planned: bool,
    ) -> Phase:
        """This tick's phase for the robot at ``pose`` (x, y, theta) striking with its centre
        at (``x``, ``y``) heading ``theta`` at ``speed`` (a :class:`Contact`'s fields;
        ``planned``: by the planned approach)."""
        c, s = math.cos(theta), math.sin(theta)
        dx, dy = pose[0] - x, pose[1] - y
        along, across = c * dx + s * dy, c * dy - s * dx  # from the contact point (m)
        heading_error = angle_diff(pose[2], theta)
        on_line = abs(across) <= ON_LINE_M and abs(heading_error) <= ON_LINE_RAD
        last = self.at
        run_in_m = PLANNED_RUN_IN_M if planned else RUN_IN_M
        running = self.running
        direct = self.phase is Phase.DIRECT
        if last is None or math.hypot(x - last[0], y - last[1]) > NEW_STRIKE_M:
            # a new strike: too near for a plan onto the line and a run-in, the plan goes to
            # the contact point itself and its follow-through strikes (the paper's hit); a
            # planned one only from close behind it (it may start anywhere round the ball)
            if planned:
                direct = (
                    not on_line
                    and -(run_in_m + RUN_IN_PLAN_M) < along <= 0.0
                    and abs(across) <= 2.0 * PLANNED_LINE_ACROSS_M
                )
            else:
                direct = not on_line and -along < RUN_IN_M + RUN_IN_PLAN_M
        self.at = (x, y)
        if direct:
            self.phase = Phase.DIRECT
            return self.phase
        entry = run_in_m + (2.0 if running else 1.0) * RUN_IN_ENTRY_M  # hysteresis
        if planned:
            if running and along > STRIKE_FOLLOW_THROUGH_M:
                running = False  # past the contact point: struck, or the ball moved on
            enter = (on_line and along <= 0.0) or (
                -entry <= along <= (STRIKE_FOLLOW_THROUGH_M if running else 0.0)
                and (running or abs(across) <= PLANNED_LINE_ACROSS_M)
            )
        else:
            enter = on_line or (along >= -entry and (running or abs(across) <= LINE_ACROSS_M))
        if enter:
            # on the line and facing the aim already, no plan is needed (a short one from
            # rest can be slow to start): the run along it speeds up within traction
            if along > STRIKE_FOLLOW_THROUGH_M:
                self.phase = Phase.PAST
            else:
                self.phase = Phase.RUN_IN
                self.command = run_in_command(speed, heading_error, along, across)
            return self.phase
        self.phase = Phase.PLAN
        self.target = (x - run_in_m * c, y - run_in_m * s)
        return self.phase
