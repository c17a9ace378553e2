"""Bezier curves joined end to end and followed under one velocity profile (Section 6).

Metres, seconds, m/s. The deviations of Section 6 replace the tail of a path by new Bezier
pieces (P-A of the original curve, then A-B-D-C and C-E-F-S of Fig. 9). Each joint shares its
point and tangent; the curvature may jump. The pieces are sampled one by one and profiled as
one path: the forward pass from P and the backward pass from S (``velocity.py``) run over the
concatenated samples, each joint one sample shared by the two pieces and carrying the larger of
their two curvatures there. So the speed is continuous across every joint (one speed at the
end of one piece and the start of the next), and the friction ellipse (Eq. 19) holds at every
sample, at a joint for either side's curvature. A piece may carry a speed cap: the robot slows
down before it (the deceleration of Section 6 while approaching an obstacle), except that near
P the cap is raised to what braking from v0 at half of a_tMax allows, so a cap never asks the
robot to be slower at P than it is.

This is the planner's one profile pipeline: ``run_profile`` (one curve, what the optimisers
evaluate and what a ``Plan`` holds) and ``profile_chain`` (the deviations) both end in
``profile_pieces``; ``strike.travel`` has the float copy of its arithmetic for the travel
estimate, pinned to it bit for bit by the tests. The chain's own verdict (``Chain.reasons``)
is kinematic: v0 at P, vs at S, no cusp, no stop inside.

``split_curve`` cuts a Bezier curve at u (de Casteljau): both halves are Bezier curves of the
same degree tracing the same points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from mirosot_sim.planning import reasons as why
from mirosot_sim.planning.bezier import BezierCurve, CurveSamples, find_cusp, sample_curve
from mirosot_sim.planning.reasons import Reason
from mirosot_sim.planning.trajectory import (
    PathProfile,
    Reference,
    ReferencePoint,
    Sampling,
    Segment,
    Trajectory,
)
from mirosot_sim.planning.velocity import (
    Limits,
    PassTables,
    ellipse_usage,
    max_allowable_squares,
    pass_tables,
    travel_times,
)

FloatArray = npt.NDArray[np.float64]

#: Speeds (m/s) within this of v0 or vs count as met.
SPEED_TOL_MPS = 1e-9
#: Fewest samples of one piece of a chain.
MIN_PIECE_SAMPLES = 24
#: Share of a_tMax with which a cap near P is assumed reachable by braking from v0.
CAP_BRAKING_SHARE = 0.5


def split_curve(curve: BezierCurve, u: float) -> tuple[BezierCurve, BezierCurve]:
    """The two halves of ``curve`` at parameter u (de Casteljau), each of the same degree."""
    pts = np.array(curve.control_points, dtype=float)
    left = [pts[0].copy()]
    right = [pts[-1].copy()]
    while pts.shape[0] > 1:
        pts = (1.0 - u) * pts[:-1] + u * pts[1:]
        left.append(pts[0].copy())
        right.append(pts[-1].copy())
    return BezierCurve(np.array(left)), BezierCurve(np.array(right[::-1]))


@dataclass(frozen=True, eq=False)
class Chain(Sampling):
    """Pieces of Bezier curve from P to S with one maximum allowable profile over them all.

    Arrays run over every piece's samples in order, a joint being the last sample of one piece
    and the first of the next. ``bounds[k]`` is the slice of piece k (consecutive slices share
    their joint sample); ``pieces[k]`` holds its own parameters u and |dB/du|. A chain of one
    piece is a plan's profile. ``curves[k]`` is piece k's curve as planned (``pieces[k].curve``
    traces the same points: for ``fast``, a quintic may stand for the cubic that was sampled).
    """

    curves: tuple[BezierCurve, ...]
    pieces: tuple[CurveSamples, ...]
    bounds: tuple[tuple[int, int], ...]
    s: FloatArray  # arc length from P (m)
    ds: FloatArray  # interval lengths (m)
    kappa: FloatArray  # curvature (1/m); at a joint the larger of the two pieces' in size
    v: FloatArray  # maximum allowable speed (m/s)
    t: FloatArray  # time stamps (s), Eq. (12)
    v0: float
    vs: float
    limits: Limits
    v_back_start: float  # the backward pass from S at P (m/s): below v0, the robot is too fast
    v_forward_end: float  # the forward pass from P at S (m/s): below vs, it arrives too slowly
    cap_start: float  # the speed cap at P (curvature, vmax and the pieces' caps; m/s)
    cap_end: float  # the speed cap at S (m/s)
    caps: tuple[float | None, ...] = ()  # the pieces' speed caps (m/s), None: none
    verdict: tuple[Reason, ...] | None = None  # a verdict given with it (a plan's), else its own

    # --- the verdict --------------------------------------------------------------------------
    @property
    def start_margin(self) -> float:
        """Backward pass at P minus v0 (m/s): < 0 when the robot must be slower at P."""
        return self.v_back_start - self.v0

    @property
    def arrival_margin(self) -> float:
        """Forward pass at S minus vs (m/s): < 0 when it cannot reach vs."""
        return self.v_forward_end - self.vs

    @cached_property
    def reasons(self) -> tuple[Reason, ...]:
        """Why the profile cannot be followed: v0 at P, vs at S, a cusp, a stop inside."""
        if self.verdict is not None:
            return self.verdict
        out = speed_reasons(
            self.v0, self.vs, self.v_back_start, self.v_forward_end, self.cap_start,
            self.cap_end, self.limits,
        )  # fmt: skip
        for k, cs in enumerate(self.pieces):
            cusp = find_cusp(cs)
            if cusp is not None:
                out.append(why.cusp(cusp, k + 1))
        if not math.isfinite(float(self.t[-1])):
            out.append(why.stops_inside())
        return tuple(out)

    @property
    def feasible(self) -> bool:
        return not self.reasons

    # --- geometry -----------------------------------------------------------------------------
    @cached_property
    def points(self) -> FloatArray:
        """The path's samples, N x 2 (m)."""
        first, *rest = self.pieces
        if not rest:
            return first.points
        return np.concatenate([first.points, *(cs.points[1:] for cs in rest)])

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @property
    def polygons(self) -> tuple[FloatArray, ...]:
        return tuple(c.control_points for c in self.curves)

    def locate(self, s: float) -> tuple[int, float]:
        """The piece and its parameter u at arc length s from P (linear between samples)."""
        s = min(max(s, 0.0), self.length)
        for k, (a, b) in enumerate(self.bounds):
            if s <= self.s[b - 1] or k == len(self.bounds) - 1:
                return k, float(np.interp(s, self.s[a:b], self.pieces[k].u))
        raise AssertionError("unreachable")

    def piece_of(self, index: int) -> int:
        """The piece that the interval starting at sample ``index`` belongs to."""
        for k, (_, b) in enumerate(self.bounds):
            if index < b - 1:
                return k
        return len(self.bounds) - 1

    def ellipse_usage(self) -> FloatArray:
        """(a_t/a_tMax)² + (a_r/a_rMax)² per sample (<= 1 everywhere, Eq. 19)."""
        return ellipse_usage(self.ds, self.v, self.kappa, self.limits)

    # --- motion -------------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def travel_time(self) -> float:
        return self.duration

    @cached_property
    def segments(self) -> tuple[PathProfile, ...]:
        """One ``PathProfile`` per piece, its arc length and time from the piece's start."""
        if len(self.pieces) == 1:
            cs = self.pieces[0]
            return (PathProfile(self.curves[0], cs.u, self.s, cs.speed_u, self.v, self.t),)
        out = []
        for curve, cs, (a, b) in zip(self.curves, self.pieces, self.bounds, strict=True):
            out.append(
                PathProfile(
                    curve,
                    cs.u,
                    self.s[a:b] - self.s[a],
                    cs.speed_u,
                    self.v[a:b],
                    self.t[a:b] - self.t[a],
                )
            )
        return tuple(out)

    @cached_property
    def motion(self) -> Segment:
        """What ``sample`` reads: the one piece's profile, or the pieces in turn."""
        segments = self.segments
        return segments[0] if len(segments) == 1 else Trajectory(segments)

    def sample_array(self, t: FloatArray) -> Reference:
        return self.motion.sample_array(t)

    def sample_point(self, t: float) -> ReferencePoint:
        return self.motion.sample_point(t)


