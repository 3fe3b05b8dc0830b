"""Which verdicts replicate: the "beats" verdicts of one range of test scenarios, judged again
on a second, independent range run with the same command.

Each verdict of the first range (X beats Y in a condition, on success or on mean SPL with
success equivalent) is looked up on the second, whose verdicts come from the same decision rule
under its own Holm family (:mod:`navbench.report.wins`):

- ``held``: X beats Y there too, on either ground;
- ``reversed``: Y beats X there;
- ``not significant``: neither beats the other there;
- ``absent``: the second range has no such condition or method.

A verdict that holds on a second range is one a reader may expect to hold on a third: the
share that held is the README's figure of how far its claims can be trusted to travel.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from navbench.report.text import condition_title
from navbench.report.wins import Standing, where_each_wins

#: What became of a verdict on the second range.
OUTCOMES = ("held", "reversed", "not significant", "absent")


@dataclass(frozen=True)
class Verdict:
    """``winner`` beats ``loser`` in ``condition``, on ``ground`` (``success`` or ``spl``)."""

    condition: str
    winner: str
    loser: str
    ground: str


@dataclass(frozen=True)
class Replication:
    verdict: Verdict
    outcome: str
    """One of :data:`OUTCOMES`."""


def verdicts(standings: Sequence[Standing]) -> list[Verdict]:
    """Every "beats" verdict of the standings, in their order."""
    return [
        Verdict(s.condition, winner, s.method, ground)
        for s in standings
        for winner, ground in zip(s.beaten_by, s.beaten_on)
    ]


def replicate(
    first: Sequence[Mapping[str, Any]], second: Sequence[Mapping[str, Any]]
) -> list[Replication]:
    """Each verdict of the rows ``first``, with what became of it on the rows ``second``."""
    again = {(v.condition, v.winner, v.loser) for v in verdicts(where_each_wins(second))}
    present = {(s.condition, s.method) for s in where_each_wins(second)}
    out = []
    for v in verdicts(where_each_wins(first)):
        if (v.condition, v.winner) not in present or (v.condition, v.loser) not in present:
            outcome = "absent"
        elif (v.condition, v.winner, v.loser) in again:
            outcome = "held"
        elif (v.condition, v.loser, v.winner) in again:
            outcome = "reversed"
        else:
            outcome = "not significant"
        out.append(Replication(v, outcome))
    return out


def counts(replications: Sequence[Replication]) -> dict[str, int]:
    """How many verdicts met each outcome."""
    return {o: sum(r.outcome == o for r in replications) for o in OUTCOMES}


def replication_sentence(replications: Sequence[Replication]) -> str:
    """The share that held, in one sentence, with what became of the rest."""
    n = counts(replications)
    tested = len(replications) - n["absent"]
    if tested == 0:
        return "The first range states no verdict that the second could test."
    share = n["held"] / tested
    text = (
        f'Of the {tested} verdicts "X beats Y" of the first range, {n["held"]} '
        f"({share:.0%}) held on the second, independent range"
    )
    text += f", {n['not significant']} were not significant there"
    text += f" and {n['reversed']} reversed."
    failed = [r for r in replications if r.outcome in ("reversed", "not significant")]
    if failed:
        text += " Those that did not hold: " + "; ".join(
            f"{r.verdict.winner} over {r.verdict.loser} ({condition_title(r.verdict.condition)}, "
            f"on {'success' if r.verdict.ground == 'success' else 'mean SPL'}: {r.outcome})"
            for r in failed
        )
        text += "."
    return text
