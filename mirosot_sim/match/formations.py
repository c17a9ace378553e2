"""Where robots and ball go after a stoppage: kick-off, free ball, goal kick, penalty kick.

Pure functions of the field geometry and the team size (metres, radians, field frame): a
placement maps each robot id to a pose ``(x, y, theta)`` and gives the ball's position; the match
loop puts the robots and the ball there at rest. Every robot faces the ball, which is also the
direction of the opponent goal for the robots that take the restart.

Who stands where, for a team of N: ``<team>1`` in its goal area (the goalkeeper's place),
``<team>2`` takes kick-offs, free balls and penalties (with one robot, ``<team>1`` does; in a
free ball whose spot lies inside the team's goal area ``<team>1`` takes it), and the others,
``<team>3`` on, stand where the laws leave them: the first ones on the spots chosen for the 3 a
side game (fractions of the half length ``hl`` and half width ``hw``, so they scale with the
field), every further one on the free place of the region the law gives it (its own half
outside the centre circle, outside the ball's quarter, the other half) that is farthest from
everybody placed so far (a greedy spread over a lattice of robot-size steps). The strategies
then give roles from the play, not from these numbers.

Each fixed spot is written once, for a team defending the goal at -x ("own frame"), and turned
by 180 degrees for the team defending +x. ``placement_problems`` checks any placement against
the field and the robot size; ``formation_problems`` checks every restart of a match at once
(a team too big for its field is an input error, not overlapping robots).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from mirosot_sim.field import Field, FloatArray, robot_footprint
from mirosot_sim.teams import AWAY, HOME, TEAMS, other_team, team_robot_ids

RobotPose = tuple[float, float, float]
"""x (m), y (m), theta (rad, counter-clockwise from +x)."""

FREE_BALL_DISTANCE_M = 0.25
"""Free ball: each team's taker this far from the ball along the long axis (FIRA laws; IEEE VSS
uses 0.20 m, the 5 v 5 field 0.30 m): ``rules.free_ball_distance_m``'s default."""

KICK_GAP_M = 0.01
"""Gap between a restart taker's front face and the ball (our choice: close, not touching)."""

GOAL_KICK_BALL_INSET_M = 0.005
"""Goal kick: the ball lies wholly inside the goal area, this far behind its front edge (ours)."""

SPREAD_WALL_SIZES = 1.5
"""Computed spots keep their centre this many robot sizes from every wall (ours)."""

SPREAD_AREA_SIZES = 1.0
"""... and this many robot sizes (beyond its half diagonal) from a goal area (ours)."""

# Positions the laws leave free, as fractions (of hl along x, of hw along y), in the own frame of
# the team they belong to (own goal at -x). Our choice, checked by placement_problems in the tests.
KICKOFF_SUPPORT = (-0.40, 0.45)  # attacking team's support: own half, outside the centre circle
KICKOFF_DEFENDERS = ((-0.40, 0.30), (-0.40, -0.30))  # defending team, outside the circle
GOAL_KICK_DEFENDERS = ((-0.55, 0.55), (-0.55, -0.55))  # beside their goal area, outside it
GOAL_KICK_ATTACKERS = ((-0.15, 0.40), (-0.15, -0.40))  # attackers wait in their own half
PENALTY_DEFENDERS = ((0.20, 0.40), (0.20, -0.40))  # in the other half, defender's own frame
PENALTY_ATTACKER_SUPPORT = (-0.40, 0.0)  # attacker's own frame: its own half = the other half
# Free ball, absolute frame, for the quarter (+1, +1); "near" is the team defending the goal of
# that half (+x), "far" the other one. Reflected into the quarter actually awarded.
FREE_BALL_NEAR_OTHERS = ((0.50, -0.40), (0.20, -0.70))  # outside the quarter and the goal area
FREE_BALL_NEAR_KEEPER_Y = -0.25  # of the goal area's half width: own goal area, other quarter
FREE_BALL_FAR_SUPPORT = (-0.20, 0.30)  # far team's own half, outside the quarter

Region = Callable[[FloatArray, FloatArray], "np.ndarray[tuple[int], np.dtype[np.bool_]]"]
"""Where computed spots may go: a mask over points (x array, y array), field frame."""


@dataclass(frozen=True, slots=True)
class Placement:
    """Poses to put robots at (a subset of the robots may be given) and the ball position (m)."""

    robots: Mapping[str, RobotPose]
    ball: tuple[float, float]


