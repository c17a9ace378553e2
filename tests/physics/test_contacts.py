"""Walls, goals and bodies: nothing leaves the field but into a goal, nothing passes through.

1000 random ball shots up to 6 m/s (2.5 cm per 240 Hz step) at goal mouths, corner triangles and
walls; robots driven at full throttle into walls, corners, goal posts and each other.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.field import Field, robot_footprint
from mirosot_sim.physics import WALL, World
from mirosot_sim.physics.walls import wall_polygons

CONFIG = default_config()
FIELD = Field(CONFIG.field)
SIZE = CONFIG.robot.size_m
RADIUS = CONFIG.ball.diameter_m / 2.0
HL, HW, GW = FIELD.half_length, FIELD.half_width, FIELD.goal_half_width
SUBSTEPS = CONFIG.physics.substeps


def test_walls_are_solid_around_the_field() -> None:
    world = World(CONFIG, [])
    space = world.space
    polys = wall_polygons(FIELD)
    assert len(polys) == len(FIELD.boundary) + 12  # a solid per face, a filler per convex corner

    def solid(x: float, y: float) -> bool:
        hits = space.point_query((x, y), 0.0, pymunk.ShapeFilter())
        return any(h.shape is not None and h.shape.collision_type == WALL for h in hits)

    for tri in FIELD.corner_triangles():  # the corner triangles are solid (centroid and apex)
        assert solid(*tri.mean(axis=0))
        assert solid(*(0.99 * tri[0]))
    for sx in (1, -1):  # goal pockets are closed at the back and the sides
        assert solid(sx * (HL + CONFIG.field.goal_depth_m + 0.01), 0.0)
        assert solid(sx * (HL + 0.05), GW + 0.01)
        assert solid(sx * (HL + 0.05), -GW - 0.01)
        assert not solid(sx * (HL + 0.05), 0.0)  # ... and open at the mouth
        assert not solid(sx * (HL - 0.01), GW - 0.01)
    # Nothing solid inside the playable region, everything solid just outside it.
    rng = np.random.default_rng(3)
    pts = rng.uniform([-HL - 0.12, -HW - 0.12], [HL + 0.12, HW + 0.12], size=(3000, 2))
    d = FIELD.signed_distance(pts)
    for p, dist in zip(pts, d, strict=True):
        if dist > 1e-6:
            assert not solid(*p)
        elif dist < -1e-6 and dist > -0.09:
            assert solid(*p)


def _shot(rng: np.random.Generator) -> tuple[float, float, float, float]:
    """A start inside the field and a velocity aimed at a goal mouth, a corner or a wall."""
    while True:
        x, y = rng.uniform(-HL + 0.05, HL - 0.05), rng.uniform(-HW + 0.05, HW - 0.05)
        if FIELD.contains(x, y, RADIUS + 0.01):
            break
    kind = rng.integers(3)
    if kind == 0:  # a goal mouth
        tx, ty = rng.choice([-1.0, 1.0]) * HL, rng.uniform(-GW, GW)
    elif kind == 1:  # a corner triangle's face
        tri = FIELD.corner_triangles()[rng.integers(4)]
        a = rng.uniform()
        tx, ty = a * tri[1] + (1 - a) * tri[2]
    else:  # anywhere on the boundary
        seg = FIELD.boundary_segments[rng.integers(len(FIELD.boundary_segments))]
        a = rng.uniform()
        tx, ty = seg[:2] * a + seg[2:] * (1 - a)
    heading = math.atan2(ty - y, tx - x)
    speed = rng.uniform(0.3, 6.0)
    return x, y, speed * math.cos(heading), speed * math.sin(heading)


def test_thousand_ball_shots_stay_in_and_every_goal_entry_is_detected() -> None:
    """World A steps substep by substep and checks the ball after each; world B (the same
    physics: same config and inputs) runs camera ticks and must latch every goal in the tick
    where A first saw the ball wholly inside."""
    rng = np.random.default_rng(2024)
    a, b = World(CONFIG, []), World(CONFIG, [])
    goals = {1: 0, -1: 0}
    centres = []
    for _ in range(1000):
        shot = _shot(rng)
        a.place_ball(*shot)
        b.place_ball(*shot)
        for _tick in range(36):  # at most 0.6 s per shot
            seen = 0
            for _ in range(SUBSTEPS):
                a.step()
                x, y = a.snapshot().ball_position.tolist()
                centres.append((x, y))
                seen = seen or FIELD.ball_in_goal(x, y, RADIUS)
            latched = b.step_tick()
            snap = a.snapshot()
            assert latched == seen
            assert np.array_equal(snap.ball_position, b.snapshot().ball_position)
            if seen:
                goals[seen] += 1
                break
            if not snap.ball_velocity.any():
                break
    clearance = FIELD.signed_distance(np.array(centres))
    # A ball hitting a wall overlaps it for one step by at most its travel in that step: its
    # centre can be behind the face only faster than radius / dt = 5.1 m/s, and then by at most
    # 6 m/s * dt - radius = 3.7 mm. It is always pushed back, never through.
    assert clearance.min() > -(6.0 * CONFIG.physics.physics_dt_s - RADIUS)
    assert np.count_nonzero(clearance < 0.0) < 10
    assert min(goals.values()) > 100  # both goals were really tested


def _wall_penetration(world: World) -> float:
    s = world.snapshot()
    worst = 0.0
    for x, y, theta in s.robot_pose:
        corners = robot_footprint(x, y, theta, SIZE)
        worst = max(worst, -float(FIELD.signed_distance(corners).min()))
    return worst


def _overlap(a: np.ndarray, b: np.ndarray) -> float:
    """Penetration depth of two convex polygons by separating axes (0 when apart)."""
    depth = math.inf
    for poly in (a, b):
        for e in np.roll(poly, -1, axis=0) - poly:
            n = np.array([-e[1], e[0]]) / math.hypot(*e)
            pa, pb = a @ n, b @ n
            o = min(pa.max(), pb.max()) - max(pa.min(), pb.min())
            if o <= 0.0:
                return 0.0
            depth = min(depth, o)
    return depth


def _robot_penetration(world: World) -> float:
    s = world.snapshot()
    feet = [robot_footprint(x, y, t, SIZE) for x, y, t in s.robot_pose]
    return max(
        (_overlap(feet[i], feet[j]) for i in range(len(feet)) for j in range(i + 1, len(feet))),
        default=0.0,
    )


def _push(world: World, ticks: int, penetration) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Step at full throttle; the worst penetration (m) over the run and over its last 0.5 s,
    checked after every substep (an impact's overlap lasts a few substeps)."""
    worst = late = 0.0
    steps = ticks * SUBSTEPS
    for k in range(steps):
        world.step()
        p = penetration(world)
        worst = max(worst, p)
        if k >= steps - SUBSTEPS * 30:
            late = max(late, p)
    return worst, late


