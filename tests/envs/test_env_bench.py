"""``mirosot-sim bench env`` runs and reports its figures (speed itself is not a test)."""

from __future__ import annotations

import json

import pytest

from mirosot_sim.bench import env as bench_env


def test_bench_env_reports_steps_overhead_and_the_psim_floors(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert bench_env.main(["--seconds", "0.25", "--runs", "1", "--psim-steps-per-s", "100"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "env" and out["psim_steps_per_s"] == 100.0
    for opponent, floor in (("idle", 1.5), ("default", 1.0)):
        figures = out[opponent]
        assert figures["steps_per_s"] > 0 and figures["bare_tick_steps_per_s"] > 0
        assert figures["vs_psim"] == pytest.approx(figures["steps_per_s"] / 100.0, abs=1e-3)
        assert figures["floor_vs_psim"] == floor
        assert figures["meets_floor"] == (figures["vs_psim"] >= floor)
        overhead = figures["bare_tick_steps_per_s"] / figures["steps_per_s_actions_drawn_ahead"] - 1
        assert figures["overhead"] == pytest.approx(overhead, abs=1e-3)


def test_bench_env_is_listed_by_the_cli() -> None:
    from mirosot_sim.cli.bench import available

    assert "env" in available()


def test_bench_env_stages_add_up_to_the_step_and_measure_the_floor_left(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["--seconds", "0.5", "--runs", "1", "--psim-steps-per-s", "1000", "--stages"]
    assert bench_env.main(args) == 0
    out = json.loads(capsys.readouterr().out)
    for opponent, floor in (("idle", 1.5), ("default", 1.0)):
        figures = out[opponent]
        stages = figures["stages_us_per_step"]
        timed = set(bench_env.WORLD_STAGES) | {"decision", "pilots", "drive", "observers"}
        assert timed <= set(stages) and all(stages[name] > 0.0 for name in timed)
        assert stages["env"] > 0.0
        world = sum(stages[name] for name in bench_env.WORLD_STAGES)
        assert stages["world"] == pytest.approx(world, abs=0.1)
        parts = sum(v for k, v in stages.items() if k not in ("world", "total"))
        assert parts == pytest.approx(stages["total"], rel=1e-3, abs=0.3)
        assert figures["floor_us_per_step"] == pytest.approx(1e6 / (floor * 1000.0), abs=0.1)
        left = figures["floor_us_per_step"] - stages["world"]
        assert figures["floor_left_after_world_us"] == pytest.approx(left, abs=0.1)


def test_bench_env_without_stages_has_no_breakdown(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench_env.main(["--seconds", "0.1", "--runs", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "stages_us_per_step" not in out["idle"] and "floor_us_per_step" not in out["idle"]


def test_bench_env_bare_ticks_are_the_env_runs_ticks() -> None:
    """The overhead compares like with like: the bare run, and the env run with its actions
    drawn ahead or in the loop, play the same episodes tick for tick (a goal and its reset
    included: with seed 7 a goal ends the first episode at 2.717 s)."""
    runs = []
    for run in ("ahead", "sampled", "bare"):
        env, actions = bench_env.prepared("default", 3.0, 7)
        match = env.session.match
        assert match is not None
        first_seed = match.seed
        if run == "bare":
            bench_env.run_bare(env, actions)
        else:
            bench_env.run_env(env, actions, 7 if run == "sampled" else None)
        assert match.seed != first_seed  # the goal's reset: the env's next episode
        runs.append((match.result().digest, match.seed, round(match.world.time_s, 6)))
    assert runs[0] == runs[1] == runs[2]
    assert runs[0][2] == pytest.approx(3.0 - 2.717, abs=1e-3)


def test_bench_env_vector_reports_each_batch_size_floors_and_stages(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["--seconds", "0.1", "--runs", "1", "--psim-steps-per-s", "100", "--stages"]
    assert bench_env.main([*args, "--vector", "1", "--vector", "2"]) == 0
    vector = json.loads(capsys.readouterr().out)["vector"]
    assert vector["sizes"] == [1, 2] and vector["pymunk"]["ceiling_steps_per_s"] > 0
    for opponent in ("idle", "default"):
        figures = vector[opponent]
        single = figures["single_env_steps_per_s"]
        one, two = figures["1"], figures["2"]
        assert one["meets_single_env_floor"] == (one["steps_per_s"] >= single)
        assert two["vs_psim"] == pytest.approx(two["steps_per_s"] / 100.0, abs=1e-3)
        stages = two["stages_us_per_env_step"]
        assert {"physics", "estimator", "decision", "env"} <= set(stages)
        assert all(stages[k] > 0.0 for k in ("physics", "env"))
        parts = sum(v for k, v in stages.items() if k != "total")
        assert parts == pytest.approx(stages["total"], rel=1e-3, abs=0.1)
    with pytest.raises(SystemExit):
        bench_env.main(["--vector", "0"])
