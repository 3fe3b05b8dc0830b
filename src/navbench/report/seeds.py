"""One training recipe over several training seeds, as the field reports it: the table of
interquartile means and means with their intervals, each seed's own, and the performance
profile. The estimates are :mod:`navbench.stats.seeds`'s (rliable, Agarwal et al. 2021)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.report.summary import markdown
from navbench.stats.seeds import REPS, SeedAggregate, profile

HEADER = (
    "method",
    "seeds",
    "scenarios",
    "success IQM [95 % CI]",
    "success mean [95 % CI]",
    "SPL IQM [95 % CI]",
    "SPL mean [95 % CI]",
    "success per seed (in the order of the labels)",
    "SPL per seed (in the order of the labels)",
)


def aggregate_markdown(aggregates: Sequence[SeedAggregate]) -> str:
    """The aggregates as a Markdown table."""
    rows = []
    for a in aggregates:
        cells = [a.method, str(len(a.labels)), str(a.scenarios)]
        cells += [_interval(a.iqm["success"]), _interval(a.mean["success"])]
        cells += [_interval(a.iqm["spl"]), _interval(a.mean["spl"])]
        cells += [_spread(a.per_seed["success"]), _spread(a.per_seed["spl"])]
        rows.append(cells)
    return markdown(HEADER, rows)


def _interval(estimate: tuple[float, float, float]) -> str:
    point, low, high = estimate
    return f"{point:.3f} [{low:.3f}, {high:.3f}]"


def _spread(values: Sequence[float]) -> str:
    return f"{', '.join(f'{v:.2f}' for v in values)} ({min(values):.2f} to {max(values):.2f})"


def performance_profile_figure(
    rows: Sequence[Mapping[str, Any]], groups: Mapping[str, Sequence[str]], reps: int = REPS
) -> Figure:
    """The fraction of (seed, scenario) episodes with an SPL above each threshold, per
    method, with its stratified bootstrap 95 % band (:func:`navbench.stats.seeds.profile`)."""
    thresholds, profiles, bands = profile(rows, groups, reps)
    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.subplots()
    for k, method in enumerate(profiles):
        colour = f"C{k}"
        ax.plot(thresholds, profiles[method], color=colour, lw=2, label=method)
        low, high = bands[method]
        ax.fill_between(thresholds, low, high, color=colour, alpha=0.2)
    ax.set_xlabel("SPL threshold τ")
    ax.set_ylabel("fraction of episodes with SPL > τ")
    ax.set_title("Performance profile over seeds x scenarios (95 % CI)")
    ax.set_ylim(0, 1.02)
    ax.legend()
    return fig
