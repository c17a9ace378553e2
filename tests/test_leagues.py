"""Leagues and team sizes: ids for N robots, the league presets, formations for any N, the
penalty-area laws, the default team's roles for N, and the errors of a bad team size."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.cli import main
from mirosot_sim.config import load_config, parse_yaml
from mirosot_sim.errors import InputError
from mirosot_sim.field import Field
from mirosot_sim.match.formations import Formations, formation_problems, placement_problems
from mirosot_sim.match.loop import Match
from mirosot_sim.match.referee import Referee
from mirosot_sim.match.scenario import load_scenario, scenario_from_item
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.placement import placement_problems as team_placement_problems
from mirosot_sim.strategy.default import DefaultStrategy
from mirosot_sim.teams import AWAY, HOME, in_order, parse_robot_id, robot_ids, team_of
from mirosot_sim.testing import config_with, situation, snapshot

ROOT = Path(__file__).resolve().parents[1]


def scenario(text: str, name: str = "<test>.yaml"):  # type: ignore[no-untyped-def]
    return scenario_from_item(parse_yaml(text, name))


# --- ids ---------------------------------------------------------------------------------------
def test_ids_for_any_team_size_in_snapshot_order() -> None:
    ids = robot_ids(11)
    assert ids[:3] == ("home1", "home2", "home3") and ids[10] == "home11" and ids[11] == "away1"
    assert len(ids) == 22 and len(set(ids)) == 22
    assert in_order(["away2", "home10", "home2", "away1"]) == ("home2", "home10", "away1", "away2")
    assert parse_robot_id("away10") == (AWAY, 10) and team_of("away10") == AWAY
    for bad in ("home0", "home01", "homer", "ball", "home", "away-1"):
        assert parse_robot_id(bad) is None, bad
    assert Colours.number("home10") == 9 and Colours.robot_id(HOME, 9) == "home10"


# --- leagues -----------------------------------------------------------------------------------
def test_the_middle_league_preset_and_the_small_default() -> None:
    small = config_with()
    assert (small.league, small.robots_per_team, small.field.length_m) == ("small", 3, 1.5)
    assert small.field.penalty_area_depth_m == 0.0 and small.rules.penalty_area_defenders == 0
    middle = config_with("league: middle")
    f = middle.field
    assert middle.robots_per_team == 5
    assert (f.length_m, f.width_m, f.goal_depth_m, f.goal_area_width_m) == (2.2, 1.8, 0.15, 0.5)
    assert (f.penalty_area_depth_m, f.penalty_area_width_m) == (0.35, 0.8)
    assert f.penalty_mark_x_m == pytest.approx(1.1 - 0.375)
    assert (f.free_ball_mark_x_m, f.free_ball_mark_y_m) == (0.55, 0.6)
    assert middle.rules.free_ball_distance_m == 0.3
    assert (middle.rules.penalty_area_defenders, middle.rules.penalty_area_attackers) == (4, 3)
    # what a file sets wins over the preset, which wins over the defaults
    own = config_with("league: middle\nrobots_per_team: 2\nfield: {length_m: 2.5}")
    assert (own.robots_per_team, own.field.length_m, own.field.width_m) == (2, 2.5, 1.8)


def test_a_config_file_names_its_league(tmp_path: Path) -> None:
    path = tmp_path / "middle.yaml"
    path.write_text("league: middle\n")
    assert load_config(path).field.width_m == 1.8


@pytest.mark.parametrize(
    ("text", "key", "line", "words"),
    [
        ("league: large\n", "league", 2, "must be one of small, middle"),
        ("robots_per_team: 0\n", "robots_per_team", 2, "must be >= 1"),
        ("robots_per_team: 12\n", "robots_per_team", 2, "must be <= 11"),
        ("league: middle\nplacement:\n  home6: {x: 0, y: 0}\n", "placement.home6", 4, "beyond"),
        ("placement:\n  home4: {x: 0, y: 0}\n", "placement.home4", 3, "robots_per_team = 3"),
        ("script:\n  - {t: 1, robot: away4, command: hold}\n", "script[0]", 3, "beyond"),
        ("expect:\n  - no_skid: away7\n", "expect[0]", 3, "beyond"),
        (
            "robots_per_team: 11\nconfig: {field: {length_m: 0.8, width_m: 0.6}}\n",
            "robots_per_team",
            2,
            "do not fit this field",
        ),
    ],
)
def test_bad_team_sizes_and_ids_are_one_line_errors(
    text: str, key: str, line: int, words: str
) -> None:
    with pytest.raises(InputError) as info:
        scenario("duration_s: 5\n" + text, "bad.yaml")
    message = str(info.value)
    assert message.startswith(f"bad.yaml:{line}: {key}: "), message
    assert words in message and "\n" not in message


def test_the_cli_exits_2_on_a_bad_league(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("duration_s: 5\nleague: large\n")
    assert main(["validate", str(path)]) == 2
    captured = capsys.readouterr()
    err = (captured.err + captured.out).strip()
    assert err.endswith("bad.yaml:2: league: must be one of small, middle; got 'large'"), err
    assert len(err.splitlines()) == 1


# --- formations --------------------------------------------------------------------------------
@pytest.mark.parametrize("league", ["small", "middle"])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 11])
def test_every_restart_fits_and_keeps_the_laws_for_any_team_size(league: str, n: int) -> None:
    config = config_with(f"league: {league}\nrobots_per_team: {n}")
    referee = Referee.from_config(config)
    f = referee.formations
    assert formation_problems(f) == []
    for restart in f.every_restart():
        placement = restart.placement
        assert sorted(placement.robots) == sorted(robot_ids(n)), restart
        assert placement_problems(f.field, f.robot_size, f.ball_radius, placement) == []
        kind = {"penalty_kick": "penalty"}.get(restart.kind, restart.kind)
        referee.home_side = restart.home_side
        for team in (HOME, AWAY):
            # the laws a team's own placement is held to, held by the referee's formation
            own = {rid: pose for rid, pose in placement.robots.items() if team_of(rid) == team}
            problems = team_placement_problems(referee, kind, restart.team, team, placement, own)
            assert problems == [], (league, n, restart.kind, restart.what, team, problems)


def test_a_three_a_side_team_keeps_the_tabled_spots() -> None:
    config = config_with()
    f = Formations(Field(config.field), config.robot.size_m, config.ball.diameter_m / 2, 3)
    five = Formations(Field(config.field), config.robot.size_m, config.ball.diameter_m / 2, 5)
    for a, b in zip(f.every_restart(), five.every_restart(), strict=True):
        for rid, pose in a.placement.robots.items():
            assert b.placement.robots[rid] == pose, (a.what, rid)  # extra robots only add


# --- laws --------------------------------------------------------------------------------------
def _referee(league: str) -> Referee:
    referee = Referee.from_config(config_with(f"league: {league}"))
    referee.initial_kickoff(0.0)
    return referee


def _five_defenders() -> dict[str, tuple[float, float, float]]:
    """Home (defending -x) with all five robots in its penalty area, x in [-1.1, -0.75] and
    |y| <= 0.4, its keeper alone in the goal area; away in its own half."""
    spots = [(-1.05, 0.0), (-0.80, 0.30), (-0.80, -0.30), (-0.85, 0.10), (-0.85, -0.12)]
    poses = {f"home{i + 1}": (x, y, 0.0) for i, (x, y) in enumerate(spots)}
    return poses | {f"away{i + 1}": (0.5, 0.3 * i - 0.6, math.pi) for i in range(5)}


def _call(decision: Any) -> tuple[str, str, str]:
    assert decision is not None
    (event,) = decision.events
    return event.kind, event.team, event.detail["reason"]


def test_five_defenders_in_the_middle_leagues_penalty_area_give_a_penalty() -> None:
    referee = _referee("middle")
    poses = _five_defenders()
    decision = referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=2.0))
    assert _call(decision) == ("penalty", AWAY, "defenders_in_penalty_area")
    # four are allowed; and with the ball out of the area nobody counts
    four = dict(poses, home5=(-0.5, 0.0, 0.0))
    assert _referee("middle").observe(snapshot(four, ball=(-0.9, 0.2), t_s=2.0)) is None
    assert _referee("middle").observe(snapshot(poses, ball=(-0.6, 0.2), t_s=2.0)) is None


def test_four_attackers_in_the_opponents_penalty_area_give_a_goal_kick() -> None:
    referee = _referee("middle")
    spots = [(0.80, 0.30), (0.80, -0.30), (0.85, 0.10), (0.85, -0.15)]
    poses = {f"home{i + 2}": (x, y, 0.0) for i, (x, y) in enumerate(spots)}
    poses |= {"home1": (-1.0, 0.0, 0.0), "away1": (1.05, 0.0, math.pi)}
    decision = referee.observe(snapshot(poses, ball=(0.95, -0.3), t_s=2.0))
    assert _call(decision) == ("goal_kick", AWAY, "attackers_in_penalty_area")


def test_under_vssreferees_preset_a_crowded_penalty_area_is_called_after_its_timer() -> None:
    """VSSReferee times its five-defenders and four-attackers checks as its goal-area ones."""
    preset = (ROOT / "configs" / "vssreferee.yaml").read_text()
    config = config_with(preset + "\nleague: middle\n")
    assert config.rules.area_foul_delay_s == 2.0 and config.rules.penalty_area_defenders == 4
    poses = _five_defenders()
    referee = Referee.from_config(config)
    referee.initial_kickoff(0.0)
    assert referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=1.5)) is None  # crowded since
    assert referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=3.0)) is None
    assert referee.observe(snapshot(poses, ball=(-0.6, 0.2), t_s=3.2)) is None  # a break
    assert referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=3.4)) is None  # crowded again
    assert referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=5.3)) is None
    decision = referee.observe(snapshot(poses, ball=(-0.9, 0.2), t_s=5.4))
    assert _call(decision) == ("penalty", AWAY, "defenders_in_penalty_area")


def test_the_small_league_has_no_penalty_area_law() -> None:
    referee = _referee("small")
    poses = {f"home{i + 1}": (-0.55, 0.25 * i - 0.25, 0.0) for i in range(3)}
    assert referee.observe(snapshot(poses, ball=(-0.5, 0.0), t_s=2.0)) is None


# --- teams of N --------------------------------------------------------------------------------
def test_the_default_keeper_is_chosen_from_the_play() -> None:
    config = config_with("league: middle")
    sc = situation(
        {"home1": (0.5, 0.0, 0.0), "home2": (-1.0, 0.1, 0.0), "home3": (0.0, 0.5, 0.0)},
        ball=(0.2, 0.0),
        config=config,
    )
    match = Match(sc, duration_s=1.0)
    strategy = DefaultStrategy(HOME, {}, np.random.default_rng(0))
    for _ in range(3):
        match.step()
    orders = strategy.decide(match.view(HOME))
    assert strategy.keeper_id == "home2"  # nearest the own goal by far, not robot number 1
    assert set(orders) == {"home1", "home2", "home3"}


@pytest.mark.parametrize(
    ("text", "n"),
    [("robots_per_team: 1", 1), ("league: middle", 5), ("robots_per_team: 11", 11)],
)
def test_any_team_size_plays_deterministically(text: str, n: int) -> None:
    sc = scenario(f"duration_s: 4\n{text}\n")
    results = [Match(sc, seed=3).run() for _ in range(2)]
    assert results[0].error is None and results[0].digest == results[1].digest
    assert len(results[0].events) >= 1  # the kick-off
    match = Match(sc, seed=3, duration_s=0.5)
    assert match.robot_ids == robot_ids(n)
    five_views = [r.id for r in match.view(HOME).own]
    assert five_views == list(robot_ids(n)[:n])


def test_the_5v5_scenario_is_a_full_middle_league_match() -> None:
    sc = load_scenario(ROOT / "scenarios" / "kickoff_5v5.yaml")
    assert sc.config.league == "middle" and sc.robot_ids == robot_ids(5)
    assert sc.duration_s is None and sc.match_duration_s == 600.0


def test_the_keeper_is_held_while_a_restart_leaves_the_view_stale() -> None:
    from mirosot_sim.strategy.base import RobotView, TeamView

    config = config_with()
    field = Field(config.field)

    def view(restart: str | None, t: float) -> TeamView:
        own = (
            RobotView("home1", 0.68, 0.16, 0.0, 0.0, 0.0, 0.0),  # where it was before half time
            RobotView("home2", -0.60, 0.0, 0.0, 0.0, 0.0, 0.0),
        )
        ball = np.array([0.2, 0.1])
        return TeamView(t, HOME, own, (), ball, np.zeros(2), field, config, restart=restart)

    strategy = DefaultStrategy(HOME, {}, np.random.default_rng(0))
    strategy.keeper_id = "home1"
    latency = config.vision.latency_frames
    for tick in range(latency + 1):
        strategy.decide(view("kickoff" if tick == 0 else None, tick / 60))
        assert strategy.keeper_id == "home1", tick
    strategy.decide(view(None, 1.0))
    assert strategy.keeper_id == "home2"  # the view still shows it: 1.4 m nearer the goal