#: A body hitting a wall at speed v overlaps it for a step or two by up to v dt (pymunk then
#: pushes it out, 20% per step): 12.5 mm at 3 m/s, a robot's top speed at full throttle.
IMPACT_BOUND_M = 3.0 * CONFIG.physics.physics_dt_s


@pytest.mark.parametrize(
    ("x", "y", "theta", "pressed"),
    [
        (0.55, 0.40, 0.0, True),  # end wall, head-on: pressed against it
        (0.0, 0.45, math.pi / 2, True),  # side wall
        (0.55, 0.45, math.pi / 4, True),  # into a corner triangle
        (0.55, 0.0, 0.0, True),  # into the goal, to its back
        (0.55, 0.19, 0.0, False),  # half onto a goal post: glances off, careers on
        (-0.3, -0.3, -2.0, False),  # oblique into the side wall, tumbles along it
    ],
)
def test_robot_driven_into_walls_never_passes_through(
    x: float, y: float, theta: float, pressed: bool
) -> None:
    world = World(CONFIG, ["home1"])
    world.place_ball(-0.6, 0.5)
    world.place_robot("home1", x, y, theta)
    world.set_motor_commands([[1.0, 1.0]])
    worst, late = _push(world, 120, _wall_penetration)  # 2 s at full throttle
    assert worst < IMPACT_BOUND_M
    if pressed:
        assert late < 0.003  # pushing the wall at full throttle: under 3 mm
    assert FIELD.contains(*world.snapshot().robot_pose[0, :2].tolist(), SIZE / 2 - 0.003)


