"""Who wins where: per condition, the set of best methods, a verdict for every method, and one
sentence a reader can quote.

A *condition* is the rows of one profile under one environment variation (``hard / default``
is the thesis comparison; ``hard-random / random-moving`` is random tasks among moving
obstacles). Every pair of its methods is compared on the same episodes
(:mod:`navbench.report.pairs`). Method X *beats* Y when X's success is significantly higher
(Holm-adjusted p under 0.05, the direction from the test's own statistic); and, among the
methods no other beats on success, when X's SPL is significantly higher. In two stages, so that
a method that loses on success cannot knock out, on SPL alone, one that does not.

The *best set* of a condition is every method no other method beats. It is read off the whole
family of pairwise tests, Holm-corrected together; no single best is picked from the data first
and then tested against, so with probability at least 95 % no test in the family calls a
difference that is not there, and then every method that is truly as good as all the others is
in the set.

Equivalence is claimed only where TOST says so, against the stated margins; any other pair is
"not significantly different", with its n and the smallest difference it could have detected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from navbench.report.pairs import (
    ALPHA,
    Margins,
    Pair,
    condition_of,
    episodes_by_condition,
    pairwise,
)
from navbench.report.text import condition_title, interval_text, p_text
from navbench.schema import short_knowledge
from navbench.stats import Estimate, bootstrap, spl_terms, success_rate
from navbench.stats.summaries import scenario_clusters

__all__ = ["ALPHA", "Standing", "condition_of", "sentences", "where_each_wins", "wins_rows"]


@dataclass(frozen=True)
class Versus:
    """A pair seen from one method: its difference from ``other`` (this minus other)."""

    other: str
    pair: Pair
    sign: int
    """+1 when this method is ``pair.a``, -1 when it is ``pair.b``."""

    def difference(self, metric: str) -> Estimate:
        e = self.pair.differences[metric].estimate
        return e if self.sign > 0 else _negated(e)

    def significant(self, metric: str) -> int:
        """+1 when this method is significantly higher, -1 lower, 0 neither."""
        return self.sign * self.pair.significant(metric)


@dataclass(frozen=True)
class Standing:
    """One method in one condition."""

    condition: str
    method: str
    episodes: int
    success: Estimate
    spl: Estimate
    best: bool
    """No other method of the condition beats it."""
    reference: str
    """The condition's leader: of the best set, the highest success (SPL breaks ties)."""
    versus: Versus | None
    """This method against the leader (``None`` for the leader)."""
    beaten_by: tuple[str, ...]
    knowledge: str = "undeclared"
    """What the method was given (the rows' ``knowledge``)."""

    @property
    def verdict(self) -> str:
        if self.versus is None:
            return "best (leads)"
        v, ref = self.versus, self.reference
        if self.best:
            return "best, " + _relation(v, ref)
        if v.significant("success") < 0:
            return f"below {ref} in success, {interval_text(v.difference('success'), '+.2f')}"
        if ref in self.beaten_by:
            return f"below {ref} in SPL, {interval_text(v.difference('spl'), '+.3f')}"
        return f"beaten by {', '.join(self.beaten_by)}; against {ref}: " + _relation(v, ref)


def _relation(v: Versus, reference: str) -> str:
    """How a method that ``reference`` does not beat stands to it."""
    if v.pair.equivalent("success") and v.pair.equivalent("spl"):
        return f"equivalent to {reference} (TOST)"
    detectable = _detectable(v.pair.differences["success"].detectable)
    return (
        f"not significantly different from {reference} (n = {v.pair.episodes}, smallest "
        f"detectable success difference {detectable})"
    )


def where_each_wins(
    rows: Sequence[Mapping[str, Any]],
    margins: Margins | None = None,
    pairs: Sequence[Pair] | None = None,
) -> list[Standing]:
    """A standing per (condition, method), conditions and methods in the order they appear.
    ``pairs`` is :func:`pairwise` of the same rows and margins when the caller has it already
    (its tests are most of the cost)."""
    pairs = pairwise(rows, margins) if pairs is None else pairs
    knows = {(condition_of(r), r["algorithm"]): r.get("knowledge") for r in rows}
    out = []
    for condition, methods in episodes_by_condition(rows).items():
        versus = _versus(condition, pairs)
        estimates = {m: _estimates(eps) for m, eps in methods.items()}
        beaten_by = _beaten_by(methods, versus.get)
        best = [m for m in methods if not beaten_by[m]]
        leader = max(best, key=lambda m: tuple(_value(e) for e in estimates[m]))
        for method, episodes in methods.items():
            out.append(
                Standing(
                    condition,
                    method,
                    len(episodes),
                    *estimates[method],
                    method in best,
                    leader,
                    None if method == leader else versus[method][leader],
                    beaten_by[method],
                    str(knows.get((condition, method)) or "undeclared"),
                )
            )
    return out


def _beaten_by(methods: Sequence[str], versus: Any) -> dict[str, tuple[str, ...]]:
    """Who beats each method: first on success; then, among the methods no one beats on success
    (whose success no other method's is significantly above), on SPL. In two stages, since a
    method that loses on success cannot knock out, on SPL, one that does not."""
    on_success = {
        m: tuple(o for o, v in (versus(m) or {}).items() if v.significant("success") < 0)
        for m in methods
    }
    # The highest success is never significantly below another's, so this is never empty.
    first = [m for m in methods if not on_success[m]]
    on_spl = {
        m: tuple(o for o in first if o != m and (versus(m) or {})[o].significant("spl") < 0)
        for m in first
    }
    if all(on_spl[m] for m in first):  # a cycle of SPL wins: the success stage decides
        on_spl = {m: () for m in first}
    return {m: on_success[m] + on_spl.get(m, ()) for m in methods}


