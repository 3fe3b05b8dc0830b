"""The comparison chart: one panel per metric, a bar per method, intervals and episode counts."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.stats import Estimate, spl, summarise_method

#: (title, y label, summary key) of each panel; SPL has no interval.
PANELS = (
    ("Success rate", "fraction of episodes (Wilson 95 % CI)", "success"),
    ("Path length (solved)", "px, mean (bootstrap 95 % CI)", "path_length_mean"),
    ("Optimality ratio (solved)", "path / exact optimum", "optimality_ratio_mean"),
    ("Steps (solved)", "steps, mean", "steps_mean"),
    ("Planning time", "s per query, mean", "planning_time_s_mean"),
    ("SPL", "success weighted by path length", "spl"),
)


def comparison_figure(rows: Sequence[Mapping[str, Any]], title: str) -> tuple[Figure, Any]:
    """Bars of every method on every panel metric; a metric that does not apply to a method
    is written ``n/a`` where its bar would be, never drawn as 0."""
    methods = list(dict.fromkeys(r["algorithm"] for r in rows))
    summaries = {m: summarise_method([r for r in rows if r["algorithm"] == m]) for m in methods}
    fig = Figure(figsize=(4.2 * 3, 3.6 * 2), layout="constrained")
    axes = fig.subplots(2, 3)
    colours = [f"C{i}" for i in range(len(methods))]
    for ax, (name, unit, key) in zip(axes.flat, PANELS):
        values = []
        for i, m in enumerate(methods):
            est = summaries[m][key]
            if key == "spl":
                n = summaries[m]["episodes"]
                est = Estimate(spl([r for r in rows if r["algorithm"] == m]), None, None, n)
            values.append(est)
            if est.value is None:
                ax.text(
                    i,
                    0.03,
                    "n/a",
                    ha="center",
                    va="bottom",
                    fontsize=10,
                    color="0.35",
                    transform=ax.get_xaxis_transform(),
                )
                continue
            err = None
            if est.low is not None and est.high is not None:
                err = [[est.value - est.low], [est.high - est.value]]
            ax.bar(i, est.value, color=colours[i], yerr=err, capsize=4, width=0.65)
            top = est.high if est.high is not None else est.value
            ax.annotate(
                f"n={est.n}",
                (i, top),
                textcoords="offset points",
                xytext=(0, 3),
                ha="center",
                fontsize=8,
            )
        ax.set_title(name)
        ax.set_ylabel(unit)
        ax.set_xticks(range(len(methods)), methods, rotation=20)
        known = [v.high if v.high is not None else v.value for v in values if v.value is not None]
        if known:
            ax.set_ylim(0, max(known) * 1.18 or 1)
        if key == "optimality_ratio_mean" and known:
            low = min(
                v.low if v.low is not None else v.value for v in values if v.value is not None
            )
            ax.set_ylim(max(0.0, low - 0.05), max(known) + 0.04)
    fig.suptitle(title)
    return fig, axes
