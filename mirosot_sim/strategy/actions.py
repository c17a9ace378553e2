"""Action selection geometry (paper Section 2): hit point, direction of hit theta2 and hit speed.

Robots have no kicker: they strike the ball with the front of the body, so the plan's target S is
where the robot's centre is at contact, one half-size plus a ball radius behind the ball along
the direction of hit, and the hit speed vs follows from the ball speed wanted and the collision.
Team-relative frame (own goal at -x), metres, m/s, radians.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import NamedTuple

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.geometry import angle_diff
from mirosot_sim.planning import Limits, cubic_control_points, paper_sides
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import GoToPose, HitBall, PlanTo

#: Lowest hit speed worth planning for (m/s): slower and the robot stalls against the ball.
MIN_HIT_SPEED_MPS = 0.3
#: Ball speeds wanted for each action (m/s).
SHOT_SPEED_MPS = 2.0
PASS_SPEED_MPS = 1.1
CLEAR_SPEED_MPS = 1.8
DRIBBLE_SPEED_MPS = 0.6
#: The approach: run-up distance behind the contact point (m), how far off the line a robot may
#: be and still strike (m, and per metre behind), and the speed at the approach points (m/s).
RUN_UP_M = 0.25
LINE_TOLERANCE_M = 0.03
LINE_SLOPE = 0.35
APPROACH_SPEED_MPS = 0.8
#: The orbit: how far round the ball the chased point leads (rad), and how close to the
#: run-up side (rad) the robot must be to line up behind the ball instead of orbiting.
ORBIT_STEP = math.radians(60.0)
ORBIT_DONE = math.radians(30.0)
#: A robot strikes only when its heading is within acos(ALIGNED_COS) of the hit direction
#: and it is RUN_IN_M + STRIKE_ROOM_M (m) further behind than the contact point, or already
#: running (IN_LINE_SPEED_MPS) on the line (LINE_TOLERANCE_M) facing the aim (IN_LINE_COS).
#: From further off the line or more turned the plan onto the line ends with the robot still
#: turning fast (5 rad/s seen), which the run-in cannot settle before contact.
ALIGNED_COS = math.cos(math.radians(20.0))
IN_LINE_COS = math.cos(math.radians(8.0))
IN_LINE_SPEED_MPS = 0.3
STRIKE_ROOM_M = 0.05
#: The strike's final approach: the plan ends this far (m) behind the contact point on the line
#: of the hit, the robot runs the rest straight at the hit speed (:mod:`mirosot_sim.match.pilot`).
RUN_IN_M = 0.10
#: ... and that of a strike by the planned approach (m): its plan comes onto the line from
#: anywhere round the ball, and ends turning harder.
PLANNED_RUN_IN_M = 0.15
STRIKING_ALIGNED_COS = math.cos(math.radians(60.0))  # ... and keeps striking within this
#: A ball estimated slower than this (m/s) is taken to be at rest: the estimator's velocity
#: noise on a still ball (a few cm/s) would otherwise move the intercept point around.
BALL_AT_REST_MPS = 0.08
#: Horizon of the moving-ball intercept (s) and its fixed-point iterations (one at least).
INTERCEPT_HORIZON_S = 2.0
INTERCEPT_ITERATIONS = 2


@dataclass(frozen=True, slots=True)
class Action:
    """What the robot at the ball does: a named hit (``PlanTo``) and why."""

    name: str  # shoot | pass | clear | dribble | block
    command: PlanTo
    aim: tuple[float, float]


class _HitConstants(NamedTuple):
    """What the hit geometry reads of one config, worked out once per config (a match has
    one) by the same operations as the functions that use them: the same bits."""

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


def _constants(config: Config, field: Field | None = None) -> _HitConstants:
    """The hit constants of ``config``: worked out once per match when ``field`` (the match's
    own, as a view has it) is given, kept on it (:meth:`Field.derived`), else anew."""
    if field is None:
        return _hit_constants(config)
    return field.derived("hit_constants", config, _hit_constants)


def _hit_constants(config: Config) -> _HitConstants:
    """The hit constants of ``config``, worked out."""
    m_r, m_b = config.robot.mass_kg, config.ball.mass_kg
    restitution_1 = 1.0 + config.ball.robot_restitution
    size = config.robot.size_m
    half = 0.5 * size
    contact = size / 2.0 + config.ball.diameter_m / 2.0
    consts = _HitConstants(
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
    return consts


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
    k = _constants(config, field)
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


SQRT2 = math.sqrt(2.0)

#: Fixed-point iterations of :func:`strike_for` (the friction term converges in two or three).
STRIKE_ITERATIONS = 4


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
    h = _constants(config, field)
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
    return _constants(config, field).contact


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
    """A strike (``PlanTo.strike``) that meets the ball at ``ball`` and sends it towards
    ``aim`` at the wanted ball speed; ``ball_velocity``: the ball's there and then (m/s), for
    which the body's heading and speed at contact are corrected (:func:`strike_for`).

    With ``field``, a ball near a wall is struck along the reachable direction closest to the
    aim: the robot's centre at contact must be inside the field by a half robot, or the robot
    would push the ball into the wall (it cannot get between them). With ``robot``, a robot
    that is not behind the ball first goes round it (:func:`approach`): a path from in front
    of the ball to the contact point would run through the ball. With both, the points of
    that detour are kept where a robot can stand (``Field.nearest_clear_point``). ``planned``:
    a robot strikes from where it is whenever the pilot's plan onto
    the line of the hit clears the ball and the walls (:func:`plan_clears_ball`), and goes
    round the ball only where it does not.
    """
    wanted = math.atan2(aim[1] - ball[1], aim[0] - ball[0])
    theta2, vs = strike_for(wanted, ball_speed, ball_velocity, config, field)
    k = _constants(config, field)
    d, size = k.contact, k.size
    if field is not None:
        theta2 = reachable_direction(ball, theta2, d, size, field)
    if robot is not None:
        half = k.half
        turn = k.turn  # where a robot can turn round
        run_up = k.run_up  # the line-up point: behind the ball, where the robot can turn
        if field is not None:
            run_up = back_line_reach(ball, theta2, run_up, turn, field)
        room = min(RUN_IN_M + STRIKE_ROOM_M, max(run_up - d - LINE_UP_SLACK_M, 0.0))
        detour = approach(robot, ball, theta2, d, size, striking, room, run_up)
        if (
            planned
            and detour is not None
            and plan_clears_ball(robot, ball, theta2, vs, k, field, striking)
        ):
            detour = None  # the plan onto the line of the hit goes round the ball itself
        if detour is not None:
            if field is None:
                return detour
            if not field.clear_of_walls(detour.x, detour.y, half):
                # an orbit point beyond the walls: the tightest orbit instead, which a robot
                # can go round on more often (a ball near a wall)
                detour = approach(robot, ball, theta2, d, size, striking, room, run_up, True)
                assert detour is not None  # the same robot is still not behind the ball
            # a point still beyond them (a ball by a wall or in a corner) cannot be reached:
            # the nearest one that can, or the robot stays pinned; where it can turn round,
            # or it would stay pinned there turning against the wall
            tx, ty = field.nearest_clear_point(detour.x, detour.y, turn)
            if tx == detour.x and ty == detour.y:
                return detour  # clear already (most ticks): the same pose
            return GoToPose(tx, ty, detour.theta, detour.speed_mps)
    return PlanTo(
        ball[0] - d * math.cos(theta2),
        ball[1] - d * math.sin(theta2),
        theta2,
        vs,
        strike=True,
        planned=planned,
    )


#: Parameters at which a planned approach is checked against the ball.
CLEARANCE_U = tuple(i / 15.0 for i in range(1, 15))
#: Room (m) a planned approach keeps between the robot's half diagonal and the ball.
BALL_CLEARANCE_M = 0.015


def plan_clears_ball(
    robot: RobotView,
    ball: tuple[float, float],
    theta2: float,
    vs: float,
    k: _HitConstants,
    field: Field | None = None,
    striking: bool = False,
) -> bool:
    """Whether the pilot's plan from ``robot`` to the strike's run-in point (PLANNED_RUN_IN_M behind
    the contact point on the line of the hit, heading ``theta2``, at ``vs`` m/s) keeps the
    robot's corners clear of the ball: the paper's cubic (Fig. 5, as the pilot shapes it with
    the hit speed clamped to what the hop allows) sampled along u, each point at least half a
    diagonal, a ball radius and BALL_CLEARANCE_M from the ball's centre, and with ``field``
    inside the walls by the avoidance's boundary margin r_m (where the run-in point is: the
    pilot's avoidance would otherwise hold the robot rather than follow a path out of the
    field). Then the strike is planned from where the robot is; otherwise it goes round the
    ball first (:func:`approach`). ``striking``: a strike under way keeps going with no room
    beyond the corners' (hysteresis: the re-planned cubic moves with the estimates)."""
    back = k.contact + PLANNED_RUN_IN_M
    c2, s2 = math.cos(theta2), math.sin(theta2)
    sx, sy = ball[0] - back * c2, ball[1] - back * s2
    px, py = robot.x, robot.y
    limits = k.limits
    v0 = min(max(robot.speed, 0.0), limits.vmax)
    hop = math.hypot(sx - px, sy - py)
    if hop < 1e-3:
        return True
    vs = min(vs, limits.vmax, math.sqrt(v0 * v0 + 2.0 * limits.at_max * RUN_ACCEL_SHARE * hop))
    d1, d2, _ = paper_sides((px, py), robot.theta, (sx, sy), theta2, v0, vs, limits)
    if d1 <= 0.0 and d2 <= 0.0:
        return False
    margin = k.wall_margin
    if field is not None and not field.clear_of_walls(sx, sy, margin):
        field = None  # a target by the wall: the pilot does not keep the boundary either
    cp = cubic_control_points((px, py), robot.theta, (sx, sy), theta2, d1, d2)
    (ax, ay), (bx, by), (cx, cy), (ex, ey) = cp.tolist()
    need = k.turn + k.ball_radius + (0.0 if striking else BALL_CLEARANCE_M)
    need2 = need * need
    qx, qy = ball
    for u in CLEARANCE_U:
        w = 1.0 - u
        b0, b1, b2, b3 = w * w * w, 3.0 * w * w * u, 3.0 * w * u * u, u * u * u
        x = b0 * ax + b1 * bx + b2 * cx + b3 * ex - qx
        y = b0 * ay + b1 * by + b2 * cy + b3 * ey - qy
        if x * x + y * y < need2:
            return False
        if field is not None and not field.clear_of_walls(x + qx, y + qy, margin):
            return False
    return True


