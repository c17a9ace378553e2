"""The regression oracle: the golden digests of mirosot_sim/match/golden.py, recorded per
platform, and the early trajectory that holds on every platform."""

from __future__ import annotations

import pytest

from mirosot_sim.match import golden


def test_the_golden_digests_of_this_platform() -> None:
    known = golden.recorded()["digests"].get(golden.platform_key())
    if known is None:
        pytest.skip(
            f"no digests recorded for {golden.platform_key()}: "
            "record them with `python tools/golden_digests.py --write` on a tree known good"
        )
    assert golden.digests() == known


def test_the_early_trajectory_within_its_tolerance() -> None:
    rows = golden.trajectory()
    recorded = golden.recorded()["trajectory"]
    assert len(rows) == len(recorded) == len(golden.TRAJECTORY[1])
    for got, want in zip(rows, recorded, strict=True):
        assert got == pytest.approx(want, abs=golden.TRAJECTORY_TOLERANCE_M)
