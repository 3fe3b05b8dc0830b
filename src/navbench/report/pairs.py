"""Every pair of methods in a condition, with paired differences, tests and equivalence tests.

Every pair of a condition is paired on the same scenarios (suite, id, content hash and seed;
a sampling planner's extra planner seeds pair with nobody, so each pair meets on the
scenario's own seed). The scenario is the unit: a learned recipe run with several training
seeds gives each scenario the mean over its seeds.

Behind the verdicts, four tests a pair, each of the quantity it names:

- success: the difference A minus B with Newcombe's interval and McNemar's exact test (a
  recipe's fractional successes: the mean difference and the sign-flip test), and TOST
  against the success margin;
- mean SPL: the mean difference with its t interval, the sign-flip permutation test of the
  mean, and TOST against the SPL margin. Per-episode SPL counts a failure as 0, so it mixes
  success and path.

These form one family: every verdict test of every condition of the table, Holm-corrected
together (:class:`Family`), so that with probability at least 95 % no verdict of the table is
wrong. The intervals shown beside them are simultaneous at the family's level (Bonferroni,
1 - 0.05 / m), and each difference says the smallest difference its episodes could have
detected at the family's strictest step.

Apart from the verdicts, on the episodes *both* solved: efficiency (the geometric mean ratio of
path lengths, or of times on the unicycle), and path length, steps, mean clearance and turning
per px as Hodges-Lehmann shifts with Wilcoxon-Pratt tests. They are descriptive: their own
Holm family, their own simultaneous level, and no verdict rests on them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from navbench.errors import InputError
from navbench.report.text import interval_text, p_text
from navbench.stats import holm, spl_terms
from navbench.stats.differences import (
    Difference,
    mean_difference,
    ratio_difference,
    shift_difference,
    success_difference,
)
from navbench.stats.intervals import CONFIDENCE, is_nan

#: The metrics compared on the episodes both solved, with the unit the table gives them (a
#: length is in px on the primitives, in m on the unicycle: its condition's rows say which).
JOINT_METRICS = {
    "path_length": ("path (px | m)", "+.2f"),
    "steps": ("steps", "+.1f"),
    "mean_clearance": ("mean clearance (px | m)", "+.2f"),
    "angle_over_length": ("turning rad per (px | m)", "+.4f"),
}
#: The metrics behind the verdicts, over every paired scenario.
VERDICT_METRICS = ("success", "spl")
#: Tests a pair brings to the verdicts' family: each verdict metric's test and its TOST.
VERDICT_TESTS = 2 * len(VERDICT_METRICS)
#: Every metric a pair compares, in the table's order.
METRICS = (*VERDICT_METRICS, "efficiency", *JOINT_METRICS)
#: The family-wise error rate of the verdicts: adjusted p-values under this are differences.
ALPHA = 1 - CONFIDENCE


@dataclass(frozen=True)
class Margins:
    """The equivalence margins of TOST: success in proportion points, SPL in its own units."""

    success: float = 0.05
    spl: float = 0.05

    def __post_init__(self) -> None:
        for name in ("success", "spl"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise InputError(
                    f"the {name} equivalence margin must be a number above 0, got {value!r}"
                )


@dataclass(frozen=True)
class Family:
    """One Holm family: ``tests`` hypotheses, their error rate held at :data:`ALPHA`
    together."""

    tests: int

    @property
    def confidence(self) -> float:
        """The simultaneous (Bonferroni) level of the intervals shown beside its verdicts."""
        return 1 - ALPHA / max(self.tests, 1)


#: A scenario's rows of one method: one per training seed of a recipe, else one.
Episodes = dict[tuple[str, str, str, int], list[Mapping[str, Any]]]


def condition_of(row: Mapping[str, Any]) -> str:
    return f"{row['difficulty']} / {row.get('variation') or 'default'}"


def episode_of(row: Mapping[str, Any]) -> tuple[str, str, str, int]:
    """The scenario and seed a row ran: what paired tests meet on."""
    return (
        str(row.get("suite") or ""),
        str(row.get("scenario_id") or ""),
        str(row["scenario_hash"]),
        int(row["seed"]),
    )


def training_seed_of(row: Mapping[str, Any]) -> Any:
    seed = row.get("training_seed")
    return None if seed is None or (isinstance(seed, float) and math.isnan(seed)) else seed


def episodes_by_condition(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Episodes]]:
    """``condition -> method -> episode -> rows``, in the order they appear: one row per
    training seed (a later row of the same episode and training seed replaces an earlier)."""
    groups: dict[str, dict[str, dict[tuple[Any, ...], dict[Any, Mapping[str, Any]]]]] = {}
    for r in rows:
        methods = groups.setdefault(condition_of(r), {})
        seeds = methods.setdefault(r["algorithm"], {}).setdefault(episode_of(r), {})
        seeds[training_seed_of(r)] = r
    return {
        condition: {
            method: {episode: list(seeds.values()) for episode, seeds in episodes.items()}
            for method, episodes in methods.items()
        }
        for condition, methods in groups.items()
    }


def training_seeds(episodes: Episodes) -> int:
    """How many training seeds a method's rows hold (1 for every method that is no recipe)."""
    return max((len(rows) for rows in episodes.values()), default=1)


