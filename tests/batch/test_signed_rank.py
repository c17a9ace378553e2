"""The signed-rank test: the vectorised p-values equal SciPy's row by row, ties and zeros are
handled exactly for small runs, and the simulated power figures mean what they say."""

from __future__ import annotations

import numpy as np
import pytest

from mirosot_sim.batch import signed_rank as sr


@pytest.mark.parametrize("n", [3, 7, 10, 14, 30, 60])
def test_the_vectorised_p_values_equal_scipy_row_by_row(n: int) -> None:
    rng = np.random.default_rng(n)
    rows = rng.integers(-3, 4, size=(12, n)).astype(float)  # ties and zeros
    rows[::4] += rng.normal(0.0, 0.3, size=rows[::4].shape)  # and rows without them
    rows[1] = 0.0  # nothing moved
    np.testing.assert_allclose(sr.p_values(rows), sr.reference_p_values(rows), rtol=1e-12)


def test_ties_and_zeros_get_the_exact_conditional_p_value() -> None:
    # sizes 1 1 1 2 2 3 3 3 (one zero dropped): of the 256 sign patterns, 61 put at most the
    # observed rank sum on the positive side
    d = [1, 1, -1, 2, 2, -3, -3, -3, 0]
    got = sr.signed_rank_less(d)
    assert got is not None and (got.worse, got.better, got.same) == (4, 4, 1)
    assert got.p_less == pytest.approx(61 / 256)
    assert sr.signed_rank_less([0, 0, 0]).p_less == 1.0  # type: ignore[union-attr]
    assert sr.hodges_lehmann([1.0, 2.0, 9.0]) == pytest.approx(3.5)  # of 1 1.5 2 5 5.5 9


def test_the_detectable_drop_is_found_that_often_on_fresh_draws() -> None:
    """The drop the figures promise to see with 80 % power is seen at least about that often on
    samples drawn anew from the same spread (not the simulation's own draws), and a drop a
    tenth smaller is not (whole-goal changes make the power climb in steps)."""
    spread = sr.spread_of([-2, -1, 0, 0, 1, 1, 2, 3, -1, 0, 2, -3])
    n = 12
    drop = sr.min_detectable_drop(spread, n, 0.01)
    assert drop is not None and 0.5 < drop < 4.0
    rng = np.random.default_rng(99)
    fresh = spread[rng.integers(0, spread.size, size=(2000, n))]
    seen = float(np.mean(sr.p_values(fresh - drop) < 0.01))
    smaller = float(np.mean(sr.p_values(fresh - 0.9 * drop) < 0.01))
    assert seen >= 0.75 and smaller < 0.85, (seen, smaller)
    # and seeds_needed is the first count at which a smaller drop reaches 80 %
    need = sr.seeds_needed(spread, 0.5 * drop, 0.01)
    assert need is not None and need > n
    assert (
        sr.power(spread, need, 0.5 * drop, 0.01)
        >= 0.8
        > sr.power(spread, need - 1, 0.5 * drop, 0.01)
    )


def test_too_few_seeds_can_see_nothing() -> None:
    spread = sr.spread_of([-1, 1, 0, 2])
    assert sr.fewest_seeds(0.01) == 7  # 2^-7 < 0.01 <= 2^-6
    assert sr.min_detectable_drop(spread, 6, 0.01) is None
    assert sr.power(spread, 6, 100.0, 0.01) == 0.0