def test_robots_pushing_each_other_and_into_walls_never_pass_through() -> None:
    world = World(CONFIG, ["home1", "home2", "away1", "away2"])
    world.place_ball(0.0, 0.55)
    world.place_robot("home1", -0.25, 0.0, 0.0)  # head-on with away1
    world.place_robot("away1", 0.25, 0.0, math.pi)
    world.place_robot("home2", 0.45, -0.3, 0.0)  # pushes away2 into the end wall
    world.place_robot("away2", 0.6, -0.3, 0.0)
    world.set_motor_commands([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [-1.0, -1.0]])
    worst, late = _push(world, 120, _robot_penetration)
    assert worst < 2 * IMPACT_BOUND_M  # head-on: both move
    assert late < 0.003  # pushing each other, and one into the wall
    assert _wall_penetration(world) < 0.003
    assert world.robot_collisions >= 2
    x = world.snapshot().robot_pose[:, 0]
    assert x[0] < x[2]  # home1 still left of away1: nobody went through anybody
    assert x[1] < x[3]


#: The ball's deepest overlap with a wall (m) in play: pymunk finds a contact only after a step
#: has moved the ball into the wall, so a ball arriving at v overlaps it by up to v * dt before
#: the contact pushes it back: 8.3 mm for a 2 m/s shot at 240 Hz (measured 6.6-7.0 mm), 8.4 mm
#: for a ball carried along a wall into a corner by a robot at full throttle.
BALL_WALL_OVERLAP_M = 0.009


def _deepest_ball_overlap(world: World, steps: int) -> float:
    deepest = 0.0
    for _ in range(steps):
        world.step()
        d = float(FIELD.signed_distance(world.snapshot().ball_position[None])[0])
        deepest = max(deepest, RADIUS - d)
    return deepest


@pytest.mark.parametrize(("x", "y", "heading_deg"), [(-0.5, 0.3, 180.0), (-0.55, -0.45, 225.0)])
def test_a_shot_into_a_wall_or_corner_overlaps_it_by_under_one_step_of_travel(
    x: float, y: float, heading_deg: float
) -> None:
    """A 2 m/s ball (the default team's shot) into the x wall / a corner triangle, at 8 phases
    of the impact within a step: the overlap stays under v * dt = 8.3 mm and is more than 4 mm
    at some phase (a 4 mm bound on the ball in a match is too tight for a shot)."""
    v, dt = 2.0, CONFIG.physics.physics_dt_s
    a = math.radians(heading_deg)
    deepest = []
    for k in range(8):
        world = World(CONFIG, [])
        world.place_ball(x + k * v * dt / 8 * math.cos(a), y, v * math.cos(a), v * math.sin(a))
        deepest.append(_deepest_ball_overlap(world, 240))
    assert max(deepest) < v * dt < BALL_WALL_OVERLAP_M
    assert max(deepest) > 0.004


def test_a_ball_carried_into_a_corner_at_full_throttle_overlaps_the_wall_under_9_mm() -> None:
    """A robot 15 cm behind the ball, both against the -y wall, driven at full throttle along
    it for 2 s: it carries the ball into the corner triangle, overlapping it by 8.4 mm at
    most (under BALL_WALL_OVERLAP_M)."""
    world = World(CONFIG, ["away2"])
    by = -HW + RADIUS + 0.001
    world.place_ball(0.0, by)
    world.place_robot("away2", 0.15 + RADIUS + SIZE / 2, by, math.pi)
    world.set_motor_commands([[1.0, 1.0]])
    deepest = _deepest_ball_overlap(world, 480)
    assert 0.004 < deepest < BALL_WALL_OVERLAP_M
