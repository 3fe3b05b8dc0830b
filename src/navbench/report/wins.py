"""Who wins where: per condition, the set of best methods, a verdict for every method, a compact
table and one sentence a reader can quote.

A *condition* is the rows of one profile under one environment variation (``hard / default``
is the thesis comparison; ``hard-random / random-moving`` is random tasks among moving
obstacles). Every pair of its methods is compared on the same scenarios
(:mod:`navbench.report.pairs`). The decision rule, and nothing else, makes the verdicts:

- method X *beats* Y when X's success is significantly higher;
- or, when the two are *equivalent in success* (TOST against the stated margin), when X's
  mean SPL is significantly higher.

Without equivalence in success an SPL difference decides nothing: a success gap the episodes
cannot detect is no licence to judge on SPL alone. "Significantly" means under 0.05 after
Holm's correction over one family: every verdict test (success, mean SPL and both TOSTs) of
every pair of every condition of the table, so that with probability at least 95 % no
verdict of the table is wrong.

The *best set* of a condition is every method no other method beats. It is read off the whole
family; no single best is picked from the data first and then tested against. Equivalence is
claimed only where TOST says so; any other pair is "not significantly different", with the
smallest difference its scenarios could have detected. Where the scenarios are too few for any
success difference to be significant after the correction, the condition says so instead of
naming a best set.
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
    training_seeds,
)
from navbench.report.text import condition_title, interval_text, p_text
from navbench.schema import short_knowledge
from navbench.stats import Estimate, bootstrap, spl_terms, success_rate
from navbench.stats.summaries import scenario_clusters

__all__ = [
    "ALPHA",
    "Standing",
    "condition_of",
    "decision_statement",
    "leading_rows",
    "sentences",
    "where_each_wins",
    "wins_rows",
]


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

    def beaten_on(self) -> str | None:
        """How ``other`` beats this method by the decision rule: ``success``, ``spl`` (equivalent
        in success, significantly higher in mean SPL), or ``None``."""
        if self.significant("success") < 0:
            return "success"
        if self.pair.equivalent("success") and self.significant("spl") < 0:
            return "spl"
        return None


@dataclass(frozen=True)
class Standing:
    """One method in one condition."""

    condition: str
    method: str
    episodes: int
    """Scenarios the method ran."""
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
    seeds: int = 1
    """Training seeds behind the rows (a learned recipe's; 1 for any other method)."""
    beaten_on: tuple[str, ...] = ()
    """For each of ``beaten_by``, how: ``success`` or ``spl``."""
    decidable: bool = True
    """Whether the condition's scenarios could call any success difference significant."""

    @property
    def name(self) -> str:
        """The method as sentences name it: a recipe with its seeds, ``ppo (3 seeds)``."""
        return self.method if self.seeds <= 1 else f"{self.method} ({self.seeds} seeds)"

    @property
    def verdict(self) -> str:
        if not self.decidable:
            return "too few scenarios to decide"
        if self.versus is None:
            return "best (leads)"
        v, ref = self.versus, self.reference
        if self.best:
            return "best, " + _relation(v, ref)
        how = dict(zip(self.beaten_by, self.beaten_on))
        if how.get(ref) == "success":
            return f"below {ref} in success, {interval_text(v.difference('success'), '+.2f')}"
        if how.get(ref) == "spl":
            return (
                f"below {ref} in mean SPL, {interval_text(v.difference('spl'), '+.3f')} "
                "(equivalent in success)"
            )
        return f"beaten by {', '.join(self.beaten_by)}; against {ref}: " + _relation(v, ref)


def _relation(v: Versus, reference: str) -> str:
    """How a method that ``reference`` does not beat stands to it."""
    if v.pair.equivalent("success") and v.pair.equivalent("spl"):
        return f"equivalent to {reference} in success and mean SPL (TOST)"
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
        beaten = _beaten_by(methods, versus.get)
        best = [m for m in methods if not beaten[m]]
        leader = max(best, key=lambda m: tuple(_value(e) for e in estimates[m]))
        decidable = any(
            v.pair.differences["success"].detectable is not None
            for others in versus.values()
            for v in others.values()
        )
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
                    tuple(o for o, _ in beaten[method]),
                    str(knows.get((condition, method)) or "undeclared"),
                    training_seeds(episodes),
                    tuple(how for _, how in beaten[method]),
                    decidable or len(methods) == 1,
                )
            )
    return out


