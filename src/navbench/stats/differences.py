"""Paired differences between two methods, as a reviewer asks for them: an estimate with its
interval, a test of the quantity the estimate names, an equivalence test against a stated
margin, and the smallest difference the episodes could have detected.

- Success, one episode a side (every value 0 or 1): the difference of two paired proportions
  with Newcombe's hybrid score interval (Newcombe 1998, method 10), McNemar's exact test
  (:func:`navbench.stats.paired.mcnemar`), and two one-sided tests (TOST, Schuirmann 1987) in
  their interval form: equivalent at level alpha when the (1 - 2 alpha) Newcombe interval lies
  inside the margin.
- A mean of per-scenario values (SPL; success where a learned recipe's scenario is the mean
  over its training seeds): the mean difference with Student's t interval, the sign-flip
  permutation test of the mean (exact up to :data:`EXACT_SIGN_FLIPS` non-zero differences,
  Monte Carlo with :data:`SIGN_FLIPS` resamples above), its direction from the mean, and TOST
  by two one-sided t tests.
- A typical shift of a continuous value on the episodes both solved (steps, clearance): the
  Hodges-Lehmann estimate with the interval that inverts the signed-rank test, Wilcoxon's test
  with Pratt's treatment of zero differences (they are kept, ranked, and then not counted).
- Efficiency on the episodes both solved: the geometric mean of the per-episode ratio A / B of
  path lengths or times, its interval from the t interval of the log ratios, and the sign-flip
  test of the mean log ratio.

Formulas and references: ``docs/metrics.md``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import stats as scipy_stats

from navbench.stats.intervals import CONFIDENCE, RANDOM_STATE, Estimate, wilson_bounds
from navbench.stats.paired import mcnemar

#: The power at which :func:`detectable_shift` states the smallest detectable difference.
POWER = 0.8
#: Monte Carlo resamples of the sign-flip test: its smallest p-value is 1 / (SIGN_FLIPS + 1),
#: about 2e-5, under 0.05 / 1,000, so a family of a thousand tests can still reject.
SIGN_FLIPS = 50_000
#: The sequential test stops at this many resampled sums at least as extreme as the observed.
SEQUENTIAL_HITS = 100
#: Up to this many non-zero differences the sign-flip test enumerates every sign (2^16).
EXACT_SIGN_FLIPS = 16


@dataclass(frozen=True)
class Difference:
    """A paired difference, A minus B, with its tests (p-values unadjusted until a family's
    correction replaces them)."""

    estimate: Estimate
    """The difference with its interval; ``n`` is the number of pairs behind it."""
    p: float | None
    """The two-sided test of no difference (``None``: nothing to test)."""
    direction: int
    """+1 when A is higher by the quantity the estimate names, -1 when lower, 0 when neither."""
    tost_p: float | None
    """The equivalence test's p-value against ``margin`` (``None``: no margin, or no pairs)."""
    margin: float | None
    detectable: float | None
    """The smallest difference these pairs could have called significant (see the functions)."""
    test: str = ""
    """The test behind ``p``: ``McNemar``, ``sign-flip`` or ``Wilcoxon-Pratt``."""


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
    first: Sequence[float],
    second: Sequence[float],
    margin: float,
    confidence: float = CONFIDENCE,
    family: int = 1,
) -> Difference:
    """Success of ``first`` minus ``second`` on the same scenarios, in order. Each value is a
    scenario's success: 0 or 1 for one episode, a mean over a recipe's training seeds
    otherwise. All 0 or 1: McNemar and Newcombe; any fraction: the mean difference
    (:func:`mean_difference`), since a mean of seeds is no 2 x 2 table."""
    if len(first) != len(second):
        raise ValueError(f"paired successes differ in length: {len(first)} and {len(second)}")
    values = np.asarray([*first, *second], dtype=np.float64)
    if values.size and not np.all((values == 0) | (values == 1)):
        d = np.asarray(first, dtype=np.float64) - np.asarray(second, dtype=np.float64)
        found = mean_difference(d, margin, confidence, family)
        # The t interval of a mean knows no bounds; a difference of rates lies in [-1, 1].
        low, high = found.estimate.low, found.estimate.high
        bounded = replace(found.estimate, low=max(-1.0, low), high=min(1.0, high))
        return replace(found, estimate=bounded)
    pairs = list(zip(map(bool, first), map(bool, second)))
    n = len(pairs)
    if n == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, margin, None, "McNemar")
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
        detectable_success(n, 1 - CONFIDENCE, family),
        "McNemar",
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
    k = fewest_discordant(alpha, family)  # at least 1, so no number of none
    return k / n if k <= n else None


