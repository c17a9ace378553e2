"""The Wilcoxon signed-rank test on paired per-seed changes, and its power by simulation.

Goal differences and collision counts are counts with heavy tails: a team that got worse loses
some seeds by one goal and others by nine, and a t-test's standard error grows with the nine.
The signed-rank test ranks the per-seed changes by size and asks whether the negative ones
carry more than half the rank sum; a seed that changed by nine weighs as the largest rank, not
as nine goals. Zero changes are left out (Wilcoxon's ``zero_method="wilcox"``: a seed that did
not move says nothing about the direction) and tied sizes share their mean rank.

:func:`signed_rank_less` is the test (``scipy.stats.wilcoxon(..., alternative="less",
method="auto")``: the exact distribution when the sizes have no ties and there are at most 50
seeds; with ties or zeros the exact distribution of the mid-rank sums over every sign pattern up
to 13 seeds, the normal approximation with the tie correction above that).

Power has no closed form for it, so it is simulated: :func:`power` draws ``SIM_SAMPLES`` sets of
``n`` per-seed changes from the run's own spread (its changes less their Hodges-Lehmann centre,
the median of the pairwise means), shifts them down by the drop, and counts how often the same
test rejects at ``alpha``. The draws come from a generator seeded by ``SIM_SEED`` and ``n``, so
the figures are the same on every run, and the same draws serve every drop (the power grows with
the drop, and bisection finds where it reaches 80 %). :func:`min_detectable_drop` and
:func:`seeds_needed` answer the two questions a user asks. :func:`p_values` is the test on many
samples at once (NumPy across the rows: every sign pattern as a matrix product for up to 13
seeds, SciPy's vectorised exact and normal forms above); :func:`reference_p_values` calls SciPy
row by row, and a test pins the two equal. Units: whatever the changes are in (goals, counts).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mirosot_sim.batch.stats import DEFAULT_POWER, scipy_stats

#: Simulated samples per power figure.
SIM_SAMPLES = 400
#: Seed of the simulation (with the number of seeds): the figures are reproducible.
SIM_SEED = 25
#: Up to this many seeds the null distribution is enumerated (every sign pattern), as SciPy does.
ENUMERATED = 13
#: SciPy's exact distribution without ties is used up to this many seeds.
EXACT_NO_TIES = 50
#: Seeds beyond which :func:`seeds_needed` stops looking (and answers None).
MAX_SIM_SEEDS = 5000
_FloatArray = np.ndarray[Any, np.dtype[np.float64]]


@dataclass(frozen=True, slots=True)
class SignedRank:
    """The test on per-seed changes: their mean, their Hodges-Lehmann centre (``shift``), how
    many seeds moved each way, and the one-sided p-value of a drop."""

    n: int
    mean: float
    shift: float
    worse: int
    better: int
    p_less: float

    @property
    def same(self) -> int:
        return self.n - self.worse - self.better


def hodges_lehmann(d: Sequence[float] | _FloatArray) -> float:
    """The median of the Walsh averages (d_i + d_j) / 2, i <= j: the centre the signed-rank test
    estimates (0.0 for no values)."""
    x = np.asarray(d, dtype=float)
    if x.size == 0:
        return 0.0
    i, j = np.triu_indices(x.size)
    return float(np.median((x[i] + x[j]) / 2.0))


def signed_rank_less(changes: Sequence[float]) -> SignedRank | None:
    """One-sided signed-rank test that the per-seed ``changes`` lean below 0; None without any.
    No change at all: p = 1."""
    d = np.asarray(changes, dtype=float)
    if d.size == 0:
        return None
    worse, better = int(np.sum(d < 0)), int(np.sum(d > 0))
    p = 1.0 if worse + better == 0 else float(p_values(d[None, :])[0])
    return SignedRank(d.size, float(d.mean()), hodges_lehmann(d), worse, better, p)


def reference_p_values(rows: _FloatArray) -> _FloatArray:
    """The test's p-value for each row, by SciPy one row at a time (the plain reference of
    :func:`p_values`); 1.0 for a row without a nonzero value."""
    st = scipy_stats()
    out = np.ones(rows.shape[0])
    for k, row in enumerate(rows):
        if np.any(row != 0):
            res = st.wilcoxon(row, zero_method="wilcox", alternative="less", method="auto")
            out[k] = float(res.pvalue)
    return out


def _has_ties_or_zeros(rows: _FloatArray) -> np.ndarray[Any, np.dtype[np.bool_]]:
    a = np.sort(np.abs(rows), axis=1)
    found: np.ndarray[Any, np.dtype[np.bool_]] = np.any(a == 0, axis=1) | np.any(
        a[:, 1:] == a[:, :-1], axis=1
    )
    return found


def p_values(rows: _FloatArray) -> _FloatArray:
    """The test's p-value for each row of ``rows`` (samples x seeds) at once; equal to
    :func:`reference_p_values` (the same choice of method per row)."""
    st = scipy_stats()
    rows = np.asarray(rows, dtype=float)
    n_rows, n = rows.shape
    out = np.ones(n_rows)
    moved = np.any(rows != 0, axis=1)
    if n <= ENUMERATED:
        absolute = np.where(rows == 0, np.nan, np.abs(rows))
        ranks = np.nan_to_num(st.rankdata(absolute, axis=1, nan_policy="omit"), nan=0.0)
        observed = np.sum(np.where(rows > 0, ranks, 0.0), axis=1)
        patterns = ((np.arange(2**n)[:, None] >> np.arange(n)) & 1).astype(float)
        null = ranks @ patterns.T  # every sign pattern's sum of positive ranks
        p = np.mean(null <= observed[:, None] + 1e-9, axis=1)
        out[moved] = p[moved]
        return out
    tied = _has_ties_or_zeros(rows)
    exact = moved & ~tied if n <= EXACT_NO_TIES else np.zeros(n_rows, dtype=bool)
    normal = moved & ~exact
    if np.any(exact):
        res = st.wilcoxon(rows[exact], alternative="less", method="exact", axis=1)
        out[exact] = res.pvalue
    if np.any(normal):
        res = st.wilcoxon(
            rows[normal], zero_method="wilcox", alternative="less", method="asymptotic", axis=1
        )
        out[normal] = np.nan_to_num(res.pvalue, nan=1.0)
    return out


# --- power -------------------------------------------------------------------------------------
def spread_of(changes: Sequence[float]) -> _FloatArray:
    """The per-seed changes less their Hodges-Lehmann centre: what a change to come would
    scatter like, with no drop."""
    d: _FloatArray = np.asarray(changes, dtype=float)
    centred: _FloatArray = d - hodges_lehmann(d)
    return centred


def seed_to_seed_spread(base: Sequence[float], cur: Sequence[float]) -> _FloatArray:
    """Differences of two different seeds' numbers (every ordered pair of the pooled values):
    the spread of a per-seed change when the seed explained nothing (an upper bound)."""
    v = np.asarray([*base, *cur], dtype=float)
    i, j = np.nonzero(~np.eye(v.size, dtype=bool))
    return v[i] - v[j] if v.size > 1 else np.zeros(1)


def _draws(spread: _FloatArray, n: int) -> _FloatArray:
    rng = np.random.default_rng([SIM_SEED, n])
    return spread[rng.integers(0, spread.size, size=(SIM_SAMPLES, n))]


def fewest_seeds(alpha: float) -> int:
    """The fewest seeds at which the test can reject at all (every seed worse: p = 2^-n)."""
    return max(1, math.ceil(math.log2(1.0 / alpha) - 1e-12))


def power(spread: _FloatArray, n: int, drop: float, alpha: float) -> float:
    """Probability that the test on ``n`` seeds rejects at ``alpha`` when the changes scatter as
    ``spread`` around a true drop of ``drop`` (simulated, seeded)."""
    if n < fewest_seeds(alpha):
        return 0.0
    return float(np.mean(p_values(_draws(spread, n) - drop) < alpha))


def min_detectable_drop(
    spread: _FloatArray, n: int, alpha: float, target: float = DEFAULT_POWER
) -> float | None:
    """The smallest drop the test on ``n`` seeds finds with probability ``target``; 0 when the
    changes do not scatter at all, None when no drop can be found with so few seeds."""
    if n < fewest_seeds(alpha):
        return None
    if not np.any(spread != 0):
        return 0.0
    draws = _draws(spread, n)

    def enough(drop: float) -> bool:
        return float(np.mean(p_values(draws - drop) < alpha)) >= target

    hi = float(np.max(np.abs(spread)))
    for _ in range(40):
        if enough(hi):
            break
        hi *= 2.0
    else:
        return None
    lo = 0.0
    for _ in range(14):
        mid = (lo + hi) / 2.0
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi


def seeds_needed(
    spread: _FloatArray, effect: float, alpha: float, target: float = DEFAULT_POWER
) -> int | None:
    """The fewest seeds at which the test finds a drop of ``effect`` with probability
    ``target``; None beyond :data:`MAX_SIM_SEEDS` or for no effect."""
    if effect <= 0.0:
        return None

    def enough(n: int) -> bool:
        return power(spread, n, effect, alpha) >= target

    lo = fewest_seeds(alpha) - 1
    hi = lo + 1
    while not enough(hi):
        lo, hi = hi, hi * 2
        if hi > MAX_SIM_SEEDS:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi
