"""Paired tests of two methods on the same episodes, and the correction for many of them.

- McNemar's exact test on success (a two-sided binomial test on the discordant episodes);
- Wilcoxon's signed-rank test on per-episode differences (zero differences ranked, then not
  counted: Pratt's treatment, scipy's ``zero_method="pratt"``);
- Holm's step-down correction of a table's p-values;
- the mean difference of a metric over the scenarios both methods solved, with its bootstrap
  interval and win / tie / loss counts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from scipy import stats as scipy_stats

from navbench.stats.intervals import Estimate, bootstrap


def wilcoxon(differences: Sequence[float]) -> float | None:
    """Wilcoxon's signed-rank p-value of paired differences with Pratt's treatment of zeros: 1
    when all are zero, ``None`` when there are none."""
    if not differences:
        return None
    if all(d == 0 for d in differences):
        return 1.0
    return float(scipy_stats.wilcoxon(differences, zero_method="pratt").pvalue)


def mcnemar(only_first: int, only_second: int) -> float:
    """McNemar's exact two-sided p-value from the discordant counts (a binomial test)."""
    discordant = only_first + only_second
    if discordant == 0:
        return 1.0
    return float(scipy_stats.binomtest(only_first, discordant, 0.5).pvalue)


def holm(p_values: Sequence[float | None], family: int | None = None) -> list[float | None]:
    """Holm's step-down adjustment of the p-values that are not ``None``, in a family of
    ``family`` tests (default: as many as there are p-values; a larger family, one that counts
    tests that had nothing to test, is stricter and still controls the error rate)."""
    indexed = sorted((p, i) for i, p in enumerate(p_values) if p is not None)
    adjusted: list[float | None] = list(p_values)
    running = 0.0
    m = max(len(indexed), family or 0)
    for rank, (p, i) in enumerate(indexed):
        running = max(running, min(1.0, (m - rank) * p))
        adjusted[i] = running
    return adjusted


@dataclass(frozen=True)
class Paired:
    """Method A against method B on the scenarios both solved (A minus B)."""

    a: str
    b: str
    metric: str
    scenarios: int
    mean_difference: Estimate
    wins: int
    """Scenarios where A's value is lower (better for lengths, steps and times)."""
    ties: int
    losses: int


def paired_comparison(
    rows: Sequence[Mapping[str, Any]],
    a: str,
    b: str,
    metric: str = "path_length",
    tie_tolerance: float = 1e-9,
) -> Paired:
    """Compare methods ``a`` and ``b`` on ``metric`` over the scenarios both solved."""
    by_method: dict[str, dict[str, float]] = {a: {}, b: {}}
    for r in rows:
        if r["algorithm"] in by_method and r["success"] and r.get(metric) is not None:
            by_method[r["algorithm"]][r["scenario_id"]] = float(r[metric])
    common = sorted(set(by_method[a]) & set(by_method[b]))
    diffs = [by_method[a][s] - by_method[b][s] for s in common]
    wins = sum(d < -tie_tolerance for d in diffs)
    losses = sum(d > tie_tolerance for d in diffs)
    return Paired(
        a,
        b,
        metric,
        len(common),
        bootstrap(diffs, "mean"),
        wins,
        len(common) - wins - losses,
        losses,
    )
