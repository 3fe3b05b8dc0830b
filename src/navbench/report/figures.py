"""The figures of a report: comparison charts per condition and the gallery of failures, and
the whole report of a results folder assembled from them."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from navbench.config import InputError
from navbench.io import inside, safe_file_name, save_figure, write_atomic
from navbench.registry import MethodOptions
from navbench.report.html import build_report, figure_data_uri, provenance
from navbench.scenarios import Scenario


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
        fig, _ = comparison_figure(subset, f"navbench comparison — {label}")
        if folder is not None:
            name = safe_file_name(label.replace(", ", "_").replace(" ", "-"))
            save_figure(fig, inside(folder, f"comparison_{name}.png"))
        figures[f"Comparison of methods, {label}"] = figure_data_uri(fig)
    return figures


def failure_gallery(
    rows: Sequence[Mapping[str, Any]],
    suite: Sequence[Scenario] | None,
    options: MethodOptions,
    limit: int,
) -> list[tuple[str, str]]:
    """``(caption, picture)`` of up to ``limit`` failed episodes, every method re-run on each
    scenario (the runs are deterministic, so the pictures show what the rows record)."""
    from navbench.evaluation.replay import replay, scenario_of_row
    from navbench.plots.trajectory import trajectory_figure

    methods = list(dict.fromkeys(r["algorithm"] for r in rows))
    gallery = []
    # Re-runs use the default environment, so only rows of the default variation are drawn.
    failed = [r for r in rows if not r["success"] and r.get("variation", "default") == "default"]
    for row in failed[:limit]:
        try:
            scenario = scenario_of_row(row, suite)
        except InputError:
            continue  # a scenario that cannot be recovered is left out of the gallery
        fig, _ = trajectory_figure([scenario], [replay(scenario, methods, options)])
        gallery.append(
            (f"{row['algorithm']}: {row['outcome']} on {scenario.id}", figure_data_uri(fig))
        )
    return gallery


def write_report(
    rows: Sequence[Mapping[str, Any]],
    episodes: Path,
    output: Path,
    options: MethodOptions,
    suite: Sequence[Scenario] | None = None,
    max_failures: int = 12,
    figures_folder: Path | None = None,
    title: str = "navbench report",
) -> int:
    """Write the report of ``rows`` (read from ``episodes``) to ``output``, the comparison
    charts also into ``figures_folder`` when given; returns the number of failures drawn."""
    figures = comparison_figures(rows, figures_folder)
    gallery = failure_gallery(rows, suite, options, max_failures)
    page = build_report(rows, figures, gallery, provenance(episodes), title=title)
    write_atomic(output, page)
    return len(gallery)
