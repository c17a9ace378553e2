"""``mirosot-sim bench match``: one JSON object; ``--stages`` adds where each tick's time went."""

from __future__ import annotations

import json

import pytest

from mirosot_sim.bench.match import main

STAGES = {"camera", "estimator", "decision", "pilots", "drive", "physics", "snapshot", "referee"}


def test_bench_match_times_each_stage_of_the_tick(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--duration", "2", "--stages"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "match" and out["sim_time_s"] == pytest.approx(2.0)
    assert out["metrics"]["ticks"] == 120
    assert out["real_time_factor"] > 1.0 and isinstance(out["meets_floor"], bool)
    stages = out["stages_us_per_tick"]
    assert STAGES | {"observers", "other", "total"} <= set(stages)
    assert all(stages[name] > 0.0 for name in STAGES)
    parts = sum(v for k, v in stages.items() if k != "total")
    assert parts == pytest.approx(stages["total"], rel=1e-3, abs=0.2)


def test_bench_match_without_stages_has_no_breakdown(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--duration", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "stages_us_per_tick" not in out and out["metrics"]["ticks"] == 60


def test_bench_match_plays_strikers_in_the_same_run(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--duration", "1", "--strikers"]) == 0
    out = json.loads(capsys.readouterr().out)["strikers"]
    assert out["real_time_factor"] > 0.0 and out["floor_ratio"] == 0.8
    assert isinstance(out["meets_floor"], bool) and set(out["score"]) == {"home", "away"}


def test_bench_match_plays_the_leagues_in_one_run(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--duration", "0.5", "--leagues"]) == 0
    out = json.loads(capsys.readouterr().out)
    runs = out["leagues"]
    assert [runs[k]["robots_per_team"] for k in ("small", "middle", "large")] == [3, 5, 11]
    assert runs["middle"]["field_m"] == [2.2, 1.8] and runs["large"]["field_m"] == [4.0, 2.8]
    for name in ("middle", "large"):
        run = runs[name]
        ratio = run["real_time_factor"] / runs["small"]["real_time_factor"]
        assert run["ratio_to_small"] == pytest.approx(ratio, abs=1e-3)
        assert run["meets_floor"] == (run["ratio_to_small"] >= run["floor_ratio"])
        assert run["us_per_robot_tick"] > 0.0


def test_bench_match_takes_a_league_and_a_team_size(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--duration", "0.5", "--league", "middle", "--robots-per-team", "2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["league"], out["robots_per_team"]) == ("middle", 2)
    for bad in (["--robots-per-team", "12"], ["--field", "2x"], ["--league", "large"]):
        with pytest.raises(SystemExit):
            main(["--duration", "0.5", *bad])
