"""Resets from a pool of maps in one compiled call.

Training draws each episode's map from a pool made and proven ahead of time
(``BatchedNavigationEnv(pool=...)``), so a reset is only copying a map into the robot's row
and sensing it. In Python that copy (a dozen array writes, and the observation's kernel typed
through its dispatcher) cost more than the batch's step itself. :class:`PoolTable` packs the
pool's maps once, as arrays, and :func:`load_rows` resets every finished robot of a batch step
from them at once.

It writes what :meth:`RobotBatch.load <navbench.env.robot.dynamics.RobotBatch.load>` writes,
value for value, so a batch gives the same trajectories either way (tests/test_batched.py). It
covers the configurations whose reset needs nothing drawn or computed per episode besides the
copy: no geodesic field, no moving obstacles, no pedestrians. The others load row by row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from navbench.compiled import kernel
from navbench.env.layout import Movers, RobotState, StepResult, World
from navbench.env.robot.outcome import RUNNING
from navbench.env.sensing.noise import ENV_NOISE, scenario_key
from navbench.env.sensing.observation import observe_row
from navbench.scenarios import Scenario


class PoolTable(NamedTuple):
    """A pool's maps as arrays, one row a map (K its largest rectangle count)."""

    boxes: np.ndarray
    """``(P, K, 4)`` float: each map's rectangles."""
    n_boxes: np.ndarray
    """``(P,)`` int: how many rows of ``boxes`` are the map's."""
    pose: np.ndarray
    """``(P, 3)`` float: the start, the heading in ``[-pi, pi)``."""
    goal: np.ndarray
    """``(P, 2)`` float."""
    geom: np.ndarray
    """``(P, 4)`` float: arena width and height, robot and goal radii."""
    keys: np.ndarray
    """``(P,)`` uint64: each map's noise key (0 when the configuration draws no noise)."""


def start_heading(scenario: Scenario) -> float:
    """``scenario``'s start heading in ``[-pi, pi)``, as the step keeps headings."""
    heading = math.remainder(scenario.start_heading, 2 * math.pi)
    return heading - 2 * math.pi if heading >= math.pi else heading


def pack(scenarios: Sequence[Scenario], noisy: bool) -> PoolTable:
    """The table of ``scenarios``; ``noisy``: whether their noise keys are needed."""
    count = len(scenarios)
    largest = max(1, max(s.boxes.shape[0] for s in scenarios))
    table = PoolTable(
        boxes=np.zeros((count, largest, 4)),
        n_boxes=np.zeros(count, dtype=np.int64),
        pose=np.zeros((count, 3)),
        goal=np.zeros((count, 2)),
        geom=np.zeros((count, 4)),
        keys=np.zeros(count, dtype=np.uint64),
    )
    for k, s in enumerate(scenarios):
        table.boxes[k, : s.boxes.shape[0]] = s.boxes
        table.n_boxes[k] = s.boxes.shape[0]
        table.pose[k] = (s.start[0], s.start[1], start_heading(s))
        table.goal[k] = s.goal
        table.geom[k] = (s.arena_width, s.arena_height, s.robot_radius, s.goal_radius)
        if noisy:
            table.keys[k] = scenario_key(s, ENV_NOISE)
    return table


@kernel
def load_rows(rows, picks, table, state, world, movers, sensing, noise, result, params):
    """Reset robot ``rows[j]`` on the pool's map ``picks[j]``, for every ``j``, and sense it.

    The structures come as plain tuples of their fields (:mod:`navbench.env.layout`), ``table``
    a :class:`PoolTable`; the world's arrays hold at least the table's rectangle count."""
    table = PoolTable(*table)
    robots = RobotState(*state)
    maps = World(*world)
    ends = StepResult(*result)
    moving = Movers(*movers)
    for j in range(rows.shape[0]):
        i, k = rows[j], picks[j]
        count = table.n_boxes[k]
        for b in range(count):
            for c in range(4):
                maps.all_boxes[i, b, c] = table.boxes[k, b, c]
                maps.boxes[i, b, c] = table.boxes[k, b, c]
        maps.n_all[i] = count
        maps.n_boxes[i] = count
        for c in range(3):
            robots.pose[i, c] = table.pose[k, c]
        for c in range(2):
            maps.goal[i, c] = table.goal[k, c]
            robots.velocity[i, c] = 0.0
        for c in range(4):
            maps.geom[i, c] = table.geom[k, c]
        robots.steps[i] = 0
        robots.prev_action[i] = -1
        robots.travelled[i] = 0.0
        ends.terminated[i] = False
        ends.truncated[i] = False
        ends.outcome[i] = RUNNING
        ends.reward[i] = 0.0
        for c in range(ends.terms.shape[1]):
            ends.terms[i, c] = 0.0
        noise[0][i] = table.keys[k]
        moving.count[i] = 0
        moving.n_people[i] = 0
        observe_row(i, state, world, movers, sensing, noise, params)
