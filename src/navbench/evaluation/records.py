"""Results files: long-format episode rows and thesis-style summary rows (docs/results.md).

Every value that does not apply is written as an empty field, never as 0. Files are replaced
atomically (a temporary file, then a rename), and an existing file whose header differs from
navbench's is refused before anything is written.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from filelock import FileLock

from navbench.config import InputError
from navbench.io import escape_cell, write_atomic
from navbench.stats import spl


def format_value(value: Any) -> str:
    """CSV text of a value: empty for ``None`` or NaN, full precision for floats."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    if isinstance(value, str):
        return escape_cell(value)
    return str(value)


def read_rows(path: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    """The rows of an existing results file, refusing one whose header is not ``columns``, or
    that is not a readable CSV of such rows (a folder, binary content, a row of another
    length). A refused file is left untouched."""
    if not path.exists():
        return []
    untouched = "it was left untouched. Write to another --out folder or move the file away"
    if not path.is_file():
        raise InputError(f"{path} exists but is not a file; {untouched}")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            return _checked_rows(path, csv.reader(handle), columns, untouched)
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{path} is not a CSV results file ({exc}); {untouched}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None


def _checked_rows(
    path: Path, reader: Any, columns: Sequence[str], untouched: str
) -> list[dict[str, str]]:
    header = next(reader, None)
    if header is None:
        return []
    if tuple(header) != tuple(columns):
        missing = [c for c in columns if c not in header]
        extra = [c for c in header if c not in columns]
        detail = "; ".join(
            part
            for part in (
                f"missing {', '.join(missing)}" if missing else "",
                f"unexpected {', '.join(extra)}" if extra else "",
                "columns in another order" if not missing and not extra else "",
            )
            if part
        )
        raise InputError(f"{path} exists with a different header ({detail}); {untouched}")
    rows = []
    for number, row in enumerate(reader, start=2):
        if len(row) != len(columns):
            raise InputError(
                f"{path} line {number} has {len(row)} fields, the header {len(columns)}; "
                f"{untouched}"
            )
        rows.append(dict(zip(header, row)))
    return rows


def merge_rows(
    path: Path, columns: Sequence[str], new_rows: Iterable[Mapping[str, Any]], key: Sequence[str]
) -> int:
    """Add ``new_rows`` to the file at ``path`` (replacing rows with the same ``key``),
    atomically. Returns the number of rows in the file afterwards.

    The read, merge and write hold a lock on the file (``.<name>.lock`` beside it), so that two
    commands writing one results folder at once both keep their rows."""
    with FileLock(path.parent / f".{path.name}.lock"):
        return _merge_rows(path, columns, new_rows, key)


def _merge_rows(
    path: Path, columns: Sequence[str], new_rows: Iterable[Mapping[str, Any]], key: Sequence[str]
) -> int:
    existing = read_rows(path, columns)
    formatted = [{c: format_value(row.get(c)) for c in columns} for row in new_rows]
    replaced = {tuple(r[k] for k in key) for r in formatted}
    kept = [r for r in existing if tuple(r[k] for k in key) not in replaced]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(kept + formatted)
    write_atomic(path, buffer.getvalue())
    return len(kept) + len(formatted)


def summarise(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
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
    }


def seed_spread(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How much a sampling planner's results vary with its seed alone: over the scenarios it
    ran with several seeds, the mean of each scenario's standard deviation of success (0 or 1)
    and of solved path length (where two or more seeds solved it). ``None`` where one seed
    ran."""
    by_scenario: dict[str, list[Mapping[str, Any]]] = {}
    for r in rows:
        by_scenario.setdefault(str(r["scenario_hash"]), []).append(r)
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