def team_ids(team: str, robots_per_team: int = 3) -> tuple[str, ...]:
    """The team's robot ids by number: the goal area's robot, the restarts' taker, the others."""
    return team_robot_ids(team, robots_per_team)


def own_side(team: str, home_side: int) -> int:
    """The goal (+1/-1) a team defends when home defends ``home_side``."""
    return home_side if team == HOME else -home_side


def facing(x: float, y: float, target: tuple[float, float]) -> RobotPose:
    """A pose at (x, y) facing ``target``."""
    return (x, y, math.atan2(target[1] - y, target[0] - x))


class Formations:
    """The placements of the FIRA restarts on one field for teams of ``robots_per_team`` robots
    of side ``robot_size`` (m)."""

    def __init__(
        self,
        field: Field,
        robot_size: float,
        ball_radius: float,
        robots_per_team: int = 3,
        free_ball_distance: float = FREE_BALL_DISTANCE_M,
    ) -> None:
        self.field = field
        self.robot_size = robot_size
        self.ball_radius = ball_radius
        self.robots_per_team = robots_per_team
        self.free_ball_distance = free_ball_distance
        self._hl = field.half_length
        self._hw = field.half_width
        self._keeper_x = field.half_length - field.config.goal_area_depth_m / 2.0  # area middle
        self._taker_offset = ball_radius + robot_size / 2.0 + KICK_GAP_M  # centre to centre
        self._reach = robot_size / math.sqrt(2.0)  # half diagonal
        self._lattice: FloatArray | None = None  # candidate spots, made on first need

    def team_ids(self, team: str) -> tuple[str, ...]:
        """The team's robot ids by number (see the module docstring for who stands where)."""
        return team_ids(team, self.robots_per_team)

    # --- frames ---------------------------------------------------------------------------
    def _own(self, side: int, fx: float, fy: float) -> tuple[float, float]:
        """A point given in fractions of (hl, hw) in the own frame of a team defending ``side``."""
        x, y = fx * self._hl, fy * self._hw
        return (x, y) if side < 0 else (-x, -y)

    # --- computed spots -------------------------------------------------------------------
    def _candidates(self) -> FloatArray:
        """The lattice of spots (M x 2, robot-size steps) clear of the walls and goal areas."""
        if self._lattice is None:
            step = self.robot_size
            xs = np.arange(-self._hl + step, self._hl - 0.5 * step, step)
            ys = np.arange(-self._hw + step, self._hw - 0.5 * step, step)
            gx, gy = np.meshgrid(xs - xs.mean(), ys - ys.mean(), indexing="xy")
            pts = np.column_stack([gx.ravel(), gy.ravel()])
            clear = self.field.signed_distance(pts) >= SPREAD_WALL_SIZES * self.robot_size
            grow = self._reach + SPREAD_AREA_SIZES * self.robot_size
            for side in (1, -1):
                x0, _, x1, y1 = self.field.goal_area_rect(side)
                inside = (pts[:, 0] > x0 - grow) & (pts[:, 0] < x1 + grow)
                clear &= ~(inside & (np.abs(pts[:, 1]) < y1 + grow))
            self._lattice = pts[clear]
        return self._lattice

    def _spread(
        self,
        rids: tuple[str, ...],
        spots: tuple[tuple[float, float], ...],
        region: Region,
        robots: dict[str, RobotPose],
        ball: tuple[float, float],
    ) -> None:
        """Put ``rids`` facing the ball: the first on ``spots`` (absolute), the rest each on the
        spot of ``region`` farthest from the ball and every robot placed so far."""
        for rid, (x, y) in zip(rids, spots, strict=False):
            robots[rid] = facing(x, y, ball)
        rest = rids[len(spots) :]
        if not rest:
            return
        pts = self._candidates()
        pts = pts[region(pts[:, 0], pts[:, 1])]
        if len(pts) == 0:  # no room: stack them on the ball (placement_problems tells)
            for rid in rest:
                robots[rid] = facing(ball[0], ball[1], ball)
            return
        taken = np.array([ball, *((p[0], p[1]) for p in robots.values())])
        nearest = np.min(
            np.hypot(pts[:, None, 0] - taken[None, :, 0], pts[:, None, 1] - taken[None, :, 1]),
            axis=1,
        )
        for rid in rest:
            k = int(np.argmax(nearest))
            x, y = float(pts[k, 0]), float(pts[k, 1])
            robots[rid] = facing(x, y, ball)
            nearest = np.minimum(nearest, np.hypot(pts[:, 0] - x, pts[:, 1] - y))

    def _half(self, side: int) -> Region:
        """The half of the team defending ``side``, wholly (a robot's half diagonal in)."""
        reach = self._reach
        return lambda x, y: x * side > reach

    # --- restarts -------------------------------------------------------------------------
    def kickoff(self, kicking_team: str, home_side: int) -> Placement:
        """Kick-off: ball on the centre spot; the kicking team's taker inside the centre circle
        right behind it, everybody else in their own half outside the circle, the robot with
        number 1 in its goal area."""
        ball = (0.0, 0.0)
        robots: dict[str, RobotPose] = {}
        clear = self.field.config.centre_circle_radius_m + self._reach
        for team in (kicking_team, other_team(kicking_team)):
            side = own_side(team, home_side)
            ids = self.team_ids(team)
            own_half = self._half(side)

            def region(x: FloatArray, y: FloatArray, own_half: Region = own_half) -> np.ndarray:
                return own_half(x, y) & (np.hypot(x, y) > clear)

            if team == kicking_team and len(ids) == 1:
                robots[ids[0]] = facing(side * self._taker_offset, 0.0, ball)
                continue
            robots[ids[0]] = facing(side * self._keeper_x, 0.0, ball)
            spots: tuple[tuple[float, float], ...]
            if team == kicking_team:
                robots[ids[1]] = facing(side * self._taker_offset, 0.0, ball)
                spots = (self._own(side, *KICKOFF_SUPPORT),)
                self._spread(ids[2:], spots, region, robots, ball)
            else:
                spots = tuple(self._own(side, *s) for s in KICKOFF_DEFENDERS)
                self._spread(ids[1:], spots, region, robots, ball)
        return Placement(robots, ball)

    def free_ball(self, quarter: tuple[int, int], home_side: int) -> Placement:
        """Free ball in ``quarter`` (sx, sy): ball on its mark, one taker per team
        ``free_ball_distance`` from it along the long axis on the side of its own goal, the
        others outside the quarter."""
        sx, sy = quarter
        ball = self.field.free_ball_mark(quarter)
        near = HOME if home_side == sx else AWAY  # defends the goal of the quarter's half
        far = other_team(near)
        robots: dict[str, RobotPose] = {}
        reach = self._reach

        def put(rid: str, x: float, y: float) -> None:  # x, y in the (+1, +1) layout
            robots[rid] = facing(sx * x, sy * y, ball)

        def at(fx: float, fy: float) -> tuple[float, float]:  # fractions, (+1, +1) layout
            return (sx * fx * self._hl, sy * fy * self._hw)

        def near_region(x: FloatArray, y: FloatArray) -> np.ndarray:  # own half, other quarter
            return (x * sx > reach) & (y * sy < -reach)

        def far_region(x: FloatArray, y: FloatArray) -> np.ndarray:  # its own half
            return x * sx < -reach

        bx, by = abs(ball[0]), abs(ball[1])
        ids = self.team_ids(near)
        keeper, rest = ids[0], ids[1:]
        taker_x = bx + self.free_ball_distance
        area_half_width = self.field.config.goal_area_width_m / 2.0
        others: tuple[str, ...]
        spots: tuple[tuple[float, float], ...]
        if not rest or self.field.robot_in_goal_area(taker_x, by, math.pi, self.robot_size) == 1:
            put(keeper, taker_x, by)  # the spot is in its own goal area: the keeper takes it
            others = rest
            spots = tuple(at(*s) for s in FREE_BALL_NEAR_OTHERS)
        else:
            put(rest[0], taker_x, by)
            put(keeper, self._keeper_x, FREE_BALL_NEAR_KEEPER_Y * area_half_width)
            others = rest[1:]
            spots = tuple(at(*s) for s in FREE_BALL_NEAR_OTHERS[:1])
        self._spread(others, spots, near_region, robots, ball)

        ids = self.team_ids(far)
        if len(ids) == 1:
            put(ids[0], bx - self.free_ball_distance, by)
        else:
            put(ids[1], bx - self.free_ball_distance, by)
            put(ids[0], -self._keeper_x, 0.0)
            spots = (at(*FREE_BALL_FAR_SUPPORT),)
            self._spread(ids[2:], spots, far_region, robots, ball)
        return Placement(robots, ball)

    def goal_kick(self, defending_team: str, home_side: int) -> Placement:
        """Goal kick: ball inside the defending team's goal area, its robot number 1 right
        behind it; the defenders' other robots outside the area in their half, the attackers in
        their own half."""
        side = own_side(defending_team, home_side)
        area_front = self._hl - self.field.config.goal_area_depth_m
        ball_x = area_front + self.ball_radius + GOAL_KICK_BALL_INSET_M  # distance from centre
        ball = (side * ball_x, 0.0)
        keeper, *others = self.team_ids(defending_team)
        robots: dict[str, RobotPose] = {
            keeper: facing(side * (ball_x + self._taker_offset), 0.0, ball)
        }
        spots = tuple(self._own(side, *s) for s in GOAL_KICK_DEFENDERS)
        self._spread(tuple(others), spots, self._half(side), robots, ball)
        keeper, *others = self.team_ids(other_team(defending_team))
        robots[keeper] = facing(-side * self._keeper_x, 0.0, ball)
        spots = tuple(self._own(-side, *s) for s in GOAL_KICK_ATTACKERS)
        self._spread(tuple(others), spots, self._half(-side), robots, ball)
        return Placement(robots, ball)

    def penalty_kick(self, kicking_team: str, home_side: int) -> Placement:
        """Penalty kick: ball on the penalty mark in front of the defending team's goal, the
        kicking team's taker behind it, the defending robot number 1 touching its goal line,
        everybody else in the other half."""
        defending = other_team(kicking_team)
        side = own_side(defending, home_side)
        ball = self.field.penalty_mark(side)
        robots: dict[str, RobotPose] = {}
        keeper, *others = self.team_ids(defending)
        robots[keeper] = facing(side * (self._hl - self.robot_size / 2.0), 0.0, ball)
        other_half = self._half(-side)
        spots = tuple(self._own(side, *s) for s in PENALTY_DEFENDERS)
        self._spread(tuple(others), spots, other_half, robots, ball)
        ids = self.team_ids(kicking_team)
        taker = ids[1] if len(ids) > 1 else ids[0]
        robots[taker] = facing(ball[0] - side * self._taker_offset, 0.0, ball)
        if len(ids) > 1:
            robots[ids[0]] = facing(-side * self._keeper_x, 0.0, ball)
        spots = (self._own(-side, *PENALTY_ATTACKER_SUPPORT),)
        self._spread(ids[2:], spots, other_half, robots, ball)
        return Placement(robots, ball)

    def every_restart(self) -> Iterator[Restart]:
        """Each restart a match can place, at both ends."""
        for home_side in (-1, 1):
            for team in TEAMS:
                yield Restart("kickoff", team, None, home_side, self.kickoff(team, home_side))
                yield Restart("goal_kick", team, None, home_side, self.goal_kick(team, home_side))
                yield Restart(
                    "penalty_kick", team, None, home_side, self.penalty_kick(team, home_side)
                )
            for q in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                yield Restart("free_ball", None, q, home_side, self.free_ball(q, home_side))


