"""The statistics of the regression check: SciPy's ``stats`` for the tests, power from the
noncentral t.

Tests, each one-sided ("worse" against "the same"; a p-value is the probability of a change at
least this bad if nothing had changed, so small means beyond the noise):

- :func:`paired_less`: paired t-test that the per-seed differences (current minus baseline) are
  below 0 (as ``scipy.stats.ttest_rel``);
- :func:`welch_less`: Welch's unequal-variance t-test that the current mean is below the
  baseline's (as ``scipy.stats.ttest_ind`` with ``equal_var=False``), for unmatched runs;
- :func:`sign_less`: the exact sign test on paired pass-fail outcomes (McNemar's exact test: the
  seeds that got worse among those that changed, binomial with p = 1/2);
- :func:`fisher_less`: one-sided Fisher exact test that a pass rate went down, for unmatched runs;
- :func:`mann_whitney_less`: the Mann-Whitney U test that counts went down, for unmatched runs
  (the paired count test, Wilcoxon's signed-rank, is :mod:`.signed_rank`).

Power (one-sided tests at ``alpha``; the spread is the run's own estimate):

- :func:`t_power`: the probability that a t-test with standard error ``se`` and ``df`` degrees
  of freedom finds a drop of ``effect`` (noncentral t, noncentrality ``effect / se``);
- :func:`min_detectable_drop`: the smallest drop found with probability ``power`` (default 0.8);
- :func:`seeds_needed`: the fewest seeds (pairs) at which a paired test finds a drop of
  ``effect`` with that probability;
- :func:`min_detectable_rate_drop`: the same for a pass rate, by the normal approximation of
  the arcsine-transformed proportions (Cohen's h); unpaired, so conservative for paired runs.

Also :func:`mean_std` and :func:`wilson_interval` (pure Python: the summary needs no SciPy).
SciPy is the ``batch`` extra (``pip install 'mirosot-sim[batch]'``) and is imported on first use.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType

from mirosot_sim.errors import InputError

#: Probability of finding a change that is there (the power the figures are given for).
DEFAULT_POWER = 0.8
#: Seeds beyond which :func:`seeds_needed` stops looking (and answers None).
MAX_SEEDS = 100_000

_stats_module: ModuleType | None = None


def scipy_stats() -> ModuleType:
    """``scipy.stats``, imported on first use; a one-line install hint when it is missing."""
    global _stats_module
    if _stats_module is None:
        try:
            from scipy import stats
        except ModuleNotFoundError:
            raise InputError(
                "the regression check needs SciPy: pip install 'mirosot-sim[batch]'",
                source="<command line>",
                key="--baseline",
            ) from None
        _stats_module = stats
    return _stats_module


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (0 for fewer than two values; (0, 0) for none)."""
    n = len(values)
    if n == 0:
        return 0.0, 0.0
    m = math.fsum(values) / n
    if n < 2:
        return m, 0.0
    return m, math.sqrt(math.fsum((v - m) ** 2 for v in values) / (n - 1))


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of the proportion k/n (95 % for the default z); (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


# --- tests -------------------------------------------------------------------------------------
def fisher_less(k_base: int, n_base: int, k_cur: int, n_cur: int) -> float:
    """P(current passes <= k_cur | both runs' passes together, equal rates): one-sided Fisher.

    1.0 when either run has no trials (nothing to compare)."""
    if n_base == 0 or n_cur == 0:
        return 1.0
    table = [[k_cur, n_cur - k_cur], [k_base, n_base - k_base]]
    return float(scipy_stats().fisher_exact(table, alternative="less").pvalue)


def sign_less(worse: int, better: int) -> float:
    """Exact one-sided sign (McNemar) test: P(at least ``worse`` of the ``worse + better`` pairs
    that changed got worse | each change is as likely either way). 1.0 when none changed."""
    n = worse + better
    if n == 0:
        return 1.0
    return float(scipy_stats().binomtest(worse, n, 0.5, alternative="greater").pvalue)


def mann_whitney_less(base: Sequence[float], cur: Sequence[float]) -> float:
    """One-sided Mann-Whitney U test that ``cur`` tends below ``base`` (unpaired, for counts):
    ``scipy.stats.mannwhitneyu`` (exact without ties for small runs, else normal with the tie
    correction); 1.0 when every value is the same."""
    if len(set(base) | set(cur)) < 2:
        return 1.0
    res = scipy_stats().mannwhitneyu(cur, base, alternative="less", method="auto")
    return float(res.pvalue)


@dataclass(frozen=True, slots=True)
class TTest:
    """Current minus baseline (mean of the differences when paired), its standard error and
    degrees of freedom; ``p_less``: one-sided p-value of a drop this large with no change."""

    diff: float
    se: float
    df: float
    p_less: float
    paired: bool

    def upper_bound(self, alpha: float) -> float:
        """The one-sided (1 - alpha) upper confidence bound of the difference."""
        if self.se == 0.0:
            return self.diff
        return self.diff + float(scipy_stats().t.ppf(1.0 - alpha, self.df)) * self.se


#: The unpaired test's result; the name of the earlier module.
Welch = TTest


def _noise_free(diff: float, paired: bool) -> TTest:
    """Zero spread: any drop is certain (p = 0), none is impossible (p = 1)."""
    return TTest(diff, 0.0, math.inf, 0.0 if diff < 0 else 1.0, paired)


def welch_less(base: Sequence[float], cur: Sequence[float]) -> TTest | None:
    """One-sided Welch test that ``cur``'s mean is below ``base``'s; None below two values a side.

    Both spreads zero (a noise-free scenario): any drop is certain (p = 0), no drop p = 1."""
    n1, n2 = len(base), len(cur)
    if n1 < 2 or n2 < 2:
        return None
    m1, s1 = mean_std(base)
    m2, s2 = mean_std(cur)
    a, b = s1 * s1 / n1, s2 * s2 / n2
    diff = m2 - m1
    se = math.sqrt(a + b)
    if se == 0.0:
        return _noise_free(diff, False)
    df = (a + b) ** 2 / (a * a / (n1 - 1) + b * b / (n2 - 1))  # Welch-Satterthwaite
    # scipy.stats.ttest_ind(cur, base, equal_var=False, alternative="less") without its
    # precision warning on nearly equal values
    return TTest(diff, se, df, float(scipy_stats().t.cdf(diff / se, df)), False)


def paired_less(base: Sequence[float], cur: Sequence[float]) -> TTest | None:
    """One-sided paired t-test that ``cur - base`` (pair by pair) is below 0; None below two
    pairs. Differences without spread: any drop is certain, no drop is none."""
    if len(base) != len(cur):
        raise ValueError(f"paired samples differ in length: {len(base)} and {len(cur)}")
    n = len(base)
    if n < 2:
        return None
    d = [c - b for b, c in zip(base, cur, strict=True)]
    m, s = mean_std(d)
    if s == 0.0:
        return _noise_free(m, True)
    se = s / math.sqrt(n)
    # scipy.stats.ttest_rel(cur, base, alternative="less"), without its precision warning
    return TTest(m, se, float(n - 1), float(scipy_stats().t.cdf(m / se, n - 1)), True)


# --- power -------------------------------------------------------------------------------------
def t_power(effect: float, se: float, df: float, alpha: float) -> float:
    """Probability that a one-sided t-test at ``alpha`` (standard error ``se``, ``df`` degrees
    of freedom) finds a true drop of ``effect`` (> 0): P(T' > t_{1-alpha}), T' noncentral t
    with noncentrality effect / se."""
    if se == 0.0:
        return 1.0 if effect > 0 else 0.0
    st = scipy_stats()
    crit = float(st.t.ppf(1.0 - alpha, df))
    return float(st.nct.sf(crit, df, effect / se))


def min_detectable_drop(se: float, df: float, alpha: float, power: float = DEFAULT_POWER) -> float:
    """The smallest true drop a one-sided t-test at ``alpha`` finds with probability ``power``
    (0 when there is no noise)."""
    if se == 0.0:
        return 0.0
    st = scipy_stats()
    crit = float(st.t.ppf(1.0 - alpha, df))
    hi = (crit + float(st.norm.ppf(power)) + 2.0) * se
    while t_power(hi, se, df, alpha) < power:
        hi *= 2.0
    from scipy.optimize import brentq  # scipy_stats() above has told a missing SciPy

    return float(brentq(lambda e: t_power(e, se, df, alpha) - power, 0.0, hi, xtol=1e-9 * hi))


def paired_power(effect: float, sd_diff: float, n: int, alpha: float) -> float:
    """Power of the paired t-test with ``n`` pairs whose differences spread by ``sd_diff``."""
    return t_power(effect, sd_diff / math.sqrt(n), float(n - 1), alpha)


def seeds_needed(
    effect: float, sd_diff: float, alpha: float, power: float = DEFAULT_POWER
) -> int | None:
    """The fewest seeds (pairs, at least 2) at which a paired one-sided t-test at ``alpha`` finds
    a drop of ``effect`` with probability ``power``, the differences spreading by ``sd_diff``;
    None beyond :data:`MAX_SEEDS` or for no effect."""
    if effect <= 0.0:
        return None
    if sd_diff == 0.0:
        return 2

    def enough(n: int) -> bool:
        return paired_power(effect, sd_diff, n, alpha) >= power

    lo, hi = 1, 2  # not enough at lo (a single pair has no test), try hi
    while not enough(hi):
        lo, hi = hi, hi * 2
        if hi > MAX_SEEDS:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi


def min_detectable_rate_drop(
    p_base: float, n_base: int, n_cur: int, alpha: float, power: float = DEFAULT_POWER
) -> float | None:
    """The smallest drop below ``p_base`` of a pass rate measured on ``n_base`` and ``n_cur``
    checks that a one-sided test at ``alpha`` finds with probability ``power`` (arcsine
    approximation: h = (z_{1-alpha} + z_power) sqrt(1/n_base + 1/n_cur)); None when even a drop
    to 0 would not be found."""
    if n_base == 0 or n_cur == 0:
        return None
    st = scipy_stats()
    h = float(st.norm.ppf(1.0 - alpha) + st.norm.ppf(power)) * math.sqrt(1 / n_base + 1 / n_cur)
    phi = math.asin(math.sqrt(min(max(p_base, 0.0), 1.0))) - h / 2.0
    if phi <= 0.0:
        return None
    return p_base - math.sin(phi) ** 2
