"""Views built only when used: an external team's view is made only to aim its ``HitBall``, and
each frame's rows only when a view of that frame is asked for; the results are the same."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields

from mirosot_sim.geometry import mirrored_robot
from mirosot_sim.match import views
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


def test_the_rows_of_one_frame_are_those_of_both_built_at_once() -> None:
    match = Match(STRIKE, seed=5)
    for _ in range(30):
        match.step()
    both = match.views.build_rows(("home", "away"))
    for frame in ("home", "away"):
        alone = match.views.build_rows((frame,))
        one, two = alone[frame], both[frame]
        assert list(alone) == [frame] and (one.home, one.away) == (two.home, two.away)
        assert one.ball_position.tolist() == two.ball_position.tolist()
        assert one.ball_velocity.tolist() == two.ball_velocity.tolist()
    home, away = both["home"], both["away"]
    assert len(home.home) == len(home.away) == 1
    assert away.home[0].x == -home.home[0].x and away.away[0].omega == home.away[0].omega
    for mine, theirs in ((away.home, home.home), (away.away, home.away)):  # the written-out mirror
        assert [tuple(r) for r in mine] == [mirrored_robot(*r) for r in theirs]
    assert away.ball_position.tolist() == (-home.ball_position).tolist()
    view = match.view("away")  # the strategy's view: its own robot, in its frame
    assert view.own == away.away and view.opponents == away.home


def test_a_view_is_the_team_view_its_constructor_makes() -> None:
    match = Match(STRIKE, seed=5)
    for _ in range(10):
        match.step()
    assert views.team_view is views.new_team_view  # the fast one: TeamView's fields unchanged
    for team in ("home", "away"):
        view = match.view(team)
        made = TeamView(*(getattr(view, f.name) for f in fields(TeamView)))
        assert type(view) is TeamView and view == made and vars(view) == vars(made)
        assert view.ball == made.ball  # the lazily worked-out ball, as on a constructed view
