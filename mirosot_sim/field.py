"""MiroSot field geometry (metres), pure: no pymunk, no pygame. Any field the config describes:
the small league's by default, the middle league's with its penalty areas (docs/leagues.md).

Field frame: origin at the centre spot, x along the long axis towards the goal at +x, y to the
left. The goal at -x is the one the home team defends in the first half; which team defends which
goal is the referee's business, so queries here name a goal by the sign of its x (``-1`` or ``+1``).

The playable region is bounded by the inner faces of the walls, cut by the four corner triangles
and extended by the two goal pockets behind the goal lines (``boundary``: a counter-clockwise
polygon). The physics world builds its walls from the same polygon.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import FieldConfig

FloatArray = npt.NDArray[np.float64]
SourceT = TypeVar("SourceT")
DerivedT = TypeVar("DerivedT")


@dataclass(frozen=True)
class Field:
    """The geometry of one field, with the queries the referee, planner and renderer need."""

    config: FieldConfig

    # --- dimensions -------------------------------------------------------------------------
    @cached_property
    def half_length(self) -> float:
        return self.config.length_m / 2.0

    @cached_property
    def half_width(self) -> float:
        return self.config.width_m / 2.0

    @cached_property
    def goal_half_width(self) -> float:
        return self.config.goal_width_m / 2.0

    # --- outline ----------------------------------------------------------------------------
    @cached_property
    def boundary(self) -> FloatArray:
        """Vertices (N x 2) of the playable region, counter-clockwise, starting at the +x goal."""
        hl, hw, gw = self.half_length, self.half_width, self.goal_half_width
        c, d = self.config.corner_leg_m, self.config.goal_depth_m
        pts: list[tuple[float, float]] = [
            (hl, -gw),
            (hl + d, -gw),
            (hl + d, gw),
            (hl, gw),
            (hl, hw - c),
            (hl - c, hw),
            (-hl + c, hw),
            (-hl, hw - c),
            (-hl, gw),
            (-hl - d, gw),
            (-hl - d, -gw),
            (-hl, -gw),
            (-hl, -hw + c),
            (-hl + c, -hw),
            (hl - c, -hw),
            (hl, -hw + c),
        ]
        if c == 0.0:  # no corner triangles: drop the duplicated corner vertices
            pts = [p for i, p in enumerate(pts) if p != pts[i - 1]]
        return np.array(pts, dtype=float)

    @cached_property
    def boundary_segments(self) -> FloatArray:
        """Wall faces as segments (N x 4: x0, y0, x1, y1), in the order of ``boundary``."""
        b = self.boundary
        return np.hstack([b, np.roll(b, -1, axis=0)])

    def corner_triangles(self) -> list[FloatArray]:
        """The four solid corner triangles (3 x 2 vertices each)."""
        hl, hw, c = self.half_length, self.half_width, self.config.corner_leg_m
        out = []
        for sx in (1.0, -1.0):
            for sy in (1.0, -1.0):
                corner = (sx * hl, sy * hw)
                out.append(np.array([corner, (sx * (hl - c), sy * hw), (sx * hl, sy * (hw - c))]))
        return out

    def goal_rect(self, side: int) -> tuple[float, float, float, float]:
        """The goal pocket of goal ``side`` (+1 or -1) as (x_min, y_min, x_max, y_max)."""
        hl, gw, d = self.half_length, self.goal_half_width, self.config.goal_depth_m
        return (hl, -gw, hl + d, gw) if side > 0 else (-hl - d, -gw, -hl, gw)

    def goal_area_rect(self, side: int) -> tuple[float, float, float, float]:
        """The goal area in front of goal ``side`` as (x_min, y_min, x_max, y_max).

        The 20 cm x 5 cm arc in front of the rectangle is not part of it here.
        """
        return self._goal_areas[1 if side > 0 else 0]

    @cached_property
    def _goal_areas(self) -> tuple[tuple[float, float, float, float], ...]:
        hl = self.half_length
        a = self.config.goal_area_depth_m
        hw = self.config.goal_area_width_m / 2.0
        return ((-hl, -hw, -hl + a, hw), (hl - a, -hw, hl, hw))

    @property
    def has_penalty_area(self) -> bool:
        """Whether the field has penalty areas (the middle league's; the small league's not)."""
        return self.config.penalty_area_depth_m > 0.0 and self.config.penalty_area_width_m > 0.0

    def penalty_area_rect(self, side: int) -> tuple[float, float, float, float]:
        """The penalty area in front of goal ``side`` as (x_min, y_min, x_max, y_max), the goal
        area inside it (empty, at the goal line, on a field without one)."""
        hl = self.half_length
        a = self.config.penalty_area_depth_m
        hw = self.config.penalty_area_width_m / 2.0
        return (hl - a, -hw, hl, hw) if side > 0 else (-hl, -hw, -hl + a, hw)

    # --- marks ------------------------------------------------------------------------------
    def penalty_mark(self, side: int) -> tuple[float, float]:
        """Penalty mark in front of goal ``side``."""
        return (math.copysign(self.config.penalty_mark_x_m, side), 0.0)

    def free_ball_mark(self, quarter: tuple[int, int]) -> tuple[float, float]:
        """Free-ball mark of the quarter named by its signs (sx, sy)."""
        sx, sy = quarter
        return (sx * self.config.free_ball_mark_x_m, sy * self.config.free_ball_mark_y_m)

    # --- queries ----------------------------------------------------------------------------
    def ball_in_goal(self, x: float, y: float, radius: float) -> int:
        """+1 or -1 when the whole ball is over that goal line between the goal's sides, else 0."""
        hl, gw = self.half_length, self.goal_half_width
        if abs(y) >= gw:
            return 0
        if x - radius > hl:
            return 1
        if x + radius < -hl:
            return -1
        return 0

    def quarter(self, x: float, y: float) -> tuple[int, int]:
        """The quarter a point is in, as the signs (sx, sy) of its coordinates (0 counts as +)."""
        return (1 if x >= 0.0 else -1, 1 if y >= 0.0 else -1)

    def in_goal_area(self, x: float, y: float) -> int:
        """+1 or -1 when the point is inside that goal area (rectangle), else 0."""
        for side in (1, -1):
            x0, y0, x1, y1 = self.goal_area_rect(side)
            if x0 <= x <= x1 and y0 <= y <= y1:
                return side
        return 0

    def robot_in_goal_area(self, x: float, y: float, theta: float, size: float) -> int:
        """+1 or -1 when more than half of a robot's square footprint lies in that goal area."""
        square = robot_footprint(x, y, theta, size)
        full = size * size
        for side in (1, -1):
            inside = clip_area(square, self.goal_area_rect(side))
            if inside > 0.5 * full:
                return side
        return 0

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether a point lies in the playable region at least ``margin`` from every wall."""
        return bool(self.signed_distance(np.array([[x, y]]))[0] >= margin)

    def clear_of_walls(self, x: float, y: float, margin: float) -> bool:
        """A quick scalar test: the point is at least ``margin`` inside the rectangle and its
        corner cuts (goal pockets not counted). False means "maybe not": ask signed_distance."""
        hl, hw = self.half_length - margin, self.half_width - margin
        if abs(x) > hl or abs(y) > hw:
            return False
        # corner cut |x| + |y| <= hl + hw - c, moved inwards by margin along its normal
        cut = self.half_length + self.half_width - self.config.corner_leg_m
        return abs(x) + abs(y) <= cut - margin * math.sqrt(2.0)

    def nearest_clear_point(self, x: float, y: float, margin: float) -> tuple[float, float]:
        """(x, y) itself when ``clear_of_walls(x, y, margin)``, else the nearest point that is:
        inside the rectangle moved in by ``margin``, then off the corner cut along its normal."""
        hl, hw = self.half_length - margin, self.half_width - margin
        cx, cy = min(max(x, -hl), hl), min(max(y, -hw), hw)
        cut = self.half_length + self.half_width - self.config.corner_leg_m
        excess = abs(cx) + abs(cy) - (cut - margin * math.sqrt(2.0))
        if excess > 0.0:  # beyond the corner cut: back along its normal (-sx, -sy) / sqrt 2
            cx -= math.copysign(0.5 * excess, cx)
            cy -= math.copysign(0.5 * excess, cy)
        return cx, cy

    def signed_distance(self, points: npt.ArrayLike) -> FloatArray:
        """Distance (m) of each point (N x 2) to the nearest wall face; negative outside."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        seg = self.boundary_segments
        a, b = seg[:, :2], seg[:, 2:]
        ab = b - a
        ap = p[:, None, :] - a[None, :, :]
        t = np.clip(np.einsum("nki,ki->nk", ap, ab) / np.einsum("ki,ki->k", ab, ab), 0.0, 1.0)
        closest = a[None] + t[..., None] * ab[None]
        dist = np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)
        return np.asarray(np.where(self._inside(p), dist, -dist), dtype=np.float64)

    def _inside(self, p: FloatArray) -> npt.NDArray[np.bool_]:
        """Even-odd point-in-polygon test against ``boundary``."""
        b = self.boundary
        x0, y0 = b[:, 0], b[:, 1]
        x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
        px, py = p[:, 0:1], p[:, 1:2]
        crosses = (y0 > py) != (y1 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
        hits = crosses & (px < x_at)
        return np.asarray(hits.sum(axis=1) % 2 == 1)

    def derived(self, name: str, source: SourceT, make: Callable[[SourceT], DerivedT]) -> DerivedT:
        """``make(source)``, worked out once per field object and ``source`` (by identity) and
        kept on the field: what the strategies derive from a match's config, per match (a
        match makes its own Field), so that two matches played by turns keep their own."""
        known = self.__dict__.get(name)
        if known is None or known[0] is not source:
            known = self.__dict__[name] = (source, make(source))
        value: DerivedT = known[1]
        return value


def robot_footprint(x: float, y: float, theta: float, size: float) -> FloatArray:
    """Corners (4 x 2, counter-clockwise) of a robot's square footprint."""
    h = size / 2.0
    c, s = math.cos(theta), math.sin(theta)
    local = np.array([[h, h], [-h, h], [-h, -h], [h, -h]])
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(local @ rot.T + np.array([x, y]))


def clip_area(polygon: FloatArray, rect: tuple[float, float, float, float]) -> float:
    """Area of a convex polygon clipped to an axis-aligned rectangle (Sutherland-Hodgman)."""
    x0, y0, x1, y1 = rect
    pts = [tuple(p) for p in polygon]
    for axis, bound, keep_below in ((0, x0, False), (0, x1, True), (1, y0, False), (1, y1, True)):
        out: list[tuple[float, ...]] = []
        for i, cur in enumerate(pts):
            prev = pts[i - 1]
            cur_in = cur[axis] <= bound if keep_below else cur[axis] >= bound
            prev_in = prev[axis] <= bound if keep_below else prev[axis] >= bound
            if cur_in != prev_in:
                t = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append(tuple(prev[k] + t * (cur[k] - prev[k]) for k in range(2)))
            if cur_in:
                out.append(cur)
        pts = out
        if not pts:
            return 0.0
    xs = np.array([p[0] for p in pts])
    ys = np.array([p[1] for p in pts])
    return float(0.5 * abs(np.dot(xs, np.roll(ys, -1)) - np.dot(ys, np.roll(xs, -1))))
