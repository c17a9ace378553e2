"""The referee's events in words, for the heads-up strip, the banners and the replay's timeline.

``caption`` says what a restart is and why (``penalty to AWAY: two or more home defenders in the
goal area``, ``kick-off HOME: after a goal``); ``banner`` gives the big card a goal, half time or
full time gets in a video (``GOAL`` over ``HOME (red) scores: 1 - 0``). Events are read as
:class:`~mirosot_sim.match.events.Event` objects or as their ``to_dict()`` form (``t``, ``kind``,
``team``, the detail's keys), so a recording's events caption the same as a live match's. Times
in simulated seconds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from mirosot_sim.teams import AWAY, HOME

BANNER_KINDS = ("goal", "half_time", "full_time")
"""Events that get a card held on the screen before play goes on."""
RESTART_KINDS = frozenset(
    {"kickoff", "goal", "free_ball", "goal_kick", "penalty", "half_time", "full_time"}
)
"""Events that place the ball (the ball trail breaks at them) or stop play."""

KICKOFF_WHY = {
    "goal": "after a goal",
    "half_time": "second half",
}


def as_dict(event: Any) -> dict[str, Any]:
    """An Event or its ``to_dict()`` form, as the dict."""
    if isinstance(event, Mapping):
        return dict(event)
    return dict(event.to_dict())


def _other(team: str) -> str:
    return AWAY if team == HOME else HOME


def reason_words(kind: str, team: str | None, reason: str) -> str:
    """A referee reason code in words; ``team`` is the team the restart is given to."""
    taker = team or ""
    other = _other(taker) if taker else ""
    words = {
        ("penalty", "defenders_in_goal_area"): f"two or more {other} defenders in the goal area",
        ("penalty", "goalkeeper_not_clearing"): f"the {other} goalkeeper kept the ball in the "
        "goal area",
        ("goal_kick", "attackers_in_goal_area"): f"two or more {other} attackers in the "
        f"{taker} goal area",
        ("goal_kick", "stalemate"): "the ball stuck in the goal area",
    }
    return words.get((kind, reason), reason.replace("_", " "))


def caption(events: Sequence[Any], i: int) -> str:
    """What ``events[i]`` is, with its reason in words, for the heads-up strip."""
    e = as_dict(events[i])
    kind = str(e.get("kind"))
    team = e.get("team")
    team_up = str(team).upper() if team else ""
    if kind == "kickoff":
        prev = as_dict(events[i - 1]) if i > 0 else {}
        same_time = prev and abs(float(prev.get("t", -1.0)) - float(e.get("t", 0.0))) < 1e-9
        why = KICKOFF_WHY.get(str(prev.get("kind")), "start") if same_time else "start"
        if why == "start" and i > 0 and int(e.get("half", 1) or 1) > 1:
            why = "second half"
        return f"kick-off {team_up}: {why if why != 'start' else 'start of the match'}"
    if kind == "goal":
        return f"GOAL {team_up}"
    if kind in ("penalty", "goal_kick"):
        head = f"penalty to {team_up}" if kind == "penalty" else f"goal kick {team_up}"
        reason = str(e.get("reason") or "")
        return f"{head}: {reason_words(kind, team, reason)}" if reason else head
    if kind == "free_ball":
        return "free ball: the ball stuck (stalemate)"
    if kind == "half_time":
        return "half time: the teams change ends"
    if kind == "full_time":
        return "full time"
    text = kind.replace("_", " ")
    return f"{text} {team_up}".strip()


def banner(
    event: Any, score: Mapping[str, int], colour_names: Mapping[str, str]
) -> tuple[str, str] | None:
    """The card for a goal, half time or full time (title, line below it), else None."""
    e = as_dict(event)
    kind = str(e.get("kind"))
    if kind not in BANNER_KINDS:
        return None
    home, away = int(score.get(HOME, 0)), int(score.get(AWAY, 0))
    result = f"{HOME.upper()} {home} - {away} {AWAY.upper()}"
    if kind == "goal":
        team = str(e.get("team") or "")
        colour = colour_names.get(team)
        who = f"{team.upper()} ({colour})" if colour else team.upper()
        return "GOAL", f"{who} scores: {result}"
    if kind == "half_time":
        return "HALF TIME", result
    return "FULL TIME", result
