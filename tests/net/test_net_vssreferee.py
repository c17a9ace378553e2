"""VSSReferee's own formations, sent as its replacer would (headings in degrees), are legal
placements under ``configs/vssreferee.yaml`` and stand where they are meant to; under the
MiroSot laws the same formations are refused where the two programs differ."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import vssreferee_formations as vss
from harness import placing_both, play, scenario

from mirosot_sim.config import load_config
from mirosot_sim.match.formations import Placement, own_side
from mirosot_sim.match.referee import Referee
from mirosot_sim.net.codec import QUADRANT_OF_QUARTER
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.placement import placement_problems
from mirosot_sim.net.server import ServeOptions

ROOT = Path(__file__).resolve().parents[2]
VSSREFEREE = ROOT / "configs" / "vssreferee.yaml"
COLOURS = Colours("blue")


def _poses(team: str, formation: vss.Formation) -> dict[str, tuple[float, float, float]]:
    """A formation as the server reads it: robot ids, headings in radians."""
    return {
        Colours.robot_id(team, n): (x, y, math.radians(deg)) for n, (x, y, deg) in formation.items()
    }


def _restarts(referee: Referee) -> list[tuple[str, str | None, Placement, dict[str, Any]]]:
    """Each restart of our referee with VSSReferee's formation of each team for it."""
    f, side = referee.formations, referee.home_side
    out = []
    for taker in ("home", "away"):
        for kind, ours, make in (
            ("kickoff", f.kickoff(taker, side), lambda left, taking: vss.kickoff(left)),
            ("goal_kick", f.goal_kick(taker, side), vss.goal_kick),
            ("penalty", f.penalty_kick(taker, side), vss.penalty),
        ):
            theirs = {
                team: make(own_side(team, side) == -1, team == taker) for team in ("home", "away")
            }
            out.append((kind, taker, ours, theirs))
    for quarter, quadrant in QUADRANT_OF_QUARTER.items():
        theirs = {
            team: vss.free_ball(own_side(team, side) == -1, quadrant) for team in ("home", "away")
        }
        out.append(("free_ball", None, f.free_ball(quarter, side), theirs))
    return out


@pytest.mark.parametrize("home_side", [-1, 1])
def test_vssreferees_formations_are_legal_placements_under_its_preset(home_side: int) -> None:
    referee = Referee.from_config(load_config(VSSREFEREE))
    referee.home_side = home_side
    for kind, taker, ours, theirs in _restarts(referee):
        other = {"home": "away", "away": "home"}
        for team in ("home", "away"):
            # the other team's VSSReferee placement stands already (both teams remote)
            standing = Placement(
                {**ours.robots, **_poses(other[team], theirs[other[team]])}, ours.ball
            )
            robots = _poses(team, theirs[team])
            assert placement_problems(referee, kind, taker, team, standing, robots) == [], (
                kind,
                taker,
                team,
            )


def test_the_mirosot_laws_refuse_them_where_the_programs_differ(config) -> None:  # type: ignore[no-untyped-def]
    referee = Referee.from_config(config)  # home defends -x
    kickoff = referee.formations.kickoff("away", -1)
    home = _poses("home", vss.kickoff(left=True))  # its striker at x = -0.2, on the circle
    problems = placement_problems(referee, "kickoff", "away", "home", kickoff, home)
    assert problems == ["home2 not outside the centre circle"]
    goal_kick = referee.formations.goal_kick("away", -1)
    home = _poses("home", vss.goal_kick(left=True, taking=False))  # striker at x = +0.225
    problems = placement_problems(referee, "goal_kick", "away", "home", goal_kick, home)
    assert problems == [
        "home2 is not wholly in home's own half",
        "home3 is not wholly in home's own half",
    ]


def test_both_teams_placing_vssreferees_kickoff_stand_where_it_puts_them() -> None:
    home = vss.kickoff(left=True)  # home is blue and defends -x in the first half
    home[0] = (home[0][0], home[0][1], 90.0)  # the keeper facing +y: 90 degrees on the wire
    away = vss.kickoff(left=False)

    options = ServeOptions(remote=("home", "away"), lockstep=True)
    played = play(scenario(VSSREFEREE), options, placing_both(home, away, 3), duration_s=0.5)
    placements = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert [(e["team"], e["source"], e["reason"]) for e in placements] == [
        ("home", "team", "legal"),
        ("away", "team", "legal"),
    ]
    last = played.frames[-1]
    for robots, formation in ((last.frame.robots_blue, home), (last.frame.robots_yellow, away)):
        for r in robots:
            x, y, degrees = formation[r.robot_id]
            assert (r.x, r.y) == pytest.approx((x, y), abs=2e-3)
            assert math.cos(r.orientation - math.radians(degrees)) == pytest.approx(1.0, abs=1e-4)
    keeper = next(r for r in last.frame.robots_blue if r.robot_id == 0)
    assert keeper.orientation == pytest.approx(math.pi / 2, abs=1e-3)  # not 90 rad
    network = played.outcome.network
    assert network["ignored"]["placement_refused"] == 0  # the repeats after it: counted only
    assert network["placements_repeated"] > 0 and network["placements"] >= 2
