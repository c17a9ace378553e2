"""Obstacles, safety margins and the collision test in time (paper Section 6, Eqs. 21a-21b).

Metres, seconds, m/s. Every other robot is an obstacle: a circle of radius r_ob (the smallest
circle round a 7.5 cm robot by default) at an estimated position, moving at a constant estimated
velocity (zero: stationary). The robot itself is a circle of radius r_R. A collision happens when
the robot's centre enters an obstacle's safety margin r_o = r_ob + r_R + δ (Eq. 21b), or comes
closer to the field boundary (walls, corner triangles, goal sides) than r_m = r_R + δ (Eq. 21a).

The test is in time: the robot's position on its time-stamped plan against the obstacle's
predicted position at the same instant. Between two samples both move in straight lines at
constant velocity relative to each other (the chord error of the path between samples is far
below ``CLEARANCE_SLACK_M``), so the closest approach of each interval is solved exactly, not
just the samples; a stationary piece (a stop, a turn on the spot) is two samples. A plan counts as
safe when every closest approach is at least the margin plus ``CLEARANCE_SLACK_M``.

The boundary check is cheap in the common case: the field without its goal pockets is a convex
octagon, whose inside distance is the smallest distance to its eight side lines; only points that
come near it are measured exactly against the full boundary (``Field.signed_distance``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from mirosot_sim.config import Config
    from mirosot_sim.field import Field

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: r_R and the default r_ob: the radius of the smallest circle round a 7.5 cm square robot (m).
ROBOT_RADIUS_M = 0.075 * math.sqrt(2.0) / 2.0
#: δ of Eqs. (21a, 21b) when no config is given (m); the config's planner.safety_factor_m.
SAFETY_FACTOR_M = 0.01
#: A plan is accepted as safe only with this much more than the margin at every closest
#: approach (m): it covers the chord error between samples of the path (< 0.1 mm).
CLEARANCE_SLACK_M = 2e-4
#: The default config's speed limit (m/s), tangential limit (m/s²) and wheel track (m), for the
#: turn limits when no config is given.
DEFAULT_VMAX_MPS = 1.5
DEFAULT_AT_MAX_MPS2 = 2.0
DEFAULT_TRACK_M = 0.066


@dataclass(frozen=True, slots=True)
class Obstacle:
    """Another robot: centre (m), constant velocity (m/s; zero when stationary), radius r_ob."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    radius: float = ROBOT_RADIUS_M

    def __post_init__(self) -> None:
        for name in ("x", "y", "vx", "vy", "radius"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"obstacle {name} must be finite, got {getattr(self, name)!r}")
        if self.radius < 0.0:
            raise ValueError(f"obstacle radius must be >= 0 m, got {self.radius!r}")

    @property
    def moving(self) -> bool:
        return self.vx != 0.0 or self.vy != 0.0

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)

    def position(self, t: float) -> tuple[float, float]:
        """Predicted centre at time t (s from now), at constant velocity."""
        return self.x + self.vx * t, self.y + self.vy * t


@dataclass(frozen=True, slots=True)
class AvoidanceSettings:
    """Robot radius r_R, safety factor δ (m) and the turn on the spot of Fig. 8b.

    The turn is about the wheel axis (the robot's centre): each wheel runs along a circle of
    half the track, so its speed limit vmax and its tangential limit a_tMax give the turn rate
    and turn acceleration limits 2 vmax / track and 2 a_tMax / track.
    """

    robot_radius_m: float = ROBOT_RADIUS_M  # r_R
    safety_factor_m: float = SAFETY_FACTOR_M  # δ
    turn_rate_max_rad_s: float = 2.0 * DEFAULT_VMAX_MPS / DEFAULT_TRACK_M
    turn_accel_max_rad_s2: float = 2.0 * DEFAULT_AT_MAX_MPS2 / DEFAULT_TRACK_M

    def __post_init__(self) -> None:
        if not (self.robot_radius_m >= 0.0 and self.safety_factor_m >= 0.0):
            raise ValueError("robot radius and safety factor must be >= 0 m")
        if not (self.turn_rate_max_rad_s > 0.0 and self.turn_accel_max_rad_s2 > 0.0):
            raise ValueError("turn limits must be positive")

    @classmethod
    def from_config(cls, config: Config) -> AvoidanceSettings:
        """r_R from the robot's size, δ from planner.safety_factor_m, turn limits from the track."""
        robot, planner = config.robot, config.planner
        track = robot.wheel_track_m
        return cls(
            robot_radius_m=robot.size_m * math.sqrt(2.0) / 2.0,
            safety_factor_m=planner.safety_factor_m,
            turn_rate_max_rad_s=2.0 * planner.vmax_mps / track,
            turn_accel_max_rad_s2=2.0 * planner.at_max_mps2 / track,
        )

    @property
    def r_m(self) -> float:
        """Safety margin to the field boundary (m), Eq. (21a): r_m = r_R + δ."""
        return self.robot_radius_m + self.safety_factor_m

    def r_o(self, r_ob: float) -> float:
        """Safety margin round an obstacle of radius r_ob (m), Eq. (21b): r_o = r_ob + r_R + δ."""
        return r_ob + self.robot_radius_m + self.safety_factor_m


