"""The stepping API: ``Match.step`` with external teams, ``view``, ``result``, ``reset``, and the
example of docs/stepping.md."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest

import mirosot_sim
from mirosot_sim.match.loop import Match, MatchOverError, Step, StrategyError
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.physics.robot import wheel_loss_force
from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, GoToPose, Hold, WheelSpeeds
from mirosot_sim.testing import situation

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "stepping.md"
#: home1 faces +x in its lane, away1 out of its way, the ball in neither's path.
LANES = situation(
    {"home1": (-0.6, -0.3, 0.0), "away1": (0.6, 0.3, 180.0)},
    ball=(0.0, 0.4),
    away="idle",
    duration_s=3.0,
)


def test_wheel_speeds_from_outside_move_the_robot_as_they_say() -> None:
    match = Match(LANES, seed=1, external_teams=("home",))
    step = match.step({"home1": WheelSpeeds(0.3, 0.3)})
    for _ in range(119):  # the command is kept: 120 ticks, 2 s
        step = match.step()
    assert step.t_s == pytest.approx(2.0) and not step.done
    i = step.snapshot.index("home1")
    x, y, theta = step.snapshot.robot_pose[i]
    vx, vy, omega = step.snapshot.robot_velocity[i]
    # straight on at the wheels' 0.3 m/s: 0.6 m in 2 s less the motors' spin-up (measured
    # 0.589 m: 37 ms behind)
    assert 0.58 < x - -0.6 < 0.6
    assert abs(y - -0.3) < 1e-6 and abs(theta) < 1e-6
    # the speed loop's droop under the wheels' losses: F_loss / (F_stall K + c), 4.6 mm/s
    config = LANES.config
    stall = config.motor.stall_torque_nm / config.robot.wheel_radius_m
    damping = stall / (config.robot.wheel_radius_m * config.motor.no_load_speed_rad_s)
    droop = wheel_loss_force(config) / (stall * config.motor.speed_loop_gain + damping)
    assert vx == pytest.approx(0.3 - droop, abs=1e-6) and abs(vy) < 1e-6 and abs(omega) < 1e-6
    # the wheels the other way round: a turn on the spot at (v_r - v_l) / track
    step = match.step({"home1": WheelSpeeds(-0.1, 0.1)})
    for _ in range(29):
        step = match.step()
    omega = step.snapshot.robot_velocity[i][2]
    track = LANES.config.robot.wheel_track_m
    assert omega == pytest.approx((0.2 - 2 * droop) / track, rel=1e-3)  # 2.89 (3.03 lossless)
    moved = math.hypot(*(step.snapshot.robot_pose[i][:2] - (x, y)))
    assert moved < 0.02  # the stop from 0.3 m/s, then no travel


def test_commands_are_in_the_team_frame() -> None:
    match = Match(LANES, seed=1, external_teams=("away",))
    match.step({"away1": GoToPose(-0.3, 0.0, 0.0)})  # own frame: 0.3 m in front of its goal
    for _ in range(150):
        step = match.step()
    x, y, theta = step.snapshot.robot_pose[step.snapshot.index("away1")]
    assert abs(x - 0.3) < 0.005 and abs(y) < 0.005  # in the field frame: the mirror image
    assert abs((theta - math.pi + math.pi) % (2 * math.pi) - math.pi) < math.radians(2.0)
    own = match.view("away").own[0]  # and the away team sees itself where it asked to be
    assert abs(own.x - -0.3) < 0.005 and abs(own.y) < 0.005


def _play(commands: dict[int, dict[str, Command]], seed: int = 1) -> str:
    match = Match(LANES, seed=seed, duration_s=1.5, external_teams=("home",))
    k = 0
    while not match.done:
        match.step(commands.get(k))
        k += 1
    assert k == 90
    return match.result().digest


def test_the_same_commands_give_the_same_digest() -> None:
    plan: dict[int, dict[str, Command]] = {
        0: {"home1": GoToPose(0.0, -0.3, None)},
        30: {"home1": WheelSpeeds(0.5, 0.2)},
        60: {"home1": Hold()},
    }
    first = _play(plan)
    assert _play(plan) == first
    assert _play({**plan, 30: {"home1": WheelSpeeds(0.5, 0.3)}}) != first  # commands matter
    assert _play(plan, seed=2) != first  # and so does the seed (vision noise)


def test_done_at_the_duration_then_step_raises() -> None:
    match = Match(LANES, seed=1, duration_s=0.5, external_teams=("home",))
    steps = [match.step() for _ in range(30)]
    assert [s.done for s in steps] == [False] * 29 + [True]
    assert steps[-1].t_s == pytest.approx(0.5) and match.done
    assert isinstance(steps[-1], Step) and steps[-1].snapshot is match.snapshot
    assert (mirosot_sim.Step, mirosot_sim.MatchOverError) == (Step, MatchOverError)  # public
    with pytest.raises(MatchOverError, match="over"):
        match.step()
    result = match.result()
    assert result.metrics["ticks"] == 30 and result.sim_time_s == pytest.approx(0.5)
    assert result.error is None


def test_reset_gives_the_digest_of_a_fresh_match() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "defend.yaml")
    fresh = Match(scenario, seed=2, duration_s=1.0).run().digest
    match = Match(scenario, seed=1, duration_s=1.0)
    first = match.run().digest
    assert first != fresh
    start = match.reset(2)
    assert start.t_s == 0.0 and not start.done and match.seed == 2
    assert match.run().digest == fresh
    match.reset()  # the same seed again
    assert match.run().digest == fresh
    match.reset(1)
    assert match.run().digest == first


def test_run_is_step_played_to_the_end() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "defend.yaml")
    ran = Match(scenario, seed=3, duration_s=1.0).run()
    stepped = Match(scenario, seed=3, duration_s=1.0)
    events = list(stepped.events)  # the set-up's (none here: placed by hand)
    while not stepped.done:
        events += stepped.step().events
    assert stepped.result().digest == ran.digest
    assert [e.to_dict() for e in events] == ran.events


def test_the_view_is_what_the_strategy_decides_from() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "kickoff_3v3.yaml")
    match = Match(scenario, seed=4, duration_s=1.0)
    seen: list[TeamView] = []
    away = match.strategies["away"]

    class Spy:
        def decide(self, view: TeamView) -> Any:
            seen.append(view)
            return away.decide(view)

    match.strategies["away"] = Spy()
    for _ in range(20):
        expected = match.view("away")
        step = match.step()
        got = seen[-1]
        assert got.own == expected.own and got.opponents == expected.opponents
        assert got.ball == expected.ball and got.t_s == expected.t_s
        assert got.t_s == pytest.approx(step.snapshot.t_s - 1 / 60)  # the last snapshot's
        assert got.restart == expected.restart and got.team == "away"
    assert step.estimate is match.estimate and step.estimate.t_s == step.snapshot.t_s
    # the away frame is the estimate's own mirror, to the bit
    mirror = match.estimate.for_team("away")
    rows = [
        (rid, *p, *v)
        for rid, p, v in zip(
            mirror.robot_ids,
            mirror.robot_pose.tolist(),
            mirror.robot_velocity.tolist(),
            strict=True,
        )
    ]
    seen_away = match.view("away")
    assert [tuple(r) for r in seen_away.opponents + seen_away.own] == rows
    assert seen_away.ball_position.tolist() == mirror.ball_position.tolist()


def test_script_commands_override_an_external_team() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "paper_test_problem.yaml")
    scripted = Match(scenario).run().digest  # home: the "scripted" team, the script's plan
    match = Match(scenario, external_teams=("home",))
    while not match.done:
        match.step({"home1": WheelSpeeds(-0.5, 0.5)})  # overridden by the script's plan
    assert match.result().digest == scripted


def test_bad_commands_and_teams_are_refused() -> None:
    match = Match(LANES, seed=1, external_teams=("home",))
    with pytest.raises(ValueError, match=r"away1.*external team.*home1"):
        match.step({"away1": Hold()})  # the away team plays its strategy
    with pytest.raises(ValueError, match="home2"):
        match.step({"home2": Hold()})  # not on the field
    with pytest.raises(TypeError, match=r"not tuple"):
        match.step({"home1": (0.3, 0.3)})  # type: ignore[dict-item]  # a mistake on purpose
    assert match.result().metrics["ticks"] == 0  # nothing was played
    with pytest.raises(ValueError, match="external teams"):
        Match(LANES, external_teams=("visitors",))


def test_a_strategy_error_ends_a_stepped_match() -> None:
    match = Match(LANES, seed=1, external_teams=("home",))

    class Boom:
        def decide(self, view: TeamView) -> Any:
            raise RuntimeError("kaput")

    match.strategies["away"] = Boom()
    with pytest.raises(StrategyError, match="kaput"):
        match.step()
    assert match.done and "kaput" in (match.result().error or "")
    with pytest.raises(MatchOverError):
        match.step()


def _run_example() -> dict[str, Any]:
    code = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)[0]
    namespace: dict[str, Any] = {"print": lambda *args: None}
    exec(compile(code, str(DOC), "exec"), namespace)
    return namespace


def test_the_documented_example_scores_and_is_deterministic() -> None:
    first = _run_example()
    result, goals = first["result"], first["goals"]
    assert result.score == {"home": 1, "away": 0}  # measured: the goal at 1.38 s
    assert [g.team for g in goals] == ["home"] and 1.0 < goals[0].t_s < 2.0
    assert result.sim_time_s == pytest.approx(3.0) and result.error is None
    assert _run_example()["result"].digest == result.digest
