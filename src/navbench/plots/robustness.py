"""Robustness curves: success (Wilson 95 % CI) and SPL (bootstrap 95 % CI) against the level
of one condition, one line per method."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.plots.colours import method_colour
from navbench.schema import short_knowledge
from navbench.stats import Estimate, spl_estimate, success_rate

#: Line styles of the sweeps drawn in one figure, in order.
STYLES = ("-", "--", ":", "-.")


def robustness_figure(
    rows: Sequence[Mapping[str, Any]], levels: Sequence[float | str], field: str
) -> tuple[Figure, Any]:
    """``rows[i]`` was run at ``levels[i]`` of ``field``; two panels, a line per method.
    Numeric levels sit on a numeric axis; words (``map_knowledge``) on evenly spaced ticks,
    in the order they first appear."""
    groups = [_group(r, field) for r in rows]
    lines = list(dict.fromkeys((r["algorithm"], g) for r, g in zip(rows, groups, strict=True)))
    named = len(set(groups)) > 1
    words = any(isinstance(v, str) for v in levels)
    if words:
        order = list(dict.fromkeys(str(v) for v in levels))
        levels = [float(order.index(str(v))) for v in levels]
    xs = sorted(set(levels))
    fig = Figure(figsize=(10, 3.8), layout="constrained")
    success_ax, spl_ax = fig.subplots(1, 2)
    styles = {g: STYLES[k % len(STYLES)] for k, g in enumerate(dict.fromkeys(groups))}
    for method, group in lines:
        colour = method_colour(method)
        label = _label(method, rows) + (f", {group}" if named else "")
        mine = [
            (r, v)
            for r, v, g in zip(rows, levels, groups, strict=True)
            if r["algorithm"] == method and g == group
        ]
        for ax, estimate in ((success_ax, _success), (spl_ax, spl_estimate)):
            points = []
            for x in xs:
                subset = [r for r, v in mine if v == x]
                if subset:
                    points.append((x, estimate(subset)))
            _line(ax, points, label, colour, styles[group])
    for ax, title in (
        (success_ax, "Success rate (Wilson 95 % CI)"),
        (spl_ax, "SPL (bootstrap 95 % CI)"),
    ):
        ax.set_title(title)
        ax.set_xlabel(field)
        if words:
            ax.set_xticks(range(len(order)), order)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    success_ax.set_ylabel("fraction of episodes")
    spl_ax.legend(loc="best", fontsize="small")
    fig.suptitle(f"Robustness against {field}")
    return fig, (success_ax, spl_ax)


def _label(method: str, rows: Sequence[Mapping[str, Any]]) -> str:
    known = {r.get("knowledge") for r in rows if r["algorithm"] == method} - {None, ""}
    # Across the levels of map_knowledge a method's map differs: then it is left out.
    return f"{method} ({short_knowledge(known.pop())})" if len(known) == 1 else method


def _success(rows: Sequence[Mapping[str, Any]]) -> Estimate:
    return success_rate([r["success"] for r in rows])


def _group(row: Mapping[str, Any], field: str) -> str:
    """The sweep a row belongs to: its variation without the ``field=level`` part (a named
    sweep's name), empty for an unnamed one."""
    variation = str(row.get("variation") or "")
    parts = [p for p in variation.split("/") if p and not p.startswith(f"{field}=")]
    return "/".join(p for p in parts if p != "default")


def _line(
    ax: Any, points: list[tuple[float, Estimate]], label: str, colour: str, style: str = "-"
) -> None:
    known = [(x, e) for x, e in points if e.value is not None]
    if not known:
        return
    xs = [x for x, _ in known]
    values = [e.value for _, e in known]
    low = [e.value - (e.low if e.low is not None else e.value) for _, e in known]
    high = [(e.high if e.high is not None else e.value) - e.value for _, e in known]
    ax.errorbar(
        xs, values, yerr=[low, high], marker="o", capsize=3, label=label, color=colour,
        linestyle=style,
    )  # fmt: skip
