"""Planners that know only what their own rays have revealed: ``astar_replan`` and ``dstar_lite``.

They are given the arena, the start, the goal and the radii, and the rectangles only with
``map_knowledge = "full"``. Their map is an occupancy grid of ``resolution`` px cells that
starts unknown, treated as free (only the walls, and with the prior the rectangles, are known),
and is updated from the 24 rays every step: a ray that ends short of its range hits a point, and
once a 4 px square has been hit twice (a noisy ray's phantom hit seldom falls in the same square
again; a real surface is seen again and again), every cell whose centre lies within the robot's
radius of that point is blocked. On a static map cells never clear again. With moving obstacles
they treat what they see as static, and a ray that passes through a square takes one of its hits
away, so the place a moving obstacle was seen in clears once the rays see through it.

When the grid changes, ``astar_replan`` searches again with A* from scratch
(:func:`navbench.planners.astar.grid_astar`). ``dstar_lite`` (:mod:`navbench.replanners.dstar_lite`)
repairs its previous search, and only when the change can matter: when a cell its plan needs
closed, or any cell opened. Cells closing off the plan leave the plan a shortest path (nothing
got cheaper), so it keeps the plan and takes those changes in at its next repair; that laziness
is part of what incrementality buys. Both plan on the same grid with the same moves, so
whenever D* Lite repairs, its path costs what A*'s from scratch does; what differs is the work
(``nodes_expanded``, summed over the episode, and ``replans``, the searches or repairs made)
and the time.

The path tracker drives the current plan, its collision shield made of the confirmed points
(never the true map), each grown into a square that keeps ``shield_margin`` px (2) from the
robot's surface, the margin by which the grid's cells are inflated beyond the radius too: a
corner can stand between two rays that hit the faces beside it, and the margin covers it.
The robot's own cell counts as free for planning: it cannot be inside an obstacle, though its
cell centre may lie within a radius of one.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np

from navbench.compiled import kernel
from navbench.controllers.pure_pursuit import observed_velocity
from navbench.controllers.tracker import PathTracker, RegulatedPurePursuit, follower
from navbench.env.config import EnvConfig
from navbench.env.layout import ray_distances
from navbench.env.sensing.observation import ray_angles
from navbench.env.sensing.pose import pose_declaration
from navbench.methods import OnlineMethod
from navbench.planners.astar import SearchArrays, occupancy_grid
from navbench.replanners.dstar_lite import DStarLite
from navbench.scenarios import Scenario
from navbench.validation import check_non_negative

#: Hits are pooled in squares of this side (px): a square blocks the planning grid and shields
#: the tracker once it has been hit :data:`CONFIRMATIONS` times.
HIT_CELL = 4.0
#: Hits needed before a square counts as an obstacle: a noisy ray's phantom hit in free space
#: seldom falls in the same square twice, a real surface is seen again and again.
CONFIRMATIONS = 2
#: The default margin (px) that the grid and the shield keep between the robot's surface and
#: every sensed point, as a navigation stack inflates its costmap: the sensed planners'
#: collisions were all corners met side-on, standing between two rays that hit the faces beside
#: them; the margin grows those hits over the corner. Chosen on development maps (its tuning
#: card, navbench/tuning/).
SHIELD_MARGIN = 2.0


class SensedGrid:
    """What the rays have shown of a map: blocked cells for planning, hit points for the
    tracker's shield.

    Args:
        scenario: The arena, start, goal and radii (its rectangles only with ``prior``).
        resolution: Cell side of the planning grid in px.
        prior: Start from the whole static map (``map_knowledge = "full"``): its rectangles
            block the grid and shield the tracker from the start, and are never cleared.
        clears: Let rays clear what they see through (moving obstacles leave the squares they
            were seen in): a square a ray passes through loses one of its hits.
        margin: px kept between the robot's surface and a hit, beyond its radius.
    """

    def __init__(
        self,
        scenario: Scenario,
        resolution: float,
        prior: bool = False,
        clears: bool = False,
        margin: float = 0.0,
    ) -> None:
        self.resolution = resolution
        # Hits block the cells within the robot's radius and the margin of them.
        self.radius = scenario.robot_radius + margin
        self.clears = clears
        width, height = scenario.arena
        self.cols = math.ceil(width / resolution)
        self.rows = math.ceil(height / resolution)
        self.xs = (np.arange(self.cols) + 0.5) * resolution
        self.ys = (np.arange(self.rows) + 0.5) * resolution
        # What never changes: the walls, and with a prior the rectangles, inflated as A* does.
        known = scenario if prior else dataclasses.replace(scenario, obstacles=())
        self.base = ~occupancy_grid(known, resolution)
        self.prior_boxes = known.boxes.reshape(-1, 4)
        # How many confirmed hits cover each cell (within a radius of the hit).
        self.cover = np.zeros((self.rows, self.cols), dtype=np.int32)
        self.blocked = self.base.copy()
        self._flipped = np.empty(self.rows * self.cols, dtype=np.int64)  # scratch of _cover
        # The shield's boxes: the prior's rectangles, then a degenerate box ``(x, y, x, y)`` for
        # each confirmed square, at the hit that confirmed it. The hits are in no particular
        # order (the shield takes the nearest); ``_hits`` gives each confirmed square's row.
        self._boxes = np.vstack([self.prior_boxes, np.zeros((64, 4))])
        self._n_boxes = len(self.prior_boxes)
        self._hits: dict[tuple[int, int], int] = {}
        self._row_keys: list[tuple[int, int] | None] = [None] * self._n_boxes
        self._counts: dict[tuple[int, int], int] = {}
        #: The points the last scan hit, as degenerate boxes.
        self.scan = np.zeros((0, 4))

    def cell(self, x: float, y: float) -> int:
        row = min(max(int(y // self.resolution), 0), self.rows - 1)
        col = min(max(int(x // self.resolution), 0), self.cols - 1)
        return row * self.cols + col

    def sense(
        self,
        pose: tuple[float, float, float],
        ranges: np.ndarray,
        ray_range: float,
        offsets: np.ndarray | None = None,
    ) -> np.ndarray:
        """Mark what the rays ``ranges`` (px) from ``pose`` hit (and, when clearing, what they
        saw through); the cells whose status changed. ``offsets`` are the rays' angles to the
        heading (default: evenly over a full turn)."""
        x, y, heading = pose
        n = len(ranges)
        angles = heading + (np.arange(n) * (2 * math.pi / n) if offsets is None else offsets)
        hit = ranges < ray_range - 1e-6
        points = np.column_stack(
            [x + ranges[hit] * np.cos(angles[hit]), y + ranges[hit] * np.sin(angles[hit])]
        )
        self.scan = np.hstack([points, points])
        changed: list[np.ndarray] = []
        if self.clears:
            self._clear_seen_through(x, y, angles, ranges, changed)
        for px, py in points:
            key = (int(px // HIT_CELL), int(py // HIT_CELL))
            count = self._counts.get(key, 0) + 1
            self._counts[key] = min(count, CONFIRMATIONS + 1)
            if count == CONFIRMATIONS:
                # Confirmed: it blocks the grid and shields the tracker (an unconfirmed phantom
                # in the shield would stop the robot in free space).
                self._add_hit(key, px, py)
                self._cover(px, py, 1, changed)
        return np.concatenate(changed) if changed else np.zeros(0, dtype=np.int64)

    def _clear_seen_through(
        self, x: float, y: float, angles: np.ndarray, ranges: np.ndarray, changed: list
    ) -> None:
        """Take a hit from every square a ray passed through (more than a square short of where
        it ended); a confirmed square left with too few hits stops blocking."""
        if not self._counts:
            return
        keys = list(self._counts)
        centres = (np.array(keys, dtype=np.float64) + 0.5) * HIT_CELL
        rel = centres - (x, y)
        along = rel @ np.stack([np.cos(angles), np.sin(angles)])  # (squares, rays)
        across = np.abs(rel[:, :1] * np.sin(angles) - rel[:, 1:] * np.cos(angles))
        through = (along > 0) & (along < ranges - HIT_CELL) & (across < 0.5 * HIT_CELL)
        for index in np.flatnonzero(through.any(axis=1)):
            key = keys[index]
            count = self._counts[key] - 1
            if count <= 0:
                del self._counts[key]
            else:
                self._counts[key] = count
            if key in self._hits and count < CONFIRMATIONS:
                px, py = self._remove_hit(key)
                self._cover(px, py, -1, changed)

    def _cover(self, px: float, py: float, sign: int, changed: list) -> None:
        """Add (``sign`` 1) or take away (-1) one hit's cover of the cells within a radius of
        it; the cells whose blocked status flipped go to ``changed``."""
        n = _cover_cells(
            self.xs,
            self.ys,
            px,
            py,
            self.radius,
            sign,
            self.cover,
            self.blocked,
            self.base,
            self._flipped,
        )
        if n:
            changed.append(self._flipped[:n].copy())

    def _add_hit(self, key: tuple[int, int], px: float, py: float) -> None:
        if self._n_boxes == len(self._boxes):
            self._boxes = np.vstack([self._boxes, np.zeros_like(self._boxes)])
        row = self._n_boxes
        self._boxes[row] = (px, py, px, py)
        self._hits[key] = row
        self._row_keys.append(key)
        self._n_boxes += 1

    def _remove_hit(self, key: tuple[int, int]) -> tuple[float, float]:
        """Forget a confirmed square; its hit point. The last row takes its place."""
        row = self._hits.pop(key)
        px, py = self._boxes[row, :2]
        last = self._n_boxes - 1
        moved = self._row_keys.pop()
        if row != last:
            self._boxes[row] = self._boxes[last]
            self._row_keys[row] = moved
            self._hits[moved] = row
        self._n_boxes = last
        return float(px), float(py)

    def shield(self) -> np.ndarray:
        """The prior's rectangles and the hit points (as degenerate boxes ``(x, y, x, y)``) for
        the tracker's shield."""
        return self._boxes[: self._n_boxes].copy()


