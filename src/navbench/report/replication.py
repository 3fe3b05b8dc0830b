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
    ground_again: str | None = None
    """The ground of the second range's verdict between the two, where it has one."""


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
    second_standings = where_each_wins(second)
    again = {(v.condition, v.winner, v.loser): v.ground for v in verdicts(second_standings)}
    present = {(s.condition, s.method) for s in second_standings}
    out = []
    for v in verdicts(where_each_wins(first)):
        forward, backward = (v.condition, v.winner, v.loser), (v.condition, v.loser, v.winner)
        if (v.condition, v.winner) not in present or (v.condition, v.loser) not in present:
            out.append(Replication(v, "absent"))
        elif forward in again:
            out.append(Replication(v, "held", again[forward]))
        elif backward in again:
            out.append(Replication(v, "reversed", again[backward]))
        else:
            out.append(Replication(v, "not significant"))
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
        text += " Those that did not hold: " + "; ".join(_failed_text(r) for r in failed)
        text += "."
    return text


def _ground(ground: str | None) -> str:
    return "success" if ground == "success" else "mean SPL"


def _failed_text(replication: Replication) -> str:
    """A verdict that did not hold, and what the second range said instead."""
    v = replication.verdict
    text = (
        f"{v.winner} over {v.loser} ({condition_title(v.condition)}, on {_ground(v.ground)}: "
        f"{replication.outcome}"
    )
    if replication.outcome == "reversed":
        again = replication.ground_again
        text += f", {v.loser} higher in {_ground(again)} there"
        text += "" if again == "success" else ", equivalent in success"
    return text + ")"
