"""Network play in the middle league (5 robots a colour on the 2.20 x 1.80 m field), on
loopback: what a client sees and commands with and without ``configs/vssreferee.yaml``, and
VSSReferee's own 5v5 formations sent as placements."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import vssreferee_formations_5v5 as vss5
from harness import placing_both, play
from wire import FOUL, FOUL_NAME, Client

from mirosot_sim.match.formations import Placement, own_side
from mirosot_sim.match.referee import Referee
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.net.codec import QUADRANT_OF_QUARTER
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.placement import placement_problems
from mirosot_sim.net.server import ServeOptions
from mirosot_sim.testing import config_with

ROOT = Path(__file__).resolve().parents[2]
KICKOFF_5V5 = ROOT / "scenarios" / "kickoff_5v5.yaml"
VSSREFEREE = ROOT / "configs" / "vssreferee.yaml"
ALL_STOP = {n: (0.0, 0.0) for n in range(5)}


def _middle_referee() -> Referee:
    """The referee of configs/vssreferee.yaml with ``league: middle``."""
    preset = VSSREFEREE.read_text()
    return Referee.from_config(config_with(preset + "\nleague: middle\n"))


def _poses(team: str, formation: vss5.Formation) -> dict[str, tuple[float, float, float]]:
    """A formation as the server reads it: robot ids, headings in radians."""
    return {
        Colours.robot_id(team, n): (x, y, math.radians(deg)) for n, (x, y, deg) in formation.items()
    }


@pytest.mark.parametrize("preset", [(), (VSSREFEREE,)], ids=["mirosot", "vssreferee"])
def test_a_client_sees_and_drives_five_a_colour_on_the_middle_leagues_field(
    preset: tuple[Path, ...],
) -> None:
    match = load_scenario(KICKOFF_5V5, config_overrides=preset)
    forwards = {n: (6.0, 6.0) for n in range(5)}
    game_on: dict[str, Any] = {}

    def answer(client: Client, env: Any, k: int) -> None:
        playing = any(f.foul == FOUL["GAME_ON"] for f in client.fouls)
        if playing and "frame" not in game_on:
            game_on["frame"] = env
        if k == 1:
            client.send_wheels(False, {5: (1.0, 1.0)})  # a sixth robot the colour does not have
        client.send_wheels(False, forwards if playing else ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(match, options, answer, duration_s=5.0)
    assert len(played.frames) == 301
    for env in played.frames:
        assert [r.robot_id for r in env.frame.robots_blue] == list(range(5))
        assert [r.robot_id for r in env.frame.robots_yellow] == list(range(5))
        assert env.ByteSize() < 1024  # the league's clients' receive buffer
    field = played.frames[0].field
    assert (field.length, field.width) == pytest.approx((2.2, 1.8))
    assert (field.goal_width, field.goal_depth) == pytest.approx((0.4, 0.15))
    fouls = [FOUL_NAME[f.foul] for f in played.fouls]
    assert fouls == ["KICKOFF", "GAME_ON", "HALT"]
    # every one of robots 0..4 of the client's colour goes where it was sent
    start, end = game_on["frame"].frame.robots_blue, played.frames[-1].frame.robots_blue
    for a, b in zip(start, end, strict=True):
        moved = math.hypot(b.x - a.x, b.y - a.y)
        assert moved > 0.05, (a.robot_id, moved)
    network = played.outcome.network
    assert network["ignored"]["unknown_robot"] == 1 and network["ignored_total"] == 1
    # the transition is the rules' own: 3 s under VSSReferee's preset, 4 s by the MiroSot laws
    assert played.fouls[1].timestamp == pytest.approx(3.0 if preset else 4.0, abs=0.02)


def _restarts(
    referee: Referee, keeper_at_top: bool
) -> list[tuple[str, str | None, Placement, dict[str, vss5.Formation]]]:
    """Each restart of our referee with VSSReferee's 5v5 formation of each team for it."""
    f, side = referee.formations, referee.home_side
    left = {team: own_side(team, side) == -1 for team in ("home", "away")}
    out = []
    for taker in ("home", "away"):
        for kind, ours in (
            ("kickoff", f.kickoff(taker, side)),
            ("goal_kick", f.goal_kick(taker, side)),
            ("penalty", f.penalty_kick(taker, side)),
        ):
            theirs = {}
            for team in ("home", "away"):
                taking = team == taker
                if kind == "kickoff":
                    theirs[team] = vss5.kickoff(left[team], taking)
                elif kind == "goal_kick":
                    theirs[team] = vss5.goal_kick(left[team], taking, keeper_at_top)
                else:
                    theirs[team] = vss5.penalty(left[team], taking)
            out.append((kind, taker, ours, theirs))
    for quarter, quadrant in QUADRANT_OF_QUARTER.items():
        theirs = {team: vss5.free_ball(left[team], quadrant) for team in ("home", "away")}
        out.append(("free_ball", None, f.free_ball(quarter, side), theirs))
    return out


