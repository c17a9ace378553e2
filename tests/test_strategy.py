"""Decision layer: travel-time estimates, who goes to the ball, hit geometry and speeds."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.field import Field
from mirosot_sim.planning import (
    BezierCurve,
    Limits,
    cubic_control_points,
    paper_sides,
    plan_path,
)
from mirosot_sim.planning.plan import run_profile
from mirosot_sim.strategy import actions
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import GoToPose, HitBall, PlanTo, WheelSpeeds
from mirosot_sim.strategy.default import (
    AREA_CLEARANCE,
    KEEPER_LINE_OFFSET_M,
    PUSH_BALL_M,
    PUSH_CONTACT,
    SHOVE_DISTANCE,
    STUCK_S,
    WAIT_BESIDE_AREA,
    DefaultStrategy,
    _make_layout,
    _pushing,
)
from mirosot_sim.strategy.selection import ArrivalSelector, earliest_arrival, intercept
from mirosot_sim.strike import approach, model
from mirosot_sim.strike.travel import (
    ESTIMATE_SAMPLES,
    UNIFORM_U,
    profile_time,
    travel_time,
)

CONFIG = default_config()
FIELD = Field(CONFIG.field)


def robot(rid: str, x: float, y: float, theta: float, speed: float = 0.0) -> RobotView:
    return RobotView(rid, x, y, theta, speed * math.cos(theta), speed * math.sin(theta), 0.0)


def pair(values: np.ndarray) -> tuple[float, float]:
    """Two random numbers as the floats of a position."""
    return float(values[0]), float(values[1])


def view(own: tuple[RobotView, ...], ball: tuple[float, float]) -> TeamView:
    return TeamView(0.0, "home", own, (), np.array(ball), np.zeros(2), FIELD, CONFIG)


def test_travel_time_is_the_planners_within_a_few_percent() -> None:
    rng = np.random.default_rng(3)
    limits = Limits.from_config(CONFIG.planner)
    ratios = []
    for _ in range(40):
        r = robot("home2", *pair(rng.uniform(-0.5, 0.5, 2)), rng.uniform(-3, 3), rng.uniform(0, 1))
        target = (*pair(rng.uniform(-0.5, 0.5, 2)), rng.uniform(-3, 3))
        if math.hypot(target[0] - r.x, target[1] - r.y) < 0.2:
            continue
        fine = plan_path((r.x, r.y, r.theta), r.speed, target, 0.6, limits, method="paper")
        estimate = travel_time(r, target, 0.6, CONFIG)
        ratios.append((estimate - fine.arrival_shortfall_mps) / fine.travel_time)
    assert np.median(np.abs(np.array(ratios) - 1.0)) < 0.05


def test_the_robot_that_arrives_first_goes_even_if_further() -> None:
    # home2 is nearer (0.22 m) but beside the ball facing away from it; home3 is further
    # (0.45 m) but already running at it at 1 m/s: 0.41 s against 0.55 s by the planner
    ball = (0.2, 0.0)
    near_wrong_way = robot("home2", 0.0, 0.1, math.pi)
    far_right_way = robot("home3", -0.25, 0.0, 0.0, speed=1.0)
    v = view((robot("home1", -0.7, 0.0, 0.0), near_wrong_way, far_right_way), ball)
    chosen, _ = ArrivalSelector().select(v, (near_wrong_way, far_right_way))
    assert chosen == "home3"


def test_selection_holds_its_choice_within_the_hysteresis() -> None:
    ball = (0.2, 0.0)
    a, b = robot("home2", -0.10, 0.0, 0.0), robot("home3", -0.11, 0.02, 0.0)
    selector = ArrivalSelector(hysteresis_s=0.25, period_ticks=1)
    first, _ = selector.select(view((robot("home1", -0.7, 0, 0), a, b), ball), (a, b))
    # the other robot is now a hair nearer: not enough to take over
    a2 = robot(a.id, -0.12, 0.0, 0.0) if first == a.id else a
    b2 = robot(b.id, -0.12, 0.02, 0.0) if first == b.id else b
    again, _ = selector.select(view((robot("home1", -0.7, 0, 0), a2, b2), ball), (a2, b2))
    assert again == first


def test_after_a_restart_the_choice_is_made_afresh_until_the_view_shows_the_placement() -> None:
    """The referee places everyone at a restart; for the camera's latency the view shows where
    they were. The attacker is chosen again, without hysteresis, on each of those ticks: the
    robot placed behind the ball takes the kick, not the one chosen from the stale view."""
    keeper = robot("home1", -0.7, 0.0, 0.0)
    selector = ArrivalSelector(hysteresis_s=0.25, period_ticks=15)
    stale_a, stale_b = robot("home2", 0.30, 0.0, 0.0), robot("home3", -0.30, 0.0, 0.0)
    ball = (0.375, 0.0)
    first = dataclasses.replace(view((keeper, stale_a, stale_b), ball), restart="penalty")
    assert selector.select(first, (stale_a, stale_b))[0] == "home2"
    placed_a, placed_b = robot("home2", -0.30, 0.0, 0.0), robot("home3", 0.30, 0.0, 0.0)
    chosen = []
    for _ in range(CONFIG.vision.latency_frames + 1):
        v = view((keeper, placed_a, placed_b), ball)
        chosen.append(selector.select(v, (placed_a, placed_b))[0])
    assert chosen[-1] == "home3"  # 0.6 m nearer: held by hysteresis for 14 more ticks before
    # afterwards the hysteresis holds the fresh choice again
    near_a = robot("home2", 0.29, 0.0, 0.0)
    assert selector.select(view((keeper, near_a, placed_b), ball), (near_a, placed_b))[0] == (
        "home3"
    )


def test_earliest_arrival_bounds_the_intercept_time_from_below() -> None:
    """The selector skips timing a robot whose bound already loses by the hysteresis: that is
    only the same choice if the bound never exceeds the intercept time (500 situations, half
    of them with the ball rolling, some beyond the goal line)."""
    rng = np.random.default_rng(11)
    slack: dict[bool, list[float]] = {True: [], False: []}
    for k in range(500):
        x, y = pair(rng.uniform(-0.7, 0.7, 2))
        r = robot("home2", x, y, rng.uniform(-3, 3), rng.uniform(0, 1.4))
        ball = (float(rng.uniform(-0.8, 0.8)), float(rng.uniform(-0.6, 0.6)))
        rolling = k % 2 == 1
        ball_velocity = rng.uniform(-2, 2, 2) if rolling else np.zeros(2)
        v = TeamView(0.0, "home", (r,), (), np.array(ball), ball_velocity, FIELD, CONFIG)
        for guess in (0.0, float(rng.uniform(0.1, 3.0))):
            tau, _ = intercept(v, r, guess)
            slack[rolling].append(tau - earliest_arrival(v, r))
    assert min(slack[True]) >= 0.0 and min(slack[False]) >= 0.0
    # and it is not vacuous: for a resting ball it is 0.74 s short in the median (random
    # headings: most of these robots must turn round first)
    assert np.median(slack[False]) < 1.0


def test_hit_speed_inverts_the_body_collision() -> None:
    # 1 m/s of robot sends a resting ball off at (1 + e) m_r / (m_r + m_b): 1.393 m/s by default
    assert model.ball_speed_after_hit(1.0, CONFIG) == pytest.approx(1.393, abs=1e-3)
    assert model.hit_speed_for(1.393, CONFIG) == pytest.approx(1.0, abs=1e-3)
    assert model.hit_speed_for(10.0, CONFIG) == CONFIG.planner.vmax_mps  # clamped


def test_hit_point_is_behind_the_ball_along_the_aim() -> None:
    cmd = actions.hit_command((0.0, 0.0), (0.5, 0.0), 1.0, CONFIG)
    assert cmd.x == pytest.approx(-model.contact_offset(CONFIG))
    assert cmd.y == pytest.approx(0.0) and cmd.theta == pytest.approx(0.0)


def test_a_ball_by_the_wall_is_struck_along_it() -> None:
    # ball 5 cm from the top wall, aim straight away from the wall: the robot's centre would
    # have to stand 1 cm behind the wall, so the hit turns until the contact point is reachable
    ball = (0.0, FIELD.half_width - 0.05)
    cmd = actions.hit_command(ball, (0.0, -0.6), 1.0, CONFIG, FIELD)
    assert isinstance(cmd, PlanTo)
    assert FIELD.signed_distance([[cmd.x, cmd.y]])[0] >= CONFIG.robot.size_m / 2
    assert abs(cmd.theta + math.pi / 2) >= math.radians(60)


def test_a_robot_in_front_of_the_ball_goes_round_it() -> None:
    ball = (0.0, 0.0)
    in_front = robot("home2", 0.15, 0.0, math.pi)  # between the ball and the aim, facing it
    cmd = actions.hit_command(ball, (0.7, 0.0), 1.0, CONFIG, FIELD, in_front)
    # not a strike through the ball: a point on a circle round it, off the line
    assert math.hypot(cmd.x - ball[0], cmd.y - ball[1]) > model.contact_offset(CONFIG)
    assert abs(cmd.y) > 0.05
    behind = robot("home2", -0.3, 0.0, 0.0)
    strike = actions.hit_command(ball, (0.7, 0.0), 1.0, CONFIG, FIELD, behind)
    assert strike.x == pytest.approx(-model.contact_offset(CONFIG))


def test_the_travel_estimate_is_run_profile_on_its_grid_to_the_bit() -> None:
    """``profile_time`` skips the curve object and the profile arrays, not a rounding step."""
    rng = np.random.default_rng(5)
    limits = Limits.from_config(CONFIG.planner)
    for k in range(300):
        p, s = tuple(rng.uniform(-0.7, 0.7, 2)), tuple(rng.uniform(-0.7, 0.7, 2))
        theta1, theta2 = rng.uniform(-3.2, 3.2, 2)
        v0 = 0.0 if k % 5 == 0 else float(rng.uniform(0.0, limits.vmax))
        vs = 0.0 if k % 7 == 0 else float(rng.uniform(0.0, limits.vmax))
        d1, d2, _ = paper_sides(p, theta1, s, theta2, v0, vs, limits)
        cp = cubic_control_points(p, theta1, s, theta2, d1, d2)
        ref = run_profile(BezierCurve(cp), v0, vs, limits, ESTIMATE_SAMPLES, u=UNIFORM_U)
        assert profile_time(cp, v0, vs, limits) == (ref.travel_time, ref.arrival_margin)


def test_the_view_keeps_its_ball_floats() -> None:
    v = view((robot("home1", -0.7, 0.0, 0.0),), (0.25, -0.5))
    assert v.ball == (0.25, -0.5, 0.0, 0.0) and v.ball is v.ball
    moved = dataclasses.replace(v, ball_position=np.array((0.1, 0.2)))
    assert moved.ball == (0.1, 0.2, 0.0, 0.0)


def test_wall_directions_and_shot_aims_match_their_plain_definitions() -> None:
    """``reachable_direction`` and ``shot_aim`` against a literal reading of their docstrings
    (Field.clear_of_walls for every direction; every aim scored)."""
    rng = np.random.default_rng(8)
    d, size = model.contact_offset(CONFIG), CONFIG.robot.size_m
    hl, hw = FIELD.half_length, FIELD.half_width
    width = size / 2.0 + CONFIG.ball.diameter_m / 2.0
    for _ in range(400):
        ball = (float(rng.uniform(-hl, hl)), float(rng.uniform(-hw, hw)))
        theta2 = float(rng.uniform(-math.pi, math.pi))
        expected = next(
            (
                theta2 + step
                for step in approach.WALL_DIRECTION_STEPS
                if FIELD.clear_of_walls(
                    ball[0] - d * math.cos(theta2 + step),
                    ball[1] - d * math.sin(theta2 + step),
                    0.5 * size + 0.005,
                )
            ),
            theta2,
        )
        assert approach.reachable_direction(ball, theta2, d, size, FIELD) == expected

        own = tuple(robot(f"home{i}", *pair(rng.uniform(-0.8, 0.8, 2)), 0.0) for i in (1, 2, 3))
        opponents = tuple(robot(f"away{i}", *pair(rng.uniform(0.0, hl, 2)), 0.0) for i in (1, 2, 3))
        v = TeamView(0.0, "home", own, opponents, np.array(ball), np.zeros(2), FIELD, CONFIG)
        keeper = min(opponents, key=lambda r: (hl - r.x) ** 2 + r.y * r.y)
        gw = FIELD.goal_half_width - CONFIG.ball.diameter_m
        blockers = tuple(r for r in opponents + own if r.id != "home2")
        scored = []
        for aim in [(hl + 0.02, y) for y in (-0.6 * gw, 0.0, 0.6 * gw)]:
            clear = actions.line_is_clear(ball, aim, blockers, width)
            scored.append(((1.0 if clear else 0.0) + abs(aim[1] - keeper.y), aim, clear))
        best = max(scored, key=lambda s: s[0])  # the first of equal scores, as shot_aim
        assert actions.shot_aim(v, ball, "home2") == (best[1], best[2])


@pytest.mark.parametrize(("heading_deg", "speed"), [(180.0, 0.25), (90.0, None), (0.0, None)])
def test_field_players_slow_down_only_when_running_at_their_own_area(
    heading_deg: float, speed: float | None
) -> None:
    """The ball rests in the own goal area (the keeper's ball): the attacker waits beside the
    area on the ball's side, out of the way of opponents driving at the ball (waiting in front
    of the area, it was shoved in: a penalty). Running at the area at 1 m/s it goes there at
    0.25 m/s at most (at full speed it overshot into the area); running along it or away, it
    keeps its speed."""
    keeper = robot("home1", -0.70, 0.0, math.pi / 2)
    runner = robot("home2", -0.25, 0.10, math.radians(heading_deg), speed=1.0)
    v = view((keeper, runner, robot("home3", 0.40, -0.30, 0.0)), (-0.68, 0.05))
    cmd = DefaultStrategy("home", {}, np.random.default_rng(0)).decide(v)["home2"]
    _, _, front, side = FIELD.goal_area_rect(-1)
    beside = side + WAIT_BESIDE_AREA * CONFIG.robot.size_m  # 0.50 m: outside AREA_CLEARANCE
    assert WAIT_BESIDE_AREA > AREA_CLEARANCE
    assert isinstance(cmd, GoToPose)
    assert (cmd.x, cmd.y) == pytest.approx((front, beside))
    assert cmd.speed_mps == speed


@pytest.mark.parametrize(
    ("opponent_xy", "heading_deg", "keeper", "stops"),
    [
        ((0.55, 0.10), 0.0, True, True),  # 5 cm in front of their area, 9 cm ahead: stops
        ((0.55, 0.10), 180.0, True, False),  # behind it, moving away: goes on
        ((0.60, 0.0), 0.0, False, False),  # their keeper come out, the ball between: a strike
        ((0.30, 0.10), 0.0, True, False),  # far from their area (x 0.30 < 0.525): goes on
    ],
)
def test_a_field_player_does_not_shove_an_opponent_into_its_goal_area(
    opponent_xy: tuple[float, float], heading_deg: float, keeper: bool, stops: bool
) -> None:
    """Driving at 0.5 m/s at an opponent within SHOVE_DISTANCE robot sizes that is within a
    robot size of its own goal area (front edge x = 0.60 m) while their keeper is in it, a
    field player stops (both wheels 0): shoved in beside its keeper, the opponent is a second
    defender there, a penalty. With the ball on the way (a penalty kick at a keeper come out)
    it strikes through it: it goes on."""
    size = CONFIG.robot.size_m
    ox, oy = opponent_xy
    gap = 0.09  # centre to centre (m), on the opponent's -x side
    assert gap < SHOVE_DISTANCE * size
    mover = robot("home2", ox - gap, oy, math.radians(heading_deg), speed=0.5)
    own = (robot("home1", -0.68, 0.0, math.pi / 2), mover, robot("home3", -0.2, -0.3, 0.0))
    opponents = (robot("away2", ox, oy, math.pi),)
    ball = (0.0, 0.4)
    if keeper:
        opponents += (robot("away1", 0.68, -0.15, math.pi / 2),)
    else:  # on the line from the mover to the opponent, at the mover's front
        ball = (ox - gap + 0.055, oy)
    v = TeamView(0.0, "home", own, opponents, np.array(ball), np.zeros(2), FIELD, CONFIG)
    cmd = DefaultStrategy("home", {}, np.random.default_rng(0)).decide(v)["home2"]
    assert (cmd == WheelSpeeds(0.0, 0.0)) is stops


@pytest.mark.parametrize(
    ("other_xy", "velocity", "ball", "pushes"),
    [
        ((0.085, 0.0), (0.0, 0.0), (0.5, 0.3), True),  # touching, on the way to the target
        ((0.0, 0.085), (0.0, 0.5), (0.5, 0.3), True),  # beside the way, but moving into it
        ((0.0, 0.085), (0.0, 0.0), (0.5, 0.3), False),  # beside the way, standing
        ((-0.085, 0.0), (0.0, 0.0), (0.5, 0.3), False),  # behind it
        ((0.13, 0.0), (0.0, 0.0), (0.5, 0.3), False),  # not touching (1.73 robot sizes)
        ((0.085, 0.0), (0.0, 0.0), (0.14, 0.0), False),  # the ball at the other robot
        ((0.085, 0.0), (0.0, 0.0), (0.05, 0.04), False),  # the ball at this robot
    ],
)
def test_a_field_player_does_not_push_a_robot_it_touches_away_from_the_ball(
    other_xy: tuple[float, float],
    velocity: tuple[float, float],
    ball: tuple[float, float],
    pushes: bool,
) -> None:
    """Going to a pose 0.3 m ahead, a field player that touches another robot (centre within
    PUSH_CONTACT robot sizes) on its way, or that it moves into, holds instead when the ball is
    more than PUSH_BALL_M from both: in a full match most skid was wheels pushing a robot (its
    wheels spin, the pushed one's are dragged). Near the ball it contests it."""
    assert 0.085 < PUSH_CONTACT * CONFIG.robot.size_m < 0.13 and PUSH_BALL_M < 0.14
    mover = RobotView("home3", 0.0, 0.0, 0.0, velocity[0], velocity[1], 0.0)
    other = robot("away2", *other_xy, math.pi)
    v = TeamView(0.0, "home", (mover,), (other,), np.array(ball), np.zeros(2), FIELD, CONFIG)
    assert _pushing(v, mover, GoToPose(0.3, 0.0, None)) is pushes
    assert not _pushing(v, mover, PlanTo(0.3, 0.0, 0.0, 1.0))  # a strike goes on


def test_a_field_player_going_beside_its_area_goes_round_its_front_edge() -> None:
    """From beside the own goal area (x 0.10 m in front of its front edge) to the other side
    of it, level with the front edge (the attacker's wait for the keeper's ball): the straight
    way runs 3 cm from the area and a robot on it grazed the area (a penalty, with the keeper
    in it). It goes out to the edge of the field players' clearance first; once beside the
    area on the target's side, to the target."""
    layout = _make_layout(FIELD, CONFIG)
    target = GoToPose(layout.area_x, 0.50, None)
    start = robot("home2", -0.50, -0.45, math.pi / 2)
    cmd = DefaultStrategy._keep_out_of_own_area(layout, start, target)
    assert cmd == GoToPose(layout.edge_x, 0.50, None)
    beside = robot("home2", -0.50, 0.45, math.pi / 2)
    assert DefaultStrategy._keep_out_of_own_area(layout, beside, target) == target
    upfield = robot("home2", 0.0, -0.45, math.pi / 2)  # in front of the area: a straight way
    assert DefaultStrategy._keep_out_of_own_area(layout, upfield, target) == target


def test_the_supporter_keeps_its_distance_from_the_attacker_itself() -> None:
    """The ball in the corner beside the own area: the attacker runs up to it along the area's
    front edge, and the blocking supporter's spot lay there too (they pushed each other 6% of
    a full match). The supporter's target moves upfield of the attacker by SUPPORT_SPACING."""
    layout = _make_layout(FIELD, CONFIG)
    attacker = robot("home2", -0.46, 0.40, math.pi)
    attack = GoToPose(layout.edge_x, 0.45, None, 0.8)
    block = GoToPose(-0.45, 0.41, 2.4)
    moved = DefaultStrategy._apart_from(block, attack, attacker, layout)
    assert isinstance(moved, GoToPose)
    assert moved.x == pytest.approx(attacker.x + layout.spacing)
    assert (moved.y, moved.theta) == (block.y, block.theta)
    far = GoToPose(-0.2, -0.3, 0.0)
    assert DefaultStrategy._apart_from(far, attack, attacker, layout) == far


def test_going_round_a_ball_in_a_corner_aims_at_reachable_points() -> None:
    """The ball rests by the end wall near a corner (seen in a match: the attacker chased a
    point of its orbit 11 cm beyond the side wall and stayed pinned in the corner until the
    free ball). Every point it is sent to is clear of the walls by half a robot."""
    ball = (0.724, 0.470)
    half = CONFIG.robot.size_m / 2.0
    rng = np.random.default_rng(5)
    for _ in range(200):
        r = robot("home3", *pair(rng.uniform([0.3, 0.2], [0.7, 0.6])), rng.uniform(-3, 3))
        if math.hypot(r.x - ball[0], r.y - ball[1]) < 0.06 or not FIELD.clear_of_walls(
            r.x, r.y, half
        ):
            continue
        cmd = actions.hit_command(ball, (0.77, 0.0), 1.5, CONFIG, FIELD, r)
        assert FIELD.clear_of_walls(cmd.x, cmd.y, half - 1e-9), (r, cmd)


def test_selection_skipping_robots_chooses_as_timing_every_robot() -> None:
    """The selector does not time a robot whose earliest arrival already loses by the
    hysteresis: over 300 situations its choice is the one from timing both robots."""
    rng = np.random.default_rng(21)
    skipped = 0
    for _ in range(300):
        a, b = (
            robot(rid, *pair(rng.uniform(-0.7, 0.7, 2)), rng.uniform(-3, 3), rng.uniform(0, 1.2))
            for rid in ("home2", "home3")
        )
        ball = (float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-0.5, 0.5)))
        v = TeamView(
            0.0,
            "home",
            (robot("home1", -0.7, 0, 0), a, b),
            (),
            np.array(ball),
            rng.uniform(-0.5, 0.5, 2),
            FIELD,
            CONFIG,
        )
        selector = ArrivalSelector(hysteresis_s=0.25, period_ticks=1)
        selector.current = a.id
        chosen, _ = selector.select(v, (a, b))
        tau_a, tau_b = intercept(v, a)[0], intercept(v, b)[0]
        assert chosen == (b.id if tau_b < tau_a - 0.25 else a.id)
        skipped += b.id not in selector._tau
    assert skipped > 30  # and the skip does happen


