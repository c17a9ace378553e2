"""Views built only when used: an external team's view is made only to aim its ``HitBall``, and
each frame's rows only when a view of that frame is asked for; the results are the same."""

from __future__ import annotations

from collections.abc import Mapping

from mirosot_sim.match.loop import Match
from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, HitBall
from mirosot_sim.testing import situation

#: home1 behind the ball, facing the away goal; away1 idle, out of the way.
STRIKE = situation(
    {"home1": (-0.3, 0.0, 0.0), "away1": (0.6, 0.45, 180.0)},
    ball=(0.0, 0.0),
    away="idle",
    duration_s=2.0,
)
HIT = HitBall(target=(0.75, 0.0), ball_speed_mps=1.5)


class Striker:
    """A strategy that asks home1 for the same hit every tick."""

    def decide(self, view: TeamView) -> Mapping[str, Command]:
        return {"home1": HIT}


def test_an_external_hit_is_aimed_as_a_strategys() -> None:
    played = Match(STRIKE, seed=3)
    played.strategies["home"] = Striker()
    stepped = Match(STRIKE, seed=3, external_teams=("home",))
    step = stepped.step({"home1": HIT})  # kept: re-aimed every tick
    while not step.done:
        step = stepped.step()
    result = played.run()
    assert result.digest == stepped.result().digest
    assert result.metrics["ticks"] == stepped.result().metrics["ticks"] == 120
    assert result.score == stepped.result().score == {"home": 1, "away": 0}  # the hit scored
    goals = [e for e in stepped.events if e.kind == "goal"]
    assert [round(e.t_s, 4) for e in goals] == [1.3167]  # tick 79


def test_a_view_is_the_same_whichever_way_the_teams_are_split() -> None:
    match = Match(STRIKE, seed=5)
    for _ in range(30):
        match.step()
    assert match._home_count == 1  # home1 comes before away1
    fast = {team: match.view(team) for team in ("home", "away")}
    match._home_count = None  # the general split, by team of each row
    match._rows_of = {}
    slow = {team: match.view(team) for team in ("home", "away")}
    for team in ("home", "away"):
        assert fast[team].own == slow[team].own and len(fast[team].own) == 1
        assert fast[team].opponents == slow[team].opponents
        assert fast[team].ball == slow[team].ball
    assert fast["away"].own[0].x == -fast["home"].opponents[0].x
