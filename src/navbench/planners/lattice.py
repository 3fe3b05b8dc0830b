"""``lattice``: the robot's own optimum in steps, and the tracker's refinement of a plan.

The exact solver gives the shortest *path*, but a robot that can only step 6 px forward or turn
by ``turn_angle`` cannot drive it exactly, so the length optimum says little about how few steps
a method could have taken. The method ``lattice`` answers that with the lattice search
(:mod:`navbench.planners.lattice_search`: exact up to its 0.5 px duplicate detection) at the
start of an episode, and replays its actions. It is given the map and the exact pose, and needs
exact motion among static obstacles (the registry refuses it with motion noise or moving
obstacles). ``nodes_expanded`` counts the states it expanded; ``planning_time_s`` is the
search. The same search, kept per scenario (:func:`fewest_steps`), fills the rows'
``optimal_steps``.

The path tracker drives a planner's plan by replaying its *refinement* (:func:`refine`): the
search within 12 px of the plan, guided along it, for few steps instead of pure pursuit's
zig-zag between quantised headings. That search weights its heuristic by
:data:`REFINE_WEIGHT` (a tracker needs a good drive fast, not a proof):
``benchmarks/steps_gap.py`` measures its drives at 3-9 % above the fewest steps on hard maps,
where pure pursuit took 19-41 % more, in a few ms each.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from navbench.env.config import EnvConfig
from navbench.methods import WHOLE_MAP, OnlineMethod
from navbench.planners.lattice_search import (
    CORRIDOR_CELL,
    CORRIDOR_WIDTH,
    LEFT,
    RESOLUTION,
    LatticePlan,
    _lower_bound,
    corridor_mask,
    heading_count,
    search,
)
from navbench.scenarios import Scenario

__all__ = [
    "CORRIDOR_CELL",
    "LatticePlan",
    "LatticePlanner",
    "corridor_mask",
    "exact_motion",
    "fewest_steps",
    "heading_count",
    "refine",
    "search",
]

#: Weight of the heuristic in the tracker's corridor search (1 would be exact in the corridor).
REFINE_WEIGHT = 1.25
#: The tracker's refinement gives up sooner (the pursuit follower drives instead): a plan
#: that wanders, as RRT-Connect's can, makes a corridor that takes seconds to search.
REFINE_STATES = 1 << 18


@functools.lru_cache(maxsize=64)
def fewest_steps(scenario: Scenario, config: EnvConfig) -> LatticePlan:
    """:func:`search` from the scenario's start, kept for the scenarios seen last: the lattice
    method and the ``optimal_steps`` column share one search per scenario."""
    return search(scenario, config)


def refine(
    path: np.ndarray, scenario: Scenario, config: EnvConfig, half_width: float = CORRIDOR_WIDTH
) -> LatticePlan:
    """Few steps into the goal disc that keep the robot's centre within ``half_width`` px of
    ``path`` (and of the segment from its end to the goal point)."""
    points = np.vstack([np.asarray(path, dtype=np.float64).reshape(-1, 2), scenario.goal])
    mask = corridor_mask(points, scenario.arena, half_width)
    limits = {"max_states": REFINE_STATES, "dense": False, "weight": REFINE_WEIGHT}
    return search(scenario, config, corridor=mask, **limits)


def exact_motion(config: EnvConfig) -> bool:
    """Whether a replayed action sequence does what was searched: no motion noise, no moving
    obstacles, and headings that close (``turn_angle`` divides the circle); the primitives'
    only (the unicycle's commands are no lattice)."""
    if config.kind.turn_step(config) is None:
        return False
    if config.motion_noise_step > 0 or config.motion_noise_turn > 0 or config.moving_obstacles:
        return False
    try:
        heading_count(config.turn_angle)
    except ValueError:
        return False
    return True


class LatticePlanner(OnlineMethod):
    """``lattice``: the fewest steps to the goal, searched at the start, then replayed."""

    def __init__(self, name: str = "lattice", resolution: float = RESOLUTION) -> None:
        self.name = name
        self.resolution = resolution

    def options(self) -> dict[str, Any]:
        return {
            "resolution": self.resolution,
            "heuristic": "forward steps around the rectangles (on maps of up to 24), and turns",
        }

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        return {"map": "full", "pose": "exact", "shield": "none (it searched exact motion)"}

    def refuses(self, config: EnvConfig) -> str | None:
        """The lattice replays the actions it searched on the whole map: it needs the map, the
        primitives, and exact motion among static obstacles."""
        if self.map_knowledge == "sensed":
            return WHOLE_MAP
        if config.kind.continuous:
            return (
                "searches and replays the three primitives; it has no unicycle variant "
                "(the unicycle's planners are driven by Regulated Pure Pursuit)"
            )
        if not exact_motion(config):
            return (
                "replays the actions it searched, so it needs motion_noise_step = 0, "
                "motion_noise_turn = 0, moving_obstacles = 0 and a turn_angle that divides "
                f"the circle; got motion_noise_step={config.motion_noise_step}, "
                f"motion_noise_turn={config.motion_noise_turn}, "
                f"moving_obstacles={config.moving_obstacles}, turn_angle={config.turn_angle}"
            )
        return None

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        if self.resolution == RESOLUTION:
            self.plan = fewest_steps(scenario, config)
        else:
            self.plan = search(scenario, config, resolution=self.resolution)
        self.next = 0

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> int:
        if self.next >= self.plan.actions.shape[0]:
            return LEFT  # no way to the goal: turn in place until the episode ends
        action = int(self.plan.actions[self.next])
        self.next += 1
        return action

    def statistics(self) -> dict[str, Any]:
        return {
            "nodes_expanded": self.plan.expanded,
            "replans": 1,
            "planning_time_s": self.plan.seconds,  # the search's own, if it was kept
        }


def steps_lower_bound(scenario: Scenario, config: EnvConfig, length_floor: float | None) -> int:
    """A certified floor under the steps of any way into the goal disc from the scenario's
    start with the primitives of ``config``: the forward steps to cover ``length_floor`` (a
    lower bound on the shortest way's length, the exact optimum's) or the straight line to
    the disc, plus the turns to face it (the heuristic's argument, with the environment's own
    disc, not the search's safer one). No way into the disc is shorter; the lattice's own answer
    is only the fewest its search found."""
    goal = (float(scenario.goal[0]), float(scenario.goal[1]), float(scenario.goal_radius))
    x, y = scenario.start
    h = scenario.start_heading
    around = 0.0 if length_floor is None or not math.isfinite(length_floor) else length_floor
    return int(
        _lower_bound(
            float(x),
            float(y),
            math.cos(h),
            math.sin(h),
            goal,
            float(config.forward_step),
            float(config.turn_angle),
            0.0,
            float(around),
        )
    )
