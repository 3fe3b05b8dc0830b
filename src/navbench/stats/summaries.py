"""Summaries of one method's episode rows: the report's (with intervals) and the thesis-style
summary row of ``baselines.csv``, the failures by outcome, and the spread across planner seeds.

Path length, steps and optimality are over *successful* episodes only: mixing failed runs'
short paths into a mean path length is what misled the thesis.
"""

from __future__ import annotations

import statistics
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from navbench.schema import scenario_key
from navbench.stats.intervals import ALL_EPISODE_METRICS, METRICS, bootstrap, spl, success_rate


def failure_breakdown(rows: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    """Counts of every outcome other than ``goal``."""
    return dict(sorted(Counter(r["outcome"] for r in rows if r["outcome"] != "goal").items()))


def summarise_method(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success, SPL, failures and the bootstrap estimates of :data:`METRICS` of one method.
    The scenario is the unit of every interval: a scenario run with several planner seeds is
    one cluster (its mean success; a cluster bootstrap of the metrics)."""
    solved = [r for r in rows if r["success"]]
    clusters = scenario_clusters(rows)
    solved_clusters = [c for c, r in zip(clusters, rows) if r["success"]]
    summary: dict[str, Any] = {
        "episodes": len(rows),
        "success": success_rate([r["success"] for r in rows], clusters=clusters),
        "spl": spl(rows),
        "failures": failure_breakdown(rows),
    }
    extended = [
        r["success"] if r.get("extended_success") is None else r["extended_success"] for r in rows
    ]
    summary["extended_success"] = success_rate(extended, clusters=clusters)
    for metric in METRICS:
        values = [r.get(metric) for r in solved]
        summary[f"{metric}_mean"] = bootstrap(values, "mean", clusters=solved_clusters)
        summary[f"{metric}_median"] = bootstrap(values, "median", clusters=solved_clusters)
    for metric in ALL_EPISODE_METRICS:
        summary[f"{metric}_mean"] = bootstrap([r.get(metric) for r in rows], clusters=clusters)
    return summary


def scenario_clusters(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Each row's scenario (:func:`~navbench.schema.scenario_key`), the unit its intervals
    resample (a row without a scenario hash is its own)."""
    return [
        "/".join(scenario_key(r)) if r.get("scenario_hash") else f"row {i}"
        for i, r in enumerate(rows)
    ]


def settings_used(rows: Sequence[Mapping[str, Any]]) -> str:
    """The distinct ``settings`` of ``rows`` (the grid, budget and step the map chose), joined;
    empty when none of them has any."""
    return " / ".join(sorted({str(r.get("settings") or "") for r in rows} - {""}))


def baseline_row(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One summary row over the episode rows of one (run, algorithm).

    Path length, steps and optimality are averaged over *successful* episodes only; mixing
    failed runs' short paths into a mean path length is what misled the thesis. Reward is
    averaged over all episodes, nodes over all planning queries that report them.
    """
    first = rows[0]
    solved = [r for r in rows if r["success"]]
    outcomes = [r["outcome"] for r in rows]

    def mean(values: Iterable[Any]) -> float | None:
        values = [v for v in values if v is not None]
        return statistics.fmean(values) if values else None

    def median(values: Iterable[Any]) -> float | None:
        values = [v for v in values if v is not None]
        return statistics.median(values) if values else None

    return {
        "algorithm": first["algorithm"],
        "difficulty": first["difficulty"],
        "episodes": len(rows),
        "success_rate": len(solved) / len(rows),
        "mean_path_length": mean(r["path_length"] for r in solved),
        "median_path_length": median(r["path_length"] for r in solved),
        "mean_steps": mean(r["steps"] for r in solved),
        "mean_reward": mean(r["reward"] for r in rows),
        "mean_nodes_expanded": mean(r["nodes_expanded"] for r in rows),
        "suite": first["suite"],
        "run_id": first["run_id"],
        "successes": len(solved),
        "collisions": outcomes.count("collision"),
        "timeouts": outcomes.count("timeout"),
        "tracking_timeouts": outcomes.count("tracking_timeout"),
        "no_path": outcomes.count("no_path"),
        "budget": outcomes.count("budget"),
        "infeasible": outcomes.count("infeasible"),
        "errors": outcomes.count("error"),
        "mean_planned_length": mean(
            r["planned_length"] for r in rows if r["outcome"] not in ("no_path", "budget", "error")
        ),
        "mean_optimality_ratio": mean(r["optimality_ratio"] for r in solved),
        "mean_steps_ratio": mean(r.get("steps_ratio") for r in solved),
        "spl": spl(rows),
        "mean_planning_time_s": mean(r["planning_time_s"] for r in rows),
        "mean_decision_time_s": mean(r["decision_time_s"] for r in rows),
        "config_hash": first["config_hash"],
        "navbench_version": first["navbench_version"],
        **seed_spread(rows),
        "length_unit": first.get("length_unit") or "px",
        "settings": settings_used(rows),
        "mean_time_s": mean(r.get("time_s") for r in solved),
        "mean_time_ratio": mean(r.get("time_ratio") for r in solved),
    }


def seed_spread(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How much a sampling planner's results vary with its seed alone: over the scenarios it
    ran with several seeds, the mean of each scenario's standard deviation of success (0 or 1)
    and of solved path length (where two or more seeds solved it). ``None`` where one seed
    ran."""
    by_scenario: dict[tuple[str, str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        by_scenario.setdefault(scenario_key(r), []).append(r)
    repeated = [group for group in by_scenario.values() if len(group) > 1]
    seeds = max((len(g) for g in by_scenario.values()), default=1)
    if not repeated:
        return {"planner_seeds": seeds, "seed_sd_success": None, "seed_sd_path_length": None}
    success = [statistics.pstdev([float(r["success"]) for r in g]) for g in repeated]
    lengths = [
        statistics.stdev(solved)
        for g in repeated
        if len(solved := [r["path_length"] for r in g if r["success"]]) > 1
    ]
    return {
        "planner_seeds": seeds,
        "seed_sd_success": statistics.fmean(success),
        "seed_sd_path_length": statistics.fmean(lengths) if lengths else None,
    }
