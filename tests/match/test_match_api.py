"""The public methods other packages drive a match with: ``place``, ``hold`` / ``release``,
``add_event`` and stage observers."""

from __future__ import annotations

import math

import pytest

from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.loop import STAGES, Match
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.commands import PlanTo
from mirosot_sim.testing import situation

#: home1 behind the ball, the default team's striker; away1 far away.
PLAY = situation(
    {"home1": (-0.3, 0.0, 0.0), "away1": (0.6, 0.45, 180.0)},
    ball=(0.0, 0.0),
    away="idle",
    duration_s=3.0,
)


def test_place_puts_robots_at_rest_and_the_ball_and_forgets_the_plans() -> None:
    match = Match(PLAY, seed=1, external_teams=("home",))
    match.step({"home1": PlanTo(0.5, 0.3, 0.0, 0.0)})
    assert match.pilots["home1"].plan is not None
    match.place({"home1": (0.2, -0.3, math.pi / 2)}, (0.1, 0.2, 0.5, 0.0))
    snap = match.world.snapshot()
    row = list(snap.robot_ids).index("home1")
    assert snap.robot_pose[row].tolist() == pytest.approx([0.2, -0.3, math.pi / 2])
    assert snap.robot_velocity[row].tolist() == [0.0, 0.0, 0.0]
    assert snap.ball_position.tolist() == pytest.approx([0.1, 0.2])
    assert all(p.plan is None for p in match.pilots.values())


@pytest.mark.parametrize(
    ("robots", "ball"),
    [
        ({"home9": (0.0, 0.0, 0.0)}, None),
        ({"home1": (math.nan, 0.0, 0.0)}, None),
        ({}, (0.0, math.inf)),
        ({"home1": (0.0, 0.0)}, None),
    ],
)
def test_place_refuses_what_is_not_a_placement_and_moves_nothing(
    robots: dict[str, tuple[float, ...]], ball: tuple[float, ...] | None
) -> None:
    match = Match(PLAY, seed=1)
    before = match.world.snapshot()
    with pytest.raises(ValueError):
        match.place(robots, ball)
    after = match.world.snapshot()
    assert after.robot_pose.tolist() == before.robot_pose.tolist()
    assert after.ball_position.tolist() == before.ball_position.tolist()


def test_a_held_robot_stays_at_rest_until_released() -> None:
    match = Match(PLAY, seed=1)
    match.hold(["home1"])
    assert match.held == {"home1"}
    start = match.world.snapshot().robot_pose[0].tolist()
    for _ in range(30):
        match.step()
    assert match.world.snapshot().robot_pose[0].tolist() == pytest.approx(start, abs=1e-4)
    match.release()
    for _ in range(30):
        match.step()
    moved = match.world.snapshot().robot_pose[0].tolist()
    assert math.hypot(moved[0] - start[0], moved[1] - start[1]) > 0.02
    with pytest.raises(ValueError):
        match.hold(["nobody"])


def test_add_event_records_it() -> None:
    match = Match(PLAY, seed=1)
    event = Event(0.0, EventKind.REPLACEMENT, None, {"source": "test"})
    match.add_event(event)
    assert match.events[-1] is event
    assert [e["kind"] for e in match.run().events].count("replacement") == 1


class _Stages:
    def __init__(self) -> None:
        self.seen: list[str] = []

    def on_start(self, match: Match) -> None:
        pass

    def on_tick(self, match: Match, snapshot: Snapshot) -> None:
        self.seen.append("tick")

    def on_end(self, match: Match, result: object) -> None:
        pass

    def on_stage(self, match: Match, stage: str) -> None:
        self.seen.append(stage)


def test_a_stage_observer_is_told_of_each_stage_in_order_and_play_is_the_same() -> None:
    stages = _Stages()
    watched = Match(PLAY, seed=2, duration_s=0.5)
    watched.add_observer(stages)
    watched.add_observer(stages)  # once is enough
    digest = watched.run().digest
    ticks = watched.result().metrics["ticks"]
    one = [*STAGES[:-2], "observers", "tick", "end"]
    assert stages.seen == one * ticks
    assert digest == Match(PLAY, seed=2, duration_s=0.5).run().digest