def speed_reasons(
    v0: float,
    vs: float,
    v_start: float,
    v_end: float,
    cap_start: float,
    cap_end: float,
    limits: Limits,
    point: bool = False,
) -> list[Reason]:
    """Whether a profile starting at v_start and ending at v_end (m/s) meets v0 and vs, and
    why not: too sharp a start (its cap below v0), a turn to brake for, no room at all
    (``point``: a path of no length), or a slow arrival (noting an end cap below vs)."""
    out = []
    if v0 - v_start > SPEED_TOL_MPS:
        if point:
            out.append(why.no_distance_to_brake(v0, vs))
        elif cap_start < v0 - SPEED_TOL_MPS:
            out.append(why.start_radius(limits.min_radius(cap_start), limits.min_radius(v0)))
        else:
            out.append(why.start_braking(v_start, v0))
    if vs - v_end > SPEED_TOL_MPS:
        out.append(why.arrival(v_end, vs, cap_end < vs - SPEED_TOL_MPS))
    return out


def profile_pieces(
    curves: Sequence[BezierCurve],
    pieces: Sequence[CurveSamples],
    v0: float,
    vs: float,
    limits: Limits,
    caps: Sequence[float | None] | None = None,
) -> Chain:
    """The maximum allowable profile over sampled pieces joined end to end (one piece: a plan's
    path): forward pass from P at v0, backward pass from S at vs, their minimum timed by
    Eq. (12). ``curves[k]`` is piece k as planned (sampled as ``pieces[k]``); ``caps[k]``: a
    speed limit (m/s) on piece k, or None."""
    pieces = tuple(pieces)
    caps = tuple(caps) if caps is not None else (None,) * len(pieces)
    if len(pieces) == 1:
        cs = pieces[0]
        bounds: tuple[tuple[int, int], ...] = ((0, cs.u.shape[0]),)
        ds, s, kappa = cs.ds, cs.s, cs.kappa
    else:
        bounds, ds, s, kappa = _joined(pieces)
    tables = pass_tables(ds, kappa, limits)
    if any(c is not None for c in caps):
        tables = _with_caps(tables, caps, bounds, s, v0, limits)
    w, w_forward_end, w_back_start = max_allowable_squares(tables, v0, vs)
    v = np.sqrt(w)
    return Chain(
        curves=tuple(curves),
        pieces=pieces,
        bounds=bounds,
        s=s,
        ds=ds,
        kappa=kappa,
        v=v,
        t=travel_times(ds, v),
        v0=v0,
        vs=vs,
        limits=limits,
        v_back_start=math.sqrt(w_back_start),
        v_forward_end=math.sqrt(w_forward_end),
        cap_start=math.sqrt(tables.cap2[0]),
        cap_end=math.sqrt(tables.cap2[-1]),
        caps=caps,
    )


