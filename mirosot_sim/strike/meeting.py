"""Where and when a robot meets the ball (metres, seconds, m/s; one frame throughout).

A resting ball is met where it is. A moving one where it will be when the robot gets there:
the fixed point tau = time to reach the contact pose at ball(tau), the time being the straight
run at the hit speed for a robot already on the line of the hit (:func:`run_time`), else the
planner's own travel time (:func:`~mirosot_sim.strike.travel.travel_time`) to the run-in point
and the run-in (:func:`strike_time`), or, before a strike starts, to the goal-facing contact
pose (:func:`intercept`, also the selection's choice of who goes to the ball). :class:`Meeting`
keeps one robot's answer from tick to tick.
"""

from __future__ import annotations

import math

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.strike.approach import (
    ALIGNED_COS,
    LINE_TOLERANCE_M,
    PLANNED_RUN_IN_M,
    RUN_ACCEL_SHARE,
)
from mirosot_sim.strike.model import (
    BALL_AT_REST_MPS,
    MIN_HIT_SPEED_MPS,
    BallState,
    Mover,
    contact_offset,
    hit_speed_for,
    predict_ball,
)
from mirosot_sim.strike.travel import travel_time

#: Horizon of the moving-ball intercept (s) and its fixed-point iterations (one at least).
INTERCEPT_HORIZON_S = 2.0
INTERCEPT_ITERATIONS = 2
#: A moving ball's meeting time is re-timed with the planner every this many calls (camera
#: ticks); in between it counts down by a tick (the robot and the ball both go on as timed).
RETIME_TICKS = 10
#: Share of the way to the newest estimate of the meeting point its smoothed estimate moves
#: each tick, and the jump (m) beyond which it is a new point (the ball was struck or bounced).
MEETING_SMOOTHING = 0.25
MEETING_JUMP_M = 0.10


def intercept(
    ball: BallState, robot: Mover, config: Config, field: Field, tau_guess: float = 0.0
) -> tuple[float, tuple[float, float]]:
    """Time (s) for ``robot`` to meet the ball at ``ball`` (moving, or not), and where, striking
    it towards the centre of the goal at +x: fixed-point iterations of tau =
    travel_time(robot, ball(tau)), started from ``tau_guess`` (the last answer)."""
    tau = tau_guess
    goal = (field.half_length, 0.0)
    d = contact_offset(config, field)
    iterations = 1 if tau_guess > 0.0 else INTERCEPT_ITERATIONS
    for _ in range(iterations):
        point = predict_ball(ball, min(tau, INTERCEPT_HORIZON_S), config, field)
        theta2 = math.atan2(goal[1] - point[1], goal[0] - point[0])
        target = (point[0] - d * math.cos(theta2), point[1] - d * math.sin(theta2), theta2)
        tau = travel_time(robot, target, MIN_HIT_SPEED_MPS * 2, config)
    return tau, point


def strike_time(
    robot: Mover,
    ball: tuple[float, float],
    offset: float,
    vs: float,
    config: Config,
    target: tuple[float, float] | None = None,
    direction: float | None = None,
) -> float:
    """Seconds until ``robot`` strikes a ball at ``ball`` (contact ``offset`` m behind it along
    the hit: towards ``target``, or along ``direction`` rad): on the line of the hit already
    (within 2 LINE_TOLERANCE_M, heading within acos(ALIGNED_COS), behind the contact point),
    the straight run to it (:func:`run_time`); otherwise the pilot's plan to the run-in point
    (the planner's own travel time) and the run-in at the hit speed. Without an aim, the
    straight run."""
    gap = max(math.hypot(ball[0] - robot.x, ball[1] - robot.y) - offset, 0.0)
    if target is not None:
        direction = math.atan2(target[1] - ball[1], target[0] - ball[0])
    if direction is None:
        return run_time(gap, robot.speed, vs, config)
    c, s = math.cos(direction), math.sin(direction)
    dx, dy = robot.x - ball[0], robot.y - ball[1]
    along, across = dx * c + dy * s, -dx * s + dy * c
    if (
        along <= -offset
        and abs(across) <= 2.0 * LINE_TOLERANCE_M
        and math.cos(robot.theta - direction) >= ALIGNED_COS
    ):
        return run_time(gap, robot.speed, vs, config)
    back = offset + PLANNED_RUN_IN_M
    run_in = (ball[0] - back * c, ball[1] - back * s, direction)
    return travel_time(robot, run_in, vs, config) + PLANNED_RUN_IN_M / vs


