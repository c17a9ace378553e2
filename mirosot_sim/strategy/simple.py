"""The simplest teams: ``idle`` (every robot holds still) and ``scripted`` (only the scenario's
script moves its robots; the match loop applies script commands on top of any strategy)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, Hold

#: The one ``Hold`` the idle teams give (commands are frozen: one serves every robot and tick,
#: and a pilot given the command it holds already has nothing to change).
HOLD = Hold()


class IdleStrategy:
    """Every robot holds still, all match long."""

    def __init__(self, team: str, params: Mapping[str, Any], rng: np.random.Generator) -> None:
        self.team = team

    def decide(self, view: TeamView) -> Mapping[str, Command]:
        return {r.id: HOLD for r in view.own}


class ScriptedStrategy(IdleStrategy):
    """Robots do only what the scenario's script says; without a command they hold."""