def _beaten_by(methods: Sequence[str], versus: Any) -> dict[str, tuple[tuple[str, str], ...]]:
    """Who beats each method by the decision rule, and how. Should every method be beaten (a
    cycle: X over Y on success, Y over Z and Z over X on SPL, each pair equivalent in
    success), the success verdicts alone decide the best set."""
    out = {}
    for m in methods:
        pairs = (versus(m) or {}).items()
        out[m] = tuple((o, how) for o, v in pairs if (how := v.beaten_on()) is not None)
    if all(out[m] for m in methods):
        out = {m: tuple(b for b in out[m] if b[1] == "success") for m in methods}
    return out


def _versus(condition: str, pairs: Sequence[Pair]) -> dict[str, dict[str, Versus]]:
    """``method -> other -> Versus`` over the condition's pairs."""
    out: dict[str, dict[str, Versus]] = {}
    for p in pairs:
        if p.condition == condition:
            out.setdefault(p.a, {})[p.b] = Versus(p.b, p, 1)
            out.setdefault(p.b, {})[p.a] = Versus(p.a, p, -1)
    return out


def _estimates(episodes: Mapping[Any, Sequence[Mapping[str, Any]]]) -> tuple[Estimate, Estimate]:
    """Success and SPL, with the scenario as the unit (planner seeds and a recipe's training
    seeds are not episodes: the cluster bootstrap resamples scenarios)."""
    rows = [r for group in episodes.values() for r in group]
    success = success_rate([r["success"] for r in rows], clusters=scenario_clusters(rows))
    with_optimum = [r for r in rows if spl_terms([r])]
    spl = bootstrap(spl_terms(with_optimum), clusters=scenario_clusters(with_optimum))
    return success, spl


def _value(estimate: Estimate) -> float:
    return -math.inf if estimate.value is None else estimate.value


def _by_condition(standings: Sequence[Standing]) -> dict[str, list[Standing]]:
    groups: dict[str, list[Standing]] = {}
    for s in standings:
        groups.setdefault(s.condition, []).append(s)
    return groups


def sentences(standings: Sequence[Standing]) -> dict[str, str]:
    """Per condition, one plain sentence: who is best there, whom they beat and by how much,
    and what each method was given where that differs."""
    return {c: _sentence(c, group) for c, group in _by_condition(standings).items()}


def _best_names(group: Sequence[Standing]) -> str:
    best = sorted((s for s in group if s.best), key=lambda s: -_value(s.success))
    return ", ".join(f"{s.name} ({s.success.value:.2f})" for s in best)


def _smallest_detectable(group: Sequence[Standing]) -> float | None:
    """The smallest success difference the condition's pairs with the leader could detect."""
    values = [
        s.versus.pair.differences["success"].detectable
        for s in group
        if s.versus is not None and s.versus.pair.differences["success"].detectable is not None
    ]
    return max(values, default=None)


def _sentence(condition: str, group: Sequence[Standing]) -> str:
    n = max(s.episodes for s in group)
    head = f"{condition_title(condition)}, n = {n}"
    if not group[0].decidable:
        return (
            f"{head}: too few scenarios to tell any two methods apart after the correction "
            "(a success difference would need more scenarios solved by one method only than "
            "there are)."
        )
    lead = next(s for s in group if s.versus is None)
    best = [s for s in group if s.best]
    text = f"{head}: best {_best_names(group)}"
    if len(best) > 1:
        equivalent = [s for s in best if s.versus and s.versus.pair.equivalent("success")]
        if len(equivalent) == len(best) - 1 and all(
            s.versus.pair.equivalent("spl") for s in equivalent if s.versus
        ):
            text += ", equivalent in success and mean SPL (TOST)"
        elif (shown := _smallest_detectable(group)) is not None:
            text += f" (no success difference under {shown:.2f} detectable)"
    behind, beaten = [], []
    for s in sorted((s for s in group if not s.best), key=lambda s: -_value(s.success)):
        how = dict(zip(s.beaten_by, s.beaten_on)).get(lead.method)
        if how == "success" and s.versus is not None:
            behind.append(f"{s.name} in success by {_points(s.versus.difference('success'))}")
        elif how == "spl" and s.versus is not None:
            behind.append(
                f"{s.name} in mean SPL by {_points(s.versus.difference('spl'), 3)}, equal in "
                "success"
            )
        else:
            beaten.append(f"{s.name} is beaten by {' and '.join(s.beaten_by)}")
    if behind:
        text += f"; {lead.name} beats " + ", ".join(behind)
    if beaten:
        text += "; " + "; ".join(beaten)
    given = _given(group)
    return text + "." + (f" Given: {given}." if given else "")


