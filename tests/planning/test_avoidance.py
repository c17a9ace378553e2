"""Obstacle avoidance of Section 6 (Figs. 8a, 8b, 9-11; Eqs. 21-26), checked with numbers.

Every clearance claimed here is re-measured independently: the avoided plan's references
``sample(t)`` every millisecond against each obstacle's position at the same instant (constant
velocity), and against ``Field.signed_distance``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mirosot_sim.planning import (
    AvoidanceSettings,
    AvoidedPlan,
    Kind,
    Limits,
    Obstacle,
    Rotation,
    plan_avoiding,
    plan_path,
)
from mirosot_sim.planning.chain import Chain, profile_chain, split_curve
from mirosot_sim.planning.obstacles import CLEARANCE_SLACK_M, Scene
from mirosot_sim.planning.reasons import kinds
from mirosot_sim.planning.trajectory import Motion, ReferencePoint, point_of

from .problems import START, TARGET

#: Too fast for a start radius of a tenth of a metre (m/s).
V0_TIGHT = 1.2

#: Time step (s) of the independent clearance check.
DENSE_DT_S = 1e-3


@pytest.fixture(scope="module")
def settings(config) -> AvoidanceSettings:  # type: ignore[no-untyped-def]
    return AvoidanceSettings.from_config(config)


def dense(ap: AvoidedPlan, field) -> tuple[np.ndarray, float]:  # type: ignore[no-untyped-def]
    """Smallest centre distance to each obstacle and to the boundary, every millisecond."""
    t = np.append(np.arange(0.0, ap.duration, DENSE_DT_S), ap.duration)
    ref = ap.sample(t)
    p = np.stack([ref.x, ref.y], axis=1)
    d = np.array(
        [
            np.min(np.hypot(p[:, 0] - (o.x + o.vx * t), p[:, 1] - (o.y + o.vy * t)))
            for o in ap.obstacles
        ]
    )
    wall = float(field.signed_distance(p).min()) if field is not None else math.inf
    return d, wall


def chain_of(ap: AvoidedPlan) -> Chain:
    chains = [p for p in ap.route.parts if isinstance(p, Chain)]
    assert len(chains) == 1
    return chains[0]


# --- margins and the test in time -------------------------------------------------------------
def test_margins_are_eqs_21(settings: AvoidanceSettings) -> None:
    r_r = 0.075 * math.sqrt(2.0) / 2.0  # the smallest circle round a 7.5 cm robot
    assert settings.robot_radius_m == pytest.approx(r_r)
    assert settings.safety_factor_m == 0.01  # config planner.safety_factor_m
    assert settings.r_m == pytest.approx(r_r + 0.01)  # Eq. (21a): 0.0630 m
    assert settings.r_o(r_r) == pytest.approx(2 * r_r + 0.01)  # Eq. (21b): 0.1161 m
    assert settings.r_o(0.02) == pytest.approx(0.02 + r_r + 0.01)
    assert Obstacle(0.1, 0.2).radius == pytest.approx(r_r)
    # the turn on the spot: wheels at half the track (0.066 m) within vmax and a_tMax
    assert settings.turn_rate_max_rad_s == pytest.approx(2 * 1.5 / 0.066)
    assert settings.turn_accel_max_rad_s2 == pytest.approx(2 * 2.0 / 0.066)


def test_collision_test_is_in_time(limits: Limits, settings: AvoidanceSettings) -> None:
    """A robot that crosses the path after the robot went by is no collision; one that walks
    into the robot from off the path is, although its start is far from the path."""
    plan = plan_path((-0.5, 0.0, 0.0), 1.0, (0.5, 0.0, 0.0), 1.0, limits, method="paper")
    ends = np.array([[-0.5, 0.0], [0.5, 0.0]])
    i = int(np.argmin(np.abs(plan.points[:, 0])))
    t_mid = float(plan.t[i])  # the robot passes x = 0 at this time
    late = Obstacle(0.0, -0.3, 0.0, 0.3 / (t_mid + 0.6))  # at y = 0 0.6 s after the robot
    hit = Obstacle(0.0, -0.3, 0.0, 0.3 / t_mid)  # at y = 0 just when the robot is there
    scene = Scene([late, hit], None, settings, ends)
    v = scene.check(plan.points, plan.t)
    assert v.first_hit_index[0] == -1 and v.distances[0] == pytest.approx(0.181, abs=1e-3)
    assert v.first_hit_index[1] >= 0 and v.distances[1] < 1e-3
    assert v.at_s[1] == pytest.approx(t_mid, abs=0.01)
    # the static picture would call the first one a collision: its track crosses the path
    static = Scene([Obstacle(0.0, 0.0)], None, settings, ends).check(plan.points, plan.t)
    assert not static.safe
    assert v.earliest()[0] == 1


def test_closest_approach_between_samples(settings: AvoidanceSettings) -> None:
    """Two samples 1 s apart, the obstacle passing between them: the interval's closest
    approach is found, not just the samples'."""
    path = np.array([[-1.0, 0.0], [1.0, 0.0]])
    scene = Scene([Obstacle(0.0, 0.05)], None, settings, path)
    v = scene.check(path, np.array([0.0, 1.0]))
    assert v.distances[0] == pytest.approx(0.05)
    assert v.at_s[0] == pytest.approx(0.5)
    assert not v.safe


