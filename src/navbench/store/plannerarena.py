"""Results folders as OMPL's benchmark database, the one Planner Arena opens.

The schema is OMPL's (``ompl_benchmark_statistics.py``), as Planner Arena 1.0's
``load_database`` reads it:

- ``experiments``: one per (results folder, suite, condition). Its first twelve columns are
  OMPL's, in OMPL's order (Planner Arena takes every column after them as a parameter of the
  problem, offered as a filter): here the condition's difficulty and variation, and every
  environment field whose value differs between the experiments exported together;
- ``plannerConfigs``: one per method and configuration (a recipe's training seeds are one
  configuration each), its settings as JSON;
- ``enums``: ``status``, the outcomes, numbered in :data:`navbench.schema.OUTCOMES`' order;
- ``runs``: one per episode row: ``status``, ``solved``, the episode's SPL term (success x
  optimum / max(path, optimum), where the optimum is known), and every numeric column of the
  schema under its own name;
- ``progress``: empty (navbench records no anytime progress).

``version`` is navbench's release and commit, so that Planner Arena's regression page orders
runs of several commits.
"""

from __future__ import annotations

import json
import sqlite3
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.io import atomic_file
from navbench.schema import NUMERIC_COLUMNS, OUTCOMES
from navbench.stats.intervals import spl_terms
from navbench.store.columnar import folder_rows, read_manifest

#: OMPL's experiment columns, in the order Planner Arena counts them.
EXPERIMENT_COLUMNS = (
    ("id", "INTEGER PRIMARY KEY AUTOINCREMENT"),
    ("name", "VARCHAR(512)"),
    ("totaltime", "REAL"),
    ("timelimit", "REAL"),
    ("memorylimit", "REAL"),
    ("runcount", "INTEGER"),
    ("version", "VARCHAR(128)"),
    ("hostname", "VARCHAR(1024)"),
    ("cpuinfo", "TEXT"),
    ("date", "DATETIME"),
    ("seed", "INTEGER"),
    ("setup", "TEXT"),
)

#: What a status number means, as the enums table says it.
STATUS_DESCRIPTIONS = {
    "goal": "reached the goal (success)",
    "collision": "collided",
    "timeout": "reached the step limit",
    "tracking_timeout": "a plan was found, but driving it reached the step limit",
    "no_path": "the planner found or proved no path",
    "budget": "the planner ran out of its budget",
    "infeasible": "the exact solver proved that no path exists",
    "error": "the method raised",
}


def export(folders: Sequence[Path], database: Path) -> dict[str, int]:
    """Write the Planner Arena database of ``folders`` to ``database`` (replacing it, at once);
    returns how many experiments, configurations and runs it holds.

    Raises:
        InputError: when a folder is no results folder, or has no manifest.
    """
    sources = [_source(Path(folder)) for folder in folders]
    experiments = _experiments(sources)
    with atomic_file(database) as tmp:
        connection = sqlite3.connect(tmp)
        try:
            counts = _write(connection, experiments)
            connection.commit()
        finally:
            connection.close()
    return counts


def _source(folder: Path) -> tuple[Path, dict[str, Any], list[dict[str, Any]]]:
    manifest = read_manifest(folder)
    if manifest is None:
        raise InputError(
            f"{folder}: no manifest.json (a results folder of navbench benchmark keeps one: "
            "the software, commit and machine behind its rows)"
        )
    return folder, manifest, folder_rows(folder)


def version_of(manifest: dict[str, Any]) -> str:
    """navbench's release and the commit's first 9 digits (``0.2.0+g1a2b3c4d5``), so that two
    commits of one development version stay apart."""
    version = str(manifest.get("navbench_version") or "unknown")
    commit = str(manifest.get("git_commit") or "")
    if not commit:
        return version
    return f"{version}+g{commit[:9]}"


def _experiments(
    sources: Sequence[tuple[Path, dict[str, Any], list[dict[str, Any]]]],
) -> list[dict[str, Any]]:
    """One experiment per (folder, suite, condition), with its rows and run configurations."""
    found: dict[tuple[str, str, str, str], dict[str, Any]] = {}
    for folder, manifest, rows in sources:
        runs = {run["run_id"]: run for run in (manifest.get("runs") or {}).values()}
        for row in rows:
            variation = str(row.get("variation") or "default")
            key = (str(folder), str(row.get("suite") or ""), str(row["difficulty"]), variation)
            run = runs.get(str(row.get("run_id")), {})
            experiment = found.setdefault(
                key,
                {"manifest": manifest, "run": run, "rows": [], "difficulty": key[2]},
            )
            experiment["variation"] = variation
            experiment["rows"].append(row)
    return list(found.values())


def _parameters(experiments: Sequence[dict[str, Any]]) -> list[str]:
    """The environment fields whose values differ between the experiments."""
    values: dict[str, set[str]] = {}
    for experiment in experiments:
        for field, value in (experiment["run"].get("env") or {}).items():
            values.setdefault(field, set()).add(json.dumps(value, sort_keys=True))
    named = {field for experiment in experiments for field in experiment["run"].get("env", {})}
    return sorted(f for f in named if len(values.get(f, ())) > 1)


