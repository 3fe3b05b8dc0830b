"""The summary table, in Markdown, ready to paste into a paper."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from navbench.stats import Estimate, summarise_method


def fmt(est: Estimate | None, digits: int = 1, scale: float = 1.0) -> str:
    """``value [low, high]``, or ``n/a`` when no episode supports it."""
    if est is None or est.value is None:
        return "n/a"
    value = f"{est.value * scale:.{digits}f}"
    if est.low is None or est.high is None:
        return value
    return f"{value} [{est.low * scale:.{digits}f}, {est.high * scale:.{digits}f}]"


COLUMNS = (
    "method",
    "difficulty",
    "suite",
    "variation",
    "episodes",
    "success (95 % CI)",
    "path px (solved)",
    "optimality ratio",
    "steps (solved)",
    "planning ms",
    "SPL",
    "failures",
)


def group_key(row: Mapping[str, Any]) -> tuple[str, str, str, str]:
    """Rows of one method on one suite under one environment variation belong together."""
    return (
        row["algorithm"],
        str(row["difficulty"]),
        str(row.get("suite") or ""),
        str(row.get("variation") or "default"),
    )


def summary_rows(rows: Sequence[Mapping[str, Any]]) -> list[list[str]]:
    """One table row per (method, suite, variation), in the order they first appear."""
    groups: dict[tuple[str, str, str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault(group_key(r), []).append(r)
    table = []
    for (method, difficulty, suite, variation), subset in groups.items():
        s = summarise_method(subset)
        failures = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "none"
        table.append(
            [
                method,
                difficulty,
                suite,
                variation,
                str(s["episodes"]),
                fmt(s["success"], 2),
                fmt(s["path_length_mean"], 1),
                fmt(s["optimality_ratio_mean"], 3),
                fmt(s["steps_mean"], 1),
                fmt(s["planning_time_s_mean"], 2, 1000.0),
                "n/a" if s["spl"] is None else f"{s['spl']:.3f}",
                failures,
            ]
        )
    return table


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a Markdown table; means over solved episodes with bootstrap intervals."""
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(r) + " |" for r in summary_rows(rows)]
    return "\n".join(lines)