def test_a_start_inside_a_margin_lowers_it_to_the_gap(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    """A robot touching another (8 cm apart, inside r_o = 0.1161 m) may open the gap but not
    close it: the margin is lowered to the gap at P, so leaving is safe, pushing on is not,
    and the avoidance plans the way out at once instead of searching in vain."""
    other = Obstacle(0.08, 0.0)
    away = np.array([[0.0, 0.0], [-0.5, 0.0]])
    scene = Scene([other], None, settings, away)
    assert scene.r_o[0] == pytest.approx(0.08 - 2e-4)
    assert scene.check(away, np.array([0.0, 1.0])).safe
    towards = np.array([[0.0, 0.0], [0.04, 0.05]])  # past it, closing the gap on the way
    assert not scene.check(towards, np.array([0.0, 1.0])).safe
    sideways = np.array([[0.0, 0.0], [0.0, 0.05]])  # square to the line between them: opens
    assert Scene([other], None, settings, sideways).check(sideways, np.array([0.0, 1.0])).safe
    ap = plan_avoiding(
        (0.0, 0.0, math.pi),
        0.0,
        (-0.5, 0.1, math.pi),
        0.5,
        limits,
        [other],
        field,
        settings=settings,
    )
    assert ap.scheme == "none" and ap.safe and ap.evaluations == 0
    assert any("lowered to 0.0798 m" in n for n in ap.notes)


def test_nothing_in_the_way_is_the_plan_itself(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    start, target = (-0.4, 0.3, -0.3), (0.4, -0.1, 0.0)
    obstacles = [Obstacle(0.0, 0.5), Obstacle(-0.5, -0.4, 0.3, 0.0), Obstacle(0.5, 0.4, 0, -0.2)]
    ap = plan_avoiding(start, 0.8, target, 0.8, limits, obstacles, field, settings=settings)
    plan = plan_path(start, 0.8, target, 0.8, limits)
    assert ap.scheme == "none" and ap.schemes == () and ap.evaluations == 0
    assert ap.safe and ap.found and ap.feasible and ap.reasons == ()
    assert ap.duration == pytest.approx(plan.duration)
    np.testing.assert_allclose(ap.points, plan.points)
    t = np.linspace(0.0, plan.duration, 7)
    np.testing.assert_allclose(ap.sample(t).x, plan.sample(t).x)
    d, wall = dense(ap, field)
    assert np.all(d >= ap.route.verdict.r_o) and wall >= settings.r_m
    assert [c.min_distance_m for c in ap.clearances] == pytest.approx(d.tolist(), abs=1e-3)


def test_an_unavoided_plan_is_sampled_and_rechecked_as_before(
    config, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    """A plan with nothing in the way is read through its array path, bit for bit: the
    re-check lowers a margin the robot starts inside to the distance from that point, and the
    float path's last bit broke it at the start (a re-plan at 308.1 s of kickoff_3v3 seed 1)."""
    limits = Limits.from_config(config.planner)
    samples = config.planner.match_samples
    start = (-0.5216062295477563, -0.42103867195344274, 1.9621157459303262)
    target = (-0.557148556838264, -0.337211618637834, 2.0289713672678706)
    v0, vs = 0.46056974719116794, 0.4306666666666667
    plan = plan_path(start, v0, target, vs, limits, method="paper", samples=samples)
    ap = plan_avoiding(
        start, v0, target, vs, limits, [], field, settings=settings, samples=samples, first=plan
    )
    tau = 0.10000000000002274
    here = ap.sample(tau)
    assert ap.scheme == "none"
    assert here == point_of(plan.sample_array(np.asarray(tau)))
    assert here.y == -0.3703251244157299
    # omega goes through numpy's vectorised trig, whose last bits differ between CPUs
    assert here.omega == pytest.approx(0.1270524379644474, rel=1e-14, abs=0)
    assert plan.sample(tau).y == -0.37032512441572984  # the float path, one bit away
    pushing = Obstacle(-0.4589777593711884, -0.3266210739662553, 0.09214710311003929,
                       0.1708722539485823, 0.053033008588991064)  # fmt: skip
    verdict = ap.recheck(tau, [pushing], field)
    assert verdict.r_o[0] < settings.r_o(pushing.radius)  # lowered to the start's gap
    assert verdict.safe


# --- Fig. 8a: a stationary robot --------------------------------------------------------------
def test_fig_8a_grown_sides_clear_a_stationary_robot(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    start, target = (-0.5, 0.0, math.radians(20.0)), (0.5, 0.0, 0.0)
    robot = Obstacle(0.0, -0.065)  # 8 cm inside the path's bow
    ap = plan_avoiding(start, 0.5, target, 0.5, limits, [robot], field, settings=settings)
    first = ap.plan
    assert Scene([robot], field, settings, np.zeros((2, 2))).check(first.points, first.t).distances[
        0
    ] == pytest.approx(0.0805, abs=1e-3)  # the first plan runs into the margin (0.1161 m)
    assert ap.scheme == "grow-sides"
    assert ap.safe and ap.found and ap.feasible
    d, wall = dense(ap, field)
    r_o = settings.r_o(robot.radius)
    assert d[0] >= r_o  # 0.1336 m
    assert d[0] == pytest.approx(0.1336, abs=2e-3)
    assert wall >= settings.r_m
    (poly,) = ap.polygons
    d1, d2 = np.hypot(*(poly[1] - poly[0])), np.hypot(*(poly[3] - poly[2]))
    assert d1 > first.d1 and d2 >= first.d2 - 1e-12  # growing, never shrinking
    assert ap.length > first.length  # 1.0134 m against 1.0015 m
    assert ap.extra_length_m == pytest.approx(0.0119, abs=1e-3)
    assert ap.ellipse_usage().max() <= 1.0 + 1e-9
    assert ap.route.v[0] == pytest.approx(0.5) and ap.route.v[-1] == pytest.approx(0.5)


def test_fig_8a_falls_back_on_a_deviation(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    """A robot right on a straight path: growing d1, d2 keeps the path straight."""
    robot = Obstacle(0.0, 0.0)
    ap = plan_avoiding(
        (-0.5, 0, 0), 0.8, (0.5, 0, 0), 0.8, limits, [robot], field, settings=settings
    )
    assert ap.scheme == "deviation" and ap.feasible
    d, _ = dense(ap, field)
    assert d[0] >= settings.r_o(robot.radius)
    assert len(ap.polygons) == 3  # P..A, A-B-D-C, C-E-F-S
    assert ap.ellipse_usage().max() <= 1.0 + 1e-9


# --- Fig. 8b: the field boundary --------------------------------------------------------------
@pytest.mark.parametrize(
    ("v0", "target", "method", "turn_deg"),
    [
        (0.0, (0.28, -0.47, math.pi), "paper", -63.75),
        (0.3, (0.4536, -0.3807, math.radians(-135.0)), "min-time", -75.0),
    ],
)
def test_fig_8b_facing_a_wall_stop_turn_and_leave(
    limits: Limits, field, settings: AvoidanceSettings, v0, target, method, turn_deg
) -> None:  # type: ignore[no-untyped-def]
    start = (0.65, 0.40, 0.0)  # facing the +x wall, 10 cm from it
    assert field.signed_distance([start[:2]])[0] == pytest.approx(0.10)
    ap = plan_avoiding(start, v0, target, 0.5, limits, [], field, method=method, settings=settings)
    assert float(field.signed_distance(ap.plan.points).min()) < settings.r_m  # first plan crosses
    assert ap.scheme == "stop-and-turn" and ap.safe and ap.feasible
    (turn,) = [p for p in ap.route.parts if isinstance(p, Rotation)]
    assert math.degrees(turn.angle) == pytest.approx(turn_deg, abs=0.01)
    assert math.degrees(ap.turn_rad) == pytest.approx(turn_deg, abs=0.01)
    # stopped before the turn, within r_m of nothing, and the turn is part of the time
    t_turn = sum(p.duration for p in ap.route.parts[: ap.route.parts.index(turn)])
    ref = ap.sample(t_turn)
    assert ref.v == pytest.approx(0.0, abs=1e-9) and (ref.x, ref.y) == pytest.approx(
        (turn.x, turn.y)
    )
    mid = ap.sample(t_turn + 0.5 * turn.duration)
    assert mid.v == 0.0 and (mid.x, mid.y) == pytest.approx((turn.x, turn.y))
    after = ap.sample(t_turn + turn.duration)
    assert after.theta == pytest.approx(start[2] + turn.angle, abs=1e-9)
    assert turn.duration > 0.25
    brake = v0 / limits.at_max  # the stop along the heading at a_tMax
    assert t_turn == pytest.approx(brake, rel=1e-3, abs=1e-9)
    assert ap.duration == pytest.approx(t_turn + turn.duration + chain_duration_after(ap, turn))
    _, wall = dense(ap, field)
    assert wall >= settings.r_m
    assert ap.route.verdict.wall_distance >= settings.r_m + CLEARANCE_SLACK_M
    assert ap.route.v[-1] == pytest.approx(0.5)
    assert ap.ellipse_usage().max() <= 1.0 + 1e-9
    # one time at a time (the tracking controller's floats) is the array path's answer
    times = np.linspace(-0.1, ap.duration + 0.1, 97)
    array = ap.sample(times)
    points = [ap.sample(float(t)) for t in times]
    for name in ("x", "y", "theta", "v", "omega"):
        np.testing.assert_allclose(
            [getattr(p, name) for p in points], getattr(array, name), atol=1e-9
        )


def chain_duration_after(ap: AvoidedPlan, turn: Rotation) -> float:
    parts = ap.route.parts
    return sum(p.duration for p in parts[parts.index(turn) + 1 :])


def test_a_robot_too_fast_for_the_wall_is_not_called_safe(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    """At 1.2 m/s, 10 cm from the wall and facing it, no stop or turn keeps r_m."""
    ap = plan_avoiding((0.65, 0.4, 0.0), 1.2, (0.0, 0.4, math.pi), 0.5, limits, [], field,
                       settings=settings)  # fmt: skip
    assert not ap.safe and not ap.found and not ap.feasible
    assert ap.scheme == "stop-and-hold"  # the best effort: brake along the heading
    assert Kind.BOUNDARY in kinds(ap.reasons)
    assert any(str(r).startswith("boundary:") for r in ap.reasons)
    assert ap.reasons[-1].kind is Kind.NO_SAFE_PLAN
    _, wall = dense(ap, field)
    assert wall < settings.r_m


# --- Figs. 9-11: a moving robot ---------------------------------------------------------------
START_9 = (-0.55, 0.0, 0.0)
TARGET_9 = (0.55, 0.0, 0.0)
V_9 = 0.8


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_figs_9_11_a_robot_crossing_at_half_a_metre_per_second(
    limits: Limits, field, settings: AvoidanceSettings, sign: float
) -> None:  # type: ignore[no-untyped-def]
    """It crosses the straight path at x = 0 from y = -0.3 m (or +0.3 m) at 0.5 m/s, timed to
    meet the robot there; the robot slows down, deviates at A and passes behind it."""
    robot = Obstacle(0.0, -0.3 * sign, 0.0, 0.5 * sign)
    ap = plan_avoiding(START_9, V_9, TARGET_9, V_9, limits, [robot], field, settings=settings)
    first = ap.plan
    r_o = settings.r_o(robot.radius)
    first_d = Scene([robot], field, settings, np.zeros((2, 2))).check(first.points, first.t)
    assert first_d.distances[0] == pytest.approx(0.0719, abs=1e-3)  # deep inside r_o
    assert ap.scheme == "deviation" and ap.safe and ap.found and ap.feasible
    d, wall = dense(ap, field)
    assert d[0] >= r_o  # both moving, every millisecond: 0.1618 m against r_o = 0.1161 m
    assert d[0] == pytest.approx(0.1618, abs=2e-3)
    assert wall >= settings.r_m
    # the polygons P..A, A-B-D-C (Eqs. 22-25), C-E-F-S (Eqs. 26, 7)
    prefix, (a, b, dd, c), (c2, e, f, s) = ap.polygons
    assert np.allclose(prefix[-1], a) and np.allclose(c, c2) and np.allclose(s, TARGET_9[:2])
    assert a[1] == b[1] == 0.0 and b[0] > a[0]  # B = A + d11 (cos θ, sin θ), θ = 0 at A
    assert dd[1] == pytest.approx(c[1]) and dd[0] < c[0]  # D = C - d12 (cos θ, sin θ)
    assert e[1] == pytest.approx(c[1]) and e[0] > c[0]  # E = C + d21 (cos θ, sin θ)
    assert f[1] == pytest.approx(0.0) and f[0] < s[0]  # F on the side R-S of the first polygon
    assert c[0] == pytest.approx(0.0, abs=1e-12)  # on the normal through the obstacle's centre
    assert -sign * c[1] >= r_o  # the side it comes from, at least r_o off its track's centre
    # one profile: speed (and pose, heading) continuous at A and C
    chain = chain_of(ap)
    for _, end in chain.bounds[:-1]:
        t_joint = float(chain.t[end - 1])
        before, after = ap.sample(t_joint - 1e-7), ap.sample(t_joint + 1e-7)
        assert after.v == pytest.approx(before.v, abs=1e-5)
        assert (after.x, after.y) == pytest.approx((before.x, before.y), abs=1e-6)
        assert after.theta == pytest.approx(before.theta, abs=1e-5)
    v_a, v_c = chain.v[chain.bounds[1][0]], chain.v[chain.bounds[2][0]]
    assert v_a == pytest.approx(0.923, abs=0.01) and v_c == pytest.approx(0.923, abs=0.01)
    # it decelerates while approaching: slower at A than the first plan there (1.17 m/s)
    s_a = float(chain.s[chain.bounds[1][0]])
    assert v_a < float(np.interp(s_a, first.s, first.v)) - 0.1
    # the radial acceleration at C within a_rMax on both sides, the ellipse everywhere
    k_c = max(abs(float(k)) for k in (chain.pieces[1].kappa[-1], chain.pieces[2].kappa[0]))
    assert v_c**2 * k_c <= limits.ar_max + 1e-9
    assert ap.ellipse_usage().max() <= 1.0 + 1e-9
    # arrival at S at the required speed, a longer path and a longer time
    assert ap.route.v[-1] == pytest.approx(V_9)
    assert ap.extra_length_m == pytest.approx(0.0974, abs=2e-3)
    assert ap.extra_time_s == pytest.approx(0.31, abs=0.02)


def test_figs_9_11_repeat_for_the_next_obstacle(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    robots = [Obstacle(-0.2, -0.3, 0.0, 0.5), Obstacle(0.25, 0.35, 0.0, -0.5)]
    ap = plan_avoiding(
        (-0.6, 0, 0), 0.8, (0.6, 0, 0), 0.8, limits, robots, field, settings=settings
    )
    assert ap.schemes.count("deviation") >= 2 and ap.feasible
    assert len(ap.polygons) == 5  # P..A1, A1..C1, C1..A2, A2..C2, C2..S
    d, _ = dense(ap, field)
    assert np.all(d >= [settings.r_o(r.radius) for r in robots])
    assert ap.ellipse_usage().max() <= 1.0 + 1e-9


def test_chain_speed_is_one_value_at_each_joint(limits: Limits) -> None:
    plan = plan_path((-0.5, 0.0, 0.3), 1.0, (0.5, 0.2, -0.4), 1.0, limits)
    left, right = split_curve(plan.curve, 0.4)
    np.testing.assert_allclose(left.point([1.0]), right.point([0.0]), atol=1e-12)
    np.testing.assert_allclose(left.point([0.5]), plan.curve.point([0.2]), atol=1e-12)
    chain = profile_chain([left, right], 1.0, 1.0, limits, 256)
    (_, b0), (a1, _) = chain.bounds
    assert a1 == b0 - 1  # the joint sample is shared
    assert chain.length == pytest.approx(plan.length, rel=1e-6)
    assert chain.duration == pytest.approx(plan.duration, rel=2e-3)
    assert chain.ellipse_usage().max() <= 1.0 + 1e-9
    capped = profile_chain([left, right], 1.0, 1.0, limits, 256, caps=(None, 0.6))
    assert capped.v[a1:].max() <= 0.6 + 1e-12  # the robot slows down before the capped piece
    assert capped.v[a1] == pytest.approx(0.6) and capped.duration > chain.duration
    assert capped.ellipse_usage().max() <= 1.0 + 1e-9


# --- honest answers -------------------------------------------------------------------------
def test_an_obstacle_on_the_target_has_no_safe_plan(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    robot = Obstacle(0.45, 0.05)  # 5 cm from S: every path ends inside its margin
    ap = plan_avoiding(
        (-0.5, 0, 0), 0.5, (0.5, 0, 0), 0.5, limits, [robot], field, settings=settings
    )
    assert not ap.found and not ap.feasible
    assert any("obstacle at (0.450, 0.050) m" in str(r) for r in ap.reasons)
    assert ap.reasons[-1].kind is Kind.NO_SAFE_PLAN
    assert str(ap.reasons[-1]).startswith("no safe plan found")
    assert ap.evaluations <= 48  # the budget
    if ap.safe:  # the best effort is to stop short of it
        assert ap.scheme == "stop-and-hold" and not ap.reaches_target
        d, _ = dense(ap, field)
        assert d[0] >= settings.r_o(robot.radius)


def test_stop_and_hold_when_boxed_in(limits: Limits, field, settings: AvoidanceSettings) -> None:  # type: ignore[no-untyped-def]
    """Walls of robots round the robot at rest: it stays where it is, safely, and says so."""
    ring = [
        Obstacle(0.2 * math.cos(a), 0.2 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 13)[:-1]
    ]
    ap = plan_avoiding((0, 0, 0), 0.0, (0.5, 0.3, 0), 0.5, limits, ring, field, settings=settings)
    assert ap.scheme == "stop-and-hold" and ap.safe and not ap.found and not ap.feasible
    assert Kind.STOPS_SHORT in kinds(ap.reasons)
    assert "stop-and-hold: stops short of the target" in map(str, ap.reasons)
    ref = ap.sample(0.3)
    assert (ref.x, ref.y, ref.v) == (0.0, 0.0, 0.0)


def test_the_interface_of_the_tracking_controller(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    robot = Obstacle(0.0, -0.3, 0.0, 0.5)
    ap = plan_avoiding(START_9, V_9, TARGET_9, V_9, limits, [robot], field, settings=settings)
    one = ap.sample(0.4)
    assert isinstance(one.x, float) and isinstance(one.omega, float)
    many = ap.sample([0.0, 0.4, 10.0])  # clamped to [0, T]
    assert many.x[1] == pytest.approx(one.x)
    assert (many.x[2], many.y[2], many.v[2]) == pytest.approx((*TARGET_9[:2], V_9))
    assert ap.plan.method == "paper" and ap.route.duration == ap.duration
    cp = ap.control_points  # the polygons as one polyline for drawing
    assert (
        cp.shape == (10, 2)
        and np.allclose(cp[0], START_9[:2])
        and np.allclose(cp[-1], TARGET_9[:2])
    )
    assert ap.margins == ((0.0, -0.3, pytest.approx(settings.r_o(robot.radius))),)
    ((px, py, _),) = ap.predicted_margins
    assert px == 0.0 and py == pytest.approx(-0.3 + 0.5 * ap.clearances[0].at_s)
    out = json.loads(json.dumps(ap.summary()))
    assert out["scheme"] == "deviation" and out["safe"] and out["feasible"]
    assert out["obstacles"][0]["min_distance_m"] >= out["obstacles"][0]["r_o_m"]
    assert out["boundary"]["checked"] and out["boundary"]["clearance_m"] > 0
    assert len(out["polygons"]) == 3
    # a warm start from the previous answer
    again = plan_avoiding(START_9, V_9, TARGET_9, V_9, limits, [robot], field, settings=settings,
                          method="min-time", warm_start=ap)  # fmt: skip
    assert again.safe


def _check_motion(m: Motion) -> None:
    """The Motion protocol: one time gives the floats of the array answer, the verdict is its
    reasons, the references end where the points do."""
    assert m.feasible == (not m.reasons)
    times = np.linspace(0.0, m.duration, 9)
    many = m.sample(times)
    for k, tk in enumerate(times.tolist()):
        one = m.sample(tk)
        assert isinstance(one, ReferencePoint) and one == m.sample_point(tk)
        got = (one.x, one.y, one.theta, one.v, one.omega)
        want = (many.x[k], many.y[k], many.theta[k], many.v[k], many.omega[k])
        assert got == pytest.approx(want, abs=1e-9)
    end = m.sample(m.duration)
    assert math.hypot(end.x - m.points[-1, 0], end.y - m.points[-1, 1]) < 1e-9


def test_plans_chains_routes_and_avoided_plans_are_motions(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    robot = Obstacle(0.0, -0.3, 0.0, 0.5)
    ap = plan_avoiding(START_9, V_9, TARGET_9, V_9, limits, [robot], field, settings=settings)
    plan = ap.plan
    chain = plan.as_chain()
    motions: list[Motion] = [plan, chain, ap.first, ap.route, ap, chain_of(ap)]
    for m in motions:
        _check_motion(m)
    # the first plan, as a chain and as its own test, is followed to the bit like the plan
    for t in (0.0, 0.37, plan.duration):
        assert chain.sample(t) == plan.sample(t) == ap.first.sample(t)
    assert ap.first.kinematics == () and not ap.first.feasible  # it meets the robot
    assert [r.kind for r in ap.first.reasons] == [Kind.OBSTACLE]
    assert ap.duration == pytest.approx(plan.duration + 0.31, abs=0.03)
    assert ap.feasible and ap.route.feasible and ap.reasons == ap.route.reasons == ()


def test_one_profile_pipeline_for_plans_and_chains(limits: Limits) -> None:
    # a plan's profile is profile_chain's on one piece with the plan's own samples, to the bit
    plan = plan_path(START_9, V_9, TARGET_9, V_9, limits, method="min-time")
    chain = profile_chain([plan.curve], V_9, V_9, limits, 256, pieces=[plan.samples])
    assert np.array_equal(chain.v, plan.v) and np.array_equal(chain.t, plan.t)
    assert chain.start_margin == plan.chain.start_margin
    assert chain.arrival_margin == plan.chain.arrival_margin
    # a straight run: the fastest forward run reaches vmax at S, the profile brakes to vs
    assert plan.forward_end_mps == pytest.approx(1.5) and plan.v_end == pytest.approx(V_9)
    assert chain.reasons == plan.reasons == ()
    # too fast for its own start radius: both say so, by kind
    tight = plan_path(START, V0_TIGHT, TARGET, V0_TIGHT, limits, d1=0.1, d2=0.1)
    again = profile_chain([tight.curve], V0_TIGHT, V0_TIGHT, limits, 256, pieces=[tight.samples])
    assert Kind.START in kinds(tight.reasons) and Kind.START in kinds(again.reasons)
    assert str(tight.reasons[0]).startswith("start: radius")


# --- many situations ------------------------------------------------------------------------
def random_situations(seed: int, count: int, limits: Limits):  # type: ignore[no-untyped-def]
    """(start, v0, target, vs, obstacles): 1-5 robots, half of them moving at 0.1-0.8 m/s,
    none within 0.13 m of P or S at the start; P and S at least 0.1 m inside the walls, and a
    problem whose plan (without obstacles) the robot can follow from v0."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        p = rng.uniform([-0.65, -0.55], [0.65, 0.55])
        s = rng.uniform([-0.65, -0.55], [0.65, 0.55])
        th1, th2 = rng.uniform(-math.pi, math.pi, 2)
        v0, vs = rng.uniform(0.0, 1.2, 2)
        start, target = (*p, th1), (*s, th2)
        if np.hypot(*(p - s)) < 0.3:
            continue
        plan = plan_path(start, v0, target, vs, limits)
        if Kind.START in kinds(plan.reasons):
            continue  # the planner's problem, not the avoidance's
        obstacles: list[Obstacle] = []
        for _ in range(int(rng.integers(1, 6))):
            while True:
                c = rng.uniform([-0.7, -0.6], [0.7, 0.6])
                if np.hypot(*(c - p)) >= 0.13 and np.hypot(*(c - s)) >= 0.13:
                    break
            v = np.zeros(2)
            if rng.random() < 0.5:
                a = rng.uniform(-math.pi, math.pi)
                v = rng.uniform(0.1, 0.8) * np.array([math.cos(a), math.sin(a)])
            obstacles.append(Obstacle(float(c[0]), float(c[1]), float(v[0]), float(v[1])))
        out.append((start, float(v0), target, float(vs), obstacles))
    return out


def check_situations(limits, field, settings, seed: int, count: int) -> dict[str, int]:  # type: ignore[no-untyped-def]
    tally = {"found": 0, "feasible": 0, "no safe plan": 0, "first plan clear": 0, "avoided": 0}
    for start, v0, target, vs, obstacles in random_situations(seed, count, limits):
        ap = plan_avoiding(start, v0, target, vs, limits, obstacles, field, settings=settings)
        d, wall = dense(ap, field)
        r_o = np.array([settings.r_o(o.radius) for o in obstacles])
        if ap.safe:  # never a colliding plan reported as safe
            assert np.all(d >= r_o), (start, v0, target, vs, obstacles)
            assert wall >= settings.r_m, (start, v0, target, vs, obstacles)
            # 1e-6: the planner's own profile rounds to 1 + 1e-9 on a last interval of 1 nm
            assert ap.ellipse_usage().max() <= 1.0 + 1e-6
        else:
            assert not ap.found and not ap.feasible
            assert ap.reasons[-1].kind is Kind.NO_SAFE_PLAN
        if ap.found:
            tally["found"] += 1
            tally["feasible"] += ap.feasible
        else:
            tally["no safe plan"] += 1
        tally["first plan clear"] += ap.schemes == ()
        tally["avoided"] += bool(ap.schemes) and ap.found
    return tally


def test_500_random_situations_are_safe_or_say_so(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    tally = check_situations(limits, field, settings, seed=2009, count=500)
    assert tally["found"] + tally["no safe plan"] == 500
    # measured: 405 first plans clear, 75 of the other 95 avoided safely, 20 no safe plan
    assert tally["first plan clear"] <= 420  # avoidance had work to do
    assert tally["avoided"] >= 65
    assert tally["found"] >= 470


@pytest.mark.slow
def test_5000_random_situations_are_safe_or_say_so(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    tally = check_situations(limits, field, settings, seed=7, count=5000)
    assert tally["found"] >= 4700


def test_recheck_the_rest_against_fresh_estimates(
    limits: Limits, field, settings: AvoidanceSettings
) -> None:  # type: ignore[no-untyped-def]
    """Half-way along, the crossing robot is where it was predicted: the rest is still safe;
    had it stopped on the path instead, the rest is not."""
    robot = Obstacle(0.0, -0.3, 0.0, 0.5)
    ap = plan_avoiding(START_9, V_9, TARGET_9, V_9, limits, [robot], field, settings=settings)
    tau = 0.3
    moved = Obstacle(*robot.position(tau), robot.vx, robot.vy)
    again = ap.recheck(tau, [moved], field)
    assert again.safe
    assert again.distances[0] == pytest.approx(ap.clearances[0].min_distance_m, abs=1e-3)
    assert again.at_s[0] == pytest.approx(ap.clearances[0].at_s - tau, abs=0.01)
    blocked = ap.recheck(tau, [Obstacle(0.0, -0.19)], field)  # stopped at C
    assert not blocked.safe and blocked.distances[0] < 0.01
