"""The sequential test of ``compare --sprt D0,D1``: a GSPRT on the pairs' goal differences.

Each pair (one seed played twice, the teams swapped between home and away; in a gauntlet, new
and old each against one opponent) gives ``x``: the new team's goal difference per match less
the old team's (head to head: the new team's mean goal difference over the pair's two
matches). The hypotheses are about its mean: ``D0`` against ``D1`` goals per match (``0,-0.5``:
no change against half a goal worse).

The pairs' ``x`` are modelled as normal with an unknown variance (a generalised SPRT, as fishtest
and OpenBench run on their pentanomial scores; here on goals, the unit D0 and D1 are in): each
hypothesis takes the variance that fits it best, the mean square of the pairs about its own
mean, so after ``n`` pairs the log-likelihood ratio is::

    LLR = n / 2 * ln(var0 / var1),    vark = max(mean of (x - Dk)^2, (D1 - D0)^2 / 4)

A hypothesis far from the pairs' mean gets a large variance, and the LLR grows by about
``(D1 - D0) (2 mean - D0 - D1) / (2 var)`` a pair, the test on a known variance. The floor keeps
a run of identical pairs (two identical teams mirror each other: every ``x`` is 0) from dividing
by zero. Wald's bounds from the error rates asked for::

    lower = ln(beta / (1 - alpha))      (accept D0),
    upper = ln((1 - beta) / alpha)      (accept D1);

with ``alpha = beta = 0.05`` they are -2.944 and +2.944. No decision is taken before
``MIN_PAIRS`` pairs (the spread of fewer says too little).

Worked example: ``D0 = 0``, ``D1 = -0.5``, ``--alpha 0.05 --beta 0.05``; after 16 pairs whose ``x``
average -1.0 with a mean square about that of 1.0, ``var0 = 1.0 + 1.0^2 = 2.0`` and ``var1 =
1.0 + 0.5^2 = 1.25``, so LLR = 8 ln 1.6 = 3.76: above 2.944, D1 is accepted, the new team is
worse by half a goal or more.

:class:`Sprt` does this pair by pair; :func:`simulate` runs many tests on simulated pairs at once
(NumPy), for the error rates (``tests/batch/test_sprt.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Pairs played before the test may decide.
MIN_PAIRS = 8
H0, H1, UNDECIDED = "H0", "H1", "undecided"


def bounds(alpha: float, beta: float) -> tuple[float, float]:
    """Wald's (lower, upper) bounds of the LLR for false-positive rate ``alpha`` (accepting D1
    when D0 holds) and false-negative rate ``beta``."""
    return math.log(beta / (1.0 - alpha)), math.log((1.0 - beta) / alpha)


def variance_floor(d0: float, d1: float) -> float:
    """The least variance either hypothesis is given, goals^2 per match."""
    return (d1 - d0) ** 2 / 4.0


def llr(n: int, total: float, total_sq: float, d0: float, d1: float) -> float:
    """The LLR after ``n`` pairs whose ``x`` sum to ``total`` (squares to ``total_sq``)."""
    if n == 0:
        return 0.0
    floor = variance_floor(d0, d1)
    var0 = max((total_sq - 2.0 * d0 * total) / n + d0 * d0, floor)
    var1 = max((total_sq - 2.0 * d1 * total) / n + d1 * d1, floor)
    return n / 2.0 * math.log(var0 / var1)


@dataclass
class Sprt:
    """The test, fed pair by pair in seed order; ``decision`` is H0, H1 or undecided, ``at`` the
    number of pairs it was taken at, ``history`` the LLR after each pair."""

    d0: float
    d1: float
    alpha: float = 0.05
    beta: float = 0.05
    n: int = 0
    total: float = 0.0
    total_sq: float = 0.0
    decision: str = UNDECIDED
    at: int | None = None
    history: list[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.d0 == self.d1:
            raise ValueError("D0 and D1 must differ")
        self.lower, self.upper = bounds(self.alpha, self.beta)

    @property
    def llr(self) -> float:
        return self.history[-1] if self.history else 0.0

    def add(self, x: float) -> str:
        """One more pair; the decision (unchanged once taken: later pairs are only recorded)."""
        if self.decision != UNDECIDED:
            return self.decision
        self.n += 1
        self.total += x
        self.total_sq += x * x
        value = llr(self.n, self.total, self.total_sq, self.d0, self.d1)
        self.history.append(value)
        if self.n >= MIN_PAIRS:
            if value >= self.upper:
                self.decision, self.at = H1, self.n
            elif value <= self.lower:
                self.decision, self.at = H0, self.n
        return self.decision


def simulate(
    x: np.ndarray[Any, np.dtype[np.float64]],
    d0: float,
    d1: float,
    alpha: float = 0.05,
    beta: float = 0.05,
) -> tuple[np.ndarray[Any, np.dtype[np.int64]], np.ndarray[Any, np.dtype[np.int64]]]:
    """Run one test per row of ``x`` (tests x pairs, the pairs in order) at once: per row the
    decision (1 for D1, 0 for D0, -1 undecided after the last pair) and the pairs played (the
    row's length when undecided). Equal to :class:`Sprt` fed the row pair by pair."""
    lower, upper = bounds(alpha, beta)
    rows, m = x.shape
    n = np.arange(1, m + 1, dtype=float)
    total = np.cumsum(x, axis=1)
    total_sq = np.cumsum(x * x, axis=1)
    floor = variance_floor(d0, d1)
    var0 = np.maximum((total_sq - 2.0 * d0 * total) / n + d0 * d0, floor)
    var1 = np.maximum((total_sq - 2.0 * d1 * total) / n + d1 * d1, floor)
    value = n / 2.0 * np.log(var0 / var1)
    ok = n >= MIN_PAIRS
    crossed = ok & ((value >= upper) | (value <= lower))
    any_crossed = crossed.any(axis=1)
    first = np.where(any_crossed, crossed.argmax(axis=1), m - 1)
    at_value = value[np.arange(rows), first]
    decision = np.where(any_crossed, (at_value >= upper).astype(np.int64), -1)
    return decision.astype(np.int64), (first + 1).astype(np.int64)
