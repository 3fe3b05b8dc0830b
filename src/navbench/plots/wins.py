"""The report's first picture: per condition, every method's success with its interval, the
best set marked.

One panel per condition, side by side on a shared success axis from 0 to 1; in each, one row
per method (best first), a filled mark for a method of the best set and a hollow one for the
others, with the Wilson 95 % interval as a whisker and the episodes as n.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.plots.colours import method_colour
from navbench.report.text import condition_title


def wins_figure(standings: Sequence[Any]) -> Figure:
    """The figure of :func:`navbench.report.wins.where_each_wins`'s standings."""
    conditions: dict[str, list[Any]] = {}
    for s in standings:
        conditions.setdefault(s.condition, []).append(s)
    tallest = max(len(group) for group in conditions.values())
    # One axis for every panel, from a tenth below the lowest interval: differences near 1
    # stay visible, and the axis says where it starts.
    lows = [s.success.low for s in standings if s.success.low is not None]
    left = max(0.0, math.floor((min(lows, default=0.0) - 0.05) * 10) / 10)
    columns = len(conditions)
    fig = Figure(figsize=(max(6.0, 3.1 * columns), 1.5 + 0.42 * tallest), layout="constrained")
    axes = fig.subplots(1, columns, squeeze=False, sharex=True)[0]
    for ax, (condition, group) in zip(axes, conditions.items()):
        ordered = sorted(group, key=lambda s: (not s.best, -(s.success.value or 0.0)))
        for y, s in enumerate(ordered):
            _mark(ax, len(ordered) - 1 - y, s)
        ax.set_yticks(
            range(len(ordered)),
            [s.method for s in reversed(ordered)],
            fontsize=8,
        )
        ax.set_ylim(-0.6, tallest - 0.4)
        ax.set_xlim(left, 1.02)
        ax.grid(axis="x", alpha=0.3)
        n = max(s.episodes for s in group)
        ax.set_title(
            "\n".join(textwrap.wrap(f"{condition_title(condition)} (n = {n})", 26)), fontsize=9
        )
        ax.set_xlabel("success (Wilson 95 % CI)", fontsize=8)
        ax.tick_params(axis="x", labelsize=8)
    fig.suptitle("Who wins where: filled marks are each condition's best set", fontsize=10)
    return fig


def _mark(ax: Any, y: float, standing: Any) -> None:
    estimate = standing.success
    if estimate.value is None:
        ax.text(0.02, y, "n/a", va="center", fontsize=8)
        return
    colour = method_colour(standing.method)
    low = estimate.value - (estimate.low if estimate.low is not None else estimate.value)
    high = (estimate.high if estimate.high is not None else estimate.value) - estimate.value
    ax.errorbar(
        estimate.value,
        y,
        xerr=[[low], [high]],
        fmt="o",
        color=colour,
        markerfacecolor=colour if standing.best else "white",
        markersize=7,
        capsize=3,
    )
