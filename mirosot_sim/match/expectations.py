"""Expectations that make a scenario a regression test, tracked tick by tick and judged at the end.

Each kind of expectation (``goal``, ``no_goal``, ``score``, ``arrive``, ``min_clearance``,
``no_skid``; ``docs/scenarios.md``) is one small class: its fields are the arguments of the file
(read strictly by :func:`mirosot_sim.config.build`; ``*_rad`` fields from ``*_deg`` keys), its
``observe`` follows the ground-truth snapshot after every camera tick (a few microseconds) and its
``verdict`` judges the match. A scenario keeps the expectations as read; each match follows fresh
copies (``started``), so that one scenario can be played again and again.

:class:`ExpectationTracker` is what the match loop uses: ``observe(snapshot)`` each tick and
``results(goals, score)`` at the end, ``{name, passed, detail}`` per expectation. Metres, seconds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self

import numpy as np

from mirosot_sim.config.schema import bounded, non_negative
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import TEAMS

#: Defaults of optional arguments (m).
ARRIVE_WITHIN_M = 0.05
ARRIVE_WITHIN_RAD = math.radians(10.0)
#: A wheel slipping faster than this (m/s) skids: ``no_skid``'s default, and the match's
#: skid-time metric.
SKID_SLIP_MPS = 0.05

Goals = Sequence[tuple[float, str]]
"""The goals of a match: (t (s), scoring team), in order."""


class ExpectationKind:
    """One kind of expectation: a dataclass of its arguments, its tracking and its verdict."""

    __slots__ = ()
    NAME: ClassVar[str]
    #: The argument a bare value stands for (``goal: home`` is ``goal: {team: home}``).
    SHORTHAND: ClassVar[str | None] = None
    #: Whether ``observe`` follows the snapshots (the others judge from goals and score only).
    OBSERVES: ClassVar[bool] = False

    def started(self, robot_ids: tuple[str, ...], size_m: float) -> Self:
        """A fresh copy to follow one match with robots ``robot_ids`` of side ``size_m`` (m)."""
        return dataclasses.replace(self)  # type: ignore[type-var]

    def observe(self, snap: Snapshot) -> None:
        """Follow one camera tick's ground truth."""

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        """Whether the expectation holds, and what was seen."""
        raise NotImplementedError


def _goal_times(goals: Goals, team: str | None, after_s: float, before_s: float) -> list[float]:
    """When ``team`` (None: anyone) scored within [after_s, before_s]."""
    return [t for t, scorer in goals if team in (None, scorer) and after_s <= t <= before_s]


def _first(times: Sequence[float]) -> str:
    return f", first at {times[0]:.2f} s" if times else ""


@dataclass(slots=True)
class Goal(ExpectationKind):
    """``team`` scored at least ``count`` goals within [after_s, before_s]."""

    NAME: ClassVar[str] = "goal"
    SHORTHAND: ClassVar[str | None] = "team"
    team: str = bounded(choices=TEAMS)
    before_s: float = non_negative(default=math.inf)
    after_s: float = non_negative(default=0.0)
    count: int = bounded(0, None, default=1)

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        times = _goal_times(goals, self.team, self.after_s, self.before_s)
        return len(times) >= self.count, f"{len(times)} goal(s) by {self.team} in window" + _first(
            times
        )


@dataclass(slots=True)
class NoGoal(ExpectationKind):
    """``team`` (None: nobody) did not score up to ``before_s``."""

    NAME: ClassVar[str] = "no_goal"
    SHORTHAND: ClassVar[str | None] = "team"
    team: str | None = bounded(choices=TEAMS, default=None)
    before_s: float = non_negative(default=math.inf)

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        times = _goal_times(goals, self.team, -math.inf, self.before_s)
        return not times, f"{len(times)} goal(s) by {self.team or 'anyone'}" + _first(times)


@dataclass(slots=True)
class Score(ExpectationKind):
    """The final score is exactly ``home``-``away``."""

    NAME: ClassVar[str] = "score"
    home: int = bounded(0, None)
    away: int = bounded(0, None)

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        want = {"home": self.home, "away": self.away}
        return score == want, f"score {score['home']}-{score['away']}"


@dataclass(slots=True)
class Arrive(ExpectationKind):
    """``robot``'s centre came within ``within_m`` of (x, y) up to ``before_s`` (and, with a
    heading, was within ``within_rad`` of it when closest)."""

    NAME: ClassVar[str] = "arrive"
    OBSERVES: ClassVar[bool] = True
    robot: str = bounded()
    x: float = bounded()
    y: float = bounded()
    within_m: float = non_negative(default=ARRIVE_WITHIN_M)
    before_s: float = non_negative(default=math.inf)
    heading_rad: float | None = None
    within_rad: float = non_negative(default=ARRIVE_WITHIN_RAD)
    # tracking: the closest distance (m), when (s) and the heading error then (rad)
    best_m: float = field(default=math.inf, init=False, repr=False, compare=False)
    best_t_s: float | None = field(default=None, init=False, repr=False, compare=False)
    heading_error_rad: float | None = field(default=None, init=False, repr=False, compare=False)

    def observe(self, snap: Snapshot) -> None:
        t = snap.t_s
        if t > self.before_s or self.robot not in snap.robot_ids:
            return
        x, y, theta = snap.robot_pose[snap.index(self.robot)].tolist()  # floats: for JSON
        d = math.hypot(x - self.x, y - self.y)
        if d < self.best_m:
            self.best_m, self.best_t_s = d, t
            if self.heading_rad is not None:
                err = (theta - self.heading_rad + math.pi) % (2 * math.pi) - math.pi
                self.heading_error_rad = abs(err)

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        ok = bool(self.best_m <= self.within_m)
        detail = f"closest {self.best_m:.4f} m"
        if self.best_t_s is not None:
            detail += f" at {self.best_t_s:.2f} s"
        if self.heading_rad is not None and self.heading_error_rad is not None:
            ok = ok and bool(self.heading_error_rad <= self.within_rad)
            detail += f", heading error {math.degrees(self.heading_error_rad):.1f} deg"
        return ok, detail