def back_line_reach(
    ball: tuple[float, float], theta2: float, most: float, margin: float, field: Field
) -> float:
    """How far behind the ball (m, up to ``most``) along the line of the hit a robot's centre
    can stand ``margin`` clear of the walls (``Field.clear_of_walls``): ``most`` in open field,
    less where the walls come closer (a ball near a wall struck away from it), 0 where no
    point of the line is clear. The clear region is convex, so the clear stretch of the line
    is one interval of t in p(t) = ball - t (cos theta2, sin theta2): the eight half-planes of
    the rectangle and the corner cuts, each k t <= r, bound it in closed form."""
    bx, by = ball
    c, s = math.cos(theta2), math.sin(theta2)
    hl, hw, cut = _wall_bounds(field, margin)
    low, high = 0.0, most
    # the walls, then the corner cuts (x, y signs: ++, +-, -+, --), each k t <= r
    for k, r in (
        (-c, hl - bx),
        (c, hl + bx),
        (-s, hw - by),
        (s, hw + by),
        (-(c + s), cut - bx - by),
        (-(c - s), cut - bx + by),
        (-(s - c), cut + bx - by),
        (c + s, cut + bx + by),
    ):
        if k > 0.0:
            t = r / k
            if t < high:
                high = t
        elif k < 0.0:
            t = r / k
            if t > low:
                low = t
        elif r < 0.0:
            return 0.0
    return high if high >= low else 0.0


