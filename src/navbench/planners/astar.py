"""Grid A*, the thesis baseline, on an occupancy grid of the rectangles inflated by the robot.

The arena is cut into square cells of ``resolution`` px. A cell is blocked when its centre is a
forbidden position for the robot's centre: inside a rectangle grown by the robot radius (with
rounded corners, exactly; or as the thesis did, a square grown box) or closer than the radius
to a wall. The search is 8-connected: straight moves cost one cell side, diagonal ones sqrt(2)
sides, and the octile distance is the (admissible, consistent) heuristic. With corner cutting
forbidden, a diagonal move needs both cells it passes between to be free, as in the MovingAI
benchmark; allowed, it needs only its target cell.

``nodes_expanded`` is the number of cells taken from the open list and expanded, each counted
once: the start included, the goal (where the search stops) not. ``collision_checks`` counts the
occupancy look-ups made while generating successors.

The search itself (:func:`grid_astar`) is numba-compiled, on the moves of
:mod:`navbench.search.grid` with the queue of :mod:`navbench.search.heap` and lazy
deletion; :class:`SearchArrays` keeps its arrays between the searches of a planner that
replans.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Literal

import numba
import numpy as np

from navbench.errors import InputError
from navbench.methods import PlannerMethod
from navbench.plans import PlanResult, length_to_goal_disc
from navbench.scenarios import Scenario
from navbench.search.grid import FIRST_DIAGONAL, MOVE_COLS, MOVE_ROWS, corners_free, octile
from navbench.search.heap import pop, push
from navbench.validation import check_positive

SQRT2 = math.sqrt(2.0)
#: The heuristic is weighted by 1 + TIE_BREAK: among cells of (nearly) equal f, the one nearer
#: the goal comes first, so that on open ground A* runs down one of the many equally short
#: paths instead of widening over all of them (2.6x fewer cells over the sensed planners'
#: episodes). A path found is longer than the shortest by at most this fraction of it: under
#: 10^-6 of a cell for a path of a thousand cells, far below the gap between two distinct
#: costs of such paths (sums of 1 and sqrt(2)).
TIE_BREAK = 1e-9
Inflation = Literal["round", "square"]


def occupancy_grid(
    scenario: Scenario, resolution: float, inflation: Inflation = "round"
) -> np.ndarray:
    """``(rows, cols)`` boolean grid, True where the robot's centre may be (cell centres)."""
    check_positive("resolution", resolution)
    if inflation not in ("round", "square"):
        raise InputError(f"inflation must be 'round' or 'square', got {inflation!r}")
    width, height = scenario.arena
    r = scenario.robot_radius
    cols = math.ceil(width / resolution)
    rows = math.ceil(height / resolution)
    xs = (np.arange(cols) + 0.5) * resolution
    ys = (np.arange(rows) + 0.5) * resolution
    free = np.ones((rows, cols), dtype=bool)
    free[:, (xs < r) | (xs > width - r)] = False
    free[(ys < r) | (ys > height - r), :] = False
    for x0, y0, x1, y1 in scenario.boxes:
        gx = np.maximum(np.maximum(x0 - xs, xs - x1), 0.0)
        gy = np.maximum(np.maximum(y0 - ys, ys - y1), 0.0)
        if inflation == "round":
            blocked = gy[:, None] ** 2 + gx[None, :] ** 2 < r * r
        else:
            blocked = (gy[:, None] < r) & (gx[None, :] < r)
        free &= ~blocked
    return free


def grid_astar(free, start_row, start_col, goal_row, goal_col, corner_cutting):
    """A* on an 8-connected grid, costs 1 and sqrt(2) per move.

    Returns ``(cost, path, expanded, checks)``: the path cost in cell sides (``inf`` when the goal
    is unreachable), the ``(n, 2)`` row/column path from start to goal, the number of cells
    expanded and the number of occupancy look-ups.
    """
    arrays = SearchArrays(free.shape)
    return arrays.search(free, start_row, start_col, goal_row, goal_col, corner_cutting)


