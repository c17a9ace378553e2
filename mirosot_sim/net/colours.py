"""Teams by colour: the protocol names teams ``blue`` and ``yellow`` and robots 0..N-1 per colour.

The simulator names teams ``home`` and ``away`` and robots ``home1``.. ``awayN`` (N the match's
team size; the protocol's robot numbers are 0..N-1 within each colour). One
:class:`Colours` holds the mapping of one server (``--home-colour``): home is blue by default.
Robot number k of a colour is the team's robot ``<team><k+1>``, when the scenario has it.
"""

from __future__ import annotations

from dataclasses import dataclass

from mirosot_sim.teams import AWAY, HOME, robot_number

BLUE, YELLOW = "blue", "yellow"
COLOURS = (BLUE, YELLOW)


@dataclass(frozen=True, slots=True)
class Colours:
    """Which colour each team plays in, and the robot ids of both namings."""

    home_colour: str = BLUE

    def __post_init__(self) -> None:
        if self.home_colour not in COLOURS:
            raise ValueError(f"home colour must be one of {COLOURS}, not {self.home_colour!r}")

    def colour_of(self, team: str) -> str:
        """``blue`` or ``yellow`` for ``home`` or ``away``."""
        if team == HOME:
            return self.home_colour
        return YELLOW if self.home_colour == BLUE else BLUE

    def team_of(self, colour: str) -> str:
        """``home`` or ``away`` for ``blue`` or ``yellow``."""
        return HOME if colour == self.home_colour else AWAY

    def team_of_yellow(self, yellow: bool) -> str:
        """The team of a ``yellowteam`` flag."""
        return self.team_of(YELLOW if yellow else BLUE)

    @staticmethod
    def robot_id(team: str, number: int) -> str:
        """The simulator's id of a team's robot ``number`` (from 0): ``home1`` for (home, 0)."""
        return f"{team}{number + 1}"

    @staticmethod
    def number(robot_id: str) -> int:
        """The protocol's robot number (from 0 within the colour) of ``home1``.. ``awayN``."""
        return robot_number(robot_id) - 1