def _wall_bounds(field: Field, margin: float) -> tuple[float, float, float]:
    """``back_line_reach``'s half length, half width and corner cut moved in by ``margin``."""
    hl, hw = field.half_length - margin, field.half_width - margin
    cut = field.half_length + field.half_width - field.config.corner_leg_m
    cut -= margin * math.sqrt(2.0)
    return hl, hw, cut


#: Room (m) beyond a robot's half diagonal that a detour point keeps from the walls.
TURN_MARGIN_M = 0.005
#: What a robot lined up behind the ball may fall short of its point by (m) and still strike.
LINE_UP_SLACK_M = 0.01


def approach(
    robot: RobotView,
    ball: tuple[float, float],
    theta2: float,
    offset: float,
    size: float,
    striking: bool = False,
    room: float = RUN_IN_M + STRIKE_ROOM_M,
    run_up: float | None = None,
    tight: bool = False,
) -> GoToPose | None:
    """Where to go first when the robot is not yet behind the ball (None when it is).

    A robot behind the ball (``room``, m, further than the contact point), in line and facing
    the aim strikes directly. A robot on the run-up side lines up at ``run_up`` (m) behind the
    ball (default: a contact offset and RUN_UP_M). Any other orbits the ball: it chases a point
    on a circle round the ball, at most ORBIT_STEP further round towards the run-up side, so
    that it never crosses the ball on its way behind it; ``tight``: on the smallest circle that
    clears the ball.
    """
    c, s = math.cos(theta2), math.sin(theta2)
    dx, dy = robot.x - ball[0], robot.y - ball[1]
    along, across = dx * c + dy * s, -dx * s + dy * c
    alignment = math.cos(robot.theta - theta2)
    if striking:  # hysteresis: a strike under way goes on while the robot is still behind
        if along <= -0.3 * offset and alignment >= STRIKING_ALIGNED_COS:
            return None
    elif (
        along <= -(offset + room)
        and abs(across) <= max(LINE_TOLERANCE_M, -along * LINE_SLOPE)
        and alignment >= ALIGNED_COS
    ) or (
        along <= -offset
        and abs(across) <= LINE_TOLERANCE_M
        and alignment >= IN_LINE_COS
        and robot.speed >= IN_LINE_SPEED_MPS
    ):
        # behind the ball with room for a plan onto the line of the hit and its run-in, in
        # line and facing the aim; or already running along that line: strike
        return None
    back = theta2 + math.pi  # from the ball towards the run-up point
    phi = math.atan2(dy, dx)
    delta = (back - phi + math.pi) % (2.0 * math.pi) - math.pi
    distance = math.hypot(dx, dy)
    if abs(delta) <= ORBIT_DONE:  # on the run-up side: line up behind the ball
        if run_up is None:
            run_up = offset + RUN_UP_M
        return GoToPose(ball[0] - run_up * c, ball[1] - run_up * s, theta2, APPROACH_SPEED_MPS)
    radius = offset + size
    if not tight:
        radius = min(max(distance, radius), radius + RUN_UP_M)
    step = math.copysign(min(abs(delta), ORBIT_STEP), delta)
    target = phi + step
    tx, ty = ball[0] + radius * math.cos(target), ball[1] + radius * math.sin(target)
    # heading free: the pose controller then runs the straight chord to the point, which keeps
    # r cos(ORBIT_STEP / 2) from the ball; asked to arrive along the circle's tangent it swings
    # out on an arc (backwards, when the robot faces away) that can cut through the ball
    return GoToPose(tx, ty, None, APPROACH_SPEED_MPS)


