"""Every pair of methods in a condition, with paired differences, tests and equivalence tests.

Every pair of a condition is paired on the same episodes (scenario and seed; a sampling
planner's extra planner seeds pair with nobody, so each pair meets on the scenario's own seed,
one episode per scenario):

- success: the difference A minus B with Newcombe's interval, McNemar's exact test, and TOST
  against the success margin;
- SPL: the Hodges-Lehmann shift with its interval, Wilcoxon's signed-rank test, and TOST against
  the SPL margin. Per-episode SPL counts a failure as 0, so it mixes success and path;
- path length, steps, mean clearance and turning per px, on the episodes *both* solved:
  Hodges-Lehmann and Wilcoxon.

The family of Holm's correction is every pair of every condition of the table, separately for
each metric and for the equivalence tests; each difference also says the smallest difference its
episodes could have detected at that family's strictest step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from navbench.errors import InputError
from navbench.report.text import interval_text, p_text
from navbench.stats import holm, spl_terms
from navbench.stats.differences import Difference, shift_difference, success_difference
from navbench.stats.intervals import CONFIDENCE

#: The metrics compared on the episodes both solved, with the unit the table gives them (a
#: length is in px on the primitives, in m on the unicycle: its condition's rows say which).
JOINT_METRICS = {
    "path_length": ("path (px | m)", "+.2f"),
    "steps": ("steps", "+.1f"),
    "mean_clearance": ("mean clearance (px | m)", "+.2f"),
    "angle_over_length": ("turning rad per (px | m)", "+.4f"),
}
#: The metrics compared, in the table's order. Success and SPL over every paired episode;
#: the others over the episodes both solved.
METRICS = ("success", "spl", *JOINT_METRICS)
#: Adjusted p-values under this are differences.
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


Episodes = dict[tuple[str, str, int], Mapping[str, Any]]


def condition_of(row: Mapping[str, Any]) -> str:
    return f"{row['difficulty']} / {row.get('variation') or 'default'}"


def episodes_by_condition(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Episodes]]:
    """``condition -> method -> (scenario hash, seed) -> row``, in the order they appear: the
    episodes paired tests meet on (a later row of the same episode replaces an earlier)."""
    groups: dict[str, dict[str, Episodes]] = {}
    for r in rows:
        methods = groups.setdefault(condition_of(r), {})
        episode = (str(r.get("suite") or ""), str(r["scenario_hash"]), int(r["seed"]))
        methods.setdefault(r["algorithm"], {})[episode] = r
    return groups


@dataclass(frozen=True)
class Pair:
    """Method ``a`` against method ``b`` in one condition: per metric, A minus B."""

    condition: str
    a: str
    b: str
    episodes: int
    """Episodes both ran."""
    discordant: tuple[int, int]
    """Episodes solved by ``a`` only, and by ``b`` only."""
    solved: int
    """Episodes both solved."""
    differences: dict[str, Difference]
    """Per metric, p-values Holm-adjusted across the family."""

    def significant(self, metric: str) -> int:
        """+1 when A is significantly higher on ``metric``, -1 lower, 0 neither."""
        d = self.differences[metric]
        return d.direction if d.p is not None and d.p < ALPHA else 0

    def equivalent(self, metric: str) -> bool:
        """TOST, Holm-adjusted, says the difference lies inside the margin."""
        d = self.differences[metric]
        return d.tost_p is not None and d.tost_p < ALPHA


def pairwise(rows: Sequence[Mapping[str, Any]], margins: Margins | None = None) -> list[Pair]:
    """Every pair of methods of every condition, in the order they first appear."""
    margins = margins or Margins()
    keys = []
    for condition, methods in episodes_by_condition(rows).items():
        names = list(methods)
        for i, a in enumerate(names):
            keys += [(condition, a, b, methods[a], methods[b]) for b in names[i + 1 :]]
    family = len(keys)
    drafts = [_pair(*key, margins, family) for key in keys]
    for metric in METRICS:
        p = holm([d.differences[metric].p for d in drafts])
        tost = holm([d.differences[metric].tost_p for d in drafts])
        for k, draft in enumerate(drafts):
            draft.differences[metric] = replace(draft.differences[metric], p=p[k], tost_p=tost[k])
    return drafts


def _pair(
    condition: str,
    a: str,
    b: str,
    ours: Episodes,
    theirs: Episodes,
    margins: Margins,
    family: int,
) -> Pair:
    """The pair's differences, unadjusted."""
    common = sorted(set(ours) & set(theirs))
    first = [bool(ours[k]["success"]) for k in common]
    second = [bool(theirs[k]["success"]) for k in common]
    differences = {"success": success_difference(first, second, margins.success, family=family)}
    spl_pairs = [(spl_terms([ours[k]]), spl_terms([theirs[k]])) for k in common]
    differences["spl"] = shift_difference(
        [x[0] - y[0] for x, y in spl_pairs if x and y], margins.spl, family=family
    )
    both = [k for k in common if ours[k]["success"] and theirs[k]["success"]]
    for metric in JOINT_METRICS:
        diffs = [
            float(ours[k][metric]) - float(theirs[k][metric])
            for k in both
            if ours[k].get(metric) is not None and theirs[k].get(metric) is not None
        ]
        differences[metric] = shift_difference(diffs, None, family=family)
    only_a = sum(x and not y for x, y in zip(first, second))
    only_b = sum(y and not x for x, y in zip(first, second))
    return Pair(condition, a, b, len(common), (only_a, only_b), len(both), differences)


HEADER = (
    "condition",
    "A vs B",
    "episodes",
    "solved only by A / only by B",
    "success A - B [95 % CI]",
    "McNemar p (Holm)",
    "TOST p (Holm)",
    "smallest detectable",
    "SPL A - B, HL [95 % CI]",
    "Wilcoxon p (Holm)",
    "TOST p (Holm)",
    "both solved",
    *(
        cell
        for name, _ in JOINT_METRICS.values()
        for cell in (f"{name} A - B, HL [95 % CI]", "Wilcoxon p (Holm)")
    ),
)


def pair_rows(pairs: Sequence[Pair]) -> list[list[str]]:
    """The table's cells, one row per pair."""
    out = []
    for p in pairs:
        success, spl = p.differences["success"], p.differences["spl"]
        row = [
            p.condition,
            f"{p.a} vs {p.b}",
            str(p.episodes),
            f"{p.discordant[0]} / {p.discordant[1]}",
            interval_text(success.estimate, "+.2f"),
            p_text(success.p),
            p_text(success.tost_p),
            "n/a" if success.detectable is None else f"{success.detectable:.2f}",
            interval_text(spl.estimate, "+.3f"),
            p_text(spl.p),
            p_text(spl.tost_p),
            str(p.solved),
        ]
        for metric, (_, form) in JOINT_METRICS.items():
            d = p.differences[metric]
            row += [interval_text(d.estimate, form), p_text(d.p)]
        out.append(row)
    return out
