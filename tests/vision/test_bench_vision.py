"""``bench vision`` runs and prints its figures for each batch size (no timing asserted)."""

from __future__ import annotations

import json

import pytest

from mirosot_sim.bench.vision import main


def test_bench_vision_prints_each_size(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--sizes", "1,3", "--ticks", "5", "--repeat", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["batch"]) == {"1", "3"}
    for figures in out["batch"].values():
        assert figures["camera_us_per_slot_tick"] > 0.0
        assert figures["estimator_us_per_slot_tick"] > 0.0
    assert out["single"]["estimator_us_per_tick"] > 0.0


def test_bench_vision_refuses_bad_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["--sizes", "1,x"])
    assert exit_.value.code == 2
    assert "--sizes" in capsys.readouterr().err
