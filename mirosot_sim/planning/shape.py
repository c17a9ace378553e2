"""The paper's choice of the polygon sides d1, d2 (Section 5, Fig. 5), with honest reports.

Metres, m/s, m/s², radians. The end radii of the cubic follow from Eq. (5) at u = 0 and u = 1
(Eq. 20 as printed has sign slips; ``bezier.cubic_end_curvatures``):

    ρp = 3 d1² / (2 |h1 - d2 σ|),   ρs = 3 d2² / (2 |h2 - d1 σ|),

with h1 = cross(t1, S-P), h2 = cross(S-P, t2), σ = sin(θ2 - θ1). Fig. 5 drives ρp to
Rp = v0² / a_rMax and ρs to Rs = vs² / a_rMax by updating d1 and d2 from the errors. Here each
update solves its own equation exactly (d1 = sqrt(2 Rp |h1 - d2 σ| / 3), then d2 likewise: the
proportional update of Fig. 5 with the gain that zeroes the error), which converges in a few
sweeps; a Newton step finishes when the sweeps stall.

Degenerate cases are reported, not hidden: a zero required radius (v0 = 0 or vs = 0) or an end
that is straight for every d (h - d σ = 0: ρ infinite) leaves that side free, and it is set to
|S - P| / 3 (the evenly spaced polygon; for a loop, P == S, the other end's radius); P == S with
θ2 = θ1 or θ1 + 180°, or at rest at both ends, has no cubic at all. A target behind the robot
is only noted: the iteration runs as usual and the cubic swings round. Whether a collinear
polygon reverses (a cusp) is for the plan to find.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mirosot_sim.planning.bezier import cubic_end_curvatures, end_curvature_terms, unit
from mirosot_sim.planning.velocity import Limits

#: Sweeps of the Fig. 5 iteration before Newton's method takes over.
MAX_SWEEPS = 60
#: Newton steps after the sweeps, at most.
MAX_NEWTON = 20
#: Convergence: |ρ - R| below this share of R (plus an absolute floor, m).
RADIUS_RTOL = 1e-10
RADIUS_ATOL_M = 1e-12
#: Lengths (m) below this share of |S - P| count as zero.
REL_EPS = 1e-9
#: P and S closer than this (m) are one point.
POINT_M = 1e-6
#: The evenly spaced polygon: a free side is this share of |S - P|.
FREE_SIDE_SHARE = 1.0 / 3.0


@dataclass(frozen=True, slots=True)
class ShapeReport:
    """How d1 and d2 were chosen: method, whether the method's own goal was met, and notes."""

    method: str  # "paper", "min-time", "fast" or "given"
    converged: bool  # paper: end radii reached; optimisers: the search ended normally
    iterations: int  # sweeps/steps (paper) or travel-time evaluations (optimisers)
    notes: tuple[str, ...] = ()  # degenerate cases met, or why the method did not converge
    state: Any = field(default=None, repr=False)  # the optimisers' search state, for a warm start


def end_radii(
    p: tuple[float, float],
    theta1: float,
    s: tuple[float, float],
    theta2: float,
    d1: float,
    d2: float,
) -> tuple[float, float]:
    """ρp, ρs (m; inf where the end is straight) of the cubic with sides d1, d2 (Eq. 5)."""
    k0, k1 = cubic_end_curvatures(p, theta1, s, theta2, d1, d2)
    return (1.0 / abs(k0) if k0 else math.inf), (1.0 / abs(k1) if k1 else math.inf)


def paper_sides(
    p: tuple[float, float],
    theta1: float,
    s: tuple[float, float],
    theta2: float,
    v0: float,
    vs: float,
    limits: Limits,
) -> tuple[float, float, ShapeReport]:
    """d1, d2 (m) of Fig. 5: the cubic whose end radii are Rp = v0²/a_rMax, Rs = vs²/a_rMax."""
    rp, rs = limits.min_radius(v0), limits.min_radius(vs)
    h1, h2, sigma = end_curvature_terms(p, theta1, s, theta2)
    dist = math.hypot(s[0] - p[0], s[1] - p[1])
    eps = REL_EPS * max(dist, rp, rs)
    same = dist <= max(eps, POINT_M)
    notes = _input_notes(p, theta1, s, theta2, sigma, same)
    if same and abs(sigma) <= REL_EPS:
        notes.append("no cubic leaves P and returns to it with these headings")
        return 0.0, 0.0, ShapeReport("paper", False, 0, tuple(notes))
    if rp <= 0.0:
        notes.append("v0 = 0: any start radius will do, d1 takes the free-side default")
    if rs <= 0.0:
        notes.append("vs = 0: any end radius will do, d2 takes the free-side default")
    # a free side: the evenly spaced polygon, or for a loop (P == S) the size of the other end
    free_side = FREE_SIDE_SHARE * dist if not same else max(rp, rs)
    if free_side <= 0.0:
        notes.append("P == S at rest: only a turn on the spot is left, not a Bezier path")
        return 0.0, 0.0, ShapeReport("paper", False, 0, tuple(notes))
    tol1 = RADIUS_RTOL * rp + RADIUS_ATOL_M
    tol2 = RADIUS_RTOL * rs + RADIUS_ATOL_M
    fig5 = _Fig5(h1, h2, sigma, rp, rs, eps, free_side, tol1, tol2)
    d1, d2, iterations, done = fig5.solve()
    if not fig5.free1 and abs(h1 - d2 * sigma) <= eps:
        notes.append("the start is straight for every d1 (infinite radius): d1 = |S-P|/3")
    if not fig5.free2 and abs(h2 - d1 * sigma) <= eps:
        notes.append("the end is straight for every d2 (infinite radius): d2 = |S-P|/3")
    if not done:
        e1, e2 = end_radii(p, theta1, s, theta2, d1, d2)
        notes.append(
            f"Fig. 5 did not converge: end radii {e1:.4g}, {e2:.4g} m for {rp:.4g}, {rs:.4g} m"
        )
    if d1 <= eps or d2 <= eps:
        notes.append("a zero polygon side: the path has a cusp at its end")
    return d1, d2, ShapeReport("paper", done, iterations, tuple(notes))


