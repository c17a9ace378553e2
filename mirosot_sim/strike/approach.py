"""The strike's approach: where the robot goes before it strikes, and the contact pose itself
(metres, m/s, radians; the frame of the ball and the aim given).

A robot behind the ball, in line and facing the aim, strikes: it is sent to the contact pose
(:class:`Contact`: the pilot plans onto the line of the hit and runs the rest straight,
:mod:`mirosot_sim.strike.phases`). Any other first goes round the ball (:func:`approach`: the
orbit's heading-free points, then the line-up pose behind the ball, a :class:`Detour`), or, by
the planned approach, strikes from where it is whenever the paper's cubic onto the line clears
the ball and the walls (:func:`plan_clears_ball`). Near a wall the hit direction is the
reachable one nearest the aim (:func:`reachable_direction`), the line-up point where the robot
can still turn round (:func:`back_line_reach`); a robot with a corner on a wall that faces into
it can neither drive on nor turn (:func:`facing_a_wall`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.planning import cubic_control_points, paper_sides
from mirosot_sim.strike.model import RUN_UP_M, HitConstants, Mover, constants, strike_for

#: The approach: how far off the line a robot may be and still strike (m, and per metre
#: behind), and the speed at the approach points (m/s).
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
#: of the hit, the robot runs the rest straight at the hit speed (``phases.RunIn``).
RUN_IN_M = 0.10
#: ... and that of a strike by the planned approach (m): its plan comes onto the line from
#: anywhere round the ball, and ends turning harder.
PLANNED_RUN_IN_M = 0.15
STRIKING_ALIGNED_COS = math.cos(math.radians(60.0))  # ... and keeps striking within this
#: Share of a_tMax of a straight run up to the hit speed (``meeting.run_time``,
#: :func:`plan_clears_ball`).
RUN_ACCEL_SHARE = 0.8
#: What a robot lined up behind the ball may fall short of its point by (m) and still strike.
LINE_UP_SLACK_M = 0.01
#: A robot's front is into a wall when a step of WALL_STEP_M (m) forwards would bring its centre
#: within its half diagonal of the walls (:func:`facing_a_wall`).
WALL_STEP_M = 0.01


class Contact(NamedTuple):
    """The strike itself: the robot's centre at contact (m), its heading there (rad, the face's
    normal), the hit speed (m/s) and whether it comes by the planned approach."""

    x: float
    y: float
    theta: float
    speed_mps: float
    planned: bool = False


class Detour(NamedTuple):
    """A point to go to before the strike (m), with a heading (rad; None: free, an orbit's
    point) and the speed to arrive at (m/s)."""

    x: float
    y: float
    theta: float | None
    speed_mps: float


def hit_pose(
    ball: tuple[float, float],
    aim: tuple[float, float],
    ball_speed: float,
    config: Config,
    field: Field | None = None,
    robot: Mover | None = None,
    striking: bool = False,
    ball_velocity: tuple[float, float] = (0.0, 0.0),
    planned: bool = False,
) -> Contact | Detour:
    """The contact pose (:class:`Contact`) that meets the ball at ``ball`` and sends it towards
    ``aim`` at the wanted ball speed; ``ball_velocity``: the ball's there and then (m/s), for
    which the body's heading and speed at contact are corrected (:func:`strike_for`).

    With ``field``, a ball near a wall is struck along the reachable direction closest to the
    aim: the robot's centre at contact must be inside the field by a half robot, or the robot
    would push the ball into the wall (it cannot get between them). With ``robot``, a robot
    that is not behind the ball first goes round it (:func:`approach`): a path from in front
    of the ball to the contact point would run through the ball. With both, the points of
    that detour (:class:`Detour`) are kept where a robot can stand
    (``Field.nearest_clear_point``). ``planned``: a robot strikes from where it is whenever the
    pilot's plan onto the line of the hit clears the ball and the walls
    (:func:`plan_clears_ball`), and goes round the ball only where it does not.
    """
    wanted = math.atan2(aim[1] - ball[1], aim[0] - ball[0])
    theta2, vs = strike_for(wanted, ball_speed, ball_velocity, config, field)
    k = constants(config, field)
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
            return Detour(tx, ty, detour.theta, detour.speed_mps)
    return Contact(
        ball[0] - d * math.cos(theta2),
        ball[1] - d * math.sin(theta2),
        theta2,
        vs,
        planned,
    )


#: Parameters at which a planned approach is checked against the ball.
CLEARANCE_U = tuple(i / 15.0 for i in range(1, 15))
#: Room (m) a planned approach keeps between the robot's half diagonal and the ball.
BALL_CLEARANCE_M = 0.015


def plan_clears_ball(
    robot: Mover,
    ball: tuple[float, float],
    theta2: float,
    vs: float,
    k: HitConstants,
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


def approach(
    robot: Mover,
    ball: tuple[float, float],
    theta2: float,
    offset: float,
    size: float,
    striking: bool = False,
    room: float = RUN_IN_M + STRIKE_ROOM_M,
    run_up: float | None = None,
    tight: bool = False,
) -> Detour | None:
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
        return Detour(ball[0] - run_up * c, ball[1] - run_up * s, theta2, APPROACH_SPEED_MPS)
    radius = offset + size
    if not tight:
        radius = min(max(distance, radius), radius + RUN_UP_M)
    step = math.copysign(min(abs(delta), ORBIT_STEP), delta)
    target = phi + step
    tx, ty = ball[0] + radius * math.cos(target), ball[1] + radius * math.sin(target)
    # heading free: the pose controller then runs the straight chord to the point, which keeps
    # r cos(ORBIT_STEP / 2) from the ball; asked to arrive along the circle's tangent it swings
    # out on an arc (backwards, when the robot faces away) that can cut through the ball
    return Detour(tx, ty, None, APPROACH_SPEED_MPS)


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


def facing_a_wall(
    field: Field, x: float, y: float, theta: float, reach: float, backs_off: bool = False
) -> bool:
    """Whether a robot at (``x``, ``y``) heading ``theta`` may have a corner on a wall and
    faces into it: a step of WALL_STEP_M forwards would bring its centre nearer the walls than
    ``reach`` (its half diagonal, m); ``backs_off``: and one backwards would not (it can back
    away from that wall). Pinned so, it can neither drive on nor turn (the corner would go into
    the wall): the pose controller backs it off (``backs_off``), a push at the ball becomes a
    strike from a run-up (seen: a push held for 10 s against the side wall beside a ball
    pinned there, a free ball)."""
    if field.clear_of_walls(x, y, reach + WALL_STEP_M):
        return False  # the common case: far from every wall
    dx, dy = WALL_STEP_M * math.cos(theta), WALL_STEP_M * math.sin(theta)
    if field.clear_of_walls(x + dx, y + dy, reach):
        return False
    return not backs_off or field.clear_of_walls(x - dx, y - dy, reach)
