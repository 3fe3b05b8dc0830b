"""The report's first picture: per condition, every method's success with its interval, the
best set marked.

One panel per condition, in a grid of at most :data:`COLUMNS` panels a row on a shared success
axis; in each, one row per method (best first), a filled mark for a method of the best set and
a hollow one for the others, with the Wilson 95 % interval as a whisker and the scenarios as n.
The grid is at most :data:`WIDTH_IN` inches wide, so that at the report's resolution it fits a
1,400 px window unscaled and its smallest text (:data:`SMALLEST_FONT_PT`) stays legible.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.plots.colours import method_colour
from navbench.report.text import condition_title

#: Panels a row.
COLUMNS = 3
#: The grid's width: 10.4 in at the report's 110 dpi is 1,144 px, inside its 1,200 px column.
WIDTH_IN = 10.4
#: The smallest text of the figure (tick labels), in points: 12 px at 110 dpi.
SMALLEST_FONT_PT = 8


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
    columns = min(COLUMNS, len(conditions))
    rows = math.ceil(len(conditions) / columns)
    width = WIDTH_IN * columns / COLUMNS if len(conditions) < COLUMNS else WIDTH_IN
    fig = Figure(
        figsize=(max(4.0, width), 0.4 + rows * (1.0 + 0.3 * tallest)), layout="constrained"
    )
    grid = fig.subplots(rows, columns, squeeze=False, sharex=True)
    axes = list(grid.flat)
    for ax in axes[len(conditions) :]:
        ax.set_visible(False)
    for ax, (condition, group) in zip(axes, conditions.items()):
        ordered = sorted(group, key=lambda s: (not s.best, -(s.success.value or 0.0)))
        for y, s in enumerate(ordered):
            _mark(ax, len(ordered) - 1 - y, s)
        ax.set_yticks(
            range(len(ordered)),
            [s.method for s in reversed(ordered)],
            fontsize=SMALLEST_FONT_PT,
        )
        ax.set_ylim(-0.6, tallest - 0.4)
        ax.set_xlim(left, 1.02)
        ax.grid(axis="x", alpha=0.3)
        n = max(s.episodes for s in group)
        ax.set_title(
            "\n".join(textwrap.wrap(f"{condition_title(condition)} (n = {n})", 34)), fontsize=9
        )
        ax.tick_params(axis="x", labelsize=SMALLEST_FONT_PT, labelbottom=True)
    for ax in grid[-1]:
        ax.set_xlabel("success (Wilson 95 % CI)", fontsize=SMALLEST_FONT_PT)
    fig.suptitle("Who wins where: filled marks are each condition's best set", fontsize=10)
    return fig


def _mark(ax: Any, y: float, standing: Any) -> None:
    estimate = standing.success
    if estimate.value is None:
        ax.text(0.02, y, "n/a", va="center", fontsize=8)
        return
    colour = method_colour(standing.method)
    low = max(0.0, estimate.value - (estimate.low if estimate.low is not None else estimate.value))
    high = max(
        0.0, (estimate.high if estimate.high is not None else estimate.value) - estimate.value
    )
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
