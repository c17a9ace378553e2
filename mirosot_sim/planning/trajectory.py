"""Time-parametrised references for the tracking controller: v(t), ω(t) and the pose (Eqs. 15-16).

Seconds, metres, radians, m/s and rad/s. A plan is a sequence of segments, each sampled at any
time from its own start: a path followed under a velocity profile (``PathProfile``, what a Bezier
plan is), a turn on the spot (``Rotation``) or standing still (``Dwell``). ``Trajectory`` chains
segments, so the obstacle avoidance of Section 6 can compose deviations, stops and rotations
into one reference. Every segment has ``sample_array`` (an array of times to a ``Reference`` of
arrays of the same shape) and ``sample_point`` (one time to floats, the per-tick case); times
outside a segment are clamped to it. ``Motion`` is what the planner hands out: a segment with
its points and its verdict.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Protocol, overload

import numpy as np
import numpy.typing as npt

from mirosot_sim.planning.bezier import BezierCurve, curvature_rows, heading_rows
from mirosot_sim.planning.reasons import Reason

FloatArray = npt.NDArray[np.float64]


class Reference(NamedTuple):
    """Where the robot should be and how it should move at the sampled times."""

    x: FloatArray  # m
    y: FloatArray  # m
    theta: FloatArray  # heading (rad)
    v: FloatArray  # forward speed (m/s)
    omega: FloatArray  # turn rate (rad/s), v·κ on a path (Eq. 16)


class ReferencePoint(NamedTuple):
    """``Reference`` at one time, as floats."""

    x: float
    y: float
    theta: float
    v: float
    omega: float


class Segment(Protocol):
    """A piece of a trajectory, sampled from its own start (t = 0) to ``duration``."""

    @property
    def duration(self) -> float: ...

    def sample_array(self, t: FloatArray) -> Reference: ...

    def sample_point(self, t: float) -> ReferencePoint: ...


class Motion(Segment, Protocol):
    """A path with a speed profile and its verdict: what the tracking controller follows and
    the callers judge. ``Plan``, ``Chain``, the avoidance's ``Route`` and ``AvoidedPlan`` are
    motions; ``sample`` takes one time (floats) or an array of times (arrays)."""

    @property
    def points(self) -> FloatArray:
        """The robot's centre along the motion, N x 2 (m)."""
        ...

    @property
    def feasible(self) -> bool:
        """The motion can be followed as it says (no ``reasons``)."""
        ...

    @property
    def reasons(self) -> tuple[Reason, ...]:
        """Why it is not feasible, one per problem (empty when feasible)."""
        ...

    @overload
    def sample(self, t: float) -> ReferencePoint: ...

    @overload
    def sample(self, t: FloatArray | Sequence[float]) -> Reference: ...


class Sampling(ABC):
    """``sample`` for a segment: floats for one time (its ``sample_point``), arrays for an
    array of times (its ``sample_array``)."""

    @abstractmethod
    def sample_array(self, t: FloatArray) -> Reference: ...

    @abstractmethod
    def sample_point(self, t: float) -> ReferencePoint: ...

    @overload
    def sample(self, t: float) -> ReferencePoint: ...

    @overload
    def sample(self, t: FloatArray | Sequence[float]) -> Reference: ...

    def sample(self, t: float | FloatArray | Sequence[float]) -> Reference | ReferencePoint:
        """x, y, θ, v, ω at time(s) t (s from the start; clamped to [0, T])."""
        if isinstance(t, float | int):
            return self.sample_point(float(t))
        ref = self.sample_array(np.asarray(t, dtype=float))
        if np.ndim(t) != 0:
            return ref
        return point_of(ref)


def point_of(ref: Reference) -> ReferencePoint:
    """The first (or only) time of ``ref``, in floats."""
    return ReferencePoint(*(float(np.asarray(a).reshape(-1)[0]) for a in ref))


class _SampleLists(NamedTuple):
    t: list[float]
    s: list[float]
    v: list[float]
    u: list[float]
    speed_u: list[float]


def _horner(coefficients: list[float], u: float) -> float:
    """sum(c_k u^k) for coefficients lowest power first."""
    out = 0.0
    for c in reversed(coefficients):
        out = out * u + c
    return out