def run_time(distance: float, v0: float, vs: float, config: Config) -> float:
    """Seconds to run ``distance`` (m) straight from ``v0`` (m/s), speeding up at the share of
    a_tMax a plan may use (RUN_ACCEL_SHARE) to ``vs`` and on at ``vs``."""
    a = config.planner.at_max_mps2 * RUN_ACCEL_SHARE
    v0 = min(max(v0, 0.0), vs)
    speeding = (vs * vs - v0 * v0) / (2.0 * a)
    if distance <= speeding:
        return (math.sqrt(v0 * v0 + 2.0 * a * distance) - v0) / a
    return (vs - v0) / a + (distance - speeding) / vs


class Meeting:
    """One robot's meeting point with the ball, tick after tick: the point (``point``, m, None
    for a ball at rest), the meeting time last worked out (``tau``, s) and how many calls ago
    (``age``)."""

    __slots__ = ("age", "point", "tau")

    def __init__(self) -> None:
        self.point: tuple[float, float] | None = None
        self.tau: float | None = None
        self.age = 0

    def at(
        self,
        ball: BallState,
        robot: Mover,
        config: Config,
        field: Field,
        ball_speed: float,
        striking: bool,
        target: tuple[float, float] | None = None,
        direction: float | None = None,
    ) -> tuple[float, float]:
        """Where ``robot`` meets the ball at ``ball``: where it is, at rest; a moving ball where
        it will be when the robot gets there. On the strike's line (``striking``) that is the
        run to it at up to the hit speed (:func:`strike_time`, two fixed-point steps on the
        predicted path, warm-started from the last tau when there is an aim); before, the
        planner's intercept time (:func:`intercept`) re-timed every RETIME_TICKS calls from its
        last answer and counted down in between. The point is smoothed over ticks
        (MEETING_SMOOTHING): the estimate's velocity noise (a few cm/s) moves a point a third
        of a second ahead by centimetres from tick to tick, while the true meeting point stays
        put."""
        x, y, vx, vy = ball
        if math.hypot(vx, vy) < BALL_AT_REST_MPS:
            # the intercept time is kept (it is re-timed once it is RETIME_TICKS old): a ball
            # slowing to rest is estimated above and below the threshold by turns
            self.point = None
            self.age += 1
            return x, y
        if striking:
            vs = hit_speed_for(ball_speed, config, field)
            d = contact_offset(config, field)
            tau = 0.0 if self.tau is None or (target is None and direction is None) else self.tau
            for _ in range(INTERCEPT_ITERATIONS):
                px, py = predict_ball(ball, min(tau, INTERCEPT_HORIZON_S), config, field)
                tau = strike_time(robot, (px, py), d, vs, config, target, direction)
            self.tau, self.age = tau, 0
            point = predict_ball(ball, min(tau, INTERCEPT_HORIZON_S), config, field)
        else:
            point = self._timed(ball, robot, config, field)
        last = self.point
        if last is not None and math.hypot(point[0] - last[0], point[1] - last[1]) < MEETING_JUMP_M:
            k = MEETING_SMOOTHING
            point = (last[0] + k * (point[0] - last[0]), last[1] + k * (point[1] - last[1]))
        self.point = point
        return point

    def _timed(
        self, ball: BallState, robot: Mover, config: Config, field: Field
    ) -> tuple[float, float]:
        """The meeting point from the planner's intercept time, re-timed every RETIME_TICKS."""
        dt = 1.0 / config.physics.camera_rate_hz
        if self.tau is None or self.age >= RETIME_TICKS:
            guess = 0.0 if self.tau is None else max(self.tau - dt, dt)
            self.tau, point = intercept(ball, robot, config, field, guess)
            self.age = 1
            return point
        self.tau = max(self.tau - dt, 0.0)
        self.age += 1
        return predict_ball(ball, min(self.tau, INTERCEPT_HORIZON_S), config, field)