def _write(connection: sqlite3.Connection, experiments: Sequence[dict[str, Any]]) -> dict[str, int]:
    parameters = _parameters(experiments)
    extra = [("difficulty", "TEXT"), ("variation", "TEXT")] + [(p, "TEXT") for p in parameters]
    columns = ", ".join(f'"{name}" {kind}' for name, kind in (*EXPERIMENT_COLUMNS, *extra))
    connection.execute(f"CREATE TABLE experiments ({columns})")
    connection.execute(
        "CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, "
        "name VARCHAR(512) NOT NULL, settings TEXT)"
    )
    connection.execute(
        "CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, "
        "PRIMARY KEY (name, value))"
    )
    attributes = ["status", "solved", "spl", *NUMERIC_COLUMNS]
    run_columns = ", ".join(
        f"{_quoted(a)} {'INTEGER' if a in ('status', 'solved') else 'REAL'}" for a in attributes
    )
    connection.execute(
        "CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, "
        f"plannerid INTEGER, {run_columns}, "
        "FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE, "
        "FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE)"
    )
    connection.execute(
        "CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time), "
        "FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)"
    )
    connection.executemany(
        "INSERT INTO enums VALUES ('status', ?, ?)",
        [(i, STATUS_DESCRIPTIONS[o]) for i, o in enumerate(OUTCOMES)],
    )
    planners: dict[tuple[str, str], int] = {}
    runs = 0
    for experiment in experiments:
        experiment_id = _insert_experiment(connection, experiment, parameters)
        for row in experiment["rows"]:
            planner_id = _planner(connection, planners, experiment, row)
            spl = spl_terms([row])
            values = [_status(row), int(bool(row["success"])), spl[0] if spl else None]
            values += [_number(row.get(c)) for c in NUMERIC_COLUMNS]
            names = ", ".join(map(_quoted, ("experimentid", "plannerid", *attributes)))
            connection.execute(
                f"INSERT INTO runs ({names}) VALUES ({', '.join('?' * (2 + len(values)))})",
                [experiment_id, planner_id, *values],
            )
            runs += 1
    return {"experiments": len(experiments), "planners": len(planners), "runs": runs}


def _insert_experiment(
    connection: sqlite3.Connection, experiment: dict[str, Any], parameters: Sequence[str]
) -> int:
    manifest, run, rows = experiment["manifest"], experiment["run"], experiment["rows"]
    env = run.get("env") or {}
    times = [_number(r.get("planning_time_s")) or 0.0 for r in rows]
    suite = str(rows[0].get("suite") or "")
    name = f"{suite} · {experiment['difficulty']} / {experiment['variation']}"
    counts = Counter((str(r["algorithm"]), str(r["config_hash"])) for r in rows)
    values = [
        name,
        sum(times),
        # navbench limits an episode by steps, not seconds: the step cap stands in.
        float(env.get("max_steps") or 0),
        0.0,
        max(counts.values()),
        version_of(manifest),
        str(manifest.get("host") or ""),
        str(manifest.get("cpu") or ""),
        str(manifest.get("created") or ""),
        int(run.get("seed") or rows[0].get("seed") or 0),
        json.dumps(run, sort_keys=True),
        experiment["difficulty"],
        experiment["variation"],
        *[_parameter(env.get(p)) for p in parameters],
    ]
    names = [c for c, _ in EXPERIMENT_COLUMNS[1:]] + ["difficulty", "variation", *parameters]
    cursor = connection.execute(
        f"INSERT INTO experiments ({', '.join(map(_quoted, names))}) "
        f"VALUES ({', '.join('?' * len(values))})",
        values,
    )
    return int(cursor.lastrowid)


def _planner(
    connection: sqlite3.Connection,
    planners: dict[tuple[str, str], int],
    experiment: dict[str, Any],
    row: dict[str, Any],
) -> int:
    """The configuration's id, inserted the first time it is met."""
    label, config = str(row["algorithm"]), str(row["config_hash"])
    if (label, config) in planners:
        return planners[(label, config)]
    seed = row.get("training_seed")
    name = label if seed is None else f"{label} (training seed {int(seed)})"
    options = experiment["run"].get("algorithms") or {}
    settings = {
        "config_hash": config,
        "method": row.get("method"),
        "knowledge": row.get("knowledge"),
        "settings": row.get("settings"),
        "options": next(
            (v for k, v in options.items() if experiment["run"].get("labels", {}).get(k) == label),
            None,
        ),
    }
    cursor = connection.execute(
        "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
        (name, json.dumps(settings, sort_keys=True)),
    )
    planners[(label, config)] = int(cursor.lastrowid)
    return planners[(label, config)]


def _status(row: dict[str, Any]) -> int:
    outcome = str(row["outcome"])
    if outcome not in OUTCOMES:
        raise InputError(f"outcome {outcome!r} of a row is none of {', '.join(OUTCOMES)}")
    return OUTCOMES.index(outcome)


def _quoted(name: str) -> str:
    """A column name as SQL quotes it (navbench's names are plain words and underscores)."""
    return f'"{name}"'


def _parameter(value: Any) -> Any:
    """An environment field as an experiment's cell: nested values as JSON text."""
    return json.dumps(value, sort_keys=True) if isinstance(value, dict | list) else value


def _number(value: Any) -> float | None:
    return None if value is None else float(value)