def _judge(
    referee: Referee, kind: str, taker: str | None, ours: Placement, theirs: dict[str, Any]
) -> dict[str, list[str]]:
    """Each team's problems with its VSSReferee placement, the other team's standing already
    (both teams remote)."""
    other = {"home": "away", "away": "home"}
    out = {}
    for team in ("home", "away"):
        standing = Placement({**ours.robots, **_poses(other[team], theirs[other[team]])}, ours.ball)
        robots = _poses(team, theirs[team])
        out[team] = placement_problems(referee, kind, taker, team, standing, robots)
    return out


@pytest.mark.parametrize("keeper_at_top", [True, False])
@pytest.mark.parametrize("home_side", [-1, 1])
def test_vssreferees_5v5_formations_are_legal_placements_under_its_preset(
    home_side: int, keeper_at_top: bool
) -> None:
    referee = _middle_referee()
    assert referee.formations.robots_per_team == 5 and referee.field.half_length == 1.1
    referee.home_side = home_side
    restarts = _restarts(referee, keeper_at_top)
    assert len(restarts) == 10
    for kind, taker, ours, theirs in restarts:
        assert _judge(referee, kind, taker, ours, theirs) == {"home": [], "away": []}, (kind, taker)


def test_the_mirosot_laws_refuse_them_where_the_programs_differ_in_5v5() -> None:
    referee = Referee.from_config(config_with("league: middle"))  # home defends -x
    problems = {}
    for k, (kind, taker, ours, theirs) in enumerate(_restarts(referee, keeper_at_top=True)):
        for team, found in _judge(referee, kind, taker, ours, theirs).items():
            if found:
                problems[(k, kind, taker, team)] = found
    # its kick-off striker 0.30 m from the centre reaches into the 0.25 m circle
    assert problems[(0, "kickoff", "home", "away")] == ["away2 not outside the centre circle"]
    assert problems[(3, "kickoff", "away", "home")] == ["home2 not outside the centre circle"]
    # its free-ball takers stand 0.25 m from the ball, where the middle league asks 0.30 m
    free_balls = {key: v for key, v in problems.items() if key[1] == "free_ball"}
    assert len(free_balls) == 8 and len(problems) == 10  # goal and penalty kicks are legal
    for (_, _, _, team), found in free_balls.items():
        assert found == [f"{team}2 nearer the ball than 0.29 m"]


def test_both_teams_placing_vssreferees_5v5_kickoff_stand_where_it_puts_them() -> None:
    home = vss5.kickoff(left=True, taking=True)  # home is blue, defends -x and kicks off
    home[4] = (home[4][0], home[4][1], 90.0)  # one robot facing +y: 90 degrees on the wire
    away = vss5.kickoff(left=False, taking=False)

    match = load_scenario(KICKOFF_5V5, config_overrides=(VSSREFEREE,))
    options = ServeOptions(remote=("home", "away"), lockstep=True)
    played = play(match, options, placing_both(home, away, 5), duration_s=0.5)
    placements = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert [(e["team"], e["source"], e["reason"]) for e in placements] == [
        ("home", "team", "legal"),
        ("away", "team", "legal"),
    ]
    last = played.frames[-1].frame
    assert len(last.robots_blue) == len(last.robots_yellow) == 5
    for robots, formation in ((last.robots_blue, home), (last.robots_yellow, away)):
        for r in robots:
            x, y, degrees = formation[r.robot_id]
            assert (r.x, r.y) == pytest.approx((x, y), abs=2e-3), r.robot_id
            assert math.cos(r.orientation - math.radians(degrees)) == pytest.approx(1.0, abs=1e-4)
    assert last.robots_blue[0].x == pytest.approx(-1.1, abs=2e-3)  # its keeper on the goal line
    assert last.robots_blue[4].orientation == pytest.approx(math.pi / 2, abs=1e-3)
    assert played.outcome.network["ignored"]["placement_refused"] == 0
