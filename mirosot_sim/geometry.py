"""Plane geometry shared by every layer: angles, poses and the team-relative (mirrored) frame.

Metres and radians. Field frame: origin at the centre, x towards the away goal, y to the left,
angles counter-clockwise from +x. The away team sees the field rotated by 180 degrees, so one
strategy plays either end.
"""

from __future__ import annotations

import math
from typing import NamedTuple

TAU = 2.0 * math.pi


def wrap_angle(angle: float) -> float:
    """The angle in [-pi, pi)."""
    return (angle + math.pi) % TAU - math.pi


def wrap_heading(angle: float) -> float:
    """The angle in (-pi, pi] (the range the league's vision sends headings in)."""
    return math.pi - (math.pi - angle) % TAU


def angle_diff(a: float, b: float) -> float:
    """a - b wrapped to [-pi, pi)."""
    return wrap_angle(a - b)


class Pose(NamedTuple):
    """A planar pose: position (m) and heading (rad, counter-clockwise from +x)."""

    x: float
    y: float
    theta: float

    def distance_to(self, other: Pose) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)

    def mirrored(self) -> Pose:
        """The same pose seen from the other end of the field (rotation by pi about the centre)."""
        return Pose(-self.x, -self.y, wrap_angle(self.theta + math.pi))


def mirror_point(x: float, y: float) -> tuple[float, float]:
    """A point seen from the other end of the field."""
    return -x, -y


def mirrored_robot(
    robot_id: str, x: float, y: float, theta: float, vx: float, vy: float, omega: float
) -> tuple[str, float, float, float, float, float, float]:
    """One robot's row (id, pose in m and rad, velocity in m/s and rad/s) seen from the other
    end of the field: positions and linear velocities negated, the heading turned by pi
    (wrapped), the angular velocity unchanged (a rotation keeps the sense of turning)."""
    return robot_id, -x, -y, wrap_angle(theta + math.pi), -vx, -vy, omega


def rotate(x: float, y: float, angle: float) -> tuple[float, float]:
    """The vector (x, y) rotated counter-clockwise by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y
