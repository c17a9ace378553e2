"""The naive built-in teams ``strikers`` and ``keeper_and_strikers``: what they command, and the
default team's results against them (slow: 120 s matches)."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import Scenario, load_scenario
from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import GoToPose, HitBall, WheelSpeeds
from mirosot_sim.strategy.naive import KeeperAndStrikersStrategy, StrikersStrategy
from mirosot_sim.strategy.registry import resolve

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {
    "strikers": ROOT / "scenarios" / "vs_strikers.yaml",
    "keeper_and_strikers": ROOT / "scenarios" / "vs_keeper_and_strikers.yaml",
}


def _view(strategy: str, tick: int = 5) -> TeamView:
    match = Match(load_scenario(SCENARIOS[strategy]), duration_s=2.0)
    for _ in range(tick):
        match.step()
    return match.view("away")


def test_the_naive_teams_are_built_ins() -> None:
    assert resolve("strikers") is StrikersStrategy
    assert resolve("keeper_and_strikers") is KeeperAndStrikersStrategy


def test_strikers_strike_at_the_goal_centre() -> None:
    view = _view("strikers")
    orders = StrikersStrategy("away", {}, np.random.default_rng(0)).decide(view)
    assert set(orders) == {r.id for r in view.own}
    goal = (view.field.half_length, 0.0)
    assert all(o == HitBall(target=goal, ball_speed_mps=1.5) for o in orders.values())


def test_the_naive_keeper_keeps_its_line_in_the_goal_mouth() -> None:
    view = _view("keeper_and_strikers")
    orders = KeeperAndStrikersStrategy("away", {}, np.random.default_rng(0)).decide(view)
    keeper = orders[view.own[0].id]
    assert isinstance(keeper, GoToPose) and keeper.theta == pytest.approx(math.pi / 2)
    assert keeper.x == pytest.approx(-view.field.half_length + 0.05)
    reach = view.field.goal_half_width - view.config.robot.size_m / 2
    assert abs(keeper.y) <= reach + 1e-12
    assert all(isinstance(orders[r.id], HitBall) for r in view.own[1:])


def _scenario(opponent: str) -> Scenario:
    """The default team (home) against ``opponent`` (away) for 120 s: a shipped vs_*.yaml,
    or vs_strikers.yaml with the away strategy swapped (``idle``, ``default``)."""
    if opponent in SCENARIOS:
        return load_scenario(SCENARIOS[opponent])
    base = load_scenario(SCENARIOS["strikers"])
    away = dataclasses.replace(base.teams["away"], strategy=opponent, params={})
    return dataclasses.replace(base, teams={**base.teams, "away": away})


def _record(opponent: str, seeds: range) -> tuple[int, int, int]:
    """Wins, losses and goal difference of the default team over ``seeds`` of 120 s."""
    won = lost = difference = 0
    for seed in seeds:
        score = Match(_scenario(opponent), seed=seed).run().score
        won += score["home"] > score["away"]
        lost += score["home"] < score["away"]
        difference += score["home"] - score["away"]
    return won, lost, difference


@pytest.mark.slow
@pytest.mark.parametrize("opponent", [*sorted(SCENARIOS), "idle"])
def test_the_default_team_beats_the_naive_teams_over_ten_seeds(opponent: str) -> None:
    """Seeds 0-9 of 120 s: more wins than losses and goals ahead against each naive team
    and against ``idle`` (measured: see docs/strategy.md, the built-in teams)."""
    won, lost, difference = _record(opponent, range(10))
    assert won > lost
    assert difference > 0


def _penalty_kick_scores(seed: int) -> bool:
    """Whether home scores the penalty kick awarded at the start of a match against strikers,
    within 1.5 s."""
    match = Match(load_scenario(SCENARIOS["strikers"]), seed=seed, duration_s=10.0)
    match.step()
    kick = match.referee.formations.penalty_kick("home", match.referee.home_side)
    match.place(kick.robots, kick.ball)
    if seed == 0:
        first = match.view("home")
        taker = max(first.own, key=lambda r: r.x)
        order = match.strategies["home"].decide(first)[taker.id]
        assert isinstance(order, WheelSpeeds) and min(order.left_mps, order.right_mps) > 1.0
    for _ in range(90):  # 1.5 s
        match.step()
        if match.referee.score["home"]:
            return True
    return False


def test_the_default_team_scores_its_penalty_kicks_against_strikers() -> None:
    """The taker stands a few centimetres behind the ball: it carries the ball in, at the side
    of the goal it chose first (a strike's plan to the contact point from there looped round,
    and the strikers took the ball: 0 of 14 penalty kicks scored in a 120 s match before). A
    carry straight at the keeper no longer shoves him in since pushes obey Coulomb (his
    braking wheels hold as much as the taker's push): choosing the side afresh each tick, with
    his y in vision noise, flipped it and went straight. Seeds 0-7 measured: 7 of 8, each
    within 1.1 s."""
    assert sum(_penalty_kick_scores(seed) for seed in range(8)) >= 6


def test_the_default_team_takes_each_penalty_kick_it_is_given() -> None:
    """Seed 8 against keeper_and_strikers: from 79.8 s to 91.9 s the default team was given 10
    penalty kicks 1.3 s apart and took none (its attacker, chosen from the view before the
    placement, was the robot placed in its own half; the taker went to wait for a pass) until
    the naive strikers were in their own area again. Now every penalty kick is taken: none is
    followed by another within 2 s, and no 12 s of the match hold more than 3 (measured: at
    most 3, 75.9 s to 81.7 s, 8 in the 95 s; 14 before)."""
    match = Match(load_scenario(SCENARIOS["keeper_and_strikers"]), seed=8, duration_s=95.0)
    penalties = [e["t"] for e in match.run().events if e["kind"] == "penalty"]
    assert all(b - a > 2.0 for a, b in itertools.pairwise(penalties))
    assert all(sum(t <= p < t + 12.0 for p in penalties) <= 3 for t in penalties)
