"""The referee with VSSReferee's timing (``configs/vssreferee.yaml``'s rules keys): area fouls
that wait for the ball and 2 s, the stuck ball by speed, a stuck ball in a goal area a penalty
unless disputed. Each test places a situation by hand; the defaults stay the MiroSot laws."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest

from mirosot_sim.config import Config, load_config
from mirosot_sim.match.referee import Decision, Referee
from mirosot_sim.testing import snapshot as hand_placed

ROOT = Path(__file__).resolve().parents[2]
CAMERA_HZ = 60
Pose = tuple[float, float, float]
MIDFIELD: dict[str, Pose] = {
    "home1": (-0.30, 0.30, 0.0),
    "home2": (-0.30, 0.00, 0.0),
    "home3": (-0.30, -0.30, 0.0),
    "away1": (0.30, 0.30, 3.14),
    "away2": (0.30, 0.00, 3.14),
    "away3": (0.30, -0.30, 3.14),
}
TWO_HOME_DEFENDERS = {"home1": (-0.70, 0.12, 0.0), "home2": (-0.70, -0.12, 0.0)}
IN_HOME_AREA = (-0.66, 0.25)  # the ball in home's goal area (home defends -x in the first half)
Ball = Callable[[float], tuple[tuple[float, float], tuple[float, float]]]  # position, velocity


def referee(config: Config, **rules: object) -> Referee:
    cfg = dataclasses.replace(config, rules=dataclasses.replace(config.rules, **rules))
    ref = Referee.from_config(cfg)
    ref.initial_kickoff(0.0)  # the grace after it ends at 1 s
    return ref


def vssreferee() -> Referee:
    ref = Referee.from_config(load_config(ROOT / "configs" / "vssreferee.yaml"))
    ref.initial_kickoff(0.0)
    return ref


def play(
    ref: Referee, t0: float, t1: float, ball: Ball, robots: Mapping[str, Pose] = {}
) -> list[tuple[float, Decision]]:
    out = []
    for k in range(round(t0 * CAMERA_HZ), round(t1 * CAMERA_HZ) + 1):
        t = k / CAMERA_HZ
        position, velocity = ball(t)
        decision = ref.observe(hand_placed({**MIDFIELD, **robots}, position, t, velocity))
        if decision is not None:
            out.append((t, decision))
    return out


def still(x: float, y: float) -> Ball:
    return lambda t: ((x, y), (0.0, 0.0))


def calls(decisions: list[tuple[float, Decision]]) -> list[tuple[float, str, str | None, str]]:
    return [
        (round(t, 4), e.kind.value, e.team, e.detail.get("reason", ""))
        for t, d in decisions
        for e in d.events
    ]


def test_the_preset_sets_vssreferees_timing_and_keeps_the_rest() -> None:
    rules = load_config(ROOT / "configs" / "vssreferee.yaml").rules
    assert (rules.area_foul_delay_s, rules.area_fouls_need_ball) == (2.0, True)
    assert (rules.stalemate_s, rules.stalemate_speed_mps) == (10.0, 0.1)
    assert rules.stalemate_in_goal_area == "penalty" and not rules.goalkeeper_rule
    assert (rules.placement_laws, rules.transition_s) == ("vssreferee", 3.0)
    assert rules.half_duration_s == 300.0 and rules.penalty_kick and rules.goal_kick


def test_two_defenders_are_a_penalty_at_once_by_the_mirosot_laws(config: Config) -> None:
    ref = referee(config)
    assert calls(play(ref, 0.5, 1.5, still(0.2, 0.0), TWO_HOME_DEFENDERS)) == [
        (1.0, "penalty", "away", "defenders_in_goal_area")
    ]


def test_two_defenders_wait_for_the_ball_and_two_seconds_by_vssreferee() -> None:
    ref = vssreferee()

    def ball(t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        return (IN_HOME_AREA if t >= 4.0 else (0.2, 0.0)), (0.0, 0.0)

    # the ball out of the area: two defenders in it are no foul; in from 4 s: called at 6 s
    assert calls(play(ref, 0.5, 7.0, ball, TWO_HOME_DEFENDERS)) == [
        (6.0, "penalty", "away", "defenders_in_goal_area")
    ]


def test_a_break_restarts_the_two_seconds() -> None:
    ref = vssreferee()

    def ball(t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        return (IN_HOME_AREA if t < 2.5 or t >= 3.0 else (-0.50, 0.25)), (0.0, 0.0)

    # in from the grace's end (1 s) to 2.5 s: 1.5 s, no foul; in again from 3 s: called at 5 s
    assert calls(play(ref, 0.5, 5.5, ball, TWO_HOME_DEFENDERS)) == [
        (5.0, "penalty", "away", "defenders_in_goal_area")
    ]


def test_two_attackers_wait_the_same_way() -> None:
    ref = vssreferee()
    attackers = {"away1": (-0.70, 0.12, 3.14), "away2": (-0.70, -0.12, 3.14)}
    assert calls(play(ref, 0.5, 3.5, still(*IN_HOME_AREA), attackers)) == [
        (3.0, "goal_kick", "home", "attackers_in_goal_area")  # in from the grace's end, 1 s
    ]


def test_a_creeping_ball_is_stuck_by_vssreferees_speed_not_by_the_radius(config: Config) -> None:
    def creeping(t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        return (-0.3 + 0.05 * t, 0.15), (0.05, 0.0)  # 0.05 m/s: 0.5 m in 10 s

    mirosot = referee(config)
    assert calls(play(mirosot, 0.5, 11.0, creeping)) == []  # it leaves every 5 cm circle
    assert calls(play(vssreferee(), 0.5, 11.0, creeping)) == [
        (10.0, "free_ball", None, "")  # 0.05 m/s <= 0.1 m/s for 10 s since the kick-off
    ]

    def rolling(t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        return (-0.3 + 0.05 * t, 0.15), (0.2, 0.0)

    assert calls(play(vssreferee(), 0.5, 11.0, rolling)) == []  # faster: never stuck


def test_a_ball_stuck_in_a_goal_area_is_a_penalty_unless_disputed() -> None:
    keeper = {"home1": (-0.72, 0.25, 0.0)}
    assert calls(play(vssreferee(), 0.5, 10.5, still(*IN_HOME_AREA), keeper)) == [
        (10.0, "penalty", "away", "stalemate")
    ]
    # an attacker within 1.5 robot sizes too: disputed, the goal kick
    disputed = {**keeper, "away2": (-0.56, 0.25, 3.14)}
    assert calls(play(vssreferee(), 0.5, 10.5, still(*IN_HOME_AREA), disputed)) == [
        (10.0, "goal_kick", "home", "stalemate")
    ]


def test_the_new_keys_default_to_the_mirosot_laws(config: Config) -> None:
    rules = config.rules
    assert (rules.area_foul_delay_s, rules.area_fouls_need_ball) == (0.0, False)
    assert (rules.stalemate_speed_mps, rules.stalemate_in_goal_area) == (0.0, "goal_kick")
    assert (rules.placement_laws, rules.transition_s) == ("mirosot", 4.0)


@pytest.mark.parametrize("delay", [0.5, 2.0])
def test_the_delay_alone_does_not_need_the_ball(config: Config, delay: float) -> None:
    ref = referee(config, area_foul_delay_s=delay)
    assert calls(play(ref, 0.5, 1.9 + delay, still(0.2, 0.0), TWO_HOME_DEFENDERS)) == [
        (1.0 + delay, "penalty", "away", "defenders_in_goal_area")
    ]