@dataclass(frozen=True, eq=False)
class PathProfile(Sampling):
    """A curve followed at speed v(s), uniformly accelerating between samples (Section 4).

    ``u``, ``s``, ``v``, ``t`` are the samples' parameter, arc length (m), speed (m/s) and time
    stamp (s); ``speed_u`` is |dB/du| (m) at the samples, used to invert s(u) by cubic Hermite
    interpolation (4th order, monotone).
    """

    curve: BezierCurve
    u: FloatArray
    s: FloatArray
    speed_u: FloatArray
    v: FloatArray
    t: FloatArray

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def sample_array(self, t: FloatArray) -> Reference:
        tq = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        n = self.t.shape[0]
        j = np.clip(np.searchsorted(self.t, tq, side="right") - 1, 0, max(n - 2, 0))
        if n < 2:
            zeros = np.zeros_like(tq)
            return self._at(zeros, np.full_like(tq, float(self.v[0])))
        s0, s1 = self.s[j], self.s[j + 1]
        v0, v1 = self.v[j], self.v[j + 1]
        h = s1 - s0
        tau = np.minimum(tq - self.t[j], self.t[j + 1] - self.t[j])
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.where(h > 0.0, (v1 * v1 - v0 * v0) / (2.0 * h), 0.0)  # Eq. (14)
            a = np.where(np.isfinite(tau), a, 0.0)  # a stall (v = 0 at both ends) stays put
            tau = np.where(np.isfinite(tau), tau, 0.0)
        v = np.clip(v0 + a * tau, np.minimum(v0, v1), np.maximum(v0, v1))
        s = np.clip(s0 + v0 * tau + 0.5 * a * tau * tau, s0, s1)
        return self._at(self._u_of_s(j, s), v)

    def sample_point(self, t: float) -> ReferencePoint:
        """``sample_array`` for one time, in plain floats: what the tracking controller asks for
        every camera tick, at a few microseconds instead of an array round trip."""
        times, s_list, v_list, params, speed_u = self._floats
        n = len(times)
        tq = min(max(t, 0.0), times[-1])
        if n < 2:
            return self._point_at(0.0, float(self.v[0]))
        j = min(max(bisect_right(times, tq) - 1, 0), n - 2)
        s0, s1, v0, v1 = s_list[j], s_list[j + 1], v_list[j], v_list[j + 1]
        h = s1 - s0
        tau = min(tq - times[j], times[j + 1] - times[j])
        if not math.isfinite(tau):
            tau, a = 0.0, 0.0
        else:
            a = (v1 * v1 - v0 * v0) / (2.0 * h) if h > 0.0 else 0.0  # Eq. (14)
        v = min(max(v0 + a * tau, min(v0, v1)), max(v0, v1))
        s = min(max(s0 + v0 * tau + 0.5 * a * tau * tau, s0), s1)
        # u(s): the same monotone cubic Hermite as _u_of_s
        u0, u1 = params[j], params[j + 1]
        du = u1 - u0
        x = (s - s0) / h if h > 0.0 else 0.0
        su0, su1 = speed_u[j], speed_u[j + 1]
        m0 = min(h / su0 if su0 > 0.0 else math.inf, 3.0 * du)
        m1 = min(h / su1 if su1 > 0.0 else math.inf, 3.0 * du)
        x2 = x * x
        x3 = x2 * x
        u = (
            (2 * x3 - 3 * x2 + 1) * u0
            + (x3 - 2 * x2 + x) * m0
            + (-2 * x3 + 3 * x2) * u1
            + (x3 - x2) * m1
        )
        return self._point_at(u, v)

    def _point_at(self, u: float, v: float) -> ReferencePoint:
        u = min(max(u, 0.0), 1.0)
        (cx, cy), (cdx, cdy), (cddx, cddy) = self._coefficients
        x, y = _horner(cx, u), _horner(cy, u)  # Eq. (4)
        dx, dy = _horner(cdx, u), _horner(cdy, u)
        ddx, ddy = _horner(cddx, u), _horner(cddy, u)
        speed2 = dx * dx + dy * dy
        if speed2 <= 0.0:  # a cusp: the array path's rules
            _, d1, d2 = self.curve.evaluate_rows(np.array([u]))
            kappa = float(curvature_rows(d1, d2)[0])
            return ReferencePoint(x, y, float(heading_rows(d1, d2)[0]), v, v * kappa)
        kappa = (dx * ddy - dy * ddx) / speed2**1.5  # Eq. (5)
        return ReferencePoint(x, y, math.atan2(dy, dx), v, v * kappa)  # Eqs. (15, 16)

    @cached_property
    def _coefficients(self) -> tuple[tuple[list[float], list[float]], ...]:
        """Power-basis coefficients of B, dB/du, d²B/du² as plain lists (x row, y row)."""
        c = self.curve
        return tuple(
            (rows[0].tolist(), rows[1].tolist())
            for rows in (c.coefficients, c.d1_coefficients, c.d2_coefficients)
        )

    @cached_property
    def _floats(self) -> _SampleLists:
        """t, s, v, u and |dB/du| at the samples as plain lists (for ``sample_point``)."""
        return _SampleLists(
            *(
                np.asarray(a, dtype=float).tolist()
                for a in (self.t, self.s, self.v, self.u, self.speed_u)
            )
        )

    def _u_of_s(self, j: npt.NDArray[np.intp], s: FloatArray) -> FloatArray:
        """u at arc length s inside interval j: monotone cubic Hermite with du/ds = 1/|dB/du|."""
        u0, u1 = self.u[j], self.u[j + 1]
        h = self.s[j + 1] - self.s[j]
        du = u1 - u0
        with np.errstate(invalid="ignore", divide="ignore"):
            x = np.where(h > 0.0, (s - self.s[j]) / h, 0.0)
            m0 = np.where(self.speed_u[j] > 0.0, h / self.speed_u[j], np.inf)
            m1 = np.where(self.speed_u[j + 1] > 0.0, h / self.speed_u[j + 1], np.inf)
        m0 = np.minimum(m0, 3.0 * du)  # Fritsch-Carlson bound keeps u(s) monotone
        m1 = np.minimum(m1, 3.0 * du)
        x2 = x * x
        x3 = x2 * x
        return np.asarray(
            (2 * x3 - 3 * x2 + 1) * u0
            + (x3 - 2 * x2 + x) * m0
            + (-2 * x3 + 3 * x2) * u1
            + (x3 - x2) * m1
        )

    def _at(self, u: FloatArray, v: FloatArray) -> Reference:
        flat = np.clip(u.reshape(-1), 0.0, 1.0)
        pts, d1, d2 = self.curve.evaluate_rows(flat)
        shape = u.shape
        kappa = curvature_rows(d1, d2).reshape(shape)
        return Reference(
            x=pts[0].reshape(shape),
            y=pts[1].reshape(shape),
            theta=heading_rows(d1, d2).reshape(shape),  # Eq. (15)
            v=v,
            omega=v * kappa,  # Eq. (16): dθ/dt = κ ds/dt
        )


