"""Paired differences between two methods, as a reviewer asks for them: an estimate with its
interval, a test whose statistic also gives the direction, an equivalence test against a stated
margin, and the smallest difference the episodes could have detected.

- Success: the difference of two paired proportions with Newcombe's hybrid score interval
  (Newcombe 1998, method 10), McNemar's exact test (:func:`navbench.stats.paired.mcnemar`), and
  two one-sided tests (TOST, Schuirmann 1987) in their interval form: equivalent at level alpha
  when the (1 - 2 alpha) Newcombe interval lies inside the margin.
- Continuous per-episode values (SPL, path length, steps): the Hodges-Lehmann estimate (the
  median of the Walsh averages) with the interval that inverts the exact signed-rank test, and
  Wilcoxon's signed-rank test, whose signed rank sums give the direction; TOST by the signed-rank
  test of the differences shifted by the margin either way.

Formulas and references: ``docs/metrics.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as scipy_stats

from navbench.stats.intervals import CONFIDENCE, Estimate, wilson_bounds
from navbench.stats.paired import mcnemar

#: The power at which :func:`detectable_shift` states the smallest detectable difference.
POWER = 0.8


@dataclass(frozen=True)
class Difference:
    """A paired difference, A minus B, with its tests (p-values unadjusted)."""

    estimate: Estimate
    """The difference with its 95 % interval; ``n`` is the number of pairs behind it."""
    p: float | None
    """The two-sided test of no difference (``None``: nothing to test)."""
    direction: int
    """+1 when A is higher by the test's own statistic, -1 when lower, 0 when neither."""
    tost_p: float | None
    """The equivalence test's p-value against ``margin`` (``None``: no margin, or no pairs)."""
    margin: float | None
    detectable: float | None
    """The smallest difference these pairs could have called significant (see the functions)."""


def newcombe_interval(
    both: int, only_first: int, only_second: int, neither: int, confidence: float = CONFIDENCE
) -> tuple[float, float]:
    """Newcombe's interval (method 10) of p1 - p2, the paired difference of success rates.

    The marginal rates' Wilson intervals are combined with the correlation of the 2 x 2
    table (0 where a margin is empty), so the interval respects [-1, 1] and stays honest at
    rates near 0 or 1, where the Wald interval collapses.
    """
    n = both + only_first + only_second + neither
    if n == 0:
        raise ValueError("a paired difference needs at least one pair")
    p1, p2 = (both + only_first) / n, (both + only_second) / n
    l1, u1 = wilson_bounds(both + only_first, n, confidence)
    l2, u2 = wilson_bounds(both + only_second, n, confidence)
    margins = (
        (both + only_first)
        * (only_second + neither)
        * (both + only_second)
        * (only_first + neither)
    )
    phi = (both * neither - only_first * only_second) / math.sqrt(margins) if margins else 0.0
    theta = p1 - p2
    below = math.sqrt(max(0.0, (p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2))
    above = math.sqrt(max(0.0, (u1 - p1) ** 2 - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) ** 2))
    return max(-1.0, theta - below), min(1.0, theta + above)


def success_difference(
    first: Sequence[bool],
    second: Sequence[bool],
    margin: float,
    confidence: float = CONFIDENCE,
    family: int = 1,
) -> Difference:
    """Success of ``first`` minus ``second`` on the same episodes, in order."""
    if len(first) != len(second):
        raise ValueError(f"paired successes differ in length: {len(first)} and {len(second)}")
    pairs = list(zip(map(bool, first), map(bool, second)))
    n = len(pairs)
    if n == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, margin, None)
    both = sum(a and b for a, b in pairs)
    only_first = sum(a and not b for a, b in pairs)
    only_second = sum(b and not a for a, b in pairs)
    neither = n - both - only_first - only_second
    table = (both, only_first, only_second, neither)
    low, high = newcombe_interval(*table, confidence)
    return Difference(
        Estimate((only_first - only_second) / n, low, high, n),
        mcnemar(only_first, only_second),
        (only_first > only_second) - (only_first < only_second),
        tost_success(table, margin),
        margin,
        detectable_success(n, 1 - confidence, family),
    )


def tost_success(table: tuple[int, int, int, int], margin: float) -> float:
    """TOST's p-value for |p1 - p2| < ``margin``: the least alpha at which the (1 - 2 alpha)
    Newcombe interval lies inside (-margin, margin), found by bisection (the intervals nest);
    1 when no such alpha below 0.5 exists."""

    def inside(alpha: float) -> bool:
        low, high = newcombe_interval(*table, 1 - 2 * alpha)
        return -margin < low and high < margin

    if not inside(0.5 - 1e-12):
        return 1.0
    low, high = 0.0, 0.5 - 1e-12
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (low, middle) if inside(middle) else (middle, high)
    return high