@kernel
def _cover_cells(xs, ys, px, py, radius, sign, cover, blocked, base, flipped):
    """Add ``sign`` to the cover of every cell whose centre is within ``radius`` of
    ``(px, py)`` and block the cells covered (or in ``base``); the flat indices of the cells
    whose status flipped go to ``flipped``, in row-major order, and their number is returned."""
    cols = xs.shape[0]
    n = 0
    for i in range(ys.shape[0]):
        dy = ys[i] - py
        if not abs(dy) < radius:
            continue
        for j in range(cols):
            dx = xs[j] - px
            if not (abs(dx) < radius and dy * dy + dx * dx < radius * radius):
                continue
            before = blocked[i, j]
            cover[i, j] += sign
            after = base[i, j] or cover[i, j] > 0
            blocked[i, j] = after
            if before != after:
                flipped[n] = i * cols + j
                n += 1
    return n


@dataclasses.dataclass(frozen=True)
class SensedSettings:
    """``astar_replan``'s and ``dstar_lite``'s settings (``--option dstar_lite.FIELD=VALUE``);
    their cell is the run's ``--resolution``."""

    shield_margin: float = SHIELD_MARGIN
    """px kept between the robot's surface and every sensed point, in the grid and the shield
    (chosen on development maps: its tuning card)."""

    def __post_init__(self) -> None:
        check_non_negative("shield_margin", self.shield_margin)