@dataclass(slots=True)
class MinClearance(ExpectationKind):
    """The gap between any two of ``robots`` (empty: all), centre distance less one robot side,
    never fell below ``min_m`` (may be negative: contact slop)."""

    NAME: ClassVar[str] = "min_clearance"
    SHORTHAND: ClassVar[str | None] = "min_m"
    OBSERVES: ClassVar[bool] = True
    min_m: float
    robots: tuple[str, ...] = bounded(default=())
    # tracking: the smallest gap (m); the pairs of robot rows and the robot side (m)
    gap_m: float = field(default=math.inf, init=False, repr=False, compare=False)
    _pairs: list[tuple[int, int]] = field(default_factory=list, init=False, repr=False)
    _size_m: float = field(default=0.0, init=False, repr=False)

    def started(self, robot_ids: tuple[str, ...], size_m: float) -> Self:
        fresh = dataclasses.replace(self)
        idx = [robot_ids.index(r) for r in (self.robots or robot_ids) if r in robot_ids]
        fresh._pairs = list(itertools.combinations(idx, 2))
        fresh._size_m = size_m
        return fresh

    def observe(self, snap: Snapshot) -> None:
        pairs = self._pairs
        if not pairs:
            return
        poses = snap.robot_pose.tolist()  # plain floats: a few pairs cost less than numpy
        d2 = math.inf
        first = True
        for a, b in pairs:  # min() of the squared distances, without a generator's frames
            (xa, ya, _), (xb, yb, _) = poses[a], poses[b]
            d = (xa - xb) ** 2 + (ya - yb) ** 2
            if first or d < d2:  # as min(): the first, then only a smaller one (NaN kept first)
                d2, first = d, False
        self.gap_m = min(self.gap_m, math.sqrt(d2) - self._size_m)

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        return bool(self.gap_m >= self.min_m), f"smallest gap {self.gap_m:.4f} m"


@dataclass(slots=True)
class NoSkid(ExpectationKind):
    """No wheel of ``robot`` (None: of any robot) slipped faster than ``max_slip_mps`` up to
    ``before_s``."""

    NAME: ClassVar[str] = "no_skid"
    SHORTHAND: ClassVar[str | None] = "robot"
    OBSERVES: ClassVar[bool] = True
    robot: str | None = bounded(default=None)
    max_slip_mps: float = non_negative(default=SKID_SLIP_MPS)
    before_s: float = non_negative(default=math.inf)
    # tracking: the largest slip speed (m/s)
    worst_mps: float = field(default=0.0, init=False, repr=False, compare=False)

    def observe(self, snap: Snapshot) -> None:
        if snap.t_s > self.before_s:
            return
        slip = snap.wheel_slip if self.robot is None else snap.wheel_slip[snap.index(self.robot)]
        self.worst_mps = max(self.worst_mps, float(np.hypot(slip[..., 0], slip[..., 1]).max()))

    def verdict(self, goals: Goals, score: dict[str, int]) -> tuple[bool, str]:
        return self.worst_mps <= self.max_slip_mps, f"largest wheel slip {self.worst_mps:.4f} m/s"


#: The kinds of expectation by name.
EXPECTATIONS: dict[str, type[ExpectationKind]] = {
    k.NAME: k for k in (Goal, NoGoal, Score, Arrive, MinClearance, NoSkid)
}


@dataclass(frozen=True, slots=True)
class Expectation:
    """One expectation of a scenario: its kind with its arguments, and how reports call it."""

    check: ExpectationKind
    name: str

    @property
    def kind(self) -> str:
        return self.check.NAME


class ExpectationTracker:
    """Follows every expectation of a scenario through one match."""

    def __init__(
        self, expectations: Sequence[Expectation], robot_ids: Sequence[str], size_m: float
    ):
        self.expectations = tuple(expectations)
        self.robot_ids = tuple(robot_ids)
        self.size_m = size_m
        self._checks = [e.check.started(self.robot_ids, size_m) for e in self.expectations]
        self._observing = [c for c in self._checks if c.OBSERVES]

    def observe(self, snap: Snapshot) -> None:
        for check in self._observing:
            check.observe(snap)

    def results(self, goals: Goals, score: dict[str, int]) -> list[dict[str, Any]]:
        """Judge every expectation; ``goals`` are (t, scoring team) in order."""
        out: list[dict[str, Any]] = []
        for e, check in zip(self.expectations, self._checks, strict=True):
            passed, detail = check.verdict(goals, score)
            out.append({"name": e.name, "passed": passed, "detail": detail})
        return out