def _input_notes(
    p: tuple[float, float],
    theta1: float,
    s: tuple[float, float],
    theta2: float,
    sigma: float,
    same: bool,
) -> list[str]:
    """The unusual geometry of the problem itself, in words: a target behind, parallel or
    opposite headings, P == S."""
    notes = []
    c1, s1 = unit(theta1)
    if not same and c1 * (s[0] - p[0]) + s1 * (s[1] - p[1]) < 0.0:
        notes.append("target behind the robot: the path turns round")
    if abs(sigma) <= REL_EPS:  # σ = sin(θ2 - θ1)
        parallel = math.cos(theta2 - theta1) > 0.0
        notes.append(f"theta2 - theta1 = {0 if parallel else 180} deg: the ends are independent")
    if same:
        notes.append("P == S: the path is a loop back to the start")
    return notes


@dataclass(frozen=True, slots=True)
class _Fig5:
    """The Fig. 5 iteration on one problem: each update solves its side's Eq. (20) exactly.

    h1, h2, σ are the terms of the end curvatures (m, m, 1), rp and rs the radii wanted (m),
    ``eps`` the length (m) below which a numerator counts as zero, ``free_side`` the side (m)
    of an end whose radius is free (rest, or straight for every side), ``tol1`` and ``tol2``
    the convergence tolerances of the radii (m)."""

    h1: float
    h2: float
    sigma: float
    rp: float
    rs: float
    eps: float
    free_side: float
    tol1: float
    tol2: float

    @property
    def free1(self) -> bool:
        return self.rp <= 0.0

    @property
    def free2(self) -> bool:
        return self.rs <= 0.0

    def update1(self, d2: float) -> float:
        num = self.h1 - d2 * self.sigma
        if self.free1 or abs(num) <= self.eps:  # ρp infinite for every d1: straight start
            return self.free_side
        return math.sqrt(2.0 * self.rp * abs(num) / 3.0)

    def update2(self, d1: float) -> float:
        num = self.h2 - d1 * self.sigma
        if self.free2 or abs(num) <= self.eps:
            return self.free_side
        return math.sqrt(2.0 * self.rs * abs(num) / 3.0)

    def converged(self, d1: float, d2: float) -> bool:
        n1, n2 = abs(self.h1 - d2 * self.sigma), abs(self.h2 - d1 * self.sigma)
        ok1 = self.free1 or n1 <= self.eps or abs(1.5 * d1 * d1 - self.rp * n1) <= self.tol1 * n1
        ok2 = self.free2 or n2 <= self.eps or abs(1.5 * d2 * d2 - self.rs * n2) <= self.tol2 * n2
        return ok1 and ok2  # Eqs. (20a, 20b)

    def solve(self) -> tuple[float, float, int, bool]:
        """d1, d2, the sweeps and steps taken, and whether the end radii were reached."""
        d1 = d2 = max(self.free_side, self.rp, self.rs)
        for iterations in range(1, MAX_SWEEPS + 1):  # Fig. 5
            d1 = self.update1(d2)
            d2 = self.update2(d1)
            if self.converged(d1, d2):
                return d1, d2, iterations, True
        d1, d2, extra, done = _newton(self.update1, self.update2, d1, d2, self.converged)
        return d1, d2, MAX_SWEEPS + extra, done


def _newton(
    update1: Callable[[float], float],
    update2: Callable[[float], float],
    d1: float,
    d2: float,
    converged: Callable[[float, float], bool],
) -> tuple[float, float, int, bool]:
    """Newton's method on F(d1, d2) = (d1 - update1(d2), d2 - update2(d1)) = 0."""
    for it in range(1, MAX_NEWTON + 1):
        f1, f2 = d1 - update1(d2), d2 - update2(d1)
        h = 1e-7 * max(d1, d2, 1e-3)
        j12 = -(update1(d2 + h) - update1(d2 - h)) / (2 * h)
        j21 = -(update2(d1 + h) - update2(d1 - h)) / (2 * h)
        det = 1.0 - j12 * j21
        if det == 0.0:
            return d1, d2, it, False
        step1 = (f1 - j12 * f2) / det
        step2 = (f2 - j21 * f1) / det
        d1, d2 = max(d1 - step1, 0.0), max(d2 - step2, 0.0)
        if converged(d1, d2):
            return d1, d2, it, True
    return d1, d2, MAX_NEWTON, False