class Restart(NamedTuple):
    """One restart's placement: its kind, the team taking it (None: a free ball), the free
    ball's quarter, the goal home defends."""

    kind: str
    team: str | None
    quarter: tuple[int, int] | None
    home_side: int
    placement: Placement

    @property
    def what(self) -> str:
        """Which one, for a message: ``home taking it``, ``in quarter (1, -1)``."""
        who = f"{self.team} taking it" if self.team else f"in quarter {self.quarter}"
        return f"{who}, home defending {'-x' if self.home_side < 0 else '+x'}"


def formation_problems(formations: Formations) -> list[str]:
    """What is wrong with any restart of a match (each restart kind's first problem), empty when
    every formation fits the field. A quick vectorised test clears the placements that are
    plainly fine (footprints well inside the walls, centres farther apart than a diagonal);
    only the others go through :func:`placement_problems`."""
    out = []
    seen: set[str] = set()
    f = formations
    for restart in f.every_restart():
        kind = restart.kind
        if kind in seen or _plainly_fine(f, restart.placement):
            continue
        problems = placement_problems(f.field, f.robot_size, f.ball_radius, restart.placement)
        if problems:
            seen.add(kind)
            out.append(f"{kind} ({restart.what}): {problems[0]}")
    return out


def _plainly_fine(f: Formations, placement: Placement) -> bool:
    """Whether a placement surely has no problem: every footprint's corners inside the walls
    and no wall vertex inside a footprint (one vectorised pass), the ball its radius inside, and
    every two robots (and a robot and the ball) farther apart than their diagonals."""
    poses = np.array(list(placement.robots.values()), dtype=float).reshape(-1, 3)
    field, h = f.field, f.robot_size / 2.0
    reach = f.robot_size / math.sqrt(2.0)
    if not field.contains(*placement.ball, margin=f.ball_radius):
        return False
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])  # (n, 1)
    u = np.array([h, -h, -h, h])
    v = np.array([h, h, -h, -h])
    corners = np.stack([poses[:, 0:1] + c * u - s * v, poses[:, 1:2] + s * u + c * v], axis=-1)
    if (field.signed_distance(corners.reshape(-1, 2)) < 0.0).any():
        return False
    b = field.boundary  # wall vertices in each robot's frame: none strictly inside a square
    dx, dy = b[None, :, 0] - poses[:, 0:1], b[None, :, 1] - poses[:, 1:2]
    lu, lv = c * dx + s * dy, -s * dx + c * dy
    if ((np.abs(lu) < h) & (np.abs(lv) < h)).any():
        return False
    bx, by = placement.ball  # the ball's centre in each robot's frame: off the square
    du, dv = (
        c[:, 0] * (bx - poses[:, 0]) + s[:, 0] * (by - poses[:, 1]),
        -s[:, 0] * (bx - poses[:, 0]) + c[:, 0] * (by - poses[:, 1]),
    )
    gap = np.hypot(np.maximum(np.abs(du) - h, 0.0), np.maximum(np.abs(dv) - h, 0.0))
    if (gap < f.ball_radius).any():
        return False
    xy = poses[:, :2]
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    return bool((d[np.triu_indices(len(poses), 1)] > 2.0 * reach).all())


