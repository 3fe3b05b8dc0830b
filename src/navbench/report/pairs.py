"""Every pair of methods in a condition, with its paired tests.

:mod:`navbench.report.wins` sets each method against its condition's best; a reviewer also
asks how any two methods compare. Here every pair of a condition is paired on the same
episodes (scenario and seed; a sampling planner's extra planner seeds pair with nobody, so
each pair meets on the scenario's own seed):

- success by the exact McNemar test (the discordant episodes);
- path length and steps by the Wilcoxon signed-rank test on the episodes *both* solved, with
  the mean difference (A minus B) and its bootstrap 95 % interval;

with Holm's correction across all the pairs of the report, separately for each of the three
tests.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from navbench.report.wins import Episodes, episodes_by_condition, interval_text, p_text
from navbench.stats import Estimate, bootstrap, holm, mcnemar, wilcoxon

#: The metrics compared on jointly solved episodes.
PAIRED_METRICS = ("path_length", "steps")


@dataclass(frozen=True)
class Pair:
    """Method ``a`` against method ``b`` in one condition."""

    condition: str
    a: str
    b: str
    episodes: int
    """Episodes both ran."""
    discordant: tuple[int, int]
    """Episodes solved by ``a`` only, and by ``b`` only."""
    success_p: float | None
    """McNemar's exact p-value, Holm-adjusted."""
    solved: int
    """Episodes both solved."""
    differences: dict[str, Estimate]
    """Per metric, the mean of ``a`` minus ``b`` over the episodes both solved."""
    metric_p: dict[str, float | None]
    """Per metric, Wilcoxon's p-value, Holm-adjusted."""


def pairwise(rows: Sequence[Mapping[str, Any]]) -> list[Pair]:
    """Every pair of methods of every condition, in the order they first appear."""
    drafts = []
    for condition, methods in episodes_by_condition(rows).items():
        names = list(methods)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                drafts.append(_pair(condition, a, b, methods[a], methods[b]))
    adjusted = holm([d.success_p for d in drafts])
    metric_adjusted = {m: holm([d.metric_p[m] for d in drafts]) for m in PAIRED_METRICS}
    return [
        Pair(
            d.condition,
            d.a,
            d.b,
            d.episodes,
            d.discordant,
            adjusted[k],
            d.solved,
            d.differences,
            {m: metric_adjusted[m][k] for m in PAIRED_METRICS},
        )
        for k, d in enumerate(drafts)
    ]


def _pair(
    condition: str,
    a: str,
    b: str,
    ours: Episodes,
    theirs: Episodes,
) -> Pair:
    """The pair's unadjusted tests."""
    common = sorted(set(ours) & set(theirs))
    only_a = sum(ours[k]["success"] and not theirs[k]["success"] for k in common)
    only_b = sum(theirs[k]["success"] and not ours[k]["success"] for k in common)
    both = [k for k in common if ours[k]["success"] and theirs[k]["success"]]
    differences, p_values = {}, {}
    for metric in PAIRED_METRICS:
        diffs = [
            float(ours[k][metric]) - float(theirs[k][metric])
            for k in both
            if ours[k].get(metric) is not None and theirs[k].get(metric) is not None
        ]
        differences[metric] = bootstrap(diffs, "mean")
        p_values[metric] = wilcoxon(diffs)
    p_success = mcnemar(only_a, only_b) if common else None
    return Pair(
        condition, a, b, len(common), (only_a, only_b), p_success, len(both), differences, p_values
    )


HEADER = (
    "condition",
    "A vs B",
    "episodes",
    "solved only by A / only by B",
    "McNemar p (Holm)",
    "both solved",
    "path px, A - B [95 % CI]",
    "Wilcoxon p (Holm)",
    "steps, A - B [95 % CI]",
    "Wilcoxon p (Holm)",
)


def pair_rows(pairs: Sequence[Pair]) -> list[list[str]]:
    """The table's cells, one row per pair."""
    out = []
    for p in pairs:
        row = [
            p.condition,
            f"{p.a} vs {p.b}",
            str(p.episodes),
            f"{p.discordant[0]} / {p.discordant[1]}",
            p_text(p.success_p),
            str(p.solved),
        ]
        for metric in PAIRED_METRICS:
            row += [interval_text(p.differences[metric], "+.1f"), p_text(p.metric_p[metric])]
        out.append(row)
    return out
