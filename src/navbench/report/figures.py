"""The figures of a report: comparison charts per condition and the gallery of failures, and
the whole report of a results folder assembled from them."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.evaluation.pool import WorkerPool, shared_or_own
from navbench.io import (
    FIGURE_DPI,
    env_level,
    inside,
    run_configurations,
    safe_file_name,
    write_atomic,
)
from navbench.registry import MethodOptions
from navbench.report.html import (
    build_report,
    figure_data_uri,
    figure_png,
    png_data_uri,
    provenance,
)
from navbench.report.pairs import Margins, condition_of
from navbench.report.text import condition_title
from navbench.scenarios import Scenario
from navbench.schema import scenario_key


def _condition(row: Mapping[str, Any]) -> tuple[str, str]:
    return str(row["difficulty"]), str(row.get("variation") or "default")


def comparison_figures(
    rows: Sequence[Mapping[str, Any]], folder: Path | None = None
) -> dict[str, str]:
    """One comparison chart per (difficulty, variation), as embedded pictures; also saved as
    ``comparison_<difficulty>[_<variation>].png`` in ``folder`` when given."""
    from navbench.plots.comparison import comparison_figure

    figures = {}
    for difficulty, variation in dict.fromkeys(_condition(r) for r in rows):
        subset = [r for r in rows if _condition(r) == (difficulty, variation)]
        label = difficulty if variation == "default" else f"{difficulty}, {variation}"
        title = condition_title(condition_of(subset[0]))
        fig, _ = comparison_figure(subset, title[:1].upper() + title[1:])
        # Drawn once, for the file and the page alike: a draw is most of a figure's cost.
        png = figure_png(fig, FIGURE_DPI)
        if folder is not None:
            name = safe_file_name(label.replace(", ", "_").replace(" ", "-"))
            write_atomic(inside(folder, f"comparison_{name}.png"), png)
        figures[f"Comparison of methods: {title}"] = png_data_uri(png)
    return figures


def swept_fields(runs: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The (dotted) environment fields whose value differs between ``runs``."""
    values: dict[str, set[str]] = {}
    for run in runs.values():
        for field, value in _flat(run.get("env", {})).items():
            values.setdefault(field, set()).add(repr(value))
    return sorted(f for f, seen in values.items() if len(seen) > 1)


