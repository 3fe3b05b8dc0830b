"""Two versions of navbench on the scenarios they share: a regression report.

Each method of each condition that both versions ran is compared with itself across the
versions, on the scenarios (and seeds) both ran, by the report's own decision rule
(:mod:`navbench.report.wins`): the candidate **improved** when it beats the baseline (on
success, or on mean SPL with success equivalent by TOST), **regressed** when the baseline beats
it, and otherwise shows no significant change (or is **equivalent** in both, by TOST). Every
comparison of the report is one Holm family, as the report's verdicts are.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from navbench.report.pairs import Margins, condition_of, episode_of, pairwise, training_seed_of
from navbench.report.text import interval_text
from navbench.report.wins import Standing, where_each_wins


@dataclass(frozen=True)
class Change:
    """One method in one condition, from the baseline version to the candidate."""

    condition: str
    method: str
    scenarios: int
    baseline: Standing
    candidate: Standing
    verdict: str
    """``improved``, ``regressed``, ``equivalent`` or ``no significant change``."""


def shared_rows(
    baseline: Sequence[Mapping[str, Any]], candidate: Sequence[Mapping[str, Any]]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The rows of each version whose (condition, method, scenario, seed, training seed) the
    other version ran too."""

    def key(row: Mapping[str, Any]) -> tuple[Any, ...]:
        return (condition_of(row), row["algorithm"], episode_of(row), training_seed_of(row))

    theirs = {key(r) for r in candidate}
    ours = {key(r) for r in baseline}
    return (
        [dict(r) for r in baseline if key(r) in theirs],
        [dict(r) for r in candidate if key(r) in ours],
    )


def regression(
    baseline: Sequence[Mapping[str, Any]],
    candidate: Sequence[Mapping[str, Any]],
    names: tuple[str, str] = ("baseline", "candidate"),
    margins: Margins | None = None,
) -> list[Change]:
    """Every (condition, method) both versions ran, the candidate judged against the baseline.

    Each method's two versions become the two "methods" of a condition of their own (the
    condition and the method's name), so that the decision rule pairs a method only with itself
    and one Holm family spans every method of every condition.
    """
    ours, theirs = shared_rows(baseline, candidate)
    relabelled = [_as_version(r, names[0]) for r in ours] + [
        _as_version(r, names[1]) for r in theirs
    ]
    if not relabelled:
        return []
    pairs = pairwise(relabelled, margins)
    standings = where_each_wins(relabelled, margins, pairs)
    by_key: dict[str, dict[str, Standing]] = {}
    for s in standings:
        by_key.setdefault(s.condition, {})[s.method] = s
    changes = []
    for key, versions in by_key.items():
        if len(versions) < 2:
            continue
        condition, method = key.rsplit(" · ", 1)
        base, cand = versions[names[0]], versions[names[1]]
        changes.append(
            Change(condition, method, base.episodes, base, cand, _verdict(base, cand, names))
        )
    return changes


def _as_version(row: dict[str, Any], name: str) -> dict[str, Any]:
    out = dict(row)
    out["variation"] = f"{row.get('variation') or 'default'} · {row['algorithm']}"
    out["algorithm"] = name
    return out


def _verdict(base: Standing, cand: Standing, names: tuple[str, str]) -> str:
    if names[0] in cand.beaten_by:
        return "regressed"
    if names[1] in base.beaten_by:
        return "improved"
    versus = cand.versus or base.versus
    if versus is not None and versus.pair.equivalent("success") and versus.pair.equivalent("spl"):
        return "equivalent"
    return "no significant change"


def change_rows(changes: Sequence[Change]) -> list[list[str]]:
    """A table of the changes: condition, method, scenarios, each version's success and mean
    SPL, and the verdict."""
    rows = [
        [
            "condition",
            "method",
            "scenarios",
            "success, baseline",
            "success, candidate",
            "mean SPL, baseline",
            "mean SPL, candidate",
            "verdict",
        ]
    ]
    for c in changes:
        rows.append(
            [
                c.condition,
                c.method,
                str(c.scenarios),
                interval_text(c.baseline.success),
                interval_text(c.candidate.success),
                interval_text(c.baseline.spl, ".3f"),
                interval_text(c.candidate.spl, ".3f"),
                c.verdict,
            ]
        )
    return rows
