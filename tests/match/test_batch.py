"""``MatchBatch``: each slot plays bit for bit as a single ``Match`` with its seed, whatever the
batch size, masks, resets, a failing strategy or ``Match.step`` on one slot; errors name the
slot."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.match.batch import MatchBatch
from mirosot_sim.match.loop import STAGES, Match, MatchOverError, StrategyError
from mirosot_sim.match.scenario import Scenario, load_scenario
from mirosot_sim.strategy.base import TeamView
from mirosot_sim.strategy.commands import Command, GoToPose, WheelSpeeds

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
KICKOFF = load_scenario(SCENARIOS / "kickoff_3v3.yaml")  # default teams, the referee's kick-off
PASS = load_scenario(SCENARIOS / "pass_and_shoot.yaml")  # placed, a script of hits
DURATION_S = 1.0
SEEDS = (3, 11, 0, 7, 42, 5, 19, 2)


def outcome(match: Match) -> dict[str, Any]:
    """Everything a match's result says but its wall times, and the last estimate's bits."""
    result = dataclasses.asdict(match.result())
    del result["wall_time_s"], result["metrics"]["mean_plan_time_ms"]
    est = match.estimate
    result["estimate"] = [
        a.tobytes()
        for a in (est.robot_pose, est.robot_velocity, est.ball_position, est.ball_velocity)
    ]
    return result


def single(scenario: Scenario, seed: int, **kwargs: Any) -> dict[str, Any]:
    match = Match(scenario, seed=seed, duration_s=DURATION_S, **kwargs)
    match.run()
    return outcome(match)


def play_out(batch: MatchBatch) -> None:
    """Step every slot not over until all are over."""
    while not all(batch.done):
        batch.step([None] * batch.size, [not d for d in batch.done])


@pytest.mark.parametrize(
    ("scenario", "size"), [(KICKOFF, 1), (KICKOFF, 3), (PASS, 3), (KICKOFF, 8), (PASS, 8)]
)
def test_each_slot_plays_as_a_single_match_with_its_seed(scenario: Scenario, size: int) -> None:
    seeds = SEEDS[:size]
    batch = MatchBatch(scenario, size, seeds=seeds, duration_s=DURATION_S)
    assert batch.size == size and [m.seed for m in batch.matches] == list(seeds)
    steps = batch.step([None] * size)
    assert all(s is not None and not s.done for s in steps)
    play_out(batch)
    got = [outcome(m) for m in batch.matches]
    assert got == [single(scenario, seed) for seed in seeds]
    assert len({g["digest"] for g in got}) == size  # the seeds do play differently


def test_an_inactive_slot_does_not_advance_at_all() -> None:
    batch = MatchBatch(KICKOFF, 3, seeds=SEEDS[:3], duration_s=DURATION_S)
    for _ in range(10):
        batch.step([None] * 3)
    paused = batch.matches[1]
    before = (paused.snapshot, paused.estimate, paused.stats.ticks, paused.result().digest)
    for _ in range(15):
        steps = batch.step([None] * 3, [True, False, True])
        assert steps[1] is None and steps[0] is not None and steps[2] is not None
    assert (paused.snapshot, paused.estimate, paused.stats.ticks) == before[:3]
    assert paused.result().digest == before[3]
    assert batch.matches[0].stats.ticks == 25 and paused.stats.ticks == 10
    batch.step([None] * 3, np.array([False, False, False]))  # nothing plays
    assert [m.stats.ticks for m in batch.matches] == [25, 10, 25]
    play_out(batch)  # a draw or a change while paused would show in the rest of its match
    assert [outcome(m) for m in batch.matches] == [single(KICKOFF, s) for s in SEEDS[:3]]


def test_a_slot_reset_mid_way_plays_as_a_new_match_with_its_new_seed() -> None:
    batch = MatchBatch(KICKOFF, 3, seeds=SEEDS[:3], duration_s=DURATION_S)
    for _ in range(20):
        batch.step([None] * 3)
    start = batch.reset(1, seed=99)
    fresh = Match(KICKOFF, seed=99, duration_s=DURATION_S)
    assert start.snapshot.robot_pose.tobytes() == fresh.snapshot.robot_pose.tobytes()
    assert start.estimate.robot_pose.tobytes() == fresh.estimate.robot_pose.tobytes()
    assert [e.kind for e in start.events] == [e.kind for e in fresh.events] == ["kickoff"]
    assert batch.matches[1].seed == 99 and batch.matches[1].stats.ticks == 0
    play_out(batch)
    want = [single(KICKOFF, s) for s in (SEEDS[0], 99, SEEDS[2])]
    assert [outcome(m) for m in batch.matches] == want


def test_a_failing_strategy_ends_its_slot_only(monkeypatch: pytest.MonkeyPatch) -> None:
    batch = MatchBatch(KICKOFF, 3, seeds=SEEDS[:3], duration_s=DURATION_S)
    for _ in range(5):
        batch.step([None] * 3)
    failing = batch.matches[1]

    def boom(view: TeamView) -> dict[str, Command]:
        raise RuntimeError("no plan")

    monkeypatch.setattr(failing.strategies["away"], "decide", boom)
    before = failing.snapshot
    steps = batch.step([None] * 3)
    assert steps[1] is not None and steps[1].done and steps[1].snapshot is before
    assert not steps[0].done and not steps[2].done  # type: ignore[union-attr]
    assert isinstance(failing.failure, StrategyError) and "no plan" in str(failing.failure)
    assert failing.result().error == str(failing.failure) and failing.stats.ticks == 5
    with pytest.raises(MatchOverError, match=r"^slot 1: the match is over"):
        batch.step([None] * 3)
    play_out(batch)
    assert outcome(batch.matches[0]) == single(KICKOFF, SEEDS[0])
    assert outcome(batch.matches[2]) == single(KICKOFF, SEEDS[2])


def test_a_bad_argument_names_its_slot_and_changes_no_slot() -> None:
    batch = MatchBatch(KICKOFF, 3, seeds=SEEDS[:3], external_teams=("home",))
    batch.step([None] * 3)
    bad: list[dict[str, Command] | None] = [
        {"home1": WheelSpeeds(0.1, 0.1)},
        None,
        {"home2": WheelSpeeds(float("nan"), 0.0)},
    ]
    with pytest.raises(ValueError, match=r"^slot 2: the command for home2 at tick 1: "):
        batch.step(bad)
    with pytest.raises(ValueError, match=r"^slot 0: 'away1' is not a robot of an external team"):
        batch.step([{"away1": WheelSpeeds(0.1, 0.1)}, None, None])
    with pytest.raises(TypeError, match=r"^slot 1: the command for home1 must be one of"):
        batch.step([None, {"home1": (0.1, 0.1)}, None])  # type: ignore[dict-item]
    with pytest.raises(TypeError, match=r"^slot 1: commands must be a mapping"):
        batch.step([None, [("home1", WheelSpeeds(0.1, 0.1))], None])  # type: ignore[list-item]
    assert [m.stats.ticks for m in batch.matches] == [1, 1, 1]
    assert batch.matches[0].teams["home"].orders == {}  # slot 0's good command was not given
    with pytest.raises(ValueError, match="commands: a batch of 3 needs 3 entries, got 2"):
        batch.step([None, None])
    with pytest.raises(TypeError, match="one mapping of robot ids to commands"):
        batch.step({"home1": WheelSpeeds(0.1, 0.1)})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="active: a batch of 3 needs 3 flags, got 1"):
        batch.step([None] * 3, [True])
    with pytest.raises(ValueError, match=r"^slot 2: seed must be a whole number >= 0"):
        batch.reset(2, seed=-1)
    with pytest.raises(IndexError, match=r"slot must be one of 0\.\.2, got 3"):
        batch.reset(3)
    with pytest.raises(TypeError, match=r"seeds\[1\] must be a whole number"):
        MatchBatch(KICKOFF, 2, seeds=[1, 2.5])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="a batch of 2 needs 2 seeds, got 1"):
        MatchBatch(KICKOFF, 2, seeds=[1])
    with pytest.raises(ValueError, match="size must be a whole number >= 1"):
        MatchBatch(KICKOFF, 0, seeds=[])


def test_external_commands_in_a_batch_act_as_in_single_matches() -> None:
    orders = [{"home1": GoToPose(0.3, 0.2, 0.0)}, {"home2": WheelSpeeds(0.2, -0.1)}, None]
    batch = MatchBatch(KICKOFF, 3, seeds=SEEDS[:3], external_teams=("home",), duration_s=0.5)
    singles = [Match(KICKOFF, seed=s, external_teams=("home",), duration_s=0.5) for s in SEEDS[:3]]
    batch.step(orders)
    for match, given in zip(singles, orders, strict=True):
        match.step(given)
    play_out(batch)
    for match in singles:
        match.run()
    assert [outcome(m) for m in batch.matches] == [outcome(m) for m in singles]


def test_match_step_on_one_slot_steps_that_slot_alone() -> None:
    batch = MatchBatch(PASS, 3, seeds=SEEDS[:3], duration_s=DURATION_S)
    batch.step([None] * 3)
    others = [(m.snapshot, m.estimate) for m in (batch.matches[0], batch.matches[2])]
    one = batch.matches[1]
    for _ in range(12):
        step = one.step()
    assert step.t_s == pytest.approx(13 / 60) and one.stats.ticks == 13
    assert [(m.snapshot, m.estimate) for m in (batch.matches[0], batch.matches[2])] == others
    assert one.tick() is one.snapshot  # the tick alone too
    play_out(batch)
    assert [outcome(m) for m in batch.matches] == [single(PASS, s) for s in SEEDS[:3]]


class StageLog:
    """A stage observer keeping the stages it is told of."""

    def __init__(self) -> None:
        self.stages: list[str] = []
        self.ticks = 0
        self.ended = False

    def on_start(self, match: Match) -> None:
        self.stages.clear()

    def on_tick(self, match: Match, snapshot: object) -> None:
        self.ticks += 1

    def on_end(self, match: Match, result: object) -> None:
        self.ended = True

    def on_stage(self, match: Match, stage: str) -> None:
        self.stages.append(stage)


def test_stage_hooks_once_per_batch_tick_and_stage_observers_per_slot() -> None:
    logs = [StageLog() for _ in range(3)]
    batch = MatchBatch(
        KICKOFF, 3, seeds=SEEDS[:3], duration_s=3 / 60, observers_of=lambda b: [logs[b]]
    )
    told: list[str] = []
    batch.add_stage_hook(told.append)
    batch.step([None] * 3)
    assert told == list(STAGES)
    batch.step([None] * 3, [True, False, True])
    assert told == list(STAGES) * 2
    assert [log.stages for log in logs] == [list(STAGES) * 2, list(STAGES), list(STAGES) * 2]
    play_out(batch)
    assert [log.ticks for log in logs] == [3, 3, 3] and all(log.ended for log in logs)