def _flat(env: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(env, Mapping):
        return {}
    out = {}
    for key, value in env.items():
        name = f"{prefix}{key}"
        out.update(_flat(value, f"{name}.") if isinstance(value, Mapping) else {name: value})
    return out


def robustness_figure_of(
    rows: Sequence[Mapping[str, Any]], runs: Mapping[str, Mapping[str, Any]], field: str
) -> Any:
    """The robustness curve of ``field``, each row at the level its run was configured with.

    When some rows' variation sets ``field`` (a sweep's ``field=level``, or ``evaluate --env
    field=level``), those are drawn with the default variation's (at the default level), and
    the other conditions left out; otherwise every row is drawn at its run's level.

    Raises:
        InputError: when no row's run sets ``field`` to a number or a word.
    """
    from navbench.plots.robustness import robustness_figure

    chosen, levels = [], []
    swept = any(_varies(r, field) and r.get("variation") != "default" for r in rows)
    for row in rows:
        if swept and not _varies(row, field):
            continue
        level = env_level(runs.get(row["run_id"], {}), field)
        if isinstance(level, int | float | str) and not isinstance(level, bool):
            chosen.append(row)
            levels.append(float(level) if isinstance(level, int | float) else level)
    if not chosen:
        raise InputError(
            f"no run of these rows sets the environment field {field!r}; the run files "
            "(run-<id>.json) beside the episodes file record each run's environment"
        )
    fig, _ = robustness_figure(chosen, levels, field)
    return fig


def _varies(row: Mapping[str, Any], field: str) -> bool:
    """Whether ``row``'s variation sets ``field`` (or is the default)."""
    variation = str(row.get("variation") or "default")
    tokens = variation.replace("/", ",").split(",")
    return variation == "default" or any(t.strip().startswith(f"{field}=") for t in tokens)


def robustness_figures(rows: Sequence[Mapping[str, Any]], episodes: Path) -> dict[str, str]:
    """One robustness curve per environment field that the rows' variations sweep, as
    embedded pictures."""
    used = {r["run_id"] for r in rows}
    runs = {k: v for k, v in run_configurations(episodes.parent).items() if k in used}
    figures = {}
    for field in swept_fields(runs):
        if not any(_varies(r, field) and r.get("variation") != "default" for r in rows):
            continue  # differs between conditions of their own, which are not a sweep
        try:
            fig = robustness_figure_of(rows, runs, field)
        except InputError:
            continue
        figures[f"Robustness against {field}"] = figure_data_uri(fig)
    return figures


def failure_gallery(
    rows: Sequence[Mapping[str, Any]],
    suite: Sequence[Scenario] | None,
    options: MethodOptions,
    limit: int,
    pool: WorkerPool | None = None,
    runs: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[tuple[str, str]]:
    """``(caption, picture)`` of up to ``limit`` failed episodes: one of each (condition,
    method, cause), taken in turn from every condition so that each is shown, and each drawn
    with only the methods that ran that scenario under that variation, re-run (the runs are
    deterministic, so the pictures show what the rows record) in that run's environment
    (``runs``: the folder's run configurations); the re-runs go to ``pool``'s workers."""
    from navbench.evaluation.replay import replay_numbered, scenario_of_row
    from navbench.plots.trajectory import trajectory_figure

    runs = runs or {}
    picked = _one_of_each_cause(rows, limit)
    items, drawn = [], []
    for row in picked:
        try:
            scenario = scenario_of_row(row, suite)
            config, given = _run_config(runs.get(str(row["run_id"])), options)
        except InputError:
            continue  # a scenario or environment that cannot be recovered is left out
        methods = _methods_on(rows, row)
        items.append((len(items), scenario, methods, given, config))
        drawn.append((row, scenario))
    with shared_or_own(pool, 1) as running:  # without a pool, one worker: this process
        replays = dict(running.map_unordered(replay_numbered, items))
    gallery = []
    for i, (row, scenario) in enumerate(drawn):
        fig, _ = trajectory_figure([scenario], [replays[i]])
        condition = condition_title(condition_of(row))
        cause = str(row["outcome"]).replace("_", " ")
        caption = f"{condition}: {row['algorithm']}, {cause} on {scenario.id}"
        gallery.append((caption, figure_data_uri(fig)))
    return gallery


def _one_of_each_cause(rows: Sequence[Mapping[str, Any]], limit: int) -> list[Mapping[str, Any]]:
    """The first failed row of each (condition, method, outcome), condition by condition in
    turn until ``limit``. Only methods under their own names are re-run (a labelled method may
    have had options of its own)."""
    groups: dict[str, dict[tuple[str, str], Mapping[str, Any]]] = {}
    for r in rows:
        if r["success"] or r["algorithm"] != (r.get("method") or r["algorithm"]):
            continue
        causes = groups.setdefault(condition_of(r), {})
        causes.setdefault((str(r["algorithm"]), str(r["outcome"])), r)
    queues = [list(causes.values()) for causes in groups.values()]
    picked: list[Mapping[str, Any]] = []
    while len(picked) < limit and any(queues):
        for queue in queues:
            if queue and len(picked) < limit:
                picked.append(queue.pop(0))
    return picked


def _methods_on(rows: Sequence[Mapping[str, Any]], row: Mapping[str, Any]) -> tuple[str, ...]:
    """The methods (under their own names) that ran ``row``'s scenario under its variation."""
    same = (scenario_key(row), row.get("variation"), row["difficulty"])
    return tuple(
        dict.fromkeys(
            str(r["algorithm"])
            for r in rows
            if (scenario_key(r), r.get("variation"), r["difficulty"]) == same
            and r["algorithm"] == (r.get("method") or r["algorithm"])
        )
    )


def _run_config(run: Mapping[str, Any] | None, options: MethodOptions) -> tuple[Any, MethodOptions]:
    """The environment a run was evaluated in, and ``options`` with the map it gave its
    methods (the defaults when its file is not there)."""
    from navbench.env.config import EnvConfig
    from navbench.env.records import condition_settings

    if run is None or not isinstance(run.get("env"), Mapping):
        return EnvConfig(), options
    config, extras = condition_settings(run["env"], f"run {run.get('run_id')}'s env")
    return config, dataclasses.replace(options, map_knowledge=extras["map_knowledge"])


def write_report(
    rows: Sequence[Mapping[str, Any]],
    episodes: Path,
    output: Path,
    options: MethodOptions,
    suite: Sequence[Scenario] | None = None,
    max_failures: int = 12,
    figures_folder: Path | None = None,
    title: str = "navbench report",
    pool: WorkerPool | None = None,
    margins: Margins | None = None,
) -> int:
    """Write the report of ``rows`` (read from ``episodes``) to ``output``, the comparison
    charts also into ``figures_folder`` when given; returns the number of failures drawn.
    The failure gallery's re-runs go to ``pool``'s workers when given."""
    figures = comparison_figures(rows, figures_folder)
    runs = run_configurations(episodes.parent)
    gallery = failure_gallery(rows, suite, options, max_failures, pool, runs)
    robustness = robustness_figures(rows, episodes)
    page = build_report(
        rows,
        figures,
        gallery,
        provenance(episodes),
        title=title,
        robustness=robustness,
        margins=margins,
    )
    write_atomic(output, page)
    return len(gallery)
