"""The sequential test of ``compare --sprt``: its LLR and bounds, the pair-by-pair test equal
to the vectorised one, and its error rates on thousands of simulated tests (no matches).

The simulated pairs are what a head-to-head pair gives: two matches' goal differences, each the
difference of two overdispersed goal counts (negative binomial, 1.5 goals a team a match on
average, dispersion 1.5: heavy-tailed like real scores), the new team's mean shifted by D.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from mirosot_sim.batch import sprt

#: Tests simulated per hypothesis and setting.
TESTS = 4000
#: Pairs each simulated test may play (fewer than 1 % are undecided at that many).
MAX_PAIRS = 600
#: How far above its nominal value a simulated error rate may be: the Wald bounds and the
#: estimated variance are approximations (skewed scores push the false negatives up most), and
#: the simulation's own spread is +-0.007 (two sd).
TOLERANCE = 0.03


def simulated_pairs(rng: np.random.Generator, shift: float, tests: int, pairs: int) -> Any:
    """``tests`` x ``pairs`` pair values x: the mean of two matches' goal differences."""
    mu, r = 1.5, 1.5

    def goals(mean: float) -> Any:
        return rng.negative_binomial(r, r / (r + mean), (tests, pairs, 2))

    return (goals(mu + shift / 2) - goals(mu - shift / 2)).mean(axis=2).astype(float)


def test_bounds_and_the_worked_example() -> None:
    lower, upper = sprt.bounds(0.05, 0.05)
    assert lower == pytest.approx(-math.log(19)) and upper == pytest.approx(math.log(19))
    # 16 pairs averaging -1.0, mean square about that 1.0: var0 = 2.0, var1 = 1.25
    assert sprt.llr(16, -16.0, 32.0, 0.0, -0.5) == pytest.approx(8 * math.log(1.6))
    test = sprt.Sprt(0.0, -0.5)
    for x in [-2.0, 0.0] * 8:
        test.add(x)
    assert test.decision == sprt.H1 and test.at is not None and test.at <= 16


def test_identical_teams_mirror_each_other_and_accept_no_change() -> None:
    test = sprt.Sprt(0.0, -0.5)
    for _ in range(sprt.MIN_PAIRS - 1):
        assert test.add(0.0) == sprt.UNDECIDED  # no decision before MIN_PAIRS
    assert test.add(0.0) == sprt.H0 and test.at == sprt.MIN_PAIRS
    assert test.add(-5.0) == sprt.H0 and test.n == sprt.MIN_PAIRS  # later pairs change nothing


def test_the_pair_by_pair_test_equals_the_vectorised_one() -> None:
    rng = np.random.default_rng(7)
    x = simulated_pairs(rng, -0.25, 60, 400)
    decision, pairs = sprt.simulate(x, 0.0, -0.5)
    for row, d, n in zip(x, decision, pairs, strict=True):
        test = sprt.Sprt(0.0, -0.5)
        for v in row:
            test.add(float(v))
        expected = {sprt.H1: 1, sprt.H0: 0, sprt.UNDECIDED: -1}[test.decision]
        assert (d, n) == (expected, test.at if test.at is not None else len(row))


@pytest.mark.parametrize(("d0", "d1", "seed"), [(0.0, -0.5, 1), (0.0, -1.0, 2), (0.0, 0.5, 3)])
def test_error_rates_hold_on_simulated_pairs(d0: float, d1: float, seed: int) -> None:
    """False positives (D1 accepted when D0 holds) and false negatives (D0 accepted when D1
    holds) within alpha and beta (0.05) plus TOLERANCE, and on average fewer pairs than a
    fixed number of pairs with the same error rates would need."""
    rng = np.random.default_rng(seed)
    alpha = beta = 0.05
    null, alternative = (simulated_pairs(rng, d, TESTS, MAX_PAIRS) for d in (d0, d1))
    fp_decision, fp_pairs = sprt.simulate(null, d0, d1, alpha, beta)
    fn_decision, fn_pairs = sprt.simulate(alternative, d0, d1, alpha, beta)
    false_positive = float(np.mean(fp_decision == 1))
    false_negative = float(np.mean(fn_decision == 0))
    assert false_positive <= alpha + TOLERANCE, false_positive
    assert false_negative <= beta + TOLERANCE, false_negative
    assert np.mean(fp_decision < 0) < 0.01 and np.mean(fn_decision < 0) < 0.01
    # a fixed design (one-sided z test) needs (z_0.95 + z_0.95)^2 var / (D1 - D0)^2 pairs
    fixed = (2 * 1.6449) ** 2 * float(null.var()) / (d1 - d0) ** 2
    assert fp_pairs.mean() < fixed and fn_pairs.mean() < fixed
    print(
        f"SPRT {d0:+g},{d1:+g}: false positive {false_positive:.4f}, false negative "
        f"{false_negative:.4f}, mean pairs {fp_pairs.mean():.1f} (D0 true), "
        f"{fn_pairs.mean():.1f} (D1 true); fixed design {fixed:.0f}"
    )
