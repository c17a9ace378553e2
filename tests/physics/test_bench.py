"""The physics benchmark prints one JSON object with its figures and the rates it ran at."""

from __future__ import annotations

import json

import pytest

from mirosot_sim.bench.physics import main


def test_bench_physics_prints_one_json_object(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--seconds", "0.5", "--repeat", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "physics"
    assert (out["robots"], out["physics_rate_hz"], out["camera_rate_hz"], out["substeps"]) == (
        6,
        240,
        60,
        4,
    )
    assert out["simulated_s"] == pytest.approx(0.5)
    assert out["steps"] == 120
    assert out["real_time_factor"] > 1.0 and out["us_per_step"] > 0.0
    assert out["robot_distance_m_mean"] > 0.1  # the robots really drove
    assert isinstance(out["meets_floor"], bool)


def test_bench_physics_through_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    from mirosot_sim.cli import main as cli

    code = cli(["bench", "physics", "--seconds", "0.2", "--repeat", "1", "--robots", "2"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["robots"] == 2 and out["steps"] == 48


def test_bench_physics_rejects_bad_arguments() -> None:
    with pytest.raises(SystemExit):
        main(["--robots", "23"])  # 11 a side at most
