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
    "episodes",
    "success (95 % CI)",
    "path px (solved)",
    "optimality ratio",
    "steps (solved)",
    "planning ms",
    "SPL",
    "failures",
)


def summary_rows(rows: Sequence[Mapping[str, Any]]) -> list[list[str]]:
    """One table row per (method, difficulty), in the order they first appear."""
    keys = list(dict.fromkeys((r["algorithm"], str(r["difficulty"])) for r in rows))
    table = []
    for method, difficulty in keys:
        subset = [
            r for r in rows if r["algorithm"] == method and str(r["difficulty"]) == difficulty
        ]
        s = summarise_method(subset)
        failures = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "none"
        table.append(
            [
                method,
                difficulty,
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