#: Directions tried around the wanted one for a ball near a wall (rad), nearest first.
WALL_DIRECTION_STEPS = tuple(
    math.radians(a) for a in (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90, -90)
)


def reachable_direction(
    ball: tuple[float, float], theta2: float, offset: float, size: float, field: Field
) -> float:
    """The hit direction nearest ``theta2`` whose contact point a robot can stand on (at least
    half a robot inside the walls and corner cuts); ``theta2`` itself when none is."""
    bx, by = ball
    need = 0.5 * size + 0.005
    # Field.clear_of_walls(x, y, need) for every direction tried, its bounds worked out once
    hl, hw = field.half_length - need, field.half_width - need
    cut = field.half_length + field.half_width - field.config.corner_leg_m
    cut -= need * math.sqrt(2.0)
    for step in WALL_DIRECTION_STEPS:
        angle = theta2 + step
        x, y = abs(bx - offset * math.cos(angle)), abs(by - offset * math.sin(angle))
        if x <= hl and y <= hw and x + y <= cut:
            return angle
    return theta2


def predict_ball(view: TeamView, tau: float) -> tuple[float, float]:
    """Where the ball will be after ``tau`` seconds, rolling with its estimated velocity,
    slowed by rolling resistance and kept inside the field."""
    x, y, vx, vy = view.ball
    speed = math.hypot(vx, vy)
    if speed < BALL_AT_REST_MPS:  # estimation noise on a resting ball is no motion
        return x, y
    k = _constants(view.config, view.field)
    decel = k.decel
    t = min(tau, speed / decel) if decel > 0 else tau
    travel = (speed * t - 0.5 * decel * t * t) / speed
    x += vx * travel
    y += vy * travel
    hl, hw = view.field.half_length, view.field.half_width
    margin = k.ball_radius
    return (min(max(x, -hl + margin), hl - margin), min(max(y, -hw + margin), hw - margin))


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