def test_a_strike_under_way_goes_on_where_a_fresh_one_would_line_up() -> None:
    """The strike phase's hysteresis lives in ``Striker``: the default team's hits and a
    ``HitBall``'s go through it."""
    ball, aim = (0.0, 0.0), (0.7, 0.0)
    d = model.contact_offset(CONFIG)  # 0.0585 m
    lined_up = robot("home2", -0.3, 0.0, 0.0)  # behind the ball, in line, facing the aim
    close = robot("home2", -0.5 * d, 0.01, 0.0)  # half the contact offset behind: too close
    striker = actions.Striker()
    fresh_view = view((close,), ball)
    first = actions.Striker().hit(ball, aim, 1.0, fresh_view, close)
    assert isinstance(first, GoToPose)  # not lined up yet: back to the run-up point
    assert first.x == pytest.approx(-(d + model.RUN_UP_M))  # 0.3085 m behind the ball
    strike = striker.hit(ball, aim, 1.0, view((lined_up,), ball), lined_up)
    assert isinstance(strike, PlanTo) and striker.striking
    assert strike.x == pytest.approx(-d) and strike.speed_mps == model.hit_speed_for(1.0, CONFIG)
    kept = striker.hit(ball, aim, 1.0, fresh_view, close)  # the same place, mid-strike
    assert isinstance(kept, PlanTo) and striker.striking
    # a HitBall towards the same aim resolves through the same striker
    resolved = striker.resolve(fresh_view, close, HitBall(target=aim, ball_speed_mps=1.0))
    assert resolved == kept
    turned = robot("home2", -0.5 * d, 0.01, math.radians(70.0))  # facing away: strike over
    assert isinstance(striker.hit(ball, aim, 1.0, fresh_view, turned), GoToPose)
    assert not striker.striking


