"""Restart formations: every placement legal on the field, and each one shaped as the laws say."""

from __future__ import annotations

import math

import pytest

from mirosot_sim.config import Config
from mirosot_sim.field import Field, robot_footprint
from mirosot_sim.match.formations import (
    FREE_BALL_DISTANCE_M,
    Formations,
    Placement,
    own_side,
    placement_problems,
    team_ids,
)
from mirosot_sim.teams import AWAY, HOME, TEAMS, other_team, robot_ids, team_of

ROBOT_IDS = robot_ids(3)

ENDS = (-1, 1)  # the goal home defends
QUARTERS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


@pytest.fixture(scope="module")
def formations(config: Config, field: Field) -> Formations:
    return Formations(field, config.robot.size_m, config.ball.diameter_m / 2.0)


def all_placements(f: Formations) -> list[tuple[str, Placement]]:
    out = []
    for home_side in ENDS:
        for team in TEAMS:
            out.append((f"kickoff {team} {home_side}", f.kickoff(team, home_side)))
            out.append((f"goal_kick {team} {home_side}", f.goal_kick(team, home_side)))
            out.append((f"penalty {team} {home_side}", f.penalty_kick(team, home_side)))
        for q in QUARTERS:
            out.append((f"free_ball {q} {home_side}", f.free_ball(q, home_side)))
    return out


def corners(f: Formations, pose: tuple[float, float, float]) -> list[tuple[float, float]]:
    return [(float(x), float(y)) for x, y in robot_footprint(*pose, f.robot_size)]


def area_side(f: Formations, pose: tuple[float, float, float]) -> int:
    return f.field.robot_in_goal_area(*pose, f.robot_size)


def test_every_placement_is_legal_and_faces_the_ball(formations: Formations) -> None:
    placements = all_placements(formations)
    assert len(placements) == 20
    for name, p in placements:
        assert sorted(p.robots) == sorted(ROBOT_IDS), name
        problems = placement_problems(
            formations.field, formations.robot_size, formations.ball_radius, p
        )
        assert problems == [], name
        for rid, (x, y, theta) in p.robots.items():
            to_ball = math.atan2(p.ball[1] - y, p.ball[0] - x)
            assert math.cos(theta - to_ball) == pytest.approx(1.0), (name, rid)


def test_placement_problems_finds_overlaps_and_robots_outside(
    formations: Formations, field: Field
) -> None:
    s, r = formations.robot_size, formations.ball_radius
    ok = Placement({"home1": (0.0, 0.3, 0.0), "away1": (0.0, 0.3 + 1.01 * s, 0.0)}, (0.0, 0.0))
    assert placement_problems(field, s, r, ok) == []
    # turned by 45 degrees, the same centres are too close: the corners reach 0.53 s each way
    turned = Placement({"home1": (0.0, 0.3, math.pi / 4), "away1": (0.0, 0.3 + s, 0.0)}, (0, 0))
    assert placement_problems(field, s, r, turned) == ["away1 and home1 overlap"]
    on_ball = Placement({"home2": (r + s / 2 - 0.001, 0.0, 0.0)}, (0.0, 0.0))
    assert placement_problems(field, s, r, on_ball) == ["home2 at (0.058, 0.000) overlaps the ball"]
    in_wall = Placement({"home3": (0.0, field.half_width - s / 2 + 0.001, 0.0)}, (0.0, 0.0))
    assert len(placement_problems(field, s, r, in_wall)) == 1
    in_corner = Placement({"home3": (0.70, 0.60, 0.0)}, (0.0, 0.0))  # the 7 cm corner triangle
    assert len(placement_problems(field, s, r, in_corner)) == 1


@pytest.mark.parametrize("home_side", ENDS)
@pytest.mark.parametrize("kicking", TEAMS)
def test_kickoff(formations: Formations, kicking: str, home_side: int) -> None:
    p = formations.kickoff(kicking, home_side)
    radius = formations.field.config.centre_circle_radius_m
    assert p.ball == (0.0, 0.0)
    inside_circle = {team: 0 for team in TEAMS}
    for rid, pose in p.robots.items():
        team = team_of(rid)
        side = own_side(team, home_side)
        pts = corners(formations, pose)
        assert all(x * side > 0.0 for x, _ in pts), f"{rid} not wholly in its own half"
        distances = [math.hypot(x, y) for x, y in pts]
        if max(distances) < radius:
            inside_circle[team] += 1
        else:
            assert min(distances) > radius, f"{rid} on the centre circle"
    assert inside_circle == {kicking: 1, other_team(kicking): 0}
    for team in TEAMS:
        keepers = [r for r in team_ids(team) if area_side(formations, p.robots[r]) != 0]
        assert keepers == [team_ids(team)[0]]
        assert area_side(formations, p.robots[keepers[0]]) == own_side(team, home_side)
    # the kicker is right behind the ball, facing the opponent goal
    x, y, theta = p.robots[team_ids(kicking)[1]]
    side = own_side(kicking, home_side)
    assert y == 0.0
    assert -side * math.cos(theta) == pytest.approx(1.0)
    assert abs(x) == pytest.approx(formations.ball_radius + formations.robot_size / 2 + 0.01)


