"""A default-vs-default match plays to the end with consistent score, restarts and physics.

The full 10-minute match is marked slow (the benchmark plays it too); CI plays 90 s of it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mirosot_sim.match.loop import Match, MatchResult
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.physics.snapshot import Snapshot

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"


class Watch:
    """Observer: the smallest distance of any robot centre or the ball to the walls, NaNs."""

    def __init__(self) -> None:
        self.min_robot_m = np.inf
        self.min_ball_m = np.inf
        self.finite = True

    def on_start(self, match: Match) -> None:
        pass

    def on_tick(self, match: Match, snap: Snapshot) -> None:
        d = match.field.signed_distance(snap.robot_pose[:, :2])
        self.min_robot_m = min(self.min_robot_m, float(d.min()))
        self.min_ball_m = min(
            self.min_ball_m, float(match.field.signed_distance(snap.ball_position[None])[0])
        )
        for a in (snap.robot_pose, snap.robot_velocity, snap.ball_position, snap.ball_velocity):
            self.finite = self.finite and bool(np.isfinite(a).all())

    def on_end(self, match: Match, result: MatchResult) -> None:
        pass


def play(duration_s: float | None, seed: int = 1) -> tuple[MatchResult, Watch]:
    watch = Watch()
    result = Match(
        load_scenario(SCENARIO), seed=seed, duration_s=duration_s, observers=[watch]
    ).run()
    return result, watch


def check(result: MatchResult, watch: Watch, duration_s: float) -> None:
    assert result.error is None
    assert result.sim_time_s == pytest.approx(duration_s, abs=1e-6)
    goals = [e for e in result.events if e["kind"] == "goal"]
    assert len(goals) == result.score["home"] + result.score["away"]
    for team in ("home", "away"):
        assert sum(1 for g in goals if g["team"] == team) == result.score[team]
    kinds = [e["kind"] for e in result.events]
    assert kinds[0] == "kickoff"
    for i, kind in enumerate(kinds):
        if kind == "goal":  # the conceding team kicks off right after every goal
            assert kinds[i + 1] == "kickoff"
            conceding = "away" if result.events[i]["team"] == "home" else "home"
            assert result.events[i + 1]["team"] == conceding
    half = 0.075 / 2
    assert watch.min_robot_m > half - 0.004  # every robot stays inside the walls
    # the ball may overlap a wall by one physics step of its travel, 8.3 mm for a 2 m/s shot
    # (tests/physics/test_contacts.py: BALL_WALL_OVERLAP_M, measured up to 8.4 mm)
    assert watch.min_ball_m > 0.0427 / 2 - 0.009
    assert watch.finite


def test_ninety_seconds_of_a_default_match() -> None:
    result, watch = play(90.0)
    check(result, watch, 90.0)
    assert result.metrics["planner_calls"] > 100


@pytest.mark.slow
def test_full_default_match() -> None:
    result, watch = play(None)
    check(result, watch, 600.0)
    kinds = [e["kind"] for e in result.events]
    assert kinds.count("half_time") == 1
    assert kinds[-1] == "full_time"