def test_a_hit_ball_needs_a_target_or_a_direction() -> None:
    with pytest.raises(ValueError, match="one of them"):
        HitBall()
    with pytest.raises(ValueError, match="one of them"):
        HitBall(target=(0.7, 0.0), direction=0.0)
    assert HitBall(direction=0.5).direction == 0.5


# --- the commands' checks and the default team's parameters ---------------------------------------
def test_command_checks_accept_the_edges_of_each_range_and_refuse_beyond() -> None:
    from mirosot_sim.strategy.commands import (
        CommandLimits,
        FollowWaypoints,
        Hold,
        WheelSpeeds,
        command_problem,
    )

    limits = CommandLimits.of(default_config())
    assert limits == CommandLimits(reach_m=1.5, wheel_mps=2.5, speed_mps=2.5, ball_speed_mps=5.0)
    fine = [
        Hold(),
        WheelSpeeds(-2.5, 2.5),
        WheelSpeeds(np.float32(1.0), 1),  # numpy scalars and ints are numbers
        GoToPose(1.5, -1.5, 7.0, 0.0),
        PlanTo(0.0, 0.0, -20.0, 2.5, "fast"),
        FollowWaypoints(((0.0, 0.0), (1.5, 1.5)), 2.5),
        FollowWaypoints([[0.1, 0.2]]),  # lists of lists work as tuples do
        HitBall(target=(0.75, 0.0), ball_speed_mps=5.0),
        HitBall(direction=-math.pi),
    ]
    assert [command_problem(c, limits) for c in fine] == [None] * len(fine)
    bad = {
        WheelSpeeds(2.5000001, 0.0): "WheelSpeeds.left_mps must be a finite number within "
        "[-2.5, 2.5] m/s, got 2.5000001",
        WheelSpeeds(0.0, True): "WheelSpeeds.right_mps must be a number, got bool True",  # type: ignore[arg-type]
        GoToPose(0.0, 0.0, math.inf): "GoToPose.theta must be a finite number, got inf",
        GoToPose(math.nan, 0.0): "GoToPose.x must be a finite number within [-1.5, 1.5] m",
        GoToPose(0.0, 0.0, None, math.inf): "GoToPose.speed_mps must be a finite number",
        WheelSpeeds(0.0, -math.inf): "WheelSpeeds.right_mps must be a finite number",
        PlanTo(0.0, 0.0, -math.inf, 1.0): "PlanTo.theta must be a finite number, got -inf",
        PlanTo(0.0, 1.6, 0.0, 1.0): "PlanTo.y must be a finite number within [-1.5, 1.5] m",
        PlanTo(0.0, 0.0, 0.0, math.nan): "PlanTo.speed_mps must be a finite number within",
        GoToPose(0.0, 0.0, None, -0.1): "GoToPose.speed_mps must be a finite number within "
        "[0, 2.5] m/s, got -0.1",
        PlanTo(0.0, 0.0, 0.0, 1.0, "slow"): "PlanTo.method must be one of paper, min-time, "
        "fast, got 'slow'",
        FollowWaypoints(()): "FollowWaypoints.points must be a non-empty sequence of (x, y), "
        "got ()",
        FollowWaypoints(((0.0, 0.0, 0.0),)): "FollowWaypoints.points[0] must be a point (x, y)",
        HitBall(target=(0.0, 0.0), ball_speed_mps=5.5): "HitBall.ball_speed_mps must be a "
        "finite number within [0, 5] m/s, got 5.5",
    }
    for command, problem in bad.items():
        found = command_problem(command, limits)
        assert found is not None and found.startswith(problem), (command, found)
    both = HitBall(target=(0.0, 0.0))
    object.__setattr__(both, "direction", 1.0)  # past __post_init__: the check still sees it
    assert command_problem(both, limits) == "HitBall needs a target or a direction (one of them)"