def sign_flip_p(differences: Sequence[float] | np.ndarray) -> float:
    """The two-sided sign-flip permutation p-value of the mean of paired differences: under
    the null each difference is as likely to have either sign, so the observed |sum| is ranked
    among the sums of the sign assignments. Zeros add nothing to any sum and are left out; the
    differences are sorted first, so the p-value does not depend on their order.

    - At most :data:`EXACT_SIGN_FLIPS` non-zero differences: every assignment, exactly.
    - Where Hoeffding's bound on the exact p-value, 2 exp(-S^2 / (2 sum d^2)), is below what
      :data:`SIGN_FLIPS` resamples could resolve, the bound itself (the exact p is smaller).
    - Otherwise random assignments, sequentially (Besag and Clifford 1991): stop at the
      :data:`SEQUENTIAL_HITS`-th sum at least as extreme, after l resamples, with p = h / l;
      else (1 + hits) / (1 + resamples) after all of them.
    """
    d = np.sort(np.asarray(differences, dtype=np.float64))
    d = d[d != 0]
    if d.size == 0:
        return 1.0
    observed = abs(float(d.sum()))
    # Sums equal to the observed one up to rounding count as at least as extreme.
    threshold = observed - 1e-9 * max(1.0, float(np.abs(d).sum()))
    if d.size <= EXACT_SIGN_FLIPS:
        signs = np.array(list(itertools.product((-1.0, 1.0), repeat=d.size)))
        return float(np.mean(np.abs(signs @ d) >= threshold))
    bound = 2 * math.exp(-(observed**2) / (2 * float(np.sum(d * d))))
    if bound < 1 / (1 + SIGN_FLIPS):
        return bound
    rng = np.random.default_rng(RANDOM_STATE)
    hits, drawn, chunk = 0, 0, 1000
    while drawn < SIGN_FLIPS:
        rows = min(chunk, SIGN_FLIPS - drawn)
        signs = rng.integers(0, 2, size=(rows, d.size), dtype=np.int8).astype(np.float64)
        extreme = np.flatnonzero(np.abs((2 * signs - 1) @ d) >= threshold)
        if hits + extreme.size >= SEQUENTIAL_HITS:
            stopped_at = drawn + int(extreme[SEQUENTIAL_HITS - hits - 1]) + 1
            return SEQUENTIAL_HITS / stopped_at
        hits, drawn = hits + extreme.size, drawn + rows
    return (1 + hits) / (1 + SIGN_FLIPS)


def t_interval(d: np.ndarray, confidence: float) -> tuple[float, float]:
    """Student's t interval of the mean of ``d`` (a point when there is no spread)."""
    mean = float(d.mean())
    if d.size < 2:
        return mean, mean
    spread = float(np.std(d, ddof=1)) / math.sqrt(d.size)
    half = float(scipy_stats.t.ppf(0.5 + confidence / 2, d.size - 1)) * spread
    return mean - half, mean + half


def tost_mean(d: np.ndarray, margin: float) -> float:
    """TOST's p-value for a mean difference inside (-margin, margin): the larger of the two
    one-sided t tests (mean above -margin, mean below +margin)."""
    mean = float(d.mean())
    if d.size < 2 or float(np.std(d, ddof=1)) == 0:
        return 0.0 if abs(mean) < margin else 1.0
    se = float(np.std(d, ddof=1)) / math.sqrt(d.size)
    lower = scipy_stats.t.sf((mean + margin) / se, d.size - 1)
    upper = scipy_stats.t.cdf((mean - margin) / se, d.size - 1)
    return float(max(lower, upper))


def mean_difference(
    differences: Sequence[float] | np.ndarray,
    margin: float | None,
    confidence: float = CONFIDENCE,
    family: int = 1,
) -> Difference:
    """Paired differences A minus B of a per-scenario value whose claim is its mean (SPL, a
    recipe's success): the mean with Student's t interval, the sign-flip permutation test
    (:func:`sign_flip_p`), the direction from the mean, TOST against ``margin`` by two
    one-sided t tests, and the smallest detectable mean shift."""
    d = np.asarray(differences, dtype=np.float64)
    if d.size == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, margin, None, "sign-flip")
    low, high = t_interval(d, confidence)
    mean = float(d.mean())
    return Difference(
        Estimate(mean, low, high, int(d.size)),
        sign_flip_p(d),
        int(mean > 0) - int(mean < 0),
        None if margin is None else tost_mean(d, margin),
        margin,
        detectable_shift(d, 1 - CONFIDENCE, family),
        "sign-flip",
    )