class WallGuard:
    """Distance (m) of points to the field boundary, exact where it matters (near r_m).

    The octagon (walls and corner triangles, without the goal pockets) lies inside the playable
    region, so its inside distance never exceeds the true one: points at least ``threshold``
    inside it need nothing more.
    """

    def __init__(self, field: Field, threshold: float) -> None:
        self.field = field
        self.threshold = threshold
        hl, hw, c = field.half_length, field.half_width, field.config.corner_leg_m
        r = 1.0 / math.sqrt(2.0)
        # rows (nx, ny, offset): distance = offset - n·p, positive inside
        self._planes = np.array(
            [
                [1.0, 0.0, hl],
                [-1.0, 0.0, hl],
                [0.0, 1.0, hw],
                [0.0, -1.0, hw],
                [r, r, (hl + hw - c) * r],
                [-r, r, (hl + hw - c) * r],
                [r, -r, (hl + hw - c) * r],
                [-r, -r, (hl + hw - c) * r],
            ]
        )

    def distance(self, points: FloatArray) -> FloatArray:
        """Signed distance (m) of each point (N x 2) to the boundary, exact below ``threshold``;
        above it, a lower bound that is itself above ``threshold``."""
        n = self._planes[:, :2]
        d = (self._planes[:, 2:3] - n @ points.T).min(axis=0)
        near = d < self.threshold
        if near.any():
            d[near] = self.field.signed_distance(points[near])
        return np.asarray(d)


@dataclass(frozen=True, slots=True)
class Verdict:
    """The collision test of one motion: closest approaches to every obstacle and the walls."""

    distances: FloatArray  # (K,) smallest centre distance to each obstacle (m)
    at_s: FloatArray  # (K,) when it happens (s)
    first_hit_s: FloatArray  # (K,) first time the margin (plus slack) is broken; inf: never
    first_hit_index: IntArray  # (K,) the sample that starts that interval; -1: never
    r_o: FloatArray  # (K,) the margins (Eq. 21b)
    wall_distance: float  # smallest distance to the boundary (m); inf without a field
    wall_first_hit_s: float  # first time closer than the wall margin (plus slack); inf: never
    wall_first_hit_index: int
    r_m: float  # the wall margin used (Eq. 21a, lowered to where P or S already are)
    finite: bool  # all time stamps finite (else the motion cannot be timed: unsafe)

    @property
    def safe(self) -> bool:
        return self.finite and bool(
            np.all(self.first_hit_index < 0) and self.wall_first_hit_index < 0
        )

    @property
    def violation(self) -> float:
        """How deep the worst margin is broken (m); <= 0 when every margin holds."""
        if not self.finite:
            return math.inf
        worst = self.r_m - self.wall_distance if math.isfinite(self.wall_distance) else -math.inf
        if self.distances.size:
            worst = max(worst, float(np.max(self.r_o - self.distances)))
        return worst

    def earliest(self) -> tuple[int | None, float, int]:
        """The first broken margin: (obstacle index, or None for the wall; time; sample)."""
        best: tuple[int | None, float, int] = (None, math.inf, -1)
        if self.wall_first_hit_index >= 0:
            best = (None, self.wall_first_hit_s, self.wall_first_hit_index)
        for j in np.flatnonzero(self.first_hit_index >= 0).tolist():
            if self.first_hit_s[j] < best[1]:
                best = (j, float(self.first_hit_s[j]), int(self.first_hit_index[j]))
        return best