def test_the_default_teams_params_are_read_strictly_also_from_code() -> None:
    from mirosot_sim.errors import InputError
    from mirosot_sim.strategy.default import DefaultParams
    from mirosot_sim.strategy.registry import strategy_params

    rng = np.random.default_rng(0)
    team = DefaultStrategy("home", {"aggression": 1.5, "selection_period_ticks": 30}, rng)
    assert (team.aggression, team.shot_speed, team.selector.period_ticks) == (
        1.5,
        actions.SHOT_SPEED_MPS,
        30,
    )
    assert strategy_params(DefaultStrategy, {}) == DefaultParams()
    with pytest.raises(InputError, match=r"params.agression: unknown key 'agression' \(did you"):
        DefaultStrategy("home", {"agression": 1.5}, rng)
    with pytest.raises(InputError, match=r"params.hysteresis_s: must be >= 0, got -1"):
        DefaultStrategy("home", {"hysteresis_s": -1}, rng)


def test_the_keeper_clears_a_resting_ball_just_outside_its_area() -> None:
    """4 cm in front of the own goal area the ball is the keeper's (the field players wait
    beside the area): the keeper goes for it instead of staying on its line (seen against
    strikers: nobody touched it for 10 s, a free ball)."""
    keeper = robot("home1", -0.70, 0.0, math.pi / 2)
    v = view(
        (keeper, robot("home2", -0.30, 0.40, 0.0), robot("home3", 0.2, 0.0, 0.0)), (-0.56, 0.03)
    )
    cmd = DefaultStrategy("home", {}, np.random.default_rng(0)).decide(v)["home1"]
    assert FIELD.in_goal_area(-0.56, 0.03) == 0
    on_line = GoToPose(-FIELD.half_length + KEEPER_LINE_OFFSET_M, 0.015, math.pi / 2)
    assert isinstance(cmd, GoToPose | PlanTo) and cmd != on_line
    assert cmd.theta is not None and abs(cmd.theta) < 1.0  # lined up to clear it upfield