def fewest_discordant(alpha: float, family: int = 1) -> int:
    """The fewest discordant episodes, all one way, whose exact McNemar p (2 x 0.5^k) is under
    ``alpha`` / ``family`` (Holm's first, strictest step)."""
    k = 1
    while 2 * 0.5**k >= alpha / family:
        k += 1
    return k


def detectable_success(n: int, alpha: float, family: int = 1) -> float | None:
    """The smallest success difference that ``n`` paired episodes could ever call significant
    at ``alpha`` / ``family``: :func:`fewest_discordant` over n (``None`` when n is fewer)."""
    if n == 0:
        return None
    k = fewest_discordant(alpha, family)
    return k / n if k <= n else None


def signed_rank_null(n: int) -> np.ndarray:
    """The exact null distribution of the signed-rank sum W+ of ``n`` untied differences:
    ``P[W+ = w]`` for w = 0 .. n(n+1)/2 (each rank's sign a fair coin)."""
    probabilities = np.zeros(n * (n + 1) // 2 + 1)
    probabilities[0] = 1.0
    for rank in range(1, n + 1):
        shifted = np.zeros_like(probabilities)
        shifted[rank:] = probabilities[:-rank]
        probabilities = (probabilities + shifted) / 2
    return probabilities


def hodges_lehmann(differences: Sequence[float], confidence: float = CONFIDENCE) -> Estimate:
    """The Hodges-Lehmann estimate of the median shift (the median of the n(n+1)/2 Walsh
    averages) with the interval that inverts the exact signed-rank test: from the k-th smallest
    to the k-th largest Walsh average, k the largest with P[W+ < k] <= (1 - confidence) / 2.
    Too few differences for that confidence give the estimate without an interval."""
    d = np.sort(np.asarray(differences, dtype=np.float64))
    n = d.size
    if n == 0:
        return Estimate(None, None, None, 0)
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2)
    point = float(np.median(walsh))
    below = np.cumsum(signed_rank_null(n))  # P[W+ <= w]
    k = int(np.searchsorted(below, (1 - confidence) / 2, side="right"))  # P[W+ <= k-1] <= a/2
    if k == 0:
        return Estimate(point, None, None, n)
    return Estimate(point, float(walsh[k - 1]), float(walsh[walsh.size - k]), n)


def shift_difference(
    differences: Sequence[float],
    margin: float | None,
    confidence: float = CONFIDENCE,
    family: int = 1,
) -> Difference:
    """Paired differences A minus B of a continuous metric: Hodges-Lehmann with its interval
    over the differences that are not zero, Wilcoxon's signed-rank test on those (zeros dropped,
    as Wilcoxon did), the direction from its signed rank sums, TOST against ``margin`` on every
    difference (a zero is evidence of equivalence), and the smallest detectable shift."""
    d = np.asarray(differences, dtype=np.float64)
    nonzero = d[d != 0]
    if d.size == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, margin, None)
    estimate = hodges_lehmann(nonzero, confidence)
    p, direction = 1.0, 0
    if nonzero.size:
        p = float(scipy_stats.wilcoxon(nonzero, zero_method="wilcox").pvalue)
        ranks = scipy_stats.rankdata(np.abs(nonzero))
        above, below = ranks[nonzero > 0].sum(), ranks[nonzero < 0].sum()
        direction = int(above > below) - int(above < below)
    return Difference(
        Estimate(estimate.value, estimate.low, estimate.high, int(nonzero.size)),
        p,
        direction,
        None if margin is None else tost_shift(d, margin),
        margin,
        detectable_shift(d, 1 - confidence, family),
    )


def tost_shift(differences: np.ndarray, margin: float) -> float | None:
    """TOST's p-value for a median shift inside (-margin, margin): the larger of the one-sided
    signed-rank tests that the differences exceed -margin and fall short of +margin."""
    if differences.size == 0:
        return None
    if margin == 0:
        return 1.0
    lower = scipy_stats.wilcoxon(differences + margin, alternative="greater").pvalue
    upper = scipy_stats.wilcoxon(differences - margin, alternative="less").pvalue
    return float(max(lower, upper))


def detectable_shift(differences: np.ndarray, alpha: float, family: int = 1) -> float | None:
    """The smallest mean shift detectable with probability :data:`POWER` at ``alpha`` /
    ``family`` (two-sided), by the normal approximation: (z(1 - a/2) + z(power)) x sd / sqrt(n),
    with the sample standard deviation of the differences (``None`` for fewer than two)."""
    n = differences.size
    if n < 2:
        return None
    z = scipy_stats.norm.ppf(1 - alpha / family / 2) + scipy_stats.norm.ppf(POWER)
    return float(z * np.std(differences, ddof=1) / math.sqrt(n))
