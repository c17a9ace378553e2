"""Naive teams a new user writes in minutes: sparring partners for the default team.

- ``strikers``: every robot only strikes the ball at the opponents' goal centre
  (a :class:`~mirosot_sim.strategy.commands.HitBall` every tick);
- ``keeper_and_strikers``: the first robot keeps goal on its line, following the ball's y; the
  others strike at the goal as above.

Team frame (own goal at -x), SI units. They are deliberately simple: a regression match against
them measures whether the default team beats what anyone would write first.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, GoToPose, HitBall
from mirosot_sim.strategy.speeds import SpeedsOf

#: The strikers' hit speed (m/s): hard, towards the goal (scaled to the config's robot,
#: :mod:`mirosot_sim.strategy.speeds`).
STRIKE_SPEED_MPS = 1.5
#: The naive keeper stands this far in front of its goal line (m).
NAIVE_KEEPER_OFFSET_M = 0.05


class StrikersStrategy:
    """Every robot strikes the ball at the opponents' goal centre, every tick."""

    def __init__(self, team: str, params: Mapping[str, Any], rng: np.random.Generator) -> None:
        self.team = team
        self.speed = float(params.get("strike_speed_mps", STRIKE_SPEED_MPS))
        self._speeds = SpeedsOf()

    def strike(self, view: TeamView) -> HitBall:
        speed = self._speeds(view.config).ball(self.speed)
        return HitBall(target=(view.field.half_length, 0.0), ball_speed_mps=speed)

    def decide(self, view: TeamView) -> Mapping[str, Command]:
        hit = self.strike(view)
        return {r.id: hit for r in view.own}


class KeeperAndStrikersStrategy(StrikersStrategy):
    """The first robot keeps goal on its line at the ball's y (within the goal mouth); the
    others strike at the opponents' goal centre."""

    def decide(self, view: TeamView) -> Mapping[str, Command]:
        if not view.own:
            return {}
        hit = self.strike(view)
        keeper = view.own[0]
        reach = view.field.goal_half_width - view.config.robot.size_m / 2.0
        y = min(max(view.ball.y, -reach), reach)
        x = -view.field.half_length + NAIVE_KEEPER_OFFSET_M
        out: dict[str, Command] = {keeper.id: GoToPose(x, y, np.pi / 2.0)}
        for robot in view.own[1:]:
            out[robot.id] = hit
        return out
