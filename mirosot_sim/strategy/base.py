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
from functools import cached_property
from typing import Any, NamedTuple, Protocol, runtime_checkable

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

    @cached_property
    def ball(self) -> BallView:
        """``ball_position`` and ``ball_velocity`` as plain floats (cheaper arithmetic)."""
        (x, y), (vx, vy) = self.ball_position.tolist(), self.ball_velocity.tolist()
        return BallView(x, y, vx, vy)

    def robot(self, robot_id: str) -> RobotView:
        for r in self.own + self.opponents:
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
