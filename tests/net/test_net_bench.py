"""``mirosot-sim bench serve``: both figures in one JSON object (tiny runs; loopback only)."""

from __future__ import annotations

import json

import pytest

from mirosot_sim.bench.serve import main


def test_bench_serve_reports_lockstep_speed_and_publication_jitter(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["--lockstep-s", "0.5", "--real-time-s", "0.5"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "serve" and isinstance(out["meets_floor"], bool)
    lockstep = out["lockstep"]
    assert lockstep["gave_up"] is None and lockstep["sim_time_s"] == pytest.approx(0.5)
    assert lockstep["real_time_factor"] > 0.0
    split = lockstep["ms_per_round_split"]
    parts = split["server_tick"] + split["server_network"] + split["wait_for_client"]
    assert parts == pytest.approx(lockstep["ms_per_round"], rel=0.01, abs=0.01)
    assert split["server_tick"] > 0.0 and split["of_which_client_work"] > 0.0
    assert 0.0 < split["server_tick_cpu"] <= split["server_tick"] + 0.1
    real_time = out["real_time"]
    assert real_time["frames"] == 30  # 0.5 s at 60 Hz
    assert 0.0 <= real_time["within_2ms_share"] <= 1.0
    assert out["floor_lockstep_real_time_factor"] == 20.0
    assert out["floor_within_2ms_share"] == 0.95