class SearchArrays:
    """The arrays of :func:`grid_astar`, kept between the searches of a planner that searches
    one grid again and again (``astar_replan``): each search starts from scratch, knowing
    nothing of the last, but without clearing arrays as large as the grid. A cell's ``g`` and
    parent count only if its mark holds this search's number."""

    def __init__(self, shape: tuple[int, int]) -> None:
        n = shape[0] * shape[1]
        self.g = np.empty(n)
        self.parent = np.empty(n, dtype=np.int64)
        self.marks = np.zeros((2, n), dtype=np.int64)  # reached, closed: the search's number
        # The queue (navbench.search.heap): f alone, not indexed. A cell is pushed at most
        # once per move into it, so 8 entries a cell are enough.
        self.keys = np.empty(8 * n + 1)
        self.cells = np.empty(8 * n + 1, dtype=np.int64)
        self.searches = 0

    def search(self, free, start_row, start_col, goal_row, goal_col, corner_cutting):
        """:func:`grid_astar` on ``free`` (of this shape), with these arrays."""
        self.searches += 1
        return _search(
            free,
            start_row,
            start_col,
            goal_row,
            goal_col,
            corner_cutting,
            self.g,
            self.parent,
            self.marks,
            self.searches,
            self.keys,
            self.cells,
        )