def placement_problems(
    field: Field, robot_size: float, ball_radius: float, placement: Placement
) -> list[str]:
    """What is wrong with a placement: a robot's footprint or the ball not wholly inside the
    playable region, robots overlapping each other or the ball. Empty when it is fine."""
    problems: list[str] = []
    bx, by = placement.ball
    if not field.contains(bx, by, margin=ball_radius):
        problems.append(f"ball at {placement.ball} is not inside the field")
    items = sorted(placement.robots.items())
    squares = {rid: robot_footprint(x, y, th, robot_size) for rid, (x, y, th) in items}
    for i, (rid, (x, y, theta)) in enumerate(items):
        square = squares[rid]
        if (field.signed_distance(square) < 0.0).any() or any(
            _inside_square(v, x, y, theta, robot_size) for v in field.boundary
        ):
            problems.append(f"{rid} at ({x:.3f}, {y:.3f}) is not wholly inside the field")
        if _square_point_distance(bx, by, x, y, theta, robot_size) < ball_radius:
            problems.append(f"{rid} at ({x:.3f}, {y:.3f}) overlaps the ball")
        for other, _ in items[i + 1 :]:
            if _squares_overlap(square, squares[other]):
                problems.append(f"{rid} and {other} overlap")
    return problems


def _to_local(px: float, py: float, x: float, y: float, theta: float) -> tuple[float, float]:
    """A point in the frame of a robot at pose (x, y, theta)."""
    c, s = math.cos(theta), math.sin(theta)
    dx, dy = px - x, py - y
    return c * dx + s * dy, -s * dx + c * dy


def _square_point_distance(
    px: float, py: float, x: float, y: float, theta: float, size: float
) -> float:
    """Distance (m) from a point to a robot's square footprint (0 inside)."""
    u, v = _to_local(px, py, x, y, theta)
    h = size / 2.0
    return math.hypot(max(abs(u) - h, 0.0), max(abs(v) - h, 0.0))


def _inside_square(point: FloatArray, x: float, y: float, theta: float, size: float) -> bool:
    u, v = _to_local(float(point[0]), float(point[1]), x, y, theta)
    return abs(u) < size / 2.0 and abs(v) < size / 2.0


def _squares_overlap(a: FloatArray, b: FloatArray) -> bool:
    """Separating-axis test of two squares given by their corners (4 x 2)."""
    for square in (a, b):
        for k in range(2):
            axis = square[k + 1] - square[k]
            pa, pb = a @ axis, b @ axis
            if pa.max() <= pb.min() or pb.max() <= pa.min():
                return False
    return True
