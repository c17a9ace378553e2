"""The strike's collision model: how a body with no kicker sends the ball off, and how the ball
rolls until the robot meets it (metres, m/s, kg, radians; any frame, as long as one is used).

Robots strike the ball with the front of the body, so the contact pose is one half-size plus a
ball radius behind the ball along the direction of hit, and the body's speed at contact follows
from the ball speed wanted and the collision (1-D impact along the face's normal with the
ball's restitution off a robot, Coulomb friction along the face). A rolling ball slows by
rolling resistance along a straight line until it stops.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.planning import Limits

#: Lowest hit speed worth planning for (m/s): slower and the robot stalls against the ball.
MIN_HIT_SPEED_MPS = 0.3
#: A ball estimated slower than this (m/s) is taken to be at rest: the estimator's velocity
#: noise on a still ball (a few cm/s) would otherwise move the meeting point around.
BALL_AT_REST_MPS = 0.08
#: The line-up point's distance behind the contact point (m, the run-up).
RUN_UP_M = 0.25
#: Room (m) beyond a robot's half diagonal that a detour point keeps from the walls.
TURN_MARGIN_M = 0.005
#: Fixed-point iterations of :func:`strike_for` (the friction term converges in two or three).
STRIKE_ITERATIONS = 4

SQRT2 = math.sqrt(2.0)


class Mover(Protocol):
    """What the strike reads of a robot: its pose (m, rad) and its signed speed along its
    heading (m/s). A strategy's ``RobotView`` is one."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...

    @property
    def theta(self) -> float: ...

    @property
    def speed(self) -> float: ...


#: The ball as the strike reads it: position (m) and velocity (m/s), (x, y, vx, vy).
BallState = tuple[float, float, float, float]


class HitConstants(NamedTuple):
    """What the strike reads of one config, worked out once per config (a match has one) by
    the same operations as the functions that use them: the same bits."""

    restitution_1: float  # 1 + e
    robot_mass: float  # m_r (kg)
    masses: float  # m_r + m_b (kg)
    per_robot_speed: float  # ball_speed_after_hit(1.0, config)
    friction: float  # ball.surface_friction
    vmax: float  # planner.vmax_mps
    contact: float  # contact_offset(config)
    size: float  # robot.size_m
    half: float  # half a robot (m)
    turn: float  # half a diagonal and TURN_MARGIN_M: where a robot can turn round (m)
    run_up: float  # the line-up point's distance behind the ball (m)
    decel: float  # the ball's rolling deceleration (m/s^2)
    ball_radius: float  # m
    limits: Limits  # the planner's
    wall_margin: float  # r_m of the avoidance's boundary (Eq. 21a): half a diagonal and delta


def constants(config: Config, field: Field | None = None) -> HitConstants:
    """The hit constants of ``config``: worked out once per match when ``field`` (the match's
    own) is given, kept on it (:meth:`Field.derived`), else anew."""
    if field is None:
        return hit_constants(config)
    return field.derived("hit_constants", config, hit_constants)


def hit_constants(config: Config) -> HitConstants:
    """The hit constants of ``config``, worked out."""
    m_r, m_b = config.robot.mass_kg, config.ball.mass_kg
    restitution_1 = 1.0 + config.ball.robot_restitution
    size = config.robot.size_m
    half = 0.5 * size
    contact = size / 2.0 + config.ball.diameter_m / 2.0
    return HitConstants(
        restitution_1=restitution_1,
        robot_mass=m_r,
        masses=m_r + m_b,
        per_robot_speed=1.0 * restitution_1 * m_r / (m_r + m_b),
        friction=config.ball.surface_friction,
        vmax=config.planner.vmax_mps,
        contact=contact,
        size=size,
        half=half,
        turn=half * SQRT2 + TURN_MARGIN_M,
        run_up=contact + RUN_UP_M,
        decel=config.ball.rolling_friction * config.physics.gravity_mps2,
        ball_radius=config.ball.diameter_m / 2.0,
        limits=Limits.from_config(config.planner),
        wall_margin=half * SQRT2 + config.planner.safety_factor_m,
    )


def ball_speed_after_hit(robot_speed: float, config: Config) -> float:
    """Speed of a ball at rest struck by the body at ``robot_speed`` (1-D impact, restitution e).

    Measured in the physics (a robot driven at 0.4 to 1.4 m/s into a resting ball, head on):
    1.394 to 1.416 times the robot's speed, against (1 + e) m_r / (m_r + m_b) = 1.393 here."""
    m_r, m_b = config.robot.mass_kg, config.ball.mass_kg
    e = config.ball.robot_restitution
    return robot_speed * (1.0 + e) * m_r / (m_r + m_b)


def hit_speed_for(ball_speed: float, config: Config, field: Field | None = None) -> float:
    """Robot speed vs at contact that sends a resting ball off at ``ball_speed`` (clamped);
    ``field``: the match's (its constants are worked out once per match)."""
    k = constants(config, field)
    vs = ball_speed / k.per_robot_speed
    return float(min(max(vs, MIN_HIT_SPEED_MPS), k.vmax))


