"""The comparison chart: one panel per metric, a mark per method, intervals and episode counts.

Amounts (success, path length, steps, SPL) are bars from zero. The optimality ratio, and the
steps ratio (steps over the fewest the primitives allow, where the rows carry
``optimal_steps``, in place of the steps), are points with whiskers on an axis that starts at
the optimum, 1, so that a small gap looks small.
Times are on a log axis, where a method a thousand times faster than another is still
visible: planning time per episode for the methods that plan, and time per decision for
policies (hatched). Every method has its own colour in every figure
(:mod:`navbench.plots.colours`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.figure import Figure

from navbench.plots.colours import method_colour
from navbench.schema import short_knowledge
from navbench.stats import Estimate, bootstrap, spl_estimate, summarise_method

#: (title, y label, what is drawn) of each panel.
PANELS = (
    ("Success rate", "fraction of episodes (Wilson 95 % CI)", "success"),
    ("Path length (solved)", "px, mean (bootstrap 95 % CI)", "path_length_mean"),
    ("Optimality ratio (solved)", "path / exact optimum, mean (95 % CI)", "ratio"),
    ("Steps (solved)", "steps, mean (95 % CI)", "steps_mean"),
    ("Planning or decision time", "s, mean (95 % CI), log scale", "time"),
    ("SPL", "success weighted by path length (95 % CI)", "spl"),
)
#: The steps panel where the rows know the fewest steps.
STEPS_RATIO_PANEL = (
    "Steps ratio (solved)",
    "steps / fewest found (lattice), mean (95 % CI)",
    "steps",
)
RATIOS = ("ratio", "steps")


def comparison_figure(rows: Sequence[Mapping[str, Any]], title: str) -> tuple[Figure, Any]:
    """Every method on every panel metric; a metric that does not apply to a method is written
    ``n/a`` where its mark would be, never drawn as 0."""
    methods = list(dict.fromkeys(r["algorithm"] for r in rows))
    by_method = {m: [r for r in rows if r["algorithm"] == m] for m in methods}
    summaries = {m: summarise_method(by_method[m]) for m in methods}
    # Wider with more methods, so that six two-line tick labels stay apart.
    width = max(4.2, 0.75 * len(methods) + 0.9)
    fig = Figure(figsize=(width * 3, 3.8 * 2), layout="constrained")
    axes = fig.subplots(2, 3)
    panels = list(PANELS)
    if any(r.get("steps_ratio") is not None for r in rows):
        panels[3] = STEPS_RATIO_PANEL
    if rows and all(r.get("length_unit") == "m" for r in rows):  # the unicycle's rows
        panels[1] = ("Path length (solved)", "m, mean (bootstrap 95 % CI)", "path_length_mean")
    for ax, (name, unit, key) in zip(axes.flat, panels):
        marks = [_estimate(key, by_method[m], summaries[m]) for m in methods]
        for i, (m, (est, hatched)) in enumerate(zip(methods, marks)):
            _mark(ax, i, est, key, method_colour(m), hatched)
        ax.set_title(name, fontsize=10)
        ax.set_ylabel(unit, fontsize=8)
        ax.set_xticks(
            range(len(methods)),
            [_label(m, by_method[m]) for m in methods],
            rotation=30,
            ha="right",
            rotation_mode="anchor",
            fontsize=8,
        )
        _limits(ax, key, [est for est, _ in marks if est.value is not None])
    fig.suptitle(title)
    return fig, axes


def _label(method: str, rows: Sequence[Mapping[str, Any]]) -> str:
    """The method's name, and under it what map it was given."""
    knowledge = rows[0].get("knowledge") if rows else None
    return f"{method}\n{short_knowledge(knowledge)}" if knowledge else method


def _estimate(key: str, rows: Sequence[Mapping[str, Any]], summary: Mapping[str, Any]):
    """The estimate a panel draws for one method, and whether it is a policy's decision time."""
    if key == "spl":
        return spl_estimate(rows), False
    if key == "ratio":
        return summary["optimality_ratio_mean"], False
    if key == "steps":
        return summary["steps_ratio_mean"], False
    if key == "time":
        planning = summary["planning_time_s_mean"]
        if planning.value is not None:
            return planning, False
        decisions = [r.get("decision_time_s") for r in rows if r["success"]]
        return bootstrap(decisions, "mean"), True
    return summary[key], False


def _mark(ax: Any, i: int, est: Estimate, key: str, colour: str, hatched: bool) -> None:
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
        return
    err = None
    if est.low is not None and est.high is not None:
        # A percentile interval holds its point up to rounding: no whisker below zero.
        err = [[max(0.0, est.value - est.low)], [max(0.0, est.high - est.value)]]
    if key in RATIOS:
        ax.errorbar(i, est.value, yerr=err, fmt="o", color=colour, capsize=5, ms=7)
    else:
        ax.bar(
            i,
            est.value,
            color=colour,
            yerr=err,
            capsize=4,
            width=0.65,
            hatch="//" if hatched else None,
            edgecolor="white" if hatched else None,
        )
    top = est.high if est.high is not None else est.value
    label = f"n={est.n}" + (", per step" if hatched else "")
    ax.annotate(label, (i, top), textcoords="offset points", xytext=(0, 3), ha="center", fontsize=8)


def _limits(ax: Any, key: str, known: Sequence[Estimate]) -> None:
    if not known:
        return
    highest = max(e.high if e.high is not None else e.value for e in known)
    if key == "time":
        ax.set_yscale("log")
        lowest = min(e.low if e.low is not None else e.value for e in known)
        ax.set_ylim(max(lowest, 1e-7) / 3, highest * 6)
    elif key in RATIOS:
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
        ax.set_ylim(0.99, max(highest, 1.0) + 0.25 * (max(highest, 1.0) - 0.99) + 0.01)
    else:
        ax.set_ylim(0, highest * 1.18 or 1)