def _still_ball_views(own: tuple[RobotView, ...], ball: tuple[float, float], times: list[float]):  # type: ignore[no-untyped-def]
    return [dataclasses.replace(view(own, ball), t_s=t) for t in times]


def test_a_ball_stuck_for_three_seconds_is_pushed_loose_from_behind() -> None:
    """Seen against strikers: the ball 10 cm from the attacker, whose line-up point for a
    clear lay in front of its own goal area (moved to the area's edge, where the supporter
    stood): no robot moved for 10 s, a free ball. After STUCK_S (3 s) of a still ball the
    field player nearest it drives into it from where it is, turning left towards it (the
    ball is 54 deg to its left): the right wheel faster, both forward."""
    own = (
        robot("home1", -0.70, 0.16, math.pi / 2),
        robot("home2", -0.42, 0.32, 0.0),
        robot("home3", -0.50, 0.32, 0.0),
    )
    team = DefaultStrategy("home", {}, np.random.default_rng(0))
    views = _still_ball_views(own, (-0.37, 0.39), [0.0, 1.0, 2.0, 2.95, 3.0])
    orders = [team.decide(v) for v in views]
    attacker = next(rid for rid, cmd in orders[-1].items() if isinstance(cmd, WheelSpeeds))
    assert STUCK_S == 3.0 and attacker == "home2"
    assert not any(isinstance(cmd, WheelSpeeds) for o in orders[:-1] for cmd in o.values())
    push = orders[-1]["home2"]
    assert isinstance(push, WheelSpeeds)
    assert push.right_mps > push.left_mps > 0.0


