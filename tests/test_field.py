"""MiroSot field geometry and the referee's queries."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mirosot_sim.field import Field, clip_area, robot_footprint


def test_dimensions_and_outline(field: Field) -> None:
    b = field.boundary
    assert b[:, 0].max() == pytest.approx(0.85)  # goal pocket 10 cm behind the 0.75 m goal line
    assert b[:, 1].max() == pytest.approx(0.65)
    # area: 1.5 x 1.3 minus four 7 cm corner triangles plus two 40 x 10 cm pockets
    x, y = b[:, 0], b[:, 1]
    area = 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert area == pytest.approx(1.5 * 1.3 - 4 * 0.5 * 0.07**2 + 2 * 0.4 * 0.1)  # > 0: CCW


def test_signed_distance(field: Field) -> None:
    d = field.signed_distance([[0.0, 0.0], [0.8, 0.0], [0.0, 0.6], [0.0, 0.7], [0.74, 0.63]])
    assert d[0] == pytest.approx(0.65)
    assert d[1] == pytest.approx(0.05)  # in the pocket: 5 cm from the back
    assert d[2] == pytest.approx(0.05)
    assert d[3] == pytest.approx(-0.05)
    # (0.74, 0.63) is inside the corner triangle cut: outside the playable region
    assert d[4] < 0
    assert field.contains(0.0, 0.0, margin=0.6)
    assert not field.contains(0.0, 0.0, margin=0.7)


@pytest.mark.parametrize(
    ("x", "y", "expected"),
    [
        (0.75 + 0.0214, 0.0, 1),  # wholly over the +x line
        (0.75 + 0.0210, 0.0, 0),  # still touching the line
        (-0.80, 0.1, -1),
        (0.80, 0.21, 0),  # beside the goal mouth
        (0.0, 0.0, 0),
    ],
)
def test_ball_in_goal(field: Field, x: float, y: float, expected: int) -> None:
    assert field.ball_in_goal(x, y, 0.04270 / 2) == expected


def test_robot_in_goal_area_more_than_half(field: Field) -> None:
    size = 0.075
    # goal area spans x in [-0.75, -0.60]: a robot centred on its edge is exactly half in
    assert field.robot_in_goal_area(-0.60, 0.0, 0.0, size) == 0
    assert field.robot_in_goal_area(-0.601, 0.0, 0.0, size) == -1
    assert field.robot_in_goal_area(0.70, 0.30, math.radians(30), size) == 1
    assert field.robot_in_goal_area(0.0, 0.0, 0.0, size) == 0


def test_quarters_and_marks(field: Field) -> None:
    assert field.quarter(0.3, -0.2) == (1, -1)
    assert field.quarter(-0.3, 0.2) == (-1, 1)
    assert field.free_ball_mark((-1, 1)) == pytest.approx((-0.375, 0.25))
    assert field.penalty_mark(1) == pytest.approx((0.375, 0.0))
    assert field.goal_rect(-1) == pytest.approx((-0.85, -0.2, -0.75, 0.2))


def test_clip_area() -> None:
    square = robot_footprint(0.0, 0.0, math.radians(45), 0.1)
    assert clip_area(square, (-1, -1, 1, 1)) == pytest.approx(0.01)
    assert clip_area(square, (0, -1, 1, 1)) == pytest.approx(0.005)
    assert clip_area(square, (2, 2, 3, 3)) == 0.0


def test_clear_of_walls_agrees_with_signed_distance(field: Field) -> None:
    rng = np.random.default_rng(7)
    pts = rng.uniform([-0.8, -0.7], [0.8, 0.7], size=(4000, 2))
    d = field.signed_distance(pts)
    quick = np.array([field.clear_of_walls(x, y, 0.05) for x, y in pts])
    assert np.all(d[quick] >= 0.05 - 1e-12)  # never says clear when it is not
    assert quick.sum() > 0.8 * (d >= 0.05).sum()  # and says so for most points that are


def test_nearest_clear_point(field: Field) -> None:
    """Points already clear stay; others land on the clear region's edge: margin from the wall
    (end and side walls) or from the corner cut, and no further than they must."""
    margin = 0.0375
    assert field.nearest_clear_point(0.2, -0.1, margin) == (0.2, -0.1)
    assert field.nearest_clear_point(0.9, 0.1, margin) == pytest.approx((0.75 - margin, 0.1))
    assert field.nearest_clear_point(-0.3, -0.8, margin) == pytest.approx((-0.3, -0.65 + margin))
    rng = np.random.default_rng(3)
    pts = rng.uniform([-0.95, -0.85], [0.95, 0.85], size=(2000, 2))
    for x, y in pts:
        cx, cy = field.nearest_clear_point(float(x), float(y), margin)
        assert field.signed_distance([(cx, cy)])[0] >= margin - 1e-9  # clear of every wall
        if field.clear_of_walls(float(x), float(y), margin):
            assert (cx, cy) == (x, y)
    # a point beyond a corner cut comes back along the cut's normal, onto the cut moved in
    cx, cy = field.nearest_clear_point(0.74, 0.64, margin)
    assert cx - 0.74 == pytest.approx(cy - 0.64)
    assert field.signed_distance([(cx, cy)])[0] == pytest.approx(margin, abs=1e-9)
