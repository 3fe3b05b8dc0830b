"""Trajectories: the map with its obstacles and inflated margins, each method's driven path
(solid) and planned path (dashed), start, goal, and a cross where a method failed."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyBboxPatch, Rectangle

from navbench.plots.colours import method_colour
from navbench.scenarios import Scenario


class DrivenRun(Protocol):
    """What a trajectory figure draws of one method's episode (the episode loop's
    ``EpisodeResult`` is one)."""

    @property
    def success(self) -> bool: ...
    @property
    def outcome(self) -> str: ...
    @property
    def plan_path(self) -> Sequence[tuple[float, float]] | None: ...
    @property
    def trail(self) -> Sequence[tuple[float, float]]: ...


def draw_map(ax: Any, scenario: Scenario) -> None:
    """Obstacles, their margins (grown by the robot radius, rounded), walls, start and goal."""
    r = scenario.robot_radius
    for x, y, w, h in scenario.obstacles:
        ax.add_patch(
            FancyBboxPatch(
                (x, y), w, h, boxstyle=f"round,pad={r}", fc="none", ec="0.6", lw=0.8, ls=":"
            )
        )
        ax.add_patch(Rectangle((x, y), w, h, fc="0.25", ec="none"))
    ax.add_patch(Circle(scenario.goal, scenario.goal_radius, fc="#3caa5a", alpha=0.5, ec="none"))
    ax.plot(*scenario.start, marker="o", color="#c88c28", ms=6)
    ax.set_xlim(0, scenario.arena_width)
    ax.set_ylim(scenario.arena_height, 0)  # y down, as in the environment
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(scenario.id, fontsize=9)


def draw_runs(ax: Any, runs: Mapping[str, DrivenRun]) -> None:
    """Each method's trail and plan; failures marked at the final position."""
    for method, result in runs.items():
        colour = method_colour(method)
        label = method if result.success else f"{method} ({result.outcome})"
        if result.plan_path:
            plan = np.asarray(result.plan_path)
            ax.plot(plan[:, 0], plan[:, 1], ls="--", lw=1, color=colour, alpha=0.8)
        if result.trail:
            trail = np.asarray(result.trail)
            ax.plot(trail[:, 0], trail[:, 1], lw=1.6, color=colour, label=label)
            if not result.success:
                ax.plot(*trail[-1], marker="x", ms=9, mew=2.5, color=colour)
        else:
            ax.plot([], [], color=colour, label=label)


def trajectory_figure(
    scenarios: Sequence[Scenario],
    runs: Sequence[Mapping[str, DrivenRun]],
    title: str | None = None,
) -> tuple[Figure, Any]:
    """A grid of maps, one per scenario, with every method's run on it."""
    n = len(scenarios)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig = Figure(figsize=(5.2 * cols, 4.2 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, scenario, scenario_runs in zip(axes, scenarios, runs):
        draw_map(ax, scenario)
        draw_runs(ax, scenario_runs)
        # Below the map, never over it.
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.04), ncol=3, fontsize=7)
    for ax in axes[n:]:
        ax.set_axis_off()
    if title:
        fig.suptitle(title)
    return fig, axes