def test_a_ball_that_moves_is_not_stuck_and_a_restart_starts_the_count_again() -> None:
    own = (
        robot("home1", -0.70, 0.16, math.pi / 2),
        robot("home2", -0.42, 0.32, 0.0),
        robot("home3", -0.50, 0.32, 0.0),
    )
    team = DefaultStrategy("home", {}, np.random.default_rng(0))
    for t in (0.0, 1.5):
        team.decide(dataclasses.replace(view(own, (-0.37, 0.39)), t_s=t))
    moved = dataclasses.replace(view(own, (-0.37, 0.39 + 0.06)), t_s=2.0)  # > 5 cm: moved
    restart = dataclasses.replace(view(own, (-0.37, 0.45)), t_s=4.0, restart="free_ball")
    for v in (moved, dataclasses.replace(view(own, (-0.37, 0.45)), t_s=3.5), restart):
        assert not any(isinstance(c, WheelSpeeds) for c in team.decide(v).values())
    later = dataclasses.replace(view(own, (-0.37, 0.45)), t_s=6.9)  # 2.9 s after the restart
    assert not any(isinstance(c, WheelSpeeds) for c in team.decide(later).values())


def test_a_stuck_ball_is_never_pushed_back_towards_the_own_goal() -> None:
    """The attacker in front of a stuck ball in its own half (between it and the opponents'
    goal) does not push it towards its own goal: it goes round it (no wheel push)."""
    own = (
        robot("home1", -0.70, 0.0, math.pi / 2),
        robot("home2", -0.20, 0.0, math.pi),
        robot("home3", 0.30, 0.30, 0.0),
    )
    team = DefaultStrategy("home", {}, np.random.default_rng(0))
    for t in (0.0, 3.0):
        orders = team.decide(dataclasses.replace(view(own, (-0.30, 0.0)), t_s=t))
    cmd = orders["home2"]
    assert not isinstance(cmd, WheelSpeeds)
    assert isinstance(cmd, GoToPose)  # the orbit round the ball to its own-goal side


