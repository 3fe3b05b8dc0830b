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
    "mean_clearance",
    "angle_over_length",
    "max_turn",
    "time_s",
    "time_ratio",
    "time_to_goal",
)
#: Metrics summarised over every episode that has them: BARN's score counts a failure as 0;
#: the moving obstacles' are there only where obstacles moved.
ALL_EPISODE_METRICS = (
    "barn_score",
    "min_mover_distance",
    "near_miss_steps",
    # The social metrics, where pedestrians walk (docs/metrics.md).
    "pedestrian_collisions",
    "min_pedestrian_distance",
    "personal_space_steps",
    "personal_space_share",
    "personal_space_entries_per_s",
    "pedestrian_delay_s",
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


def success_rate(
    successes: Sequence[bool],
    confidence: float = CONFIDENCE,
    clusters: Sequence[Any] | None = None,
) -> Estimate:
    """The success rate with its Wilson interval. With ``clusters`` (each episode's scenario),
    the scenario is the unit: a scenario run with several planner seeds counts once, by its
    mean success, and the interval is Wilson's over the scenarios (the seeds of one scenario
    are not independent episodes). ``n`` is then the number of scenarios."""
    n = len(successes)
    k = int(sum(bool(s) for s in successes))
    if clusters is not None and len(set(clusters)) < n:
        means = [float(np.mean(v)) for v in _grouped(successes, clusters)]
        rate = float(np.mean(means))
        low, high = wilson_bounds(sum(means), len(means), confidence)
        return Estimate(rate, low, high, len(means))
    low, high = wilson_interval(k, n, confidence)
    return Estimate(k / n if n else None, low, high, n)


def wilson_bounds(successes: float, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson's score interval of a proportion; ``successes`` may be fractional (a mean over a
    scenario's planner seeds, with ``n`` scenarios)."""
    z = scipy_stats.norm.ppf(0.5 + confidence / 2)
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(max(0.0, p * (1 - p)) / n + z * z / (4 * n * n))
    # The interval holds p exactly; rounding can leave 1 - 1e-16 above a rate of 1.
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def _grouped(values: Sequence[Any], clusters: Sequence[Any]) -> list[list[Any]]:
    """``values`` grouped by their cluster, clusters in the order they first appear."""
    if len(values) != len(clusters):
        raise ValueError(f"{len(values)} values but {len(clusters)} clusters")
    groups: dict[Any, list[Any]] = {}
    for value, cluster in zip(values, clusters):
        groups.setdefault(cluster, []).append(value)
    return list(groups.values())


def bootstrap(
    values: Sequence[float],
    statistic: str = "mean",
    confidence: float = CONFIDENCE,
    random_state: int = RANDOM_STATE,
    clusters: Sequence[Any] | None = None,
) -> Estimate:
    """``statistic`` (``mean`` or ``median``) of ``values`` with a percentile bootstrap
    interval. One value has no interval; none has no estimate.

    With ``clusters`` (each value's scenario) that repeat, the bootstrap resamples clusters,
    each with all its values (a cluster bootstrap): the planner seeds of one scenario are not
    independent. Clusters of one value each give exactly the ordinary bootstrap."""
    keep = [i for i, v in enumerate(values) if v is not None and not is_nan(v)]
    data = np.asarray([values[i] for i in keep], dtype=np.float64)
    fn = {"mean": np.mean, "median": np.median}[statistic]
    if data.size == 0:
        return Estimate(None, None, None, 0)
    point = float(fn(data))
    if data.size == 1 or np.all(data == data[0]):
        return Estimate(point, point, point, int(data.size))
    if clusters is not None and len(set(kept := [clusters[i] for i in keep])) < data.size:
        return _cluster_bootstrap(data, kept, fn, point, confidence, random_state)
    low, high = _percentile(data, fn, True, confidence, random_state)
    return Estimate(point, low, high, int(data.size))


def _percentile(
    data: np.ndarray, fn: Any, vectorized: bool, confidence: float, random_state: int
) -> tuple[float, float]:
    """scipy's percentile bootstrap interval of ``fn`` over ``data``, with navbench's
    resamples and a fixed random state."""
    result = scipy_stats.bootstrap(
        (data,),
        fn,
        confidence_level=confidence,
        n_resamples=BOOTSTRAP_RESAMPLES,
        method="percentile",
        random_state=np.random.default_rng(random_state),
        vectorized=vectorized,
    )
    ci = result.confidence_interval
    return float(ci.low), float(ci.high)


def _cluster_bootstrap(
    data: np.ndarray,
    clusters: Sequence[Any],
    fn: Any,
    point: float,
    confidence: float,
    random_state: int,
) -> Estimate:
    """The percentile bootstrap over clusters: scipy resamples the clusters' indices and the
    statistic is taken over every value of the clusters drawn. ``n`` is the number of
    clusters."""
    groups = [np.asarray(g) for g in _grouped(list(data), clusters)]
    if len(groups) == 1:
        return Estimate(point, None, None, 1)

    def over_clusters(indices: np.ndarray) -> float:
        return float(fn(np.concatenate([groups[int(i)] for i in indices])))

    low, high = _percentile(np.arange(len(groups)), over_clusters, False, confidence, random_state)
    return Estimate(point, low, high, len(groups))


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
        if optimal is None or is_nan(optimal) or not math.isfinite(optimal):
            continue
        if not r["success"]:
            terms.append(0.0)
        else:
            longest = max(r["path_length"], optimal)
            # A start inside the goal disc: nothing to drive, and nothing driven is optimal.
            terms.append(optimal / longest if longest > 0 else 1.0)
    return terms


def is_nan(value: Any) -> bool:
    """Whether a cell read from a results file is NaN (an empty numeric cell)."""
    return isinstance(value, float) and math.isnan(value)
