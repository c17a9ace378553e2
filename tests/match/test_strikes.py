"""Strikes: where the ball goes and how fast just after a robot strikes it (the benchmark's
floors, smaller), the collision model the hit speed comes from, and what a moving ball's
meeting point costs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mirosot_sim.bench import strikes
from mirosot_sim.config import default_config
from mirosot_sim.field import Field
from mirosot_sim.physics import World
from mirosot_sim.strategy import actions
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strike import approach, meeting, model

CONFIG = default_config()
FIELD = Field(CONFIG.field)


def _strikes(ball_speeds: tuple[float, ...], n: int, seed: int) -> list[strikes.Strike]:
    config = strikes.bench_config(vision=True)
    cases = strikes.situations(n, seed, ball_speeds, True, config)
    return [strikes.run_strike(c, config) for c in cases]


def _within(values: list[strikes.Strike], degrees: float) -> int:
    return sum(not s.missed and abs(s.direction_error_deg) <= degrees for s in values)


def _speed_within(values: list[strikes.Strike], share: float) -> int:
    return sum(not s.missed and abs(s.speed_ratio - 1.0) <= share for s in values)


def test_a_resting_ball_leaves_within_5_degrees_of_the_aim_at_the_speed_asked() -> None:
    """The benchmark's floor, smaller (vision on, default config): of 10 strikes from all
    round the ball at aims within 30 degrees of the goal's centre, at least 9 send the ball
    within 5 degrees of the aim and at least 8 within 10% of the 1 m/s asked; none misses.
    (Before the straight run-in: 13 of 30 within 5 degrees, 10 of 30 within 10%.)"""
    done = _strikes((0.0,), 10, seed=11)
    assert not any(s.missed for s in done)
    assert _within(done, 5.0) >= 9
    assert _speed_within(done, 0.10) >= 8


def test_a_rolling_ball_is_met_and_struck_where_it_is_aimed() -> None:
    """Moving ball at 0.2 to 0.5 m/s in any direction: at least 6 of 8 within 5 degrees (the
    floor is 75%), at least 6 of 8 within 10% of the speed, none missed."""
    done = _strikes((0.2, 0.35, 0.5), 8, seed=12)
    assert not any(s.missed for s in done)
    assert _within(done, 5.0) >= 6
    assert _speed_within(done, 0.10) >= 6


def test_the_collision_model_is_the_physics_head_on() -> None:
    """A robot driven at 0.7 m/s into a resting ball: the ball leaves at the model's
    (1 + e) m_r / (m_r + m_b) times the robot's speed, within 1.5% (measured 1.406)."""
    world = World(CONFIG, robot_ids=("home1",))
    world.place_robot("home1", -0.3, 0.0, 0.0, 0.7, 0.0, 0.0)
    world.place_ball(0.0, 0.0)
    for _ in range(2000):
        world.set_wheel_targets(np.array([[0.7, 0.7]]))
        world.step()
        if world.last_touch and world.ball.contacts == 0:
            break
    ball = world.snapshot().ball_velocity
    assert float(ball[0]) == pytest.approx(model.ball_speed_after_hit(0.7, CONFIG), rel=0.015)
    assert abs(float(ball[1])) < 1e-3


def test_the_strike_for_a_rolling_ball_inverts_the_collision() -> None:
    """The heading and speed :func:`strike_for` gives send the ball, by the collision model,
    along the aim at the speed asked, for a ball rolling across, along or against the aim
    (the friction on the face included); for a ball at rest they are the aim and
    ``hit_speed_for``."""
    assert model.strike_for(0.3, 1.0, (0.0, 0.0), CONFIG) == (
        0.3,
        model.hit_speed_for(1.0, CONFIG),
    )
    for u in ((0.0, 0.4), (0.4, 0.0), (-0.3, 0.2), (0.2, -0.5)):
        normal, vs = model.strike_for(0.0, 1.2, u, CONFIG)
        wx, wy = model.ball_velocity_after_hit(normal, vs, u, CONFIG)
        assert math.atan2(wy, wx) == pytest.approx(0.0, abs=math.radians(0.5)), u
        assert math.hypot(wx, wy) == pytest.approx(1.2, rel=0.01), u
    # a ball rolling across the aim at 0.4 m/s is struck with the face turned against its
    # roll: by 7.1 degrees (18.4 if the face had no friction to take some of the roll off)
    turned = math.degrees(model.strike_for(0.0, 1.2, (0.0, 0.4), CONFIG)[0])
    assert turned == pytest.approx(-7.1, abs=0.2)


