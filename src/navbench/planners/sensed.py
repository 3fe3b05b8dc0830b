"""Planners that know only what their own rays have revealed: ``astar_replan`` and ``dstar_lite``.

They are given the arena, the start, the goal and the radii, never the rectangles. Their map is
an occupancy grid of ``resolution`` px cells that starts unknown, treated as free (only the
walls are known), and is updated from the 24 rays every step: a ray that ends short of its
range hits a point, and once a 4 px square has been hit twice (a noisy ray's phantom hit seldom
falls in the same square again; a real surface is seen again and again), every cell whose
centre lies within the robot's radius of that point is blocked. Cells never clear again. When
the grid changes they replan, ``astar_replan`` with A* from scratch
(:func:`navbench.planners.astar.grid_astar`) and ``dstar_lite`` incrementally
(:mod:`navbench.planners.dstar_lite`), on the same grid with the same moves, so their paths
cost the same at every replan; what differs is the work (``nodes_expanded``, summed over the
episode, with the number of ``replans``) and the time.

The path tracker drives the current plan, its collision shield made of the confirmed points
(never the true map). The robot's own cell counts as free for planning: it cannot be
inside an obstacle, though its cell centre may lie within a radius of one.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from navbench.env.config import EnvConfig
from navbench.planners.astar import grid_astar
from navbench.planners.dstar_lite import DStarLite
from navbench.planners.tracker import PathTracker
from navbench.scenarios import Scenario

#: Hits are pooled in squares of this side (px): a square blocks the planning grid and shields
#: the tracker once it has been hit :data:`CONFIRMATIONS` times.
HIT_CELL = 4.0
#: Hits needed before a square counts as an obstacle: a noisy ray's phantom hit in free space
#: seldom falls in the same square twice, a real surface is seen again and again.
CONFIRMATIONS = 2


class SensedGrid:
    """What the rays have shown of a map: blocked cells for planning, hit points for the
    tracker's shield."""

    def __init__(self, scenario: Scenario, resolution: float) -> None:
        self.resolution = resolution
        self.radius = scenario.robot_radius
        width, height = scenario.arena
        self.cols = math.ceil(width / resolution)
        self.rows = math.ceil(height / resolution)
        self.xs = (np.arange(self.cols) + 0.5) * resolution
        self.ys = (np.arange(self.rows) + 0.5) * resolution
        self.blocked = np.zeros((self.rows, self.cols), dtype=bool)
        r = self.radius
        self.blocked[:, (self.xs < r) | (self.xs > width - r)] = True
        self.blocked[(self.ys < r) | (self.ys > height - r), :] = True
        self._hits: dict[tuple[int, int], tuple[float, float]] = {}
        self._counts: dict[tuple[int, int], int] = {}

    def cell(self, x: float, y: float) -> int:
        row = min(max(int(y // self.resolution), 0), self.rows - 1)
        col = min(max(int(x // self.resolution), 0), self.cols - 1)
        return row * self.cols + col

    def sense(
        self, pose: tuple[float, float, float], ranges: np.ndarray, ray_range: float
    ) -> np.ndarray:
        """Mark what the rays ``ranges`` (px) from ``pose`` hit; the cells newly blocked."""
        x, y, heading = pose
        n = len(ranges)
        hit = ranges < ray_range - 1e-6
        angles = heading + np.arange(n)[hit] * (2 * math.pi / n)
        points = np.column_stack(
            [x + ranges[hit] * np.cos(angles), y + ranges[hit] * np.sin(angles)]
        )
        newly = []
        r = self.radius
        for px, py in points:
            key = (int(px // HIT_CELL), int(py // HIT_CELL))
            self._counts[key] = self._counts.get(key, 0) + 1
            if self._counts[key] != CONFIRMATIONS:
                continue
            # Confirmed: it blocks the grid and shields the tracker (an unconfirmed phantom in
            # the shield would stop the robot in free space).
            self._hits[key] = (px, py)
            cols = np.flatnonzero(np.abs(self.xs - px) < r)
            rows = np.flatnonzero(np.abs(self.ys - py) < r)
            if cols.size == 0 or rows.size == 0:
                continue
            near = (self.ys[rows, None] - py) ** 2 + (self.xs[None, cols] - px) ** 2 < r * r
            block = np.zeros_like(near)
            block[near] = ~self.blocked[np.ix_(rows, cols)][near]
            if block.any():
                rr, cc = np.nonzero(block)
                self.blocked[rows[rr], cols[cc]] = True
                newly.append(rows[rr] * self.cols + cols[cc])
        return np.concatenate(newly) if newly else np.zeros(0, dtype=np.int64)

    def shield(self) -> np.ndarray:
        """The hit points as degenerate boxes ``(x, y, x, y)`` for the tracker's shield."""
        points = np.array(list(self._hits.values()), dtype=np.float64).reshape(-1, 2)
        return np.ascontiguousarray(np.hstack([points, points]))


class SensedPlanner:
    """A planner on the sensed grid; ``incremental`` chooses D* Lite over A* from scratch."""

    def __init__(self, name: str, incremental: bool, resolution: float = 12.0) -> None:
        self.name = name
        self.incremental = incremental
        self.resolution = float(resolution)

    def options(self) -> dict[str, Any]:
        return {
            "map": "sensed by its own rays",
            "replanning": "D* Lite, incremental" if self.incremental else "A* from scratch",
            "resolution": self.resolution,
        }

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        """A new episode on ``scenario``, of which only the arena, start and goal are used."""
        self.scenario = scenario
        self.config = config
        self.grid = SensedGrid(scenario, self.resolution)
        self.goal = self.grid.cell(*scenario.goal)
        self.start = self.grid.cell(*scenario.start)
        self.free = ~self.grid.blocked
        self.free.ravel()[self.start] = True
        self.search = DStarLite(self.free, self.start, self.goal) if self.incremental else None
        self.tracker: PathTracker | None = None
        self.nodes_expanded = 0
        self.replans = 0
        self.planning_time_s = 0.0
        self.costs: list[float] = []

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> int:
        """Sense, replan when the grid changed, and take the tracker's action."""
        n = self.config.n_rays
        ranges = np.asarray(observation[7 : 7 + n], dtype=np.float64) * self.config.ray_range
        changed = self.grid.sense(pose, ranges, self.config.ray_range)
        cell = self.grid.cell(pose[0], pose[1])
        if cell != self.start:
            # The override of the robot's cell moves with it: both cells may change status.
            changed = np.concatenate([changed, [self.start, cell]])
            self.start = cell
        self.free[...] = ~self.grid.blocked  # in place: D* Lite searches this very array
        self.free.ravel()[cell] = True
        if self.tracker is None or changed.size:
            self._replan(changed.astype(np.int64))
        if self.tracker is None:
            return 1  # no way through what is known: turn in place and look again
        return self.tracker.act(pose)

    def _replan(self, changed: np.ndarray) -> None:
        started = time.perf_counter()
        cols = self.grid.cols
        if self.search is not None:
            cost, expanded, cells = self.search.repair(self.start, changed)
        else:
            cost, path, expanded, _ = grid_astar(
                self.free,
                self.start // cols,
                self.start % cols,
                self.goal // cols,
                self.goal % cols,
                False,
            )
            cells = path
        self.planning_time_s += time.perf_counter() - started
        self.nodes_expanded += int(expanded)
        self.replans += 1
        self.costs.append(float(cost))
        if not math.isfinite(cost) or len(cells) == 0:
            self.tracker = None
            return
        centres = (cells[:, ::-1] + 0.5) * self.resolution
        here = self.grid.xs[self.start % cols], self.grid.ys[self.start // cols]
        waypoints = [tuple(map(float, here)), *(tuple(map(float, p)) for p in centres[1:])]
        self.tracker = PathTracker(
            waypoints, self.scenario, self.config, obstacles=self.grid.shield()
        )

    def statistics(self) -> dict[str, Any]:
        """The episode's planning effort."""
        return {
            "nodes_expanded": self.nodes_expanded,
            "replans": self.replans,
            "planning_time_s": self.planning_time_s,
        }
