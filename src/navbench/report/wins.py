"""Where each method wins: per condition, the best method and how every other one compares.

A *condition* is the rows of one profile under one environment variation (``hard /
default`` is the thesis comparison; ``hard-random / random-moving`` is random tasks among
moving obstacles). In each, the best method is the one with the highest success rate (SPL
breaks ties). Every other method is compared with it on the same episodes, paired by scenario
and seed:

- success by the exact McNemar test (a two-sided binomial test on the discordant episodes:
  solved by one and not the other);
- SPL by the Wilcoxon signed-rank test on the per-episode SPL terms (zero differences dropped);

with Holm's correction across all the comparisons of a table, separately for each test. A
method counts as *tied with the best* when neither adjusted p-value is under 0.05; otherwise
the verdict says which way it differs (a method can lose on success and win on SPL).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from navbench.stats import Estimate, bootstrap, holm, mcnemar, spl_terms, success_rate, wilcoxon

#: Adjusted p-values under this are differences.
ALPHA = 0.05


@dataclass(frozen=True)
class Verdict:
    """One method in one condition, against that condition's best."""

    condition: str
    method: str
    episodes: int
    success: Estimate
    spl: Estimate
    best: str
    discordant: tuple[int, int]
    """Episodes the best solved and this one did not, and the reverse."""
    success_p: float | None
    """McNemar's exact p-value against the best, Holm-adjusted (``None`` for the best)."""
    spl_p: float | None
    """Wilcoxon's p-value on the paired SPL terms, Holm-adjusted (``None`` for the best)."""
    spl_difference: float
    """Mean paired SPL term of this method minus the best's."""
    knowledge: str = "undeclared"
    """What the method was given (the rows' ``knowledge``)."""

    @property
    def verdict(self) -> str:
        if self.method == self.best:
            return "best"
        parts = []
        if self.success_p is not None and self.success_p < ALPHA:
            fewer = self.discordant[0] > self.discordant[1]
            parts.append("lower success" if fewer else "higher success")
        if self.spl_p is not None and self.spl_p < ALPHA:
            parts.append("lower SPL" if self.spl_difference < 0 else "higher SPL")
        return ", ".join(parts) if parts else "tied with the best"


def condition_of(row: Mapping[str, Any]) -> str:
    return f"{row['difficulty']} / {row.get('variation') or 'default'}"


Episodes = dict[tuple[str, int], Mapping[str, Any]]


def episodes_by_condition(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Episodes]]:
    """``condition -> method -> (scenario hash, seed) -> row``, in the order they appear: the
    episodes paired tests meet on (a later row of the same episode replaces an earlier)."""
    groups: dict[str, dict[str, Episodes]] = {}
    for r in rows:
        methods = groups.setdefault(condition_of(r), {})
        methods.setdefault(r["algorithm"], {})[(str(r["scenario_hash"]), int(r["seed"]))] = r
    return groups


def where_each_wins(rows: Sequence[Mapping[str, Any]]) -> list[Verdict]:
    """A verdict per (condition, method), conditions and methods in the order they appear."""
    drafts = []
    for condition, methods in episodes_by_condition(rows).items():
        estimates = {
            m: (
                success_rate([r["success"] for r in eps.values()]),
                bootstrap(spl_terms(eps.values())),
            )
            for m, eps in methods.items()
        }
        best = max(methods, key=lambda m: (_value(estimates[m][0]), _value(estimates[m][1])))
        for method, episodes in methods.items():
            tests: tuple[Any, ...] = ((0, 0), None, None, 0.0)
            if method != best:
                tests = _paired_tests(methods[best], episodes)
            drafts.append([condition, method, len(episodes), *estimates[method], best, *tests])
    for column in (7, 8):
        adjusted = holm([d[column] for d in drafts])
        for draft, p in zip(drafts, adjusted):
            draft[column] = p
    knows = {(condition_of(r), r["algorithm"]): r.get("knowledge") for r in rows}
    return [Verdict(*d, knowledge=str(knows.get((d[0], d[1])) or "undeclared")) for d in drafts]


def _value(estimate: Estimate) -> float:
    return -math.inf if estimate.value is None else estimate.value


def _paired_tests(
    best: Episodes, other: Episodes
) -> tuple[tuple[int, int], float | None, float | None, float]:
    """Discordant counts, McNemar's and Wilcoxon's p-values (unadjusted), and the mean SPL
    difference (other minus best)."""
    common = sorted(set(best) & set(other))
    if not common:
        return (0, 0), None, None, 0.0
    only_best = sum(best[k]["success"] and not other[k]["success"] for k in common)
    only_other = sum(other[k]["success"] and not best[k]["success"] for k in common)
    p_success = mcnemar(only_best, only_other)
    pairs = [(spl_terms([best[k]]), spl_terms([other[k]])) for k in common]
    differences = [b[0] - a[0] for a, b in pairs if a and b]
    p_spl = wilcoxon(differences)
    mean = sum(differences) / len(differences) if differences else 0.0
    return (only_best, only_other), p_success, p_spl, mean


HEADER = (
    "condition",
    "method",
    "given",
    "episodes",
    "success (95 % CI)",
    "SPL (95 % CI)",
    "vs the best: solved only by the best / only by this",
    "McNemar p (Holm)",
    "Wilcoxon p on SPL (Holm)",
    "verdict",
)


def wins_rows(verdicts: Sequence[Verdict]) -> list[list[str]]:
    """The table's cells, one row per verdict."""
    out = []
    for v in verdicts:
        out.append(
            [
                v.condition,
                v.method,
                v.knowledge,
                str(v.episodes),
                interval_text(v.success),
                interval_text(v.spl),
                "—" if v.method == v.best else f"{v.discordant[0]} / {v.discordant[1]}",
                p_text(v.success_p),
                p_text(v.spl_p),
                v.verdict,
            ]
        )
    return out


def interval_text(estimate: Estimate, form: str = ".2f") -> str:
    """``value [low, high]`` in the format ``form`` (``+.1f`` for a signed difference), or
    ``n/a``."""
    if estimate.value is None:
        return "n/a"
    if estimate.low is None or estimate.high is None:
        return f"{estimate.value:{form}}"
    return f"{estimate.value:{form}} [{estimate.low:{form}}, {estimate.high:{form}}]"


def p_text(p: float | None) -> str:
    """A p-value as a table shows it."""
    if p is None:
        return "—"
    return "<0.001" if p < 0.001 else f"{p:.3f}"
