"""The Strategy protocol and the team-relative view a strategy decides from.

A strategy never sees the truth: it gets a :class:`TeamView` built from the vision estimate, in
its own frame (own goal at -x), and returns a :mod:`command <mirosot_sim.strategy.commands>` per
robot. Both teams decide from the same estimate, each in its own frame, so one strategy plays
either end. Metres, m/s, radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol, overload, runtime_checkable

import numpy as np
import numpy.typing as npt

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.strategy.commands import Command

FloatArray = npt.NDArray[np.float64]


class RobotView(NamedTuple):
    """One robot as a strategy sees it: pose (m, rad) and velocity (m/s, rad/s)."""

    id: str
    x: float
    y: float
    theta: float
    vx: float
    vy: float
    omega: float

    @property
    def speed(self) -> float:
        """Signed speed along the heading (m/s)."""
        return math.cos(self.theta) * self.vx + math.sin(self.theta) * self.vy


class BallView(NamedTuple):
    """The ball as plain floats: position (m) and velocity (m/s)."""

    x: float
    y: float
    vx: float
    vy: float

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


class _BallOfView:
    """``TeamView.ball``: worked out on first use and kept in the view's ``__dict__``, as
    ``functools.cached_property`` does but without the lock that one takes in Python 3.11 (a
    view is read by its team's strategy only)."""

    @overload
    def __get__(self, view: None, owner: type | None = None) -> _BallOfView: ...

    @overload
    def __get__(self, view: TeamView, owner: type | None = None) -> BallView: ...

    def __get__(self, view: TeamView | None, owner: type | None = None) -> BallView | _BallOfView:
        if view is None:
            return self
        (x, y), (vx, vy) = view.ball_position.tolist(), view.ball_velocity.tolist()
        ball = view.__dict__["ball"] = BallView(x, y, vx, vy)
        return ball


@dataclass(frozen=True)
class TeamView:
    """What one team knows at time ``t_s``, in its own frame (own goal at -x)."""

    t_s: float
    team: str
    own: tuple[RobotView, ...]
    opponents: tuple[RobotView, ...]
    ball_position: FloatArray
    ball_velocity: FloatArray
    field: Field
    config: Config
    score_own: int = 0
    score_opponent: int = 0
    restart: str | None = None  # the referee's last restart this tick: kickoff, free_ball, ...

    #: ``ball_position`` and ``ball_velocity`` as plain floats (cheaper arithmetic).
    ball = _BallOfView()

    def robot(self, robot_id: str) -> RobotView:
        for r in self.own:
            if r.id == robot_id:
                return r
        for r in self.opponents:
            if r.id == robot_id:
                return r
        raise KeyError(robot_id)


@runtime_checkable
class Strategy(Protocol):
    """A team's brain: each camera tick, a command for each of its robots (by id).

    Robots left out of the returned mapping keep their previous command.
    """

    def decide(self, view: TeamView) -> Mapping[str, Command]: ...


class StrategyFactory(Protocol):
    """How a strategy is made: ``cls(team, params, rng)``."""

    def __call__(self, team: str, params: Mapping[str, Any], rng: np.random.Generator) -> Any: ...
