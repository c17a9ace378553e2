"""What the strategies work out per match stays with the match: two matches of different
configs stepped by turns keep their own (no process-wide cache that the other evicts), and
play as each does alone."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.strike import model
from mirosot_sim.testing import config_with

KICKOFF = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"
TICKS = 90


def _pair() -> tuple[Match, Match]:
    scenario = load_scenario(KICKOFF)
    heavier = dataclasses.replace(scenario, config=config_with("ball: {mass_kg: 0.05}"))
    return Match(scenario, seed=1, duration_s=2.0), Match(heavier, seed=2, duration_s=2.0)


def test_two_matches_by_turns_work_out_their_hit_constants_once_each(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    built: list[int] = []
    make = model.hit_constants

    def counted(config):  # type: ignore[no-untyped-def]
        built.append(id(config))
        return make(config)

    monkeypatch.setattr(model, "hit_constants", counted)
    alone = [m.run().digest for m in _pair()]
    assert len(built) == 2  # once per match, played one after the other
    built.clear()
    first, second = _pair()
    for _ in range(TICKS):
        first.step()
        second.step()
    assert len(built) == 2  # by turns too: neither evicts the other's
    while not first.done:
        first.step()
    while not second.done:
        second.step()
    assert [first.result().digest, second.result().digest] == alone
    assert len(built) == 2