class Scene:
    """The obstacles (as arrays) and the field of one planning problem, with its margins."""

    def __init__(
        self,
        obstacles: Sequence[Obstacle],
        field: Field | None,
        settings: AvoidanceSettings,
        ends: FloatArray,
    ) -> None:
        """``ends``: P and S (2 x 2). Margins are lowered to where the motion already is: the
        wall margin to P's or S's distance from the wall, an obstacle's margin to P's distance
        from it (each less the clearance slack, so that P itself passes)."""
        self.obstacles = tuple(obstacles)
        self.settings = settings
        k = len(self.obstacles)
        rows = np.array(
            [(o.x, o.y, o.vx, o.vy, settings.r_o(o.radius)) for o in self.obstacles], dtype=float
        ).reshape(k, 5)
        self.centres = rows[:, 0:2]
        self.velocities = rows[:, 2:4]
        self.r_o = rows[:, 4]
        # A robot already inside a margin at P (in contact, pushing) cannot leave it at once:
        # that margin is lowered to where it is, so the motion may keep or open the gap but
        # not close it (as r_m below); otherwise no motion at all would be safe.
        start_gap = np.hypot(*(self.centres - ends[0]).T) - CLEARANCE_SLACK_M
        self.lowered = np.flatnonzero(start_gap < self.r_o)
        self.r_o[self.lowered] = start_gap[self.lowered]
        self.moving = (self.velocities != 0.0).any(axis=1)  # Obstacle.moving
        self.any_moving = bool(self.moving.any())
        self._limit = (self.r_o + CLEARANCE_SLACK_M)[:, None]
        self.field = field
        self.r_m = settings.r_m
        self.wall: WallGuard | None = None
        if field is not None:
            guard = WallGuard(field, settings.r_m + CLEARANCE_SLACK_M)
            end_distance = float(guard.distance(ends).min())  # exact when below r_m
            if end_distance < settings.r_m + CLEARANCE_SLACK_M:  # P or S is nearer: lowered
                self.r_m = end_distance - CLEARANCE_SLACK_M
                guard = WallGuard(field, self.r_m + CLEARANCE_SLACK_M)
            self.wall = guard

    def positions(self, t: FloatArray) -> FloatArray:
        """Predicted obstacle centres at the times t: K x N x 2."""
        centres: FloatArray = (
            self.centres[:, None, :] + self.velocities[:, None, :] * t[None, :, None]
        )
        return centres

    def _obstacles(
        self, points: FloatArray, t: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
        """Closest approach (m), its time (s), the first broken interval's time (s) and sample
        (-1: none) for every obstacle.

        The closest point of an interval lies within half its length of an end, so the nearer
        end's distance minus half the length bounds the interval from below; only intervals whose
        bound could hold the smallest distance or break the margin are solved exactly.
        """
        c, w = self.centres, self.velocities
        rx = points[:, 0] - c[:, 0:1]  # K x N, relative position of the robot
        ry = points[:, 1] - c[:, 1:2]
        if self.any_moving:
            rx -= w[:, 0:1] * t
            ry -= w[:, 1:2] * t
        d = np.sqrt(rx * rx + ry * ry)
        sx, sy = rx[:, 1:] - rx[:, :-1], ry[:, 1:] - ry[:, :-1]
        step2 = sx * sx + sy * sy  # squared interval lengths
        lower = np.minimum(d[:, :-1], d[:, 1:])
        lower -= 0.5 * np.sqrt(step2)
        limit = self._limit
        ki, ii = np.nonzero((lower <= d.min(axis=1)[:, None]) | (lower < limit))
        ax, ay, bx, by = rx[ki, ii], ry[ki, ii], sx[ki, ii], sy[ki, ii]
        den = step2[ki, ii]
        moves = den > 0.0  # a zero-length interval has its closest point at its start
        tau = np.where(moves, -(ax * bx + ay * by) / np.where(moves, den, 1.0), 0.0)
        np.maximum(tau, 0.0, out=tau)
        np.minimum(tau, 1.0, out=tau)
        exact = np.full(lower.shape, np.inf)
        cx, cy = ax + tau * bx, ay + tau * by
        exact[ki, ii] = np.sqrt(cx * cx + cy * cy)
        j = np.argmin(exact, axis=1)
        rows = np.arange(exact.shape[0])
        where = np.zeros(lower.shape)
        where[ki, ii] = tau
        at = t[j] + where[rows, j] * (t[j + 1] - t[j])
        broken = exact < limit
        hit = np.where(broken.any(axis=1), np.argmax(broken, axis=1), -1)
        first = np.where(hit >= 0, t[np.maximum(hit, 0)], math.inf)
        return exact[rows, j], at, first, hit

    def check(self, points: FloatArray, times: FloatArray) -> Verdict:
        """Closest approaches of a motion sampled at ``points`` (N x 2) and ``times`` (N,)."""
        finite = bool(np.isfinite(times).all())
        tq = np.where(np.isfinite(times), times, 0.0)
        k = self.centres.shape[0]
        if k:
            distances, at, first, hit = self._obstacles(points, tq)
        else:
            distances = at = first = np.zeros(0)
            hit = np.zeros(0, dtype=np.intp)
        wall_d, wall_t, wall_i = math.inf, math.inf, -1
        if self.wall is not None:
            wd = self.wall.distance(points)
            wall_d = float(wd.min())
            bad = np.flatnonzero(wd < self.r_m + CLEARANCE_SLACK_M)
            if bad.size:
                wall_i = int(bad[0])
                wall_t = float(tq[wall_i])
        return Verdict(
            distances=np.asarray(distances),
            at_s=np.asarray(at),
            first_hit_s=np.asarray(first, dtype=float),
            first_hit_index=np.asarray(hit, dtype=np.intp),
            r_o=self.r_o,
            wall_distance=wall_d,
            wall_first_hit_s=wall_t,
            wall_first_hit_index=wall_i,
            r_m=self.r_m,
            finite=finite,
        )