@pytest.mark.parametrize("home_side", ENDS)
@pytest.mark.parametrize("quarter", QUARTERS)
def test_free_ball(formations: Formations, quarter: tuple[int, int], home_side: int) -> None:
    p = formations.free_ball(quarter, home_side)
    sx, sy = quarter
    assert p.ball == pytest.approx((sx * 0.375, sy * 0.25))
    bx, by = p.ball
    for team in TEAMS:
        side = own_side(team, home_side)
        takers = [
            r
            for r in team_ids(team)
            if p.robots[r][1] == pytest.approx(by)
            and p.robots[r][0] - bx == pytest.approx(side * FREE_BALL_DISTANCE_M)
        ]
        assert len(takers) == 1, team  # 25 cm from the ball along x, on the own goal's side
        for rid in set(team_ids(team)) - set(takers):
            pts = corners(formations, p.robots[rid])
            # wholly outside the quarter: every corner on the other side of an axis
            assert all(x * sx < 0 for x, _ in pts) or all(y * sy < 0 for _, y in pts), rid
        in_own_area = [r for r in team_ids(team) if area_side(formations, p.robots[r]) == side]
        assert len(in_own_area) == 1, team  # a goalkeeper, and no more than one
    # the team defending this half's goal has its free-ball spot in its goal area (0.625 m > 0.60)
    near = HOME if home_side == sx else AWAY
    assert p.robots[team_ids(near)[0]][:2] == pytest.approx((sx * 0.625, sy * 0.25))


@pytest.mark.parametrize("home_side", ENDS)
@pytest.mark.parametrize("defending", TEAMS)
def test_goal_kick(formations: Formations, defending: str, home_side: int) -> None:
    p = formations.goal_kick(defending, home_side)
    side = own_side(defending, home_side)
    field = formations.field
    assert field.in_goal_area(*p.ball) == side
    x0, y0, x1, y1 = field.goal_area_rect(side)
    r = formations.ball_radius
    assert x0 + r < p.ball[0] < x1 - r and y0 + r < p.ball[1] < y1 - r  # wholly inside
    keeper = p.robots[team_ids(defending)[0]]
    assert area_side(formations, keeper) == side
    gap = math.hypot(keeper[0] - p.ball[0], keeper[1] - p.ball[1]) - r - formations.robot_size / 2
    assert gap == pytest.approx(0.01)  # next to the ball, between it and the goal
    assert abs(keeper[0]) > abs(p.ball[0])
    for rid in team_ids(defending)[1:]:
        assert area_side(formations, p.robots[rid]) == 0
    for rid in team_ids(other_team(defending)):
        assert area_side(formations, p.robots[rid]) != side  # attackers out of the goal area


@pytest.mark.parametrize("home_side", ENDS)
@pytest.mark.parametrize("kicking", TEAMS)
def test_penalty_kick(formations: Formations, kicking: str, home_side: int) -> None:
    p = formations.penalty_kick(kicking, home_side)
    defending = other_team(kicking)
    side = own_side(defending, home_side)
    field = formations.field
    assert p.ball == pytest.approx((side * 0.375, 0.0))
    kicker = p.robots[team_ids(kicking)[1]]
    assert kicker[1] == 0.0 and (p.ball[0] - kicker[0]) * side > 0  # behind the ball
    assert side * math.cos(kicker[2]) == pytest.approx(1.0)  # facing the goal
    keeper = p.robots[team_ids(defending)[0]]
    assert abs(keeper[0]) + formations.robot_size / 2 == pytest.approx(field.half_length)
    assert area_side(formations, keeper) == side
    others = set(ROBOT_IDS) - {team_ids(kicking)[1], team_ids(defending)[0]}
    for rid in others:
        pts = corners(formations, p.robots[rid])
        assert all(x * side < 0 for x, _ in pts), f"{rid} not wholly in the other half"