@dataclass(frozen=True)
class Dwell(Sampling):
    """Stand still at a pose for ``duration`` seconds."""

    x: float
    y: float
    theta: float
    duration: float

    def sample_array(self, t: FloatArray) -> Reference:
        z = np.zeros_like(np.asarray(t, dtype=float))
        return Reference(z + self.x, z + self.y, z + self.theta, z, z)

    def sample_point(self, t: float) -> ReferencePoint:
        return point_of(self.sample_array(np.asarray(t, dtype=float)))


@dataclass(frozen=True)
class Rotation(Sampling):
    """Turn on the spot from ``theta_from`` by ``angle`` (rad, signed) as fast as allowed.

    Bang-bang in ω (triangular, or trapezoidal when ω reaches ``omega_max``), rad/s and rad/s².
    """

    x: float
    y: float
    theta_from: float
    angle: float
    omega_max: float
    alpha_max: float

    @property
    def _accel_time(self) -> float:
        return min(self.omega_max / self.alpha_max, math.sqrt(abs(self.angle) / self.alpha_max))

    @property
    def duration(self) -> float:
        ta = self._accel_time
        cruise = (abs(self.angle) - self.alpha_max * ta * ta) / max(self.alpha_max * ta, 1e-300)
        return 2.0 * ta + max(cruise, 0.0)

    def sample_array(self, t: FloatArray) -> Reference:
        tq = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        ta, total = self._accel_time, self.duration
        w = self.alpha_max * ta
        up = 0.5 * self.alpha_max * np.minimum(tq, ta) ** 2
        cruise = w * np.clip(tq - ta, 0.0, total - 2.0 * ta)
        tail = np.clip(tq - (total - ta), 0.0, ta)
        down = w * tail - 0.5 * self.alpha_max * tail**2
        omega = np.where(
            tq < ta, self.alpha_max * tq, np.where(tq > total - ta, w - self.alpha_max * tail, w)
        )
        sign = math.copysign(1.0, self.angle)
        z = np.zeros_like(tq)
        return Reference(
            z + self.x, z + self.y, self.theta_from + sign * (up + cruise + down), z, sign * omega
        )

    def sample_point(self, t: float) -> ReferencePoint:
        return point_of(self.sample_array(np.asarray(t, dtype=float)))


@dataclass(frozen=True)
class Trajectory(Sampling):
    """Segments one after the other; ``sample(t)`` from the start of the first."""

    segments: tuple[Segment, ...]

    @property
    def duration(self) -> float:
        return float(sum(seg.duration for seg in self.segments))

    @property
    def starts(self) -> FloatArray:
        """Start time (s) of each segment."""
        d = [seg.duration for seg in self.segments]
        return np.concatenate([[0.0], np.cumsum(d[:-1])]) if d else np.zeros(0)

    @cached_property
    def _starts(self) -> list[float]:
        return self.starts.tolist()  # type: ignore[no-any-return]

    def sample_point(self, t: float) -> ReferencePoint:
        """``sample`` for one time, through the segment's own float path."""
        if not self.segments:
            raise ValueError("an empty trajectory has no reference")
        starts = self._starts
        k = min(max(bisect_right(starts, t) - 1, 0), len(self.segments) - 1)
        return self.segments[k].sample_point(t - starts[k])

    def sample_array(self, t: FloatArray) -> Reference:
        if not self.segments:
            raise ValueError("an empty trajectory has no reference")
        tq = np.asarray(t, dtype=float)
        starts = self.starts
        k = np.clip(np.searchsorted(starts, tq, side="right") - 1, 0, len(self.segments) - 1)
        out = [np.zeros_like(tq) for _ in Reference._fields]
        for i in np.unique(k):
            mask = k == i
            ref = self.segments[int(i)].sample_array(tq[mask] - starts[i])
            for arr, part in zip(out, ref, strict=True):
                arr[mask] = part
        return Reference(*out)