def ball_velocity_after_hit(
    normal: float, robot_speed: float, ball_velocity: tuple[float, float], config: Config
) -> tuple[float, float]:
    """Velocity (m/s) of a ball moving at ``ball_velocity`` struck on the centre of the front
    face by a body moving at ``robot_speed`` along its heading ``normal`` (rad), not turning.

    Along the face's normal the 1-D impact of :func:`ball_speed_after_hit` on the closing
    speed; across it Coulomb friction (``ball.surface_friction``) against the ball's sliding
    along the face, at most mu times the normal impulse, at most what stops the sliding
    (the ball does not spin: it keeps m_b / (m_r + m_b) of it)."""
    c, s = math.cos(normal), math.sin(normal)
    ux, uy = ball_velocity
    closing = robot_speed - (ux * c + uy * s)
    if closing <= 0.0:
        return ux, uy  # the ball runs away from the face: no impact
    dv_n = ball_speed_after_hit(closing, config)
    slide = -ux * s + uy * c  # the ball's speed along the face
    m_r, m_b = config.robot.mass_kg, config.ball.mass_kg
    stop = abs(slide) * m_r / (m_r + m_b)
    dv_t = -math.copysign(min(stop, config.ball.surface_friction * dv_n), slide)
    return ux + dv_n * c - dv_t * s, uy + dv_n * s + dv_t * c


def strike_for(
    aim: float,
    ball_speed: float,
    ball_velocity: tuple[float, float],
    config: Config,
    field: Field | None = None,
) -> tuple[float, float]:
    """The body's heading at contact (rad) and speed (m/s, clamped as :func:`hit_speed_for`)
    that send a ball moving at ``ball_velocity`` off along ``aim`` (rad) at ``ball_speed``:
    :func:`ball_velocity_after_hit` inverted. For a resting ball it is (aim, hit_speed_for):
    the impulse has to supply the wanted velocity minus the ball's own, along the face's normal,
    minus what friction takes off the ball's sliding along the face."""
    ux, uy = ball_velocity
    if ux == 0.0 and uy == 0.0:
        return aim, hit_speed_for(ball_speed, config, field)
    h = constants(config, field)
    wx, wy = ball_speed * math.cos(aim), ball_speed * math.sin(aim)
    k = h.per_robot_speed
    fx, fy = 0.0, 0.0  # the friction impulse's share of the change (m/s)
    normal, vs = aim, hit_speed_for(ball_speed, config, field)
    for _ in range(STRIKE_ITERATIONS):
        nx, ny = wx - ux - fx, wy - uy - fy  # what the normal impulse must give
        dv_n = math.hypot(nx, ny)
        if dv_n < 1e-9:
            break
        normal = math.atan2(ny, nx)
        vs = dv_n / k + (ux * nx + uy * ny) / dv_n
        ox, oy = ball_velocity_after_hit(normal, vs, ball_velocity, config)
        c, s = math.cos(normal), math.sin(normal)
        along = (ox - ux) * c + (oy - uy) * s
        fx, fy = ox - ux - along * c, oy - uy - along * s
    return normal, float(min(max(vs, MIN_HIT_SPEED_MPS), h.vmax))


def contact_offset(config: Config, field: Field | None = None) -> float:
    """Distance (m) from the ball's centre to the robot's centre at contact, head on."""
    return constants(config, field).contact


def predict_ball(ball: BallState, tau: float, config: Config, field: Field) -> tuple[float, float]:
    """Where the ball at ``ball`` will be after ``tau`` seconds, rolling with its velocity,
    slowed by rolling resistance and kept inside the field; a ball slower than
    BALL_AT_REST_MPS stays where it is (estimation noise on a resting ball is no motion)."""
    x, y, vx, vy = ball
    speed = math.hypot(vx, vy)
    if speed < BALL_AT_REST_MPS:
        return x, y
    k = constants(config, field)
    decel = k.decel
    t = min(tau, speed / decel) if decel > 0 else tau
    travel = (speed * t - 0.5 * decel * t * t) / speed
    x += vx * travel
    y += vy * travel
    hl, hw = field.half_length, field.half_width
    margin = k.ball_radius
    return (min(max(x, -hl + margin), hl - margin), min(max(y, -hw + margin), hw - margin))


def ball_velocity_at(
    ball: BallState, point: tuple[float, float], config: Config, field: Field | None = None
) -> tuple[float, float]:
    """The velocity (m/s) of the ball at ``ball`` when it has rolled to ``point``
    (:func:`predict_ball`'s rolling: the same direction, slowed by rolling resistance over the
    distance); zero for a ball at rest."""
    x, y, vx, vy = ball
    speed = math.hypot(vx, vy)
    if speed < BALL_AT_REST_MPS:
        return 0.0, 0.0
    decel = constants(config, field).decel
    travel = math.hypot(point[0] - x, point[1] - y)
    left = math.sqrt(max(speed * speed - 2.0 * decel * travel, 0.0))
    return vx * left / speed, vy * left / speed