def test_mirrored_commands_are_the_dataclasses_own_frozen_instances() -> None:
    """``mirrored`` builds GoToPose and PlanTo without their __init__: the same instances."""
    from dataclasses import FrozenInstanceError

    from mirosot_sim.strategy.commands import Hold, mirrored

    go_to, plan = GoToPose(0.25, -0.5, 1.0, 0.75), PlanTo(0.25, -0.5, 1.0, 0.75, "fast", True)
    for command, want in (
        (go_to, GoToPose(-0.25, 0.5, 1.0 + math.pi, 0.75)),
        (GoToPose(0.25, -0.5), GoToPose(-0.25, 0.5)),
        (plan, PlanTo(-0.25, 0.5, 1.0 + math.pi, 0.75, "fast", True)),
    ):
        got = mirrored(command)
        assert type(got) is type(want) and got == want and hash(got) == hash(want)
        with pytest.raises(FrozenInstanceError):
            got.x = 0.0  # type: ignore[misc]
    assert mirrored(mirrored(plan)).x == plan.x and mirrored(Hold()) == Hold()


def test_the_middle_league_supporter_does_not_loop_into_its_goal_area_after_a_kick_off() -> None:
    """The ball's estimate at the centre spot jitters across the half-way line; a supporter
    whose spot flipped with it (block, pass, block) swung into its goal area beside the
    keeper: a penalty kick 1.23 s into seed 3 of the 5 a side kick-off."""
    from mirosot_sim.match.loop import run_match
    from mirosot_sim.match.scenario import load_scenario

    scenario = load_scenario(Path(__file__).parents[1] / "scenarios" / "kickoff_5v5.yaml")
    result = run_match(scenario, seed=3, duration_s=1.5)
    reasons = [e.get("reason") for e in result.events if e["kind"] == "penalty"]
    assert "defenders_in_goal_area" not in reasons
