"""Point estimates with intervals: success rates (Wilson), bootstrap means and medians, SPL.

A statistic with no episodes behind it is ``None`` (n/a), never 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats as scipy_stats

CONFIDENCE = 0.95
RANDOM_STATE = 12345
BOOTSTRAP_RESAMPLES = 2000
#: Continuous metrics summarised over successful episodes.
METRICS = (
    "path_length",
    "planned_length",
    "optimality_ratio",
    "steps",
    "steps_ratio",
    "planning_time_s",
)


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its interval and the number of values behind it."""

    value: float | None
    low: float | None
    high: float | None
    n: int


def wilson_interval(
    successes: int, n: int, confidence: float = CONFIDENCE
) -> tuple[float, float] | tuple[None, None]:
    """Wilson score interval of a binomial proportion; ``(None, None)`` for no trials."""
    if n == 0:
        return (None, None)
    ci = scipy_stats.binomtest(successes, n).proportion_ci(confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def success_rate(successes: Sequence[bool], confidence: float = CONFIDENCE) -> Estimate:
    n = len(successes)
    k = int(sum(bool(s) for s in successes))
    low, high = wilson_interval(k, n, confidence)
    return Estimate(k / n if n else None, low, high, n)


def bootstrap(
    values: Sequence[float],
    statistic: str = "mean",
    confidence: float = CONFIDENCE,
    random_state: int = RANDOM_STATE,
) -> Estimate:
    """``statistic`` (``mean`` or ``median``) of ``values`` with a percentile bootstrap
    interval. One value has no interval; none has no estimate."""
    data = np.asarray([v for v in values if v is not None and not _nan(v)], dtype=np.float64)
    fn = {"mean": np.mean, "median": np.median}[statistic]
    if data.size == 0:
        return Estimate(None, None, None, 0)
    point = float(fn(data))
    if data.size == 1 or np.all(data == data[0]):
        return Estimate(point, point, point, int(data.size))
    result = scipy_stats.bootstrap(
        (data,),
        fn,
        confidence_level=confidence,
        n_resamples=BOOTSTRAP_RESAMPLES,
        method="percentile",
        random_state=np.random.default_rng(random_state),
        vectorized=True,
    )
    ci = result.confidence_interval
    return Estimate(point, float(ci.low), float(ci.high), int(data.size))


def spl(rows: Sequence[Mapping[str, Any]]) -> float | None:
    """Success weighted by path length over the episodes with a known optimum."""
    terms = spl_terms(rows)
    return float(np.mean(terms)) if terms else None


def spl_estimate(rows: Sequence[Mapping[str, Any]]) -> Estimate:
    """SPL with a percentile bootstrap interval over its episodes."""
    return bootstrap(spl_terms(rows))


def spl_terms(rows: Sequence[Mapping[str, Any]]) -> list[float]:
    """Each episode's success x optimal / max(path, optimal), where the optimum is known."""
    terms = []
    for r in rows:
        optimal = r.get("optimal_length")
        if optimal is None or _nan(optimal) or not math.isfinite(optimal):
            continue
        if not r["success"]:
            terms.append(0.0)
        else:
            longest = max(r["path_length"], optimal)
            # A start inside the goal disc: nothing to drive, and nothing driven is optimal.
            terms.append(optimal / longest if longest > 0 else 1.0)
    return terms


def _nan(value: Any) -> bool:
    return isinstance(value, float) and math.isnan(value)
