"""Two copies of the default team for trying ``mirosot-sim compare`` (run from the repository's
top directory, so that ``examples`` imports):

- ``examples.weaker_default:OneRobotStill``: the default team with its last field player held
  still all match, a team clearly weaker than ``default``;
- ``examples.weaker_default:SameAsDefault``: the default team under another name, which plays
  exactly as ``default`` does.

    mirosot-sim compare scenarios/kickoff_3v3.yaml --new examples.weaker_default:OneRobotStill \\
        --old default --sprt 0,-0.5 --duration 60
"""

from __future__ import annotations

from collections.abc import Mapping

from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, Hold
from mirosot_sim.strategy.default import DefaultStrategy


class OneRobotStill(DefaultStrategy):
    """The default team, its last robot holding still."""

    def decide(self, view: TeamView) -> Mapping[str, Command]:
        out = dict(super().decide(view))
        if len(view.own) > 1:
            out[view.own[-1].id] = Hold()
        return out


class SameAsDefault(DefaultStrategy):
    """The default team, unchanged."""