def _given(group: Sequence[Standing]) -> str:
    """What the methods were given, grouped, when they were not all given the same."""
    kinds: dict[str, list[str]] = {}
    for s in group:
        kinds.setdefault(_given_words(s.knowledge), []).append(s.method)
    if len(kinds) < 2:
        return ""
    return "; ".join(f"{', '.join(methods)}: {words}" for words, methods in kinds.items())


def _given_words(knowledge: str) -> str:
    """A declaration's map part, and what it is told of pedestrians where that is declared."""
    parts = dict(part.split(": ", 1) for part in str(knowledge).split("; ") if ": " in part)
    words = short_knowledge(knowledge)
    seen = parts.get("pedestrians")
    if seen is None:
        return words
    if "exact" in seen and "nearest" not in seen:
        told = "every pedestrian's exact state"
    elif "nearest" in seen:
        sight = "those it sees" if "those it sees" in seen else "through walls"
        told = f"its rays and the nearest pedestrians' states, {sight}"
    else:
        told = "pedestrians by its rays"
    if "pedestrians' own" in parts.get("crowd model", ""):
        told += ", the crowd's own model"
    return f"{words}, {told}"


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


def decision_statement(pairs: Sequence[Pair]) -> str:
    """The rule and its error budget, as the report and the README state them over ``pairs``."""
    if not pairs:
        return "One method per condition: nothing to compare."
    family = pairs[0].family
    level = f"{family.confidence:.6f}".rstrip("0")
    return (
        "A method beats another when its success is significantly higher, or, when the two "
        "are equivalent in success (TOST), when its mean SPL is significantly higher. "
        f"{family.tests} tests (success, mean SPL and both equivalence tests of {len(pairs)} "
        "pairs, every condition of these rows) are one Holm family, so that with probability "
        "at least 95 % no verdict here is wrong; every interval beside a verdict is "
        f"simultaneous at that level (each at {level}, Bonferroni)."
    )


#: The compact table that leads the report and the README: one row per condition.
LEADING_HEADER = (
    "condition",
    "n",
    "best set (success)",
    "smallest detectable success difference",
)


def leading_rows(standings: Sequence[Standing]) -> list[list[str]]:
    """One row per condition: its best set with each member's success, its scenarios and the
    smallest success difference they could detect after the correction."""
    out = []
    for condition, group in _by_condition(standings).items():
        n = str(max(s.episodes for s in group))
        if not group[0].decidable:
            out.append([condition_title(condition), n, "too few scenarios to decide", "none"])
            continue
        shown = _smallest_detectable(group)
        detectable = "n/a" if shown is None else f"{shown:.2f}"
        out.append([condition_title(condition), n, _best_names(group), detectable])
    return out


HEADER = (
    "condition",
    "method",
    "given",
    "scenarios",
    "training seeds",
    "success (95 % CI)",
    "SPL (95 % CI)",
    "in the best set",
    "vs the leader: solved only by the leader / only by this",
    "success p (Holm)",
    "mean SPL p (Holm)",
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
            discordant = f"{only[1]:g} / {only[0]:g}"
        out.append(
            [
                condition_title(s.condition),
                s.method,
                short_knowledge(s.knowledge),
                str(s.episodes),
                str(s.seeds),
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