def test_a_rolling_balls_meeting_point_is_timed_with_the_planner_only_now_and_then(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A ``HitBall``'s meeting point for a rolling ball, tick after tick over 1 s: the planner's
    intercept is timed once every RETIME_TICKS ticks (6 times, not 60), and the point stays
    within 3 cm of the one timed afresh each tick (the ball's path is known)."""
    calls = 0
    timed = meeting.intercept

    def counted(*args: object) -> tuple[float, tuple[float, float]]:
        nonlocal calls
        calls += 1
        return timed(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(meeting, "intercept", counted)
    r = RobotView("home2", -0.5, -0.3, 0.0, 0.0, 0.0, 0.0)
    meets = meeting.Meeting()
    position, velocity = np.array([0.2, 0.1]), np.array([-0.4, 0.2])
    decel = CONFIG.ball.rolling_friction * CONFIG.physics.gravity_mps2
    dt = 1.0 / CONFIG.physics.camera_rate_hz
    worst = 0.0
    for tick in range(60):
        view = TeamView(tick * dt, "home", (r,), (), position, velocity, FIELD, CONFIG)
        point = meets.at(view.ball, r, CONFIG, FIELD, 1.0, False)
        fresh = timed(view.ball, r, CONFIG, FIELD)[1]
        worst = max(worst, math.hypot(point[0] - fresh[0], point[1] - fresh[1]))
        speed = float(np.hypot(*velocity))
        position = position + velocity * dt
        velocity = velocity * max(speed - decel * dt, 0.0) / speed
    assert calls == 60 // meeting.RETIME_TICKS
    assert worst < 0.03


def _robot(x: float, y: float, theta: float, speed: float = 0.0) -> RobotView:
    return RobotView("home1", x, y, theta, speed * math.cos(theta), speed * math.sin(theta), 0.0)


def test_the_planned_approach_is_taken_only_where_the_cubic_clears_the_ball() -> None:
    """``plan_clears_ball``: from behind the ball facing the aim, and from beside it facing
    along the hit, the paper's cubic to the run-in point stays clear of the ball; from in front
    of it facing the aim (the cubic's line runs through the ball) it does not, nor where the
    cubic would leave the field by the wall."""
    k = model.constants(CONFIG, FIELD)
    ball, theta2, vs = (0.0, 0.0), 0.0, 0.7
    assert approach.plan_clears_ball(_robot(-0.5, 0.0, 0.0), ball, theta2, vs, k, FIELD)
    assert approach.plan_clears_ball(_robot(-0.2, 0.35, 0.0), ball, theta2, vs, k, FIELD)
    assert not approach.plan_clears_ball(_robot(0.3, 0.0, 0.0), ball, theta2, vs, k, FIELD)
    assert not approach.plan_clears_ball(_robot(0.25, 0.02, math.pi), ball, theta2, vs, k, FIELD)
    # by the wall, a robot facing into it: the cubic swings out of the field
    hw = FIELD.half_width
    near, facing_wall = (0.0, -hw + 0.25), _robot(-0.45, -hw + 0.08, -math.pi / 2, 0.5)
    assert approach.plan_clears_ball(facing_wall, near, 0.3, vs, k)  # no field: the ball only
    assert not approach.plan_clears_ball(facing_wall, near, 0.3, vs, k, FIELD)


def test_a_robot_that_can_plan_onto_the_line_strikes_without_going_round_the_ball() -> None:
    """``hit_command``: a robot beside the ball, well clear of it, gets the strike itself (a
    ``PlanTo``), not an orbit point; a robot in front of the ball on the line gets an orbit
    point (a heading-free ``GoToPose``)."""
    ball, aim = (0.0, 0.0), (1.0, 0.0)
    side = _robot(-0.2, 0.35, 0.0)
    cmd = actions.hit_command(ball, aim, 1.0, CONFIG, FIELD, side, planned=True)
    assert isinstance(cmd, actions.PlanTo) and cmd.strike
    # without the planned approach (the built-in team's hits) it goes round the ball
    assert isinstance(actions.hit_command(ball, aim, 1.0, CONFIG, FIELD, side), actions.GoToPose)
    front = _robot(0.3, 0.0, 0.0)
    cmd = actions.hit_command(ball, aim, 1.0, CONFIG, FIELD, front, planned=True)
    assert isinstance(cmd, actions.GoToPose) and cmd.theta is None


def test_the_minimum_time_bound_of_a_rolling_ball_meets_it_where_it_will_be() -> None:
    """``min_time_s``: for a ball rolling away from the robot along the aim the bound is
    longer than for the same ball at rest, and for one rolling towards it shorter."""
    config = strikes.bench_config(vision=True)

    def bound(vx: float) -> float:
        s = strikes.Situation((-0.5, 0.0, 0.0), (0.0, 0.0), (vx, 0.0), (1.0, 0.0), 1.0, True, 0)
        return strikes.min_time_s(s, config)

    rest = bound(0.0)
    assert 0.3 < rest < 1.5
    assert bound(0.4) > rest + 0.1
    assert bound(-0.4) < rest - 0.1