def ball_velocity_at(view: TeamView, point: tuple[float, float]) -> tuple[float, float]:
    """The ball's velocity (m/s) when it has rolled from where the view has it to ``point``
    (:func:`predict_ball`'s rolling: the same direction, slowed by rolling resistance over the
    distance); zero for a ball at rest."""
    x, y, vx, vy = view.ball
    speed = math.hypot(vx, vy)
    if speed < BALL_AT_REST_MPS:
        return 0.0, 0.0
    decel = _constants(view.config, view.field).decel
    travel = math.hypot(point[0] - x, point[1] - y)
    left = math.sqrt(max(speed * speed - 2.0 * decel * travel, 0.0))
    return vx * left / speed, vy * left / speed


#: A moving ball's meeting time is re-timed with the planner every this many calls (camera
#: ticks); in between it counts down by a tick (the robot and the ball both go on as timed).
RETIME_TICKS = 10
#: Share of the way to the newest estimate of the meeting point its smoothed estimate moves
#: each tick, and the jump (m) beyond which it is a new point (the ball was struck or bounced).
MEETING_SMOOTHING = 0.25
MEETING_JUMP_M = 0.10
#: A strike or a line-up pose within these (m, rad) of the one being driven to is kept: the
#: estimate's noise moves them by a centimetre or two from tick to tick (a rolling ball's
#: meeting point more), and the pilot, chasing them, would re-plan every few ticks (a strike
#: that never gets up to speed) or never settle into its turn on the spot (a line-up).
KEEP_M = 0.02
KEEP_RAD = math.radians(3.0)
#: Share of a_tMax of a straight run up to the hit speed (:func:`run_time`).
RUN_ACCEL_SHARE = 0.8