def ratio_difference(
    first: Sequence[float], second: Sequence[float], confidence: float = CONFIDENCE
) -> Difference:
    """Efficiency on the episodes both solved: the geometric mean of A / B (path lengths or
    times, lower is more efficient) with the exponentiated t interval of the log ratios, and
    the sign-flip test of their mean. ``direction`` is +1 when A's values are larger."""
    a, b = np.asarray(first, dtype=np.float64), np.asarray(second, dtype=np.float64)
    keep = (a > 0) & (b > 0) & np.isfinite(a) & np.isfinite(b)
    logs = np.log(a[keep] / b[keep])
    if logs.size == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, None, None, "sign-flip")
    low, high = t_interval(logs, confidence)
    mean = float(logs.mean())
    return Difference(
        Estimate(_exp(mean), _exp(low), _exp(high), int(logs.size)),
        sign_flip_p(logs),
        int(mean > 0) - int(mean < 0),
        None,
        None,
        None,
        "sign-flip",
    )


def _exp(x: float) -> float:
    """e^x, infinite where it overflows (a simultaneous interval of two episodes can be)."""
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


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
    averages, zero differences included) with the interval that inverts the exact signed-rank
    test: from the k-th smallest to the k-th largest Walsh average, k the largest with
    P[W+ < k] <= (1 - confidence) / 2. Too few differences for that confidence give the
    estimate without an interval."""
    d = np.sort(np.asarray(differences, dtype=np.float64))
    n = d.size
    if n == 0:
        return Estimate(None, None, None, 0)
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2)
    point = float(np.median(walsh))
    k = _signed_rank_quantile(n, (1 - confidence) / 2)
    if k == 0:
        return Estimate(point, None, None, n)
    return Estimate(point, float(walsh[k - 1]), float(walsh[walsh.size - k]), n)


#: Above this many differences the signed-rank sum's quantile comes from its normal
#: approximation (with the continuity correction), as scipy's own test does past 50.
EXACT_SIGNED_RANKS = 50


def _signed_rank_quantile(n: int, tail: float) -> int:
    """The largest k with P[W+ <= k - 1] <= ``tail`` under the null of ``n`` differences."""
    if n <= EXACT_SIGNED_RANKS:
        below = np.cumsum(signed_rank_null(n))  # P[W+ <= w]
        return int(np.searchsorted(below, tail, side="right"))
    mean, sd = n * (n + 1) / 4, math.sqrt(n * (n + 1) * (2 * n + 1) / 24)
    # P[W+ <= k - 1] ~ Phi((k - 1 + 0.5 - mean) / sd) <= tail
    return max(0, int(math.floor(mean + sd * float(scipy_stats.norm.ppf(tail)) + 0.5)))


#: The test behind a shift's ``p``.
WILCOXON = "Wilcoxon-Pratt"


def shift_difference(
    differences: Sequence[float],
    confidence: float = CONFIDENCE,
) -> Difference:
    """Paired differences A minus B of a continuous metric, as a typical shift: Hodges-Lehmann
    with its interval over every difference (zeros kept), Wilcoxon's signed-rank test with
    Pratt's treatment of zeros (ranked with the others, then not counted: Wilcoxon's own
    dropping of them inflates the shift where zeros are common), the direction from the signed
    rank sums."""
    d = np.asarray(differences, dtype=np.float64)
    if d.size == 0:
        return Difference(Estimate(None, None, None, 0), None, 0, None, None, None, WILCOXON)
    estimate = hodges_lehmann(d, confidence)
    p, direction = 1.0, 0
    if np.any(d != 0):
        p = float(scipy_stats.wilcoxon(d, zero_method="pratt").pvalue)
        ranks = scipy_stats.rankdata(np.abs(d))
        above, below = ranks[d > 0].sum(), ranks[d < 0].sum()
        direction = int(above > below) - int(above < below)
    return Difference(estimate, p, direction, None, None, None, WILCOXON)


def detectable_shift(differences: np.ndarray, alpha: float, family: int = 1) -> float | None:
    """The smallest mean shift detectable with probability :data:`POWER` at ``alpha`` /
    ``family`` (two-sided), by the normal approximation: (z(1 - a/2) + z(power)) x sd / sqrt(n),
    with the sample standard deviation of the differences (``None`` for fewer than two)."""
    n = differences.size
    if n < 2:
        return None
    z = scipy_stats.norm.ppf(1 - alpha / family / 2) + scipy_stats.norm.ppf(POWER)
    return float(z * np.std(differences, ddof=1) / math.sqrt(n))
