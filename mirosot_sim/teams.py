"""Who is who on the field: the two teams, the robot ids and the ball's id (no units, no pymunk).

A :class:`Team` is a string enum, so ``Team.HOME == "home"``: it is a dict key, a JSON value and
a YAML word as it stands, and a team read from a file compares equal to it. The estimate's frames
are named by team too: the ``home`` frame is the field frame, the ``away`` frame the field turned
by pi about the centre (each team sees its own goal at -x in its own frame).

Robots are ``<team><n>``, numbered from 1: ``home1..homeN`` and ``away1..awayN`` for a team size
N (``robots_per_team`` in the config: 3 in the small league, 5 in the middle league, 1 to 11).
Every snapshot and estimate lists them in the order of :func:`robot_ids` (home before away,
each by number: ``home2`` before ``home10``), or the subset of it that a match was built with
(:func:`in_order`).
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import StrEnum


class Team(StrEnum):
    """One of the two teams (and the name of its frame)."""

    HOME = "home"
    AWAY = "away"

    @property
    def other(self) -> Team:
        """The opponents."""
        return Team.AWAY if self is Team.HOME else Team.HOME


HOME, AWAY = Team.HOME, Team.AWAY
TEAMS: tuple[Team, ...] = (HOME, AWAY)

BALL_ID = "ball"


def robot_id(team: str, number: int) -> str:
    """The id of ``team``'s robot ``number`` (from 1): ``home1``, ..., ``away11``."""
    return f"{team}{number}"


def team_robot_ids(team: str, robots_per_team: int) -> tuple[str, ...]:
    """``team``'s robot ids by number: ``home1 .. homeN``."""
    return tuple(robot_id(team, n) for n in range(1, robots_per_team + 1))


def robot_ids(robots_per_team: int) -> tuple[str, ...]:
    """Every robot of a match of ``robots_per_team`` a side, in snapshot order: home1..homeN,
    away1..awayN."""
    return team_robot_ids(HOME, robots_per_team) + team_robot_ids(AWAY, robots_per_team)


def parse_robot_id(rid: str) -> tuple[Team, int] | None:
    """``(team, number)`` of a robot id (``home10`` -> ``(HOME, 10)``), None when ``rid`` is not
    one (a team's name followed by a number from 1 without leading zeros)."""
    for team in TEAMS:
        digits = rid[len(team) :]
        if rid.startswith(team) and digits.isdigit() and digits[0] != "0" and digits.isascii():
            return team, int(digits)
    return None


def robot_number(rid: str) -> int:
    """The number (from 1) of a robot id within its team: ``away10`` -> 10."""
    parsed = parse_robot_id(rid)
    if parsed is None:
        raise ValueError(f"not a robot id: {rid!r}")
    return parsed[1]


def order_key(rid: str) -> tuple[int, int]:
    """Sort key of robot ids in snapshot order (home first, then by number)."""
    team, number = parse_robot_id(rid) or (AWAY, 1 << 30)
    return (0 if team == HOME else 1, number)


def in_order(ids: Iterable[str]) -> tuple[str, ...]:
    """Robot ids in snapshot order (``home2`` before ``home10``)."""
    return tuple(sorted(ids, key=order_key))


def team_of(robot_id: str) -> Team:
    """The team a robot id belongs to (``home2`` -> ``Team.HOME``)."""
    return HOME if robot_id.startswith(HOME) else AWAY


def other_team(team: str) -> Team:
    """The opponents of ``team`` (``"home"`` or ``"away"``, a :class:`Team` or its word)."""
    return AWAY if team == HOME else HOME
