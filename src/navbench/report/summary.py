"""The summary table: one row per method, suite and variation, with intervals (the command
line prints it, in Markdown or for a terminal: :mod:`navbench.cli.tables`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from navbench.stats import Estimate, seed_spread, summarise_method
from navbench.stats.summaries import settings_used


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
    "given",
    "settings",
    "difficulty",
    "suite",
    "variation",
    "episodes",
    "lengths in",
    "success (95 % CI)",
    "path (solved)",
    "planned (solved)",
    "optimality ratio",
    "steps (solved)",
    "steps ratio",
    "planning ms",
    "SPL",
    "failures",
    "planner seeds: sd success / sd path",
    "success at 2x the cap",
    "mean clearance (solved)",
    "turning rad per length (solved)",
    "BARN score",
    "min gap to a mover",
    "near-miss steps",
    "fewest steps found - certified floor",
    "time s (solved)",
    "time ratio",
    "pedestrian collisions",
    "min gap to a pedestrian",
    "personal-space share of time",
    "personal-space entries per s",
    "pedestrian delay s (n)",
)


def markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """``header`` and ``rows`` as a Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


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
        digits = 2 if _unit(subset) == "m" else 1  # a centimetre, or a pixel
        failures = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "none"
        table.append(
            [
                method,
                str(subset[0].get("knowledge") or "undeclared"),
                settings_used(subset) or "—",
                difficulty,
                suite,
                variation,
                str(s["episodes"]),
                _unit(subset),
                fmt(s["success"], 2),
                fmt(s["path_length_mean"], digits),
                fmt(s["planned_length_mean"], digits),
                fmt(s["optimality_ratio_mean"], 3),
                fmt(s["steps_mean"], 1),
                fmt(s["steps_ratio_mean"], 3),
                fmt(s["planning_time_s_mean"], 2, 1000.0),
                "n/a" if s["spl"] is None else f"{s['spl']:.3f}",
                failures,
                _spread(seed_spread(subset)),
                fmt(s["extended_success"], 2),
                fmt(s["mean_clearance_mean"], digits),
                fmt(s["angle_over_length_mean"], 4 - digits + 1),
                fmt(s["barn_score_mean"], 3),
                fmt(s["min_mover_distance_mean"], digits),
                fmt(s["near_miss_steps_mean"], 1),
                _floor_gap(subset),
                fmt(s["time_s_mean"], 1),
                fmt(s["time_ratio_mean"], 3),
                fmt(s["pedestrian_collisions_mean"], 2),
                fmt(s["min_pedestrian_distance_mean"], digits),
                fmt(s["personal_space_share_mean"], 3),
                fmt(s["personal_space_entries_per_s_mean"], 3),
                _with_n(s["pedestrian_delay_s_mean"], 2),
            ]
        )
    return table


def _with_n(est: Estimate | None, digits: int) -> str:
    """An estimate with the number of scenarios behind it, where it applies."""
    shown = fmt(est, digits)
    return shown if est is None or est.value is None else f"{shown} (n = {est.n})"


def _unit(rows: Sequence[Mapping[str, Any]]) -> str:
    """The unit of the rows' lengths: ``px`` (the primitives'), ``m`` (the unicycle's)."""
    units = {str(r.get("length_unit") or "px") for r in rows}
    return units.pop() if len(units) == 1 else "px and m (mixed: do not average)"


def _floor_gap(rows: Sequence[Mapping[str, Any]]) -> str:
    """How far the lattice's fewest steps found may be from the true fewest: the mean and the
    largest of ``optimal_steps - optimal_steps_lower_bound`` over the scenarios that have both."""
    gaps = {
        r.get("scenario_hash"): r["optimal_steps"] - r["optimal_steps_lower_bound"]
        for r in rows
        if r.get("optimal_steps") is not None and r.get("optimal_steps_lower_bound") is not None
    }
    if not gaps:
        return "n/a"
    return f"{sum(gaps.values()) / len(gaps):.1f} (at most {max(gaps.values()):g})"


def _spread(spread: Mapping[str, Any]) -> str:
    """``K: sd / sd`` of a method run with K planner seeds, ``—`` for one seed."""
    if spread["seed_sd_success"] is None:
        return "—"
    px = spread["seed_sd_path_length"]
    return f"{spread['planner_seeds']}: {spread['seed_sd_success']:.2f} / " + (
        "n/a" if px is None else f"{px:.1f}"
    )


def summary_rows_table(summaries: Sequence[Mapping[str, Any]]) -> str:
    """A plain-text table of summary rows (``baselines.csv`` rows), as ``evaluate`` prints."""
    columns = [
        ("algorithm", "algorithm", "{}"),
        ("episodes", "episodes", "{}"),
        ("success", "success_rate", "{:.2f}"),
        ("mean path", "mean_path_length", "{:.2f}"),
        ("median", "median_path_length", "{:.2f}"),
        ("unit", "length_unit", "{}"),
        ("ratio", "mean_optimality_ratio", "{:.3f}"),
        ("steps", "mean_steps", "{:.1f}"),
        ("steps ratio", "mean_steps_ratio", "{:.3f}"),
        ("time s", "mean_time_s", "{:.1f}"),
        ("time ratio", "mean_time_ratio", "{:.3f}"),
        ("reward", "mean_reward", "{:.1f}"),
        ("nodes", "mean_nodes_expanded", "{:.1f}"),
        ("plan ms", "mean_planning_time_s", "{:.1f}"),
        ("settings", "settings", "{}"),
    ]
    header = [c[0] for c in columns]
    body = []
    for s in summaries:
        cells = []
        for _, key, fmt in columns:
            value = s.get(key)
            if key == "mean_planning_time_s" and value is not None:
                value *= 1000
            cells.append("—" if value in (None, "") else fmt.format(value))
        body.append(cells)
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in body]
    return "\n".join(lines)
