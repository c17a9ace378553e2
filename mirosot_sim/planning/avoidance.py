"""Obstacle avoidance of Jolly et al. (2009), Section 6: stationary robots (Fig. 8a), the field
boundary (Fig. 8b) and moving robots (Figs. 9-11), on top of the Bezier planner.

Metres, seconds, m/s, radians. ``plan_avoiding`` plans as ``plan_path`` does, then tests the plan
in time against every other robot (predicted at constant velocity) and the boundary
(``obstacles.Scene``). In the common case nothing is in the way and that test is the whole extra
cost (about 0.13 ms among 5 robots on one core here). Otherwise the earliest broken margin is
dealt with:

- a stationary robot (Fig. 8a): the polygon's first and last sides d1, d2 are grown until the
  path clears its margin r_o (Eq. 21b); if no growth clears it, the deviation below;
- a moving robot (Figs. 9-11): the robot slows down while approaching and deviates at A through
  A-B-D-C and C-E-F-S (Eqs. 22-26, ``deviation.two_phase``), one profile over the whole path
  (speed continuous at A and C, radial acceleration within a_rMax, vs at S when feasible); the
  side follows the side the obstacle crosses from, else the path's slope at A; C is placed
  beside where the obstacle will be when the robot gets there, and pushed out while the test in
  time still finds the margin broken. A next obstacle in the way of the new path is dealt with
  the same way (stationary: the last piece's sides grown; a few levels deep);
- the boundary margin r_m (Eq. 21a) (Fig. 8b): the robot brakes to a stop along its heading,
  turns on the spot about its wheel axis by the smallest angle (either way, the quicker) whose
  new path (from rest, Fig. 5) keeps r_m, and leaves; the stop and the turn are part of the
  references and of the travel time. It is also the fallback when no deviation round an
  obstacle is safe; when the robot is too fast to stop in time, the sides are scaled either way
  instead (``change-sides``).

Every candidate is judged by the same test on its own time-stamped samples, so a plan is never
called safe unless every margin holds along it at every instant and the robot can follow it
from its speed at P (a profile that needs v(0) < v0 says nothing about where the robot will
be). When nothing safe is found within the evaluation budget the answer says so (``found``
false, the reasons) and is the least bad candidate, a stop-and-hold among them. ``recheck``
tests the rest of a motion against fresh estimates, so that a plan still safe can be kept.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, overload

import numpy as np
import numpy.typing as npt

from mirosot_sim.geometry import Pose
from mirosot_sim.planning.bezier import BezierCurve, CurveSamples, heading_rows
from mirosot_sim.planning.chain import Chain, from_plan, profile_chain, split_curve
from mirosot_sim.planning.deviation import (
    grown_polygons,
    preferred_side,
    sample_polygons,
    turned_polygons,
    two_phase,
)
from mirosot_sim.planning.obstacles import AvoidanceSettings, Obstacle, Scene, Verdict
from mirosot_sim.planning.plan import Plan
from mirosot_sim.planning.planner import DEFAULT_SAMPLES, plan_path
from mirosot_sim.planning.trajectory import (
    Hold,
    Reference,
    ReferencePoint,
    Rotation,
    Segment,
    Trajectory,
    sample_any,
)
from mirosot_sim.planning.velocity import Limits, ellipse_usage

if TYPE_CHECKING:
    from mirosot_sim.field import Field

FloatArray = npt.NDArray[np.float64]
Part = Chain | Rotation | Hold

#: Names of the schemes, as reported.
GROW = "grow-sides"  # Fig. 8a
RESHAPE = "change-sides"  # Fig. 8a's lever against the boundary, when stopping is too late
TURN = "stop-and-turn"  # Fig. 8b
DEVIATE = "deviation"  # Figs. 9-11
HOLD = "stop-and-hold"  # no safe plan found: brake and stand

#: Fig. 8a: factors on d1 and d2 (each pair but (1, 1)), uniform samples of the quick geometric
#: look, and how many grown paths are profiled and tested at most.
GROW_FACTORS = (1.0, 1.3, 1.7, 2.2, 3.0, 4.0)
RESHAPE_FACTORS = (0.4, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2)
PREFILTER_POINTS = 40
GROW_EVALUATIONS = 4
#: Fig. 8b: turn angles tried (steps up to 180 degrees each way), bisection refinements of the
#: smallest one that clears r_m, and how many turned paths are tested at most.
TURN_STEP_RAD = math.radians(15.0)
TURN_REFINEMENTS = 2
TURN_EVALUATIONS = 4
#: Samples of a straight braking line.
BRAKE_SAMPLES = 16
#: Figs. 9-11: where A lies before the first broken margin (arc length, m), the deviation speed
#: as shares of the speed at A (floored), C's margin circle beyond r_o to start with (m) and at
#: most (share of r_o), adjustments of C per candidate, levels of "the next obstacle".
DEVIATION_LEADS_M = (0.3, 0.5, 0.15)
DEVIATION_SPEED_SHARES = (1.0, 0.6, 0.35)
MIN_DEVIATION_SPEED_MPS = 0.15
RADIUS_SLACK_M = 0.005
MAX_RADIUS_SHARE = 2.5
DEVIATION_ITERATIONS = 3
MAX_DEPTH = 3
#: C is re-placed when the obstacle's predicted centre moved more than this (m).
REPLACE_C_M = 0.005
#: Profiled and tested candidates per call, at most, and how many of them the deviations leave
#: for the stop and turn of Fig. 8b.
MAX_EVALUATIONS = 48
TURN_RESERVE = 10
#: A stop-and-hold stands at least this long (s).
MIN_HOLD_S = 0.5
#: Parameters this close to a piece's start count as the start.
U_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class Route:
    """A candidate motion from the planning start: pieces of path, turns and stops in turn,
    their samples (points, time from the route's start, speed) and its collision verdict."""

    parts: tuple[Part, ...]
    schemes: tuple[str, ...]
    points: FloatArray
    t: FloatArray
    v: FloatArray
    verdict: Verdict
    reasons: tuple[str, ...]  # kinematics: why the profile cannot be followed

    @property
    def clear(self) -> bool:
        """Every margin holds along the references."""
        return self.verdict.safe

    @property
    def followable(self) -> bool:
        """The robot, at v0 at P, can be on these references: no start shortfall (else it is
        faster than they say, and where it goes is not where they go)."""
        return "start" not in _problems(self.reasons)

    @property
    def safe(self) -> bool:
        """Clear, and the robot can follow it from its speed at P."""
        return self.verdict.safe and self.followable

    @property
    def good(self) -> bool:
        return self.verdict.safe and not self.reasons

    @property
    def duration(self) -> float:
        return float(sum(p.duration for p in self.parts))

    @property
    def chains(self) -> tuple[Chain, ...]:
        return tuple(p for p in self.parts if isinstance(p, Chain))

    def rank(self) -> tuple[int, int, float]:
        """Smaller is better: safe and feasible, then safe with the fewest kinds of kinematic
        problem, then a safe stop-and-hold, then the least broken margin, then what the robot
        cannot follow from v0 (its clearances mean nothing)."""
        if not self.followable:
            return 4, 0, self.verdict.violation
        if not self.clear:
            return 3, 0, self.verdict.violation
        if HOLD in self.schemes:
            return 2, 0, self.duration
        return (0 if not self.reasons else 1), len(_problems(self.reasons)), self.duration


def _problems(reasons: Sequence[str]) -> frozenset[str]:
    """The kinds of kinematic problem among ``reasons``: start, arrival, cusp, stop, other."""
    kinds = set()
    for r in reasons:
        if r.startswith("start"):
            kinds.add("start")
        elif r.startswith("arrival"):
            kinds.add("arrival")
        elif "cusp" in r:
            kinds.add("cusp")
        elif "stops" in r:
            kinds.add("stop")
        else:
            kinds.add("other")
    return frozenset(kinds)


def _better(a: Route | None, b: Route | None) -> Route | None:
    if a is None:
        return b
    if b is None:
        return a
    return b if b.rank() < a.rank() else a


@dataclass(frozen=True, eq=False)
class _Start:
    """A candidate deviation point A: arc length, point, slope, the path up to it, speeds."""

    s: float
    a: FloatArray
    theta: float
    prefix: tuple[BezierCurve, ...]
    pieces: tuple[CurveSamples | None, ...]
    caps: tuple[float | None, ...]
    v: float  # speed at A on the path as planned
    v_reach: float  # the slowest the robot can be at A


def _part_samples(part: Part) -> tuple[FloatArray, FloatArray, FloatArray]:
    if isinstance(part, Chain):
        return part.points, part.t, part.v
    xy = np.array([[part.x, part.y], [part.x, part.y]])
    return xy, np.array([0.0, part.duration]), np.zeros(2)


class _Solver:
    """The search of one ``plan_avoiding`` call: the scene, the problem and the budget."""

    def __init__(
        self,
        scene: Scene,
        limits: Limits,
        settings: AvoidanceSettings,
        target: Pose,
        vs: float,
        method: str,
        samples: int,
        max_evaluations: int,
    ) -> None:
        self.scene = scene
        self.limits = limits
        self.settings = settings
        self.target = (target.x, target.y, target.theta)
        self.vs = vs
        self.method = method
        self.samples = samples
        self.budget = max_evaluations
        self.reserve = 0  # evaluations kept back for a later scheme
        self.evaluations = 0
        self.base_problems: frozenset[str] = frozenset()

    def ok(self, route: Route | None) -> bool:
        """Good enough to stop the search: safe, with no kind of kinematic problem that the
        first plan did not have (avoidance does not fix what the planner could not do)."""
        return (
            route is not None
            and route.safe
            and _problems(route.reasons) <= self.base_problems
            and HOLD not in route.schemes
        )

    @property
    def spent(self) -> bool:
        return self.evaluations >= self.budget - self.reserve

    def route(self, parts: Sequence[Part], schemes: tuple[str, ...], t0: float) -> Route:
        """Sample, time and test ``parts`` starting at time t0 (s)."""
        pts, ts, vs = [], [], []
        offset = 0.0
        reasons: list[str] = []
        for part in parts:
            p, t, v = _part_samples(part)
            pts.append(p)
            ts.append(t + offset)
            vs.append(v)
            offset += part.duration
            if isinstance(part, Chain):
                reasons += part.reasons
        points = np.concatenate(pts) if len(pts) > 1 else pts[0]
        t = np.concatenate(ts) if len(ts) > 1 else ts[0]
        v = np.concatenate(vs) if len(vs) > 1 else vs[0]
        verdict = self.scene.check(points, t + t0 if t0 else t)
        return Route(tuple(parts), schemes, points, t, v, verdict, tuple(reasons))

    def profile(
        self,
        curves: Sequence[BezierCurve],
        v0: float,
        vs: float,
        caps: Sequence[float | None] | None = None,
        pieces: Sequence[CurveSamples | None] | None = None,
        samples: int | None = None,
    ) -> Chain:
        self.evaluations += 1
        return profile_chain(curves, v0, vs, self.limits, samples or self.samples, caps, pieces)

    # --- the search ---------------------------------------------------------------------------
    def solve(
        self,
        start: Pose,
        v0: float,
        t0: float,
        chain: Chain,
        schemes: tuple[str, ...],
        depth: int,
        allow_turn: bool,
        tested: Route | None = None,
    ) -> Route:
        """The best route from ``start`` (at v0, time t0) starting with ``chain`` as planned
        (``tested``: its route, when already tested)."""
        first = tested if tested is not None else self.route((chain,), schemes, t0)
        if first.clear:  # nothing in the way (a start shortfall is the planner's to report)
            return first
        best: Route | None = first
        j, _, i = first.verdict.earliest()
        last = len(chain.curves) - 1
        if j is not None:
            if not self.scene.moving[j] and chain.piece_of(i) == last:
                best = _better(best, self.change_sides(v0, t0, chain, schemes, GROW_FACTORS))
                if self.ok(best):
                    return first if best is None else best
            reserve, self.reserve = self.reserve, (TURN_RESERVE if allow_turn else self.reserve)
            try:
                found = self.deviate(start, v0, t0, chain, j, first.verdict, schemes, depth)
            finally:
                self.reserve = reserve
            best = _better(best, found)
            if self.ok(best):
                return first if best is None else best
        if allow_turn and not self.spent:
            best = _better(best, self.stop_and_turn(start, v0, t0, schemes, depth))
            if self.ok(best):
                return first if best is None else best
        if j is None and not self.spent:  # it cannot stop in time: turn away instead
            best = _better(best, self.change_sides(v0, t0, chain, schemes, RESHAPE_FACTORS))
        return first if best is None else best

    def prefilter(self, pts: FloatArray) -> npt.NDArray[np.bool_]:
        """Quick look at K curves sampled as K x M x 2: clear of the stationary obstacles'
        margins and of the wall margin at the samples (the full test decides)."""
        ok = np.ones(pts.shape[0], dtype=bool)
        scene = self.scene
        still = ~scene.moving
        if still.any():
            c = scene.centres[still]
            d = np.hypot(
                pts[:, :, None, 0] - c[None, None, :, 0], pts[:, :, None, 1] - c[None, None, :, 1]
            )
            ok &= np.all(d.min(axis=1) >= scene.r_o[still][None, :], axis=1)
        if scene.wall is not None:
            wd = scene.wall.distance(pts.reshape(-1, 2)).reshape(pts.shape[:2])
            ok &= wd.min(axis=1) >= scene.r_m
        return ok

    def change_sides(
        self,
        v0: float,
        t0: float,
        chain: Chain,
        schemes: tuple[str, ...],
        factors: tuple[float, ...],
    ) -> Route | None:
        """Fig. 8a: scale the first and last sides of the last piece (d1 and d2 of a single
        plan, d21 and d22 after a deviation) by ``factors`` until the path clears every margin;
        the shortest candidates that pass the quick look are profiled and tested."""
        f = np.array([(a, b) for a in factors for b in factors if (a, b) != (1.0, 1.0)])
        polys = grown_polygons(chain.curves[-1].control_points, f)
        pts = sample_polygons(polys, PREFILTER_POINTS)
        ok = np.flatnonzero(self.prefilter(pts))
        if not ok.size:
            return None
        lengths = np.hypot(*np.diff(pts[ok], axis=1).transpose(2, 0, 1)).sum(axis=1)
        tag = GROW if min(factors) >= 1.0 else RESHAPE
        prefix, pieces = chain.curves[:-1], chain.pieces[:-1]
        caps = chain.caps[:-1]
        best: Route | None = None
        for i in ok[np.argsort(lengths)][:GROW_EVALUATIONS].tolist():
            if self.spent:
                break
            grown = self.profile(
                (*prefix, BezierCurve(polys[i])), v0, self.vs, (*caps, None), (*pieces, None)
            )
            best = _better(best, self.route((grown,), (*schemes, tag), t0))
            if self.ok(best):
                break
        return best

    def deviation_start(self, v0: float, chain: Chain, s_a: float) -> _Start:
        """The deviation point A at arc length s_a along ``chain``, and the path up to it."""
        k, u_a = chain.locate(s_a)
        curve = chain.curves[k]
        prefix = chain.curves[:k]
        pieces: tuple[CurveSamples | None, ...] = chain.pieces[:k]
        caps = chain.caps[:k]
        if u_a > U_EPS:
            prefix = (*prefix, split_curve(curve, u_a)[0])
            pieces = (*pieces, None)
            caps = (*caps, chain.caps[k])
        pts, d1, d2 = curve.evaluate_rows(np.array([u_a]))
        return _Start(
            s=s_a,
            a=pts[:, 0],
            theta=float(heading_rows(d1, d2)[0]),
            prefix=prefix,
            pieces=pieces,
            caps=caps,
            v=float(np.interp(s_a, chain.s, chain.v)),
            # the slowest the robot can be at A, braking from v0 at half of a_tMax
            v_reach=math.sqrt(max(0.0, v0 * v0 - self.limits.at_max * s_a)),
        )

    def deviate(
        self,
        start: Pose,
        v0: float,
        t0: float,
        chain: Chain,
        j: int,
        verdict: Verdict,
        schemes: tuple[str, ...],
        depth: int,
    ) -> Route | None:
        """Figs. 9-11: slow down and deviate round obstacle j through A-B-D-C and C-E-F-S."""
        scene = self.scene
        centre, vel, r_o = scene.centres[j], scene.velocities[j], float(scene.r_o[j])
        s_hit = float(chain.s[int(verdict.first_hit_index[j])])
        s_values: list[float] = []
        for lead in DEVIATION_LEADS_M if depth == 0 else DEVIATION_LEADS_M[:2]:
            s_a = max(0.0, s_hit - lead)
            if all(abs(s_a - other) > 1e-6 for other in s_values):
                s_values.append(s_a)
        starts: dict[float, _Start] = {}  # built when first needed
        first = starts[s_values[0]] = self.deviation_start(v0, chain, s_values[0])
        tags = (*schemes, DEVIATE)
        best: Route | None = None
        side0 = preferred_side(first.theta, first.a, centre + vel * verdict.at_s[j], vel)
        shares = DEVIATION_SPEED_SHARES if depth == 0 else DEVIATION_SPEED_SHARES[:2]
        for side in (side0, -side0):
            for s_a in s_values:
                st = starts.get(s_a) or starts.setdefault(s_a, self.deviation_start(v0, chain, s_a))
                speeds: list[float] = []
                for share in shares:
                    v_dev = max(share * st.v, MIN_DEVIATION_SPEED_MPS)
                    if not speeds or v_dev < speeds[-1] - 1e-6:
                        speeds.append(v_dev)
                for v_dev in speeds:
                    t_guess = float(verdict.at_s[j])  # when the robot is beside the obstacle
                    r_c = r_o + RADIUS_SLACK_M
                    for _ in range(DEVIATION_ITERATIONS):
                        if self.spent:
                            return best
                        o = centre + vel * t_guess
                        dev = two_phase(
                            st.a,
                            st.theta,
                            o,
                            r_c,
                            side,
                            max(v_dev, st.v_reach),
                            v_dev,
                            self.target,
                            self.vs,
                            self.limits,
                        )
                        if dev is None:
                            break
                        n = len(st.prefix)
                        ch = self.profile(
                            (*st.prefix, dev.phase1, dev.phase2),
                            v0,
                            self.vs,
                            caps=(*st.caps, v_dev, None),
                            pieces=(*st.pieces, None, None),
                        )
                        r = self.route((ch,), tags, t0)
                        best = _better(best, r)
                        if self.ok(r):
                            return r
                        e_j, _, _ = r.verdict.earliest()
                        t_c = t0 + float(ch.t[ch.bounds[n][1] - 1])  # arrival at C
                        if e_j == j:  # push C out by the shortfall, beside the obstacle then
                            deficit = r_o - float(r.verdict.distances[j])
                            moved = float(np.hypot(*(centre + vel * t_c - o)))
                            new_r = min(
                                r_c + max(deficit, 0.0) + RADIUS_SLACK_M, MAX_RADIUS_SHARE * r_o
                            )
                            if new_r <= r_c + 1e-9 and moved < REPLACE_C_M:
                                break
                            r_c, t_guess = new_r, t_c
                            continue
                        if e_j is not None and depth < MAX_DEPTH:  # the next obstacle
                            sub = self.solve(start, v0, t0, ch, tags, depth + 1, False, r)
                            best = _better(best, sub)
                            if self.ok(sub):
                                return sub
                        break
        return best

    def brake(self, start: Pose, v0: float) -> tuple[Chain | None, tuple[float, float]]:
        """The straight stop from v0 along the heading (a_tMax), and where it ends."""
        if v0 <= 0.0:
            return None, (start.x, start.y)
        length = v0 * v0 / (2.0 * self.limits.at_max) * (1.0 + 1e-9)
        end = (start.x + length * math.cos(start.theta), start.y + length * math.sin(start.theta))
        line = BezierCurve(np.array([[start.x, start.y], end]))
        return self.profile([line], v0, 0.0, samples=BRAKE_SAMPLES), end

    def stop_and_turn(
        self, start: Pose, v0: float, t0: float, schemes: tuple[str, ...], depth: int
    ) -> Route | None:
        """Fig. 8b: stop, turn on the spot by the smallest angle (either way) whose new path
        keeps r_m and clears the stationary robots, then follow that path from rest; of the
        two directions, the quicker."""
        stop, p = self.brake(start, v0)
        prefix: tuple[Part, ...] = (stop,) if stop is not None else ()
        tags = (*schemes, TURN)
        if prefix and not self.route(prefix, tags, t0).safe:
            return None  # it cannot even stop in time
        t_stop = stop.duration if stop is not None else 0.0
        primary, others = self._turn_angles(p, start.theta)
        best: Route | None = None
        good: list[Route] = []
        for k, (angle, poly) in enumerate([*primary, *others][:TURN_EVALUATIONS]):
            if self.spent or (good and k >= len(primary)):
                break
            turn = Rotation(
                p[0],
                p[1],
                start.theta,
                angle,
                self.settings.turn_rate_max_rad_s,
                self.settings.turn_accel_max_rad_s2,
            )
            heading = start.theta + angle
            tail = self.profile([BezierCurve(poly)], 0.0, self.vs)
            if tail.reasons and self.method != "paper":  # the planner's own method may do
                self.evaluations += 1
                planned = plan_path(
                    (p[0], p[1], heading),
                    0.0,
                    self.target,
                    self.vs,
                    self.limits,
                    method=self.method,
                    samples=self.samples,
                )
                if not planned.reasons:
                    tail = from_plan(planned)
            leave = self.solve(
                Pose(p[0], p[1], heading),
                0.0,
                t0 + t_stop + turn.duration,
                tail,
                (),
                depth + 1,
                allow_turn=False,
            )
            r = self.route((*prefix, turn, *leave.parts), (*tags, *leave.schemes), t0)
            best = _better(best, r)
            if self.ok(r):
                good.append(r)
        if good:
            return min(good, key=lambda r: r.duration)
        return best

    def _turn_angles(
        self, p: tuple[float, float], theta1: float
    ) -> tuple[list[tuple[float, FloatArray]], list[tuple[float, FloatArray]]]:
        """Turn angles (rad) whose new path passes the quick look, with their polygons: the
        smallest each way (refined by bisection), then a few larger ones."""
        steps = round(math.pi / TURN_STEP_RAD)
        mags = TURN_STEP_RAD * np.arange(1, steps + 1, dtype=float)
        primary: list[tuple[float, FloatArray]] = []
        others: list[tuple[float, FloatArray]] = []
        for sign in (1.0, -1.0):
            angles = sign * mags
            polys = turned_polygons(p, theta1, angles, self.target, self.vs, self.limits)
            ok = self.prefilter(sample_polygons(polys, PREFILTER_POINTS))
            if not ok.any():
                continue
            i = int(np.argmax(ok))
            lo, hi, poly = (float(angles[i - 1]) if i else 0.0), float(angles[i]), polys[i]
            for _ in range(TURN_REFINEMENTS):  # the smallest angle that the margin gives
                mid = np.array([0.5 * (lo + hi)])
                mp = turned_polygons(p, theta1, mid, self.target, self.vs, self.limits)
                if self.prefilter(sample_polygons(mp, PREFILTER_POINTS))[0]:
                    hi, poly = float(mid[0]), mp[0]
                else:
                    lo = float(mid[0])
            primary.append((hi, poly))
            larger = [(float(a), q) for a, q, k in zip(angles, polys, ok, strict=True) if k]
            others += larger[1:3]
        primary.sort(key=lambda item: abs(item[0]))
        others.sort(key=lambda item: abs(item[0]))
        return primary, others

    def stop_and_hold(self, start: Pose, v0: float, horizon: float) -> Route:
        """Best effort: brake along the heading and stand still until the horizon."""
        stop, p = self.brake(start, v0)
        t_stop = stop.duration if stop is not None else 0.0
        hold = Hold(p[0], p[1], start.theta, max(horizon - t_stop, MIN_HOLD_S))
        parts: tuple[Part, ...] = (stop, hold) if stop is not None else (hold,)
        r = self.route(parts, (HOLD,), 0.0)
        return Route(
            r.parts,
            r.schemes,
            r.points,
            r.t,
            r.v,
            r.verdict,
            (*r.reasons, "stop-and-hold: stops short of the target"),
        )


@dataclass(frozen=True)
class ObstacleClearance:
    """The closest approach of the plan to one obstacle: centre distance (m), when (s), r_o."""

    obstacle: Obstacle
    r_o: float
    min_distance_m: float
    at_s: float

    @property
    def clear(self) -> bool:
        return self.min_distance_m >= self.r_o


@dataclass(frozen=True, eq=False)
class AvoidedPlan:
    """A plan that keeps clear of the other robots and the boundary (Section 6), or says it
    cannot. The same interface as ``Plan`` for the tracking controller: ``sample(t)``,
    ``duration``, ``feasible``, ``reasons``, ``points``, ``control_points``, ``method``."""

    plan: Plan  # the first plan, before avoidance
    route: Route
    first: Route  # the first plan's own test
    obstacles: tuple[Obstacle, ...]
    settings: AvoidanceSettings
    evaluations: int  # candidates profiled and tested beyond the first plan
    boundary: bool  # whether the field boundary was part of the test
    notes: tuple[str, ...] = field(default=())

    # --- the verdict --------------------------------------------------------------------------
    @property
    def safe(self) -> bool:
        """Every margin (r_o to each obstacle, r_m to the boundary) holds at every instant of
        the references, and the robot can follow them from its speed at P (a plan that needs
        v(0) < v0 is never safe: the robot would not be where it says)."""
        return self.route.safe

    @property
    def reaches_target(self) -> bool:
        """False for the best effort of a blocked situation (stop and hold)."""
        return HOLD not in self.route.schemes

    @property
    def found(self) -> bool:
        """A safe plan to the target exists: safe and it gets there (else: no safe plan)."""
        return self.safe and self.reaches_target

    @property
    def feasible(self) -> bool:
        """Safe, reaching the target, and the profile can be followed (v0 at P, vs at S, no
        cusp): what ``Plan.feasible`` promises, plus the margins."""
        return self.route.good and self.reaches_target

    @property
    def schemes(self) -> tuple[str, ...]:
        """The schemes that fired, in order; empty when the first plan was clear."""
        return self.route.schemes

    @property
    def scheme(self) -> str:
        return "+".join(dict.fromkeys(self.schemes)) or "none"

    @cached_property
    def reasons(self) -> tuple[str, ...]:
        """Why it is not feasible: kinematics, broken margins (and, when no safe plan was found
        and the answer is another motion, the first plan's), and the verdict last."""
        out = list(self.route.reasons)
        out += _broken(self.route.verdict, self.obstacles, "")
        if not self.route.followable and self.route.clear:
            out.append("the robot cannot follow it from v0: its clearances are not guaranteed")
        if not self.found:
            if self.schemes:
                out += _broken(self.first.verdict, self.obstacles, "first plan: ")
            out.append("no safe plan found: " + (self.scheme if self.schemes else "first plan"))
        return tuple(out)

    # --- geometry -----------------------------------------------------------------------------
    @property
    def method(self) -> str:
        return self.plan.method

    @property
    def start(self) -> Pose:
        return self.plan.start

    @property
    def target(self) -> Pose:
        return self.plan.target

    @property
    def v0(self) -> float:
        return self.plan.v0

    @property
    def vs(self) -> float:
        return self.plan.vs

    @property
    def limits(self) -> Limits:
        return self.plan.limits

    @property
    def points(self) -> FloatArray:
        """The robot's centre along the whole motion (N x 2, m)."""
        return self.route.points

    @property
    def t(self) -> FloatArray:
        return self.route.t

    @property
    def v(self) -> FloatArray:
        return self.route.v

    @property
    def polygons(self) -> tuple[FloatArray, ...]:
        """The Bezier polygons of the path pieces (P..A, A-B-D-C, C-E-F-S, ...), in order."""
        return tuple(poly for chain in self.route.chains for poly in chain.polygons)

    @property
    def control_points(self) -> FloatArray:
        """The polygons joined into one polyline (shared joints once), for drawing."""
        polys = self.polygons
        if not polys:
            return np.array([[self.start.x, self.start.y]])
        rows = [polys[0]]
        for poly in polys[1:]:
            same = np.allclose(poly[0], rows[-1][-1], atol=1e-12)
            rows.append(poly[1:] if same else poly)
        return np.concatenate(rows)

    @property
    def margins(self) -> tuple[tuple[float, float, float], ...]:
        """(x, y, r_o) of every obstacle's safety margin where it is now (m)."""
        return tuple(
            (o.x, o.y, c.r_o) for o, c in zip(self.obstacles, self.clearances, strict=True)
        )

    @property
    def predicted_margins(self) -> tuple[tuple[float, float, float], ...]:
        """(x, y, r_o) of every obstacle's margin where it is at the closest approach (m)."""
        return tuple((*c.obstacle.position(c.at_s), c.r_o) for c in self.clearances)

    @cached_property
    def clearances(self) -> tuple[ObstacleClearance, ...]:
        v = self.route.verdict
        return tuple(
            ObstacleClearance(o, float(v.r_o[i]), float(v.distances[i]), float(v.at_s[i]))
            for i, o in enumerate(self.obstacles)
        )

    @property
    def wall_distance(self) -> float:
        """Smallest distance of the robot's centre to the boundary (m); inf when not tested."""
        return self.route.verdict.wall_distance

    @property
    def r_m(self) -> float:
        """The boundary margin used (Eq. 21a; lowered to where P or S already are)."""
        return self.route.verdict.r_m

    @property
    def length(self) -> float:
        return float(sum(c.length for c in self.route.chains))

    @property
    def turn_rad(self) -> float:
        """Total turn on the spot (rad, signed) of Fig. 8b."""
        return float(sum(p.angle for p in self.route.parts if isinstance(p, Rotation)))

    @property
    def extra_length_m(self) -> float:
        return self.length - self.plan.length

    @property
    def extra_time_s(self) -> float:
        return self.duration - self.plan.duration

    def ellipse_usage(self) -> FloatArray:
        """(a_t/a_tMax)² + (a_r/a_rMax)² at every path sample of every piece (Eq. 19)."""
        parts = [
            ellipse_usage(c.ds, c.v, c.kappa, self.limits) for c in self.route.chains if c.ds.size
        ]
        return np.concatenate(parts) if parts else np.zeros(0)

    # --- references for tracking --------------------------------------------------------------
    @property
    def duration(self) -> float:
        return self.route.duration

    @property
    def travel_time(self) -> float:
        return self.duration

    @cached_property
    def segment(self) -> Segment:
        """What ``sample`` reads: the first plan itself, or the chained pieces."""
        if not self.schemes:
            return self.plan
        segs: list[Segment] = []
        for part in self.route.parts:
            if isinstance(part, Chain):
                segs += part.segments
            else:
                segs.append(part)
        return Trajectory(tuple(segs))

    def sample_array(self, t: FloatArray) -> Reference:
        return self.segment.sample_array(t)

    def sample_point(self, t: float) -> ReferencePoint:
        point = sample_any(self.segment, t)
        assert isinstance(point, ReferencePoint)
        return point

    @overload
    def sample(self, t: float) -> ReferencePoint: ...

    @overload
    def sample(self, t: FloatArray | Sequence[float]) -> Reference: ...

    def sample(self, t: float | FloatArray | Sequence[float]) -> Reference | ReferencePoint:
        """x, y, θ, v, ω at time(s) t (s from P; clamped to [0, T]); floats for one time."""
        return sample_any(self, t)

    def recheck(
        self, tau: float, obstacles: Sequence[Obstacle], field: Field | None = None
    ) -> Verdict:
        """The rest of this motion, from ``tau`` (s after its start) on, tested against fresh
        estimates of the obstacles (where they are and how they move at ``tau``): a plan whose
        rest is still safe can be kept instead of re-planned (``verdict.safe``). Costs one
        collision test.
        """
        tau = min(max(float(tau), 0.0), self.duration)
        keep = self.t > tau
        here = self.sample(tau)
        points = np.vstack([[here.x, here.y], self.points[keep]])
        t = np.concatenate([[0.0], self.t[keep] - tau])
        ends = np.array([[here.x, here.y], [self.target.x, self.target.y]])
        return Scene(obstacles, field, self.settings, ends).check(points, t)

    # --- report -------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The ``avoidance`` block of ``mirosot-sim plan --json``."""
        v = self.route.verdict
        return {
            "scheme": self.scheme,
            "schemes": list(self.schemes),
            "safe": self.safe,
            "found": self.found,
            "feasible": self.feasible,
            "reasons": list(self.reasons),
            "length_m": self.length,
            "travel_time_s": _finite(self.duration),
            "extra_length_m": self.extra_length_m,
            "extra_time_s": _finite(self.extra_time_s),
            "turn_deg": math.degrees(self.turn_rad),
            "v_start_mps": float(self.v[0]),
            "v_end_mps": float(self.v[-1]),
            "evaluations": self.evaluations,
            "polygons": [p.tolist() for p in self.polygons],
            "obstacles": [
                {
                    "x": c.obstacle.x,
                    "y": c.obstacle.y,
                    "vx": c.obstacle.vx,
                    "vy": c.obstacle.vy,
                    "radius_m": c.obstacle.radius,
                    "r_o_m": c.r_o,
                    "min_distance_m": c.min_distance_m,
                    "clearance_m": c.min_distance_m - c.r_o,
                    "at_s": c.at_s,
                }
                for c in self.clearances
            ],
            "boundary": {
                "checked": self.boundary,
                "r_m_m": v.r_m if self.boundary else None,
                "min_distance_m": _finite(v.wall_distance),
                "clearance_m": _finite(v.wall_distance - v.r_m) if self.boundary else None,
            },
            "notes": list(self.notes),
        }


def _broken(verdict: Verdict, obstacles: Sequence[Obstacle], prefix: str) -> list[str]:
    """The margins a verdict finds broken, one line each."""
    out = []
    for i, o in enumerate(obstacles):
        if verdict.first_hit_index[i] >= 0:
            out.append(
                f"{prefix}obstacle at ({o.x:.3f}, {o.y:.3f}) m: {verdict.distances[i]:.4f} m at "
                f"t = {verdict.at_s[i]:.3f} s, inside its margin r_o = {verdict.r_o[i]:.4f} m"
            )
    if verdict.wall_first_hit_index >= 0:
        out.append(
            f"{prefix}boundary: {verdict.wall_distance:.4f} m from the wall, inside "
            f"r_m = {verdict.r_m:.4f} m"
        )
    if not verdict.finite:
        out.append(f"{prefix}the motion cannot be timed (it stops inside a path)")
    return out


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def plan_avoiding(
    start: Pose | tuple[float, float, float],
    v0: float,
    target: Pose | tuple[float, float, float],
    vs: float,
    limits: Limits,
    obstacles: Sequence[Obstacle],
    field: Field | None = None,
    *,
    method: str = "paper",
    settings: AvoidanceSettings | None = None,
    samples: int = DEFAULT_SAMPLES,
    warm_start: AvoidedPlan | Plan | tuple[float, float] | None = None,
    max_evaluations: int = MAX_EVALUATIONS,
    first: Plan | None = None,
) -> AvoidedPlan:
    """``plan_path`` from ``start`` at v0 to ``target`` at vs, kept clear of ``obstacles`` (other
    robots, predicted at constant velocity) and, when ``field`` is given, of its boundary.

    ``settings``: r_R, δ and the turn limits (``AvoidanceSettings.from_config(config)``; the
    defaults are a 7.5 cm robot, δ = 1 cm). ``warm_start``: the previous tick's answer (its first
    plan warm-starts the planner). At most ``max_evaluations`` candidates are profiled beyond the
    first plan. ``first``: that plan, when the caller has made it already (for this start,
    target and speeds; ``method`` is then only used for the new paths of Fig. 8b). Never
    raises for a blocked situation: read ``found``, ``safe``, ``feasible``, ``reasons``.
    """
    settings = settings or AvoidanceSettings()
    if first is not None:
        plan = first
    else:
        base_warm = warm_start.plan if isinstance(warm_start, AvoidedPlan) else warm_start
        plan = plan_path(
            start, v0, target, vs, limits, method=method, samples=samples, warm_start=base_warm
        )
    p, s = plan.start, plan.target
    scene = Scene(obstacles, field, settings, np.array([[p.x, p.y], [s.x, s.y]]))
    solver = _Solver(scene, limits, settings, s, plan.vs, method, samples, max_evaluations)
    chain = from_plan(plan)
    solver.base_problems = _problems(plan.reasons)
    tested = solver.route((chain,), (), 0.0)
    notes: list[str] = []
    if field is not None and scene.r_m < settings.r_m:
        notes.append(f"P or S is nearer the wall than r_m: r_m lowered to {scene.r_m:.4f} m")
    for j in scene.lowered.tolist():
        o = scene.obstacles[j]
        notes.append(
            f"P is inside the margin of the obstacle at ({o.x:.3f}, {o.y:.3f}) m: its r_o "
            f"lowered to {scene.r_o[j]:.4f} m"
        )
    if tested.clear:  # the common case: nothing in the way
        return AvoidedPlan(
            plan, tested, tested, scene.obstacles, settings, 0, field is not None, tuple(notes)
        )
    route = solver.solve(p, plan.v0, 0.0, chain, (), 0, allow_turn=True, tested=tested)
    if not route.safe:
        hold = solver.stop_and_hold(
            p, plan.v0, max(plan.duration, 0.0) if math.isfinite(plan.duration) else MIN_HOLD_S
        )
        best = _better(route, hold)
        assert best is not None
        route = best
    return AvoidedPlan(
        plan,
        route,
        tested,
        scene.obstacles,
        settings,
        solver.evaluations,
        field is not None,
        tuple(notes),
    )