@dataclass(frozen=True)
class Pair:
    """Method ``a`` against method ``b`` in one condition: per metric, A minus B."""

    condition: str
    a: str
    b: str
    episodes: int
    """Scenarios both ran."""
    discordant: tuple[float, float]
    """Scenarios solved by ``a`` only, and by ``b`` only (a recipe's scenario counts by the
    share of its seeds)."""
    solved: int
    """Scenarios both solved."""
    differences: dict[str, Difference]
    """Per metric; the verdict metrics' p-values Holm-adjusted across the verdicts' family,
    the others across theirs."""
    family: Family = field(default_factory=lambda: Family(1))
    """The verdicts' family, whose level the verdict metrics' intervals are at."""
    descriptive: Family = field(default_factory=lambda: Family(1))
    """The family of the comparisons on the episodes both solved."""

    def significant(self, metric: str) -> int:
        """+1 when A is significantly higher on ``metric``, -1 lower, 0 neither."""
        d = self.differences[metric]
        return d.direction if d.p is not None and d.p < ALPHA else 0

    def equivalent(self, metric: str) -> bool:
        """TOST, Holm-adjusted, says the difference lies inside the margin."""
        d = self.differences[metric]
        return d.tost_p is not None and d.tost_p < ALPHA


def pairwise(rows: Sequence[Mapping[str, Any]], margins: Margins | None = None) -> list[Pair]:
    """Every pair of methods of every condition, in the order they first appear, with the
    verdicts' tests in one Holm family and the descriptive comparisons in another."""
    margins = margins or Margins()
    keys = []
    for condition, methods in episodes_by_condition(rows).items():
        names = list(methods)
        for i, a in enumerate(names):
            keys += [(condition, a, b, methods[a], methods[b]) for b in names[i + 1 :]]
    family = Family(VERDICT_TESTS * len(keys))
    descriptive = Family((1 + len(JOINT_METRICS)) * len(keys))
    drafts = [_pair(*key, margins, family, descriptive) for key in keys]
    verdict_p = holm(
        [d.differences[m].p for d in drafts for m in VERDICT_METRICS]
        + [d.differences[m].tost_p for d in drafts for m in VERDICT_METRICS],
        family.tests,
    )
    joint = ("efficiency", *JOINT_METRICS)
    joint_p = holm([d.differences[m].p for d in drafts for m in joint], descriptive.tests)
    tests, tosts = iter(verdict_p[: len(verdict_p) // 2]), iter(verdict_p[len(verdict_p) // 2 :])
    others = iter(joint_p)
    for draft in drafts:
        for metric in VERDICT_METRICS:
            difference = draft.differences[metric]
            adjusted = replace(difference, p=next(tests), tost_p=next(tosts))
            draft.differences[metric] = adjusted
        for metric in joint:
            draft.differences[metric] = replace(draft.differences[metric], p=next(others))
    return drafts


def scenario_values(episodes: Episodes, keys: Sequence[Any], metric: str) -> list[float | None]:
    """Each scenario's value of ``metric`` for one method, the mean over its training seeds:
    ``success`` (0 to 1), ``spl`` (``None`` where an optimum is unknown), or a metric over the
    seeds that solved it (``None`` where none did)."""
    out: list[float | None] = []
    for key in keys:
        rows = episodes[key]
        if metric == "success":
            out.append(sum(bool(r["success"]) for r in rows) / len(rows))
        elif metric == "spl":
            terms = spl_terms(rows)
            out.append(sum(terms) / len(terms) if len(terms) == len(rows) else None)
        else:
            values = [r.get(metric) for r in rows if r["success"]]
            values = [float(v) for v in values if v is not None and not is_nan(v)]
            out.append(sum(values) / len(values) if values else None)
    return out


def _pair(
    condition: str,
    a: str,
    b: str,
    ours: Episodes,
    theirs: Episodes,
    margins: Margins,
    family: Family,
    descriptive: Family,
) -> Pair:
    """The pair's differences, unadjusted, with intervals at the families' levels."""
    common = sorted(set(ours) & set(theirs))
    first = scenario_values(ours, common, "success")
    second = scenario_values(theirs, common, "success")
    level, tests = family.confidence, family.tests
    differences = {
        "success": success_difference(first, second, margins.success, level, tests),  # type: ignore[arg-type]
    }
    spl_a, spl_b = scenario_values(ours, common, "spl"), scenario_values(theirs, common, "spl")
    spl_d = [x - y for x, y in zip(spl_a, spl_b) if x is not None and y is not None]
    differences["spl"] = mean_difference(spl_d, margins.spl, level, tests)
    both = [k for k, x, y in zip(common, first, second) if x and y]  # type: ignore[misc]
    differences["efficiency"] = _efficiency(ours, theirs, both, descriptive.confidence)
    for metric in JOINT_METRICS:
        mine = scenario_values(ours, both, metric)
        yours = scenario_values(theirs, both, metric)
        diffs = [x - y for x, y in zip(mine, yours) if x is not None and y is not None]
        differences[metric] = shift_difference(diffs, descriptive.confidence)
    only_a = sum(max(0.0, x - y) for x, y in zip(first, second))  # type: ignore[operator]
    only_b = sum(max(0.0, y - x) for x, y in zip(first, second))  # type: ignore[operator]
    return Pair(
        condition,
        a,
        b,
        len(common),
        (only_a, only_b),
        len(both),
        differences,
        family,
        descriptive,
    )


def efficiency_metric(episodes: Episodes) -> str:
    """What efficiency compares: time on the unicycle (its speed varies), path length on the
    primitives (one step, one speed)."""
    rows = next(iter(episodes.values()), [])
    # A robot of varying speed (its rows in metres) is efficient in time, the primitives'
    # constant step in path length.
    return "time_s" if any(r.get("length_unit") == "m" for r in rows) else "path_length"


def _efficiency(ours: Episodes, theirs: Episodes, both: Sequence[Any], level: float) -> Difference:
    metric = efficiency_metric(ours)
    if efficiency_metric(theirs) != metric:
        metric = "time_s"  # two robots: time in seconds is the one clock both keep
    mine, yours = scenario_values(ours, both, metric), scenario_values(theirs, both, metric)
    kept = [(x, y) for x, y in zip(mine, yours) if x is not None and y is not None]
    return ratio_difference([x for x, _ in kept], [y for _, y in kept], level)


def _count(value: float) -> str:
    return f"{value:g}" if value == int(value) else f"{value:.2f}"


HEADER = (
    "condition",
    "A vs B",
    "scenarios",
    "solved only by A / only by B",
    "success A - B [simultaneous CI]",
    "test",
    "p (Holm)",
    "TOST p (Holm)",
    "smallest detectable",
    "mean SPL A - B [simultaneous CI]",
    "sign-flip p (Holm)",
    "TOST p (Holm)",
    "both solved",
    "efficiency A / B [CI]",
    "sign-flip p (Holm, descriptive)",
    *(
        cell
        for name, _ in JOINT_METRICS.values()
        for cell in (f"{name} A - B, HL [CI]", "Wilcoxon-Pratt p (Holm, descriptive)")
    ),
)


def pair_rows(pairs: Sequence[Pair]) -> list[list[str]]:
    """The table's cells, one row per pair."""
    out = []
    for p in pairs:
        success, spl = p.differences["success"], p.differences["spl"]
        efficiency = p.differences["efficiency"]
        row = [
            p.condition,
            f"{p.a} vs {p.b}",
            str(p.episodes),
            f"{_count(p.discordant[0])} / {_count(p.discordant[1])}",
            interval_text(success.estimate, "+.2f"),
            success.test,
            p_text(success.p),
            p_text(success.tost_p),
            "n/a" if success.detectable is None else f"{success.detectable:.2f}",
            interval_text(spl.estimate, "+.3f"),
            p_text(spl.p),
            p_text(spl.tost_p),
            str(p.solved),
            interval_text(efficiency.estimate, ".3f"),
            p_text(efficiency.p),
        ]
        for metric, (_, form) in JOINT_METRICS.items():
            d = p.differences[metric]
            row += [interval_text(d.estimate, form), p_text(d.p)]
        out.append(row)
    return out