@numba.njit(cache=True)
def _search(
    free,
    start_row,
    start_col,
    goal_row,
    goal_col,
    corner_cutting,
    g,
    parent,
    marks,
    number,
    keys,
    cells,
):
    """:func:`grid_astar` in the given arrays: ``g`` and ``parent`` of a cell count once
    ``marks[0]`` holds ``number`` for it, and it is closed once ``marks[1]`` does."""
    rows, cols = free.shape
    reached, closed = marks[0], marks[1]
    start = start_row * cols + start_col
    goal = goal_row * cols + goal_col
    empty_path = np.zeros((0, 2), dtype=np.int64)
    if not free[start_row, start_col] or not free[goal_row, goal_col]:
        return np.inf, empty_path, 0, 2
    g[start] = 0.0
    parent[start] = -1
    reached[start] = number
    size = push(keys, None, cells, None, 0, 0.0, 0.0, start)
    expanded = 0
    checks = 0
    while size > 0:
        node, size = pop(keys, None, cells, None, size)
        if closed[node] == number:
            continue
        if node == goal:
            break
        closed[node] = number
        expanded += 1
        row = node // cols
        col = node - row * cols
        base = g[node]
        for m in range(8):
            r = row + MOVE_ROWS[m]
            c = col + MOVE_COLS[m]
            if r < 0 or r >= rows or c < 0 or c >= cols:
                continue
            checks += 1
            if not free[r, c]:
                continue
            if m >= FIRST_DIAGONAL:
                if not corner_cutting:
                    checks += 2
                    if not corners_free(free, row, col, r, c):
                        continue
                step = SQRT2
            else:
                step = 1.0
            nxt = r * cols + c
            candidate = base + step
            if reached[nxt] != number or candidate < g[nxt]:
                reached[nxt] = number
                g[nxt] = candidate
                parent[nxt] = node
                h = octile(r - goal_row, c - goal_col, 1.0, SQRT2)
                f = candidate + h * (1.0 + TIE_BREAK)
                size = push(keys, None, cells, None, size, f, 0.0, nxt)
    if reached[goal] != number:
        return np.inf, empty_path, expanded, checks
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    path = np.empty((length, 2), dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        path[i, 0] = node // cols
        path[i, 1] = node % cols
        node = parent[node]
    return g[goal], path, expanded, checks


#: The most grid cells A* plans on: a grid of this size and its search arrays take a few GB.
MAX_GRID_CELLS = 50_000_000


@dataclass(frozen=True)
class AStarSettings:
    """``astar``'s settings (``--option astar.FIELD=VALUE``); its cell is the run's
    ``--resolution``, which the grid planners share."""

    inflation: Inflation = "round"
    """``round`` grows the rectangles exactly (rounded corners); ``square`` as the thesis did."""
    corner_cutting: bool = False
    """Whether a diagonal move may pass between two cells when one is blocked."""

    def __post_init__(self) -> None:
        if self.inflation not in ("round", "square"):
            raise InputError(f"astar.inflation must be 'round' or 'square', got {self.inflation!r}")


class GridAStar(PlannerMethod):
    """The thesis baseline planner ``astar``.

    Args:
        resolution: Cell side in px (12 in the thesis).
        inflation: ``"round"`` grows the rectangles exactly (rounded corners); ``"square"`` as the
            thesis did, by the radius along both axes.
        corner_cutting: Whether a diagonal move may pass between two cells when one is blocked.

    The plan runs from the start through the cell centres to the goal point; ``planned_length``
    is its length up to the goal disc.
    """

    name = "astar"
    settings_type = AStarSettings

    def __init__(
        self, resolution: float = 12.0, inflation: Inflation = "round", corner_cutting: bool = False
    ) -> None:
        check_positive("resolution", resolution)
        if inflation not in ("round", "square"):
            raise InputError(f"inflation must be 'round' or 'square', got {inflation!r}")
        self.resolution = float(resolution)
        self.inflation = inflation
        self.corner_cutting = bool(corner_cutting)
        # Compile (or load) the search now, so that no query's planning time includes it.
        grid_astar(np.ones((2, 2), dtype=bool), 0, 0, 1, 1, self.corner_cutting)

    def options(self) -> dict[str, Any]:
        return {
            "resolution": self.resolution,
            "inflation": self.inflation,
            "corner_cutting": self.corner_cutting,
        }

    def check_arena(self, width: float, height: float) -> None:
        """Refuse, before any work, a resolution whose grid over the arena would not fit in
        memory (a planner failure row would hide the mistake)."""
        cols, rows = math.ceil(width / self.resolution), math.ceil(height / self.resolution)
        if cols * rows > MAX_GRID_CELLS:
            coarsest = math.sqrt(width * height / MAX_GRID_CELLS)
            raise InputError(
                f"--resolution {self.resolution:g} would need a {cols:,} x {rows:,} grid over the "
                f"{width:g} x {height:g} px arena ({cols * rows:,} cells, more than "
                f"{MAX_GRID_CELLS:,}); use a resolution of at least {coarsest:.2f} px"
            )

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        started = time.perf_counter()
        free = occupancy_grid(scenario, self.resolution, self.inflation)
        res = self.resolution
        # On a fine grid a point the disc fits on can still fall in a blocked cell (the grid
        # rounds), and a goal point may lie where the disc does not fit while the goal disc is
        # reachable: then the nearest free cell within a cell's diagonal of the start, and
        # within the goal disc, stand in for them.
        start = nearest_free_cell(free, scenario.start, res, res * math.sqrt(2))
        goal = nearest_free_cell(free, scenario.goal, res, scenario.goal_radius)
        if start is None or goal is None:
            where = "start" if start is None else "goal"
            return self._no_path(
                f"the {where} cell is blocked at {res:g} px resolution", 0, 2, started
            )
        cost, cells, expanded, checks = grid_astar(free, *start, *goal, self.corner_cutting)
        if not math.isfinite(cost):
            return self._no_path(f"no path on the {res:g} px grid", expanded, checks, started)
        elapsed = time.perf_counter() - started
        centres = [tuple(c) for c in ((cells[:, ::-1] + 0.5) * res).tolist()]
        own_start = _cell_of(scenario.start, res, free.shape) == start
        own_goal = _cell_of(scenario.goal, res, free.shape) == goal
        path = [
            scenario.start,
            *centres[1 if own_start else 0 : -1],
            scenario.goal if own_goal else centres[-1],
        ]
        return PlanResult(
            "planned",
            path=tuple((float(x), float(y)) for x, y in path),
            planned_length=length_to_goal_disc(path, scenario.goal, scenario.goal_radius),
            nodes_expanded=int(expanded),
            collision_checks=int(checks),
            planning_time_s=elapsed,
        )

    @staticmethod
    def _no_path(reason: str, expanded: int, checks: int, started: float) -> PlanResult:
        return PlanResult(
            "no_path",
            nodes_expanded=int(expanded),
            collision_checks=int(checks),
            planning_time_s=time.perf_counter() - started,
            reason=reason,
        )


def _cell_of(point: tuple[float, float], res: float, shape: tuple[int, ...]) -> tuple[int, int]:
    return min(int(point[1] // res), shape[0] - 1), min(int(point[0] // res), shape[1] - 1)


def nearest_free_cell(
    free: np.ndarray, point: tuple[float, float], res: float, reach: float
) -> tuple[int, int] | None:
    """The cell ``(row, col)`` holding ``point`` if it is free, else the free cell nearest to
    it whose centre lies within ``reach`` (ties: the first in row-major order), else None."""
    own = _cell_of(point, res, free.shape)
    if free[own]:
        return own
    span = int(math.ceil(reach / res)) + 1
    r0, r1 = max(own[0] - span, 0), min(own[0] + span + 1, free.shape[0])
    c0, c1 = max(own[1] - span, 0), min(own[1] + span + 1, free.shape[1])
    rows, cols = np.mgrid[r0:r1, c0:c1]
    distance = np.hypot((cols + 0.5) * res - point[0], (rows + 0.5) * res - point[1])
    candidates = free[r0:r1, c0:c1] & (distance <= reach)
    if not candidates.any():
        return None
    best = np.argmin(np.where(candidates, distance, np.inf))
    return int(rows.flat[best]), int(cols.flat[best])