class SensedPlanner(OnlineMethod):
    """A planner on the sensed grid; ``incremental`` chooses D* Lite over A* from scratch."""

    def __init__(
        self,
        name: str,
        incremental: bool,
        resolution: float = 12.0,
        margin: float = SHIELD_MARGIN,
    ) -> None:
        self.name = name
        self.incremental = incremental
        self.resolution = float(resolution)
        self.margin = float(margin)

    def options(self) -> dict[str, Any]:
        return {
            "map": "sensed by its own rays",
            "replanning": "D* Lite, incremental" if self.incremental else "A* from scratch",
            "resolution": self.resolution,
            "shield_margin": self.margin,
        }

    settings_type = SensedSettings

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        given = {
            "map": "full" if self.map_knowledge == "full" else "sensed",
            "pose": pose_declaration(config),
            "shield": f"sensed points, kept {self.margin:g} px off",
        }
        if config.kind.continuous:
            given["tracker"] = "regulated pure pursuit"
        return given

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        """A new episode on ``scenario``, of which only the arena, start and goal are used
        (and the rectangles when its ``map_knowledge`` is ``full``)."""
        self.scenario = scenario
        self.config = config
        self.grid = SensedGrid(
            scenario,
            self.resolution,
            prior=self.map_knowledge == "full",
            clears=config.moving_obstacles > 0,
            margin=self.margin,
        )
        self.goal = self.grid.cell(*scenario.goal)
        self.start = self.grid.cell(*scenario.start)
        self.free = ~self.grid.blocked
        self.free.ravel()[self.start] = True
        # The goal cell stays open as the start's does: a wall sensed near the goal point can
        # block its cell while the goal disc is still reachable (a real map's narrow goal);
        # the tracker's shield keeps the robot off the wall, and the disc ends the episode.
        self.free.ravel()[self.goal] = True
        self.exact_rays = config.ray_noise == 0 and config.ray_dropout == 0
        self.ray_offsets = ray_angles(config.n_rays, config.lidar_fov)
        self.search = DStarLite(self.free, self.start, self.goal) if self.incremental else None
        self.arrays = None if self.incremental else SearchArrays(self.free.shape)
        self.tracker: PathTracker | RegulatedPurePursuit | None = None
        self.nodes_expanded = 0
        self.replans = 0
        self.planning_time_s = 0.0
        self.costs: list[float] = []
        #: The decision (step) of each entry of ``costs``.
        self.cost_steps: list[int] = []
        self.decisions = 0

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> int:
        """Sense, replan when the grid changed (from the robot's cell), and take the
        tracker's action."""
        self.decisions += 1
        cfg = self.config
        ranges = ray_distances(observation, cfg.n_rays, cfg.ray_range, cfg.kind.features)
        changed = self.grid.sense(pose, ranges, cfg.ray_range, self.ray_offsets)
        cell = self.grid.cell(pose[0], pose[1])
        if cell != self.start:
            # The override of the robot's cell moves with it: a cell it leaves or enters that
            # the grid blocks changes status. (Moving alone changes nothing: the plan in hand
            # is still a shortest path of the grid, and the tracker follows it from anywhere.)
            flat = self.grid.blocked.ravel()
            moved = [c for c in (self.start, cell) if flat[c]]
            changed = np.concatenate([changed, moved]) if moved else changed
            self.start = cell
        self.free[...] = ~self.grid.blocked  # in place: D* Lite searches this very array
        self.free.ravel()[cell] = True
        self.free.ravel()[self.goal] = True
        if self.tracker is None or changed.size:
            self._replan(changed.astype(np.int64))
        if self.tracker is None:
            # No way through what is known: turn in place and look again.
            return cfg.kind.turn_action(cfg)
        shield = self.grid.shield()
        if self.exact_rays:
            # Exact rays never hit a phantom, so the shield takes what they hit now too: a face
            # seen at a glancing angle is hit at a new place every step, and may never be
            # confirmed. (Noisy rays' hits must be confirmed: a phantom would stop the robot.)
            shield = np.vstack([shield, self.grid.scan])
        # A point inside the robot's disc cannot be real (the robot never overlaps anything):
        # it is a noisy ray's, and in the shield it would block every heading.
        radius, margin = self.scenario.robot_radius, self.margin
        away = np.hypot(shield[:, 0] - pose[0], shield[:, 1] - pose[1])
        points = (shield[:, 0] == shield[:, 2]) & (shield[:, 1] == shield[:, 3])
        keep = ~(points & (away < radius))
        shield, points, away = shield[keep], points[keep], away[keep]
        # Each point grows into a square of the margin's half-side, kept that far from the
        # robot's surface (a point within the margin of the disc already stays a point).
        grow = points & (away > radius + margin * math.sqrt(2))
        shield[grow] += np.array([-margin, -margin, margin, margin])
        self.tracker.shield(shield)
        if cfg.kind.continuous:
            return self.tracker.act(pose, observed_velocity(observation, cfg))
        return self.tracker.act(pose)

    def _replan(self, changed: np.ndarray) -> None:
        started = time.perf_counter()
        cols = self.grid.cols
        if self.search is not None:
            # D* Lite decides itself whether the changes can matter; if not, it keeps the plan
            # (still a shortest path: nothing got cheaper) and takes them in at its next repair.
            repair = self.search.sense(self.start, changed, force=self.tracker is None)
            if repair is None:
                self.planning_time_s += time.perf_counter() - started
                return
            cost, expanded, cells = repair
        else:
            cost, path, expanded, _ = self.arrays.search(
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
        self.cost_steps.append(self.decisions)
        if not math.isfinite(cost) or len(cells) == 0:
            self.tracker = None
            return
        centres = (cells[:, ::-1] + 0.5) * self.resolution
        here = self.grid.xs[self.start % cols], self.grid.ys[self.start // cols]
        waypoints = [tuple(map(float, here)), *(tuple(map(float, p)) for p in centres[1:])]
        self.tracker = follower(waypoints, self.scenario, self.config, self.grid.shield())

    def statistics(self) -> dict[str, Any]:
        """The episode's planning effort."""
        return {
            "nodes_expanded": self.nodes_expanded,
            "replans": self.replans,
            "planning_time_s": self.planning_time_s,
        }
