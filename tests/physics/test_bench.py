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


def test_bench_physics_batch_prints_figures_per_batch_size(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["--batch", "1", "3", "--seconds", "0.2", "--repeat", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "physics_batch"
    assert [r["batch"] for r in out["batches"]] == [1, 3]
    for r in out["batches"]:
        assert r["world_substeps_per_s"] > 0.0
        assert r["us_per_world_substep"] == pytest.approx(
            r["step_us"] + r["snapshot_us"] + r["set_points_us"], rel=0.01
        )
        assert 0.0 < r["ceiling_fraction"] < 1.5
        assert r["pymunk_step_us"] > 0.0


def test_bench_physics_batch_rejects_a_batch_of_none() -> None:
    with pytest.raises(SystemExit):
        main(["--batch", "0"])