def _joined(
    pieces: Sequence[CurveSamples],
) -> tuple[tuple[tuple[int, int], ...], FloatArray, FloatArray, FloatArray]:
    """Bounds, interval lengths, arc length and curvature of pieces joined end to end."""
    bounds: list[tuple[int, int]] = []
    start = 0
    for cs in pieces:
        n = cs.u.shape[0]
        bounds.append((start, start + n))
        start += n - 1  # the next piece starts on this one's last sample
    parts = [pieces[0].kappa.copy()]
    for cs in pieces[1:]:
        joint = parts[-1][-1]
        if abs(cs.kappa[0]) > abs(joint):  # the joint carries the sharper side's curvature
            parts[-1][-1] = cs.kappa[0]
        parts.append(cs.kappa[1:])
    ds = np.concatenate([cs.ds for cs in pieces])
    s = np.concatenate([[0.0], np.cumsum(ds)])
    return tuple(bounds), ds, s, np.concatenate(parts)


def run_profile(
    curve: BezierCurve,
    v0: float,
    vs: float,
    limits: Limits,
    n: int,
    u: FloatArray | None = None,
) -> Chain:
    """Sample the curve (n samples, or at ``u`` if given) and profile it: a chain of one
    piece, what the optimisers evaluate."""
    return profile_pieces((curve,), (sample_curve(curve, n, u=u),), v0, vs, limits)


def profile_chain(
    curves: Sequence[BezierCurve],
    v0: float,
    vs: float,
    limits: Limits,
    samples: int,
    caps: Sequence[float | None] | None = None,
    pieces: Sequence[CurveSamples | None] | None = None,
) -> Chain:
    """Sample every piece (``samples`` in all, shared by polygon length) and profile the chain.

    ``caps[k]``: a speed limit (m/s) on piece k, or None; ``pieces[k]``: samples of piece k to
    reuse instead of sampling it afresh.
    """
    curves = tuple(curves)
    given = tuple(pieces) if pieces is not None else (None,) * len(curves)
    sides = np.array([float(c.polygon_sides.sum()) for c in curves])
    total = float(sides.sum())
    shares = sides / total if total > 0.0 else np.full(len(curves), 1.0 / len(curves))
    sampled: list[CurveSamples] = []
    for curve, share, cs in zip(curves, shares.tolist(), given, strict=True):
        if cs is None:
            cs = sample_curve(curve, max(MIN_PIECE_SAMPLES, round(samples * share)))
        sampled.append(cs)
    return profile_pieces(curves, sampled, v0, vs, limits, caps)


def _with_caps(
    tables: PassTables,
    caps: Sequence[float | None],
    bounds: Sequence[tuple[int, int]],
    s: FloatArray,
    v0: float,
    limits: Limits,
) -> PassTables:
    """The pass tables with the pieces' speed caps folded into the curvature cap."""
    cap2 = np.array(tables.cap2)
    for cap, (a, b) in zip(caps, bounds, strict=True):
        if cap is None:
            continue
        reach = v0 * v0 - 2.0 * CAP_BRAKING_SHARE * limits.at_max * s[a:b]  # braking from v0
        np.minimum(cap2[a:b], np.maximum(cap * cap, reach), out=cap2[a:b])
    return PassTables(
        cap2=cap2.tolist(),
        kk=tables.kk,
        q_lo=tables.q_lo,
        q_hi=tables.q_hi,
        rising=tables.rising,
    )