def _versus(condition: str, pairs: Sequence[Pair]) -> dict[str, dict[str, Versus]]:
    """``method -> other -> Versus`` over the condition's pairs."""
    out: dict[str, dict[str, Versus]] = {}
    for p in pairs:
        if p.condition == condition:
            out.setdefault(p.a, {})[p.b] = Versus(p.b, p, 1)
            out.setdefault(p.b, {})[p.a] = Versus(p.a, p, -1)
    return out


def _estimates(episodes: Mapping[Any, Mapping[str, Any]]) -> tuple[Estimate, Estimate]:
    """Success and SPL, with the scenario as the unit (planner seeds are not episodes)."""
    rows = list(episodes.values())
    success = success_rate([r["success"] for r in rows], clusters=scenario_clusters(rows))
    with_optimum = [r for r in rows if spl_terms([r])]
    spl = bootstrap(spl_terms(with_optimum), clusters=scenario_clusters(with_optimum))
    return success, spl


def _value(estimate: Estimate) -> float:
    return -math.inf if estimate.value is None else estimate.value


def sentences(standings: Sequence[Standing]) -> dict[str, str]:
    """Per condition, one plain sentence: who is best there, and by how much they lead."""
    by_condition: dict[str, list[Standing]] = {}
    for s in standings:
        by_condition.setdefault(s.condition, []).append(s)
    return {c: _sentence(c, group) for c, group in by_condition.items()}


def _sentence(condition: str, group: Sequence[Standing]) -> str:
    best = [s for s in group if s.best]
    rest = [s for s in group if not s.best]
    n = max(s.episodes for s in group)
    lead = next(s for s in group if s.versus is None)
    named = ", ".join(f"{s.method} ({s.success.value:.2f})" for s in best)
    if len(best) == 1:
        text = f"{condition_title(condition)}, n = {n} episodes: {lead.method} is best, "
        text += f"with success {interval_text(lead.success)}"
    else:
        text = f"{condition_title(condition)}, n = {n} episodes: no method beats {named}"
        equivalent = [s for s in best if s.versus and "equivalent" in s.verdict]
        if equivalent and len(equivalent) == len(best) - 1:
            text += ", and TOST finds them equivalent"
        else:
            detectable = [s.versus.pair.differences["success"].detectable for s in best if s.versus]
            shown = max((d for d in detectable if d is not None), default=None)
            if shown is not None:
                text += f" (at this n no success difference under {shown:.2f} could be detected)"
    behind, beaten = [], []
    for s in sorted(rest, key=lambda s: -_value(s.success)):
        if s.versus is not None and s.versus.significant("success") < 0:
            behind.append(f"{s.method} by {_points(s.versus.difference('success'))} in success")
        elif s.versus is not None and lead.method in s.beaten_by:
            behind.append(
                f"{s.method} by {_points(s.versus.difference('spl'), 3)} in SPL (its success "
                f"{s.success.value:.2f}, not significantly different)"
            )
        else:
            beaten.append(f"{s.method} is beaten by {' and '.join(s.beaten_by)}")
    if behind:
        text += f"; {lead.method} leads " + ", ".join(behind)
    if beaten:
        text += "; " + "; ".join(beaten)
    return text + "."


def _detectable(value: float | None) -> str:
    return "n/a (too few episodes)" if value is None else f"{value:.2f}"


def _points(difference: Estimate, digits: int = 2) -> str:
    """A leader's margin, positive: ``0.12 [0.08, 0.16]``."""
    return interval_text(_negated(difference), f".{digits}f")


def _negated(e: Estimate) -> Estimate:
    """The difference the other way round: B minus A, its interval flipped."""
    if e.value is None:
        return e
    return Estimate(
        -e.value, None if e.high is None else -e.high, None if e.low is None else -e.low, e.n
    )


HEADER = (
    "condition",
    "method",
    "given",
    "episodes",
    "success (95 % CI)",
    "SPL (95 % CI)",
    "in the best set",
    "vs the leader: solved only by the leader / only by this",
    "McNemar p (Holm)",
    "Wilcoxon p on SPL (Holm)",
    "smallest detectable success difference",
    "verdict",
)


def wins_rows(standings: Sequence[Standing]) -> list[list[str]]:
    """The table's cells, one row per standing."""
    out = []
    for s in standings:
        v = s.versus
        discordant = "—"
        if v is not None:
            only = v.pair.discordant if v.sign > 0 else v.pair.discordant[::-1]
            discordant = f"{only[1]} / {only[0]}"
        out.append(
            [
                condition_title(s.condition),
                s.method,
                short_knowledge(s.knowledge),
                str(s.episodes),
                interval_text(s.success),
                interval_text(s.spl),
                "yes" if s.best else "no",
                discordant,
                "—" if v is None else p_text(v.pair.differences["success"].p),
                "—" if v is None else p_text(v.pair.differences["spl"].p),
                "—" if v is None else _detectable(v.pair.differences["success"].detectable),
                s.verdict,
            ]
        )
    return out