class Striker:
    """One robot's hits, tick after tick: the hit command of the moment, with the strike
    phase's hysteresis (:func:`approach`: a strike under way goes on while the robot is still
    behind the ball, rather than falling back to the orbit on a little noise).

    The one way hits are carried out: the built-in team's own hits and a ``HitBall`` command
    (a script's or a strategy's, which the match loop resolves) alike.
    """

    __slots__ = ("_age", "_kept", "_point", "_tau", "planned", "striking")

    def __init__(self) -> None:
        self.striking = False  # the last hit command was the strike itself (a PlanTo)
        #: ``HitBall`` strikes by the planned approach (``hit_command``'s ``planned``): off by
        #: default, as it does not yet hold the matches' floors (docs/design.md, the strike)
        self.planned = False
        self._kept: PlanTo | GoToPose | None = None  # the strike or line-up being driven to
        self._point: tuple[float, float] | None = None  # the moving ball's meeting point
        self._tau: float | None = None  # the moving ball's meeting time (s), last timed
        self._age = 0  # calls since it was timed with the planner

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
        """:func:`hit_command` on the view's field for this robot, now, meeting the ball at
        ``ball`` moving at ``ball_velocity`` (None: as it will when it has rolled there from
        where the view has it, :func:`ball_velocity_at`); ``planned``: the planned approach
        (``hit_command``'s)."""
        if ball_velocity is None:
            ball_velocity = ball_velocity_at(view, ball)
        cmd = hit_command(
            ball,
            aim,
            ball_speed,
            view.config,
            view.field,
            robot,
            self.striking,
            ball_velocity,
            planned,
        )
        self.striking = isinstance(cmd, PlanTo)
        last = self._kept
        theta = cmd.theta
        if theta is not None:  # striking, or lining up (an orbit's points are heading-free)
            if (
                last is not None
                and type(last) is type(cmd)
                and last.theta is not None
                and math.hypot(cmd.x - last.x, cmd.y - last.y) < KEEP_M
                and abs(angle_diff(theta, last.theta)) < KEEP_RAD
            ):
                return last  # the same pose: estimation noise does not move it
            self._kept = cmd
        else:
            self._kept = None
        return cmd

    def resolve(self, view: TeamView, robot: RobotView, hit: HitBall) -> PlanTo | GoToPose:
        """The command that carries out a ``HitBall`` now: strike the ball where the robot
        meets it (:meth:`meeting`), by the planned approach when ``planned``."""
        if self.planned:
            ball = self.meeting(view, robot, hit.ball_speed_mps, hit.target, hit.direction)
        else:
            ball = self.meeting(view, robot, hit.ball_speed_mps)
        if hit.target is not None:
            aim = hit.target
        else:
            assert hit.direction is not None  # HitBall's contract: a target or a direction
            aim = (ball[0] + math.cos(hit.direction), ball[1] + math.sin(hit.direction))
        return self.hit(ball, aim, hit.ball_speed_mps, view, robot, planned=self.planned)

    def meeting(
        self,
        view: TeamView,
        robot: RobotView,
        ball_speed: float,
        target: tuple[float, float] | None = None,
        direction: float | None = None,
    ) -> tuple[float, float]:
        """Where the robot meets the ball: where it is, at rest; a moving ball where it will
        be when the robot gets there. On the strike's line that is the run to it at up to the
        hit speed (:func:`run_time`, two fixed-point steps on the predicted path, no planner);
        before, the planner's intercept time (:func:`~mirosot_sim.strategy.selection.intercept`)
        re-timed every RETIME_TICKS calls from its last answer and counted down in between.
        The point is smoothed over ticks (MEETING_SMOOTHING): the estimate's velocity noise
        (a few cm/s) moves a point a third of a second ahead by centimetres from tick to tick,
        while the true meeting point stays put."""
        x, y, vx, vy = view.ball
        if math.hypot(vx, vy) < BALL_AT_REST_MPS:
            # the intercept time is kept (it is re-timed once it is RETIME_TICKS old): a ball
            # slowing to rest is estimated above and below the threshold by turns
            self._point = None
            self._age += 1
            return x, y
        if self.striking:
            vs = hit_speed_for(ball_speed, view.config, view.field)
            d = contact_offset(view.config, view.field)
            tau = 0.0 if self._tau is None or (target is None and direction is None) else self._tau
            for _ in range(INTERCEPT_ITERATIONS):
                px, py = predict_ball(view, min(tau, INTERCEPT_HORIZON_S))
                tau = strike_time(robot, (px, py), d, vs, view.config, target, direction)
            self._tau, self._age = tau, 0
            point = predict_ball(view, min(tau, INTERCEPT_HORIZON_S))
        else:
            point = self._timed(view, robot)
        last = self._point
        if last is not None and math.hypot(point[0] - last[0], point[1] - last[1]) < MEETING_JUMP_M:
            k = MEETING_SMOOTHING
            point = (last[0] + k * (point[0] - last[0]), last[1] + k * (point[1] - last[1]))
        self._point = point
        return point

    def _timed(self, view: TeamView, robot: RobotView) -> tuple[float, float]:
        """The meeting point from the planner's intercept time, re-timed every RETIME_TICKS."""
        from mirosot_sim.strategy.selection import intercept  # selection builds on this module

        dt = 1.0 / view.config.physics.camera_rate_hz
        if self._tau is None or self._age >= RETIME_TICKS:
            guess = 0.0 if self._tau is None else max(self._tau - dt, dt)
            self._tau, point = intercept(view, robot, guess)
            self._age = 1
            return point
        self._tau = max(self._tau - dt, 0.0)
        self._age += 1
        return predict_ball(view, min(self._tau, INTERCEPT_HORIZON_S))


def strike_time(
    robot: RobotView,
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
    (the planner's own travel time, :func:`~mirosot_sim.strategy.travel.travel_time`) and the
    run-in at the hit speed. Without an aim, the straight run."""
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
    from mirosot_sim.strategy.travel import travel_time  # travel builds on the planner

    back = offset + PLANNED_RUN_IN_M
    run_in = (ball[0] - back * c, ball[1] - back * s, direction)
    return travel_time(robot, run_in, vs, config) + PLANNED_RUN_IN_M / vs


def run_time(distance: float, v0: float, vs: float, config: Config) -> float:
    """Seconds to run ``distance`` (m) straight from ``v0`` (m/s), speeding up at the share of
    a_tMax a plan may use (the pilot's REACHABLE_SHARE) to ``vs`` and on at ``vs``."""
    a = config.planner.at_max_mps2 * RUN_ACCEL_SHARE
    v0 = min(max(v0, 0.0), vs)
    speeding = (vs * vs - v0 * v0) / (2.0 * a)
    if distance <= speeding:
        return (math.sqrt(v0 * v0 + 2.0 * a * distance) - v0) / a
    return (vs - v0) / a + (distance - speeding) / vs
