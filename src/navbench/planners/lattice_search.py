"""The lattice search: the fewest actions from a pose into the goal disc, with the robot's own
three primitives (:mod:`navbench.planners.lattice` is the method built on it).

It is a best-first search over the states the primitives reach, (position, heading index), with
the environment's exact swept collision test. Every action costs one step, so it is A* with
unit costs, on a bucket queue.

**What is exact.** Headings are: from a start heading ``h0`` the robot only ever faces ``h0 + k
turn_angle``, so there are ``2 pi / turn_angle`` of them (an angle that does not divide the
circle is refused). Positions are continuous, and two states whose centres fall in the same
``resolution`` px square (0.5 by default) with the same heading are taken as one: the first one
expanded stands for both. That duplicate detection is the only approximation; the answer is the
fewest steps up to it. A forward step is taken only with :data:`~navbench.geometry.SAFETY` px
to spare, and the goal test asks for the same margin inside the disc, so the actions, replayed
by the environment (whose heading arithmetic differs in the last bits), do exactly what the
search saw.

**The heuristic** adds two counts no way to the goal can beat: the forward steps to cover the
distance to the goal disc, and the turns to face any point of the disc at all (every forward
step of a way that never turns further than ``m`` steps from the current heading moves within
``m turn_angle`` of it, and so does their sum). The distance is the straight line's or, where
rectangles stand in the way, a floor under the way around them
(:mod:`navbench.planners.distance_floor`, on maps of up to 24 rectangles; what it saves is
measured by ``benchmarks/steps_gap.py``). Either count can fall by more than one on a step
(the floor is kept per cell), so the heuristic is admissible but not consistent: a state
reached again with fewer steps is expanded again, and the search ends when a goal state is
*taken* from the queue, not when it is first seen. Which of two states in one square is
expanded first depends on the heuristic, so a change of heuristic can move an answer by a
step either way (within the 0.5 px duplicate detection's approximation).

A *corridor* (:func:`corridor_mask`) restricts the search to centres near a polyline and
guides it along the polyline's length still to go.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numba
import numpy as np

from navbench.compiled import kernel
from navbench.env.config import EnvConfig
from navbench.env.layout import FORWARD, LEFT
from navbench.geometry import SAFETY, disc_box_travel, point_box_distance, ray_exit_box
from navbench.planners.distance_floor import MAX_RECTANGLES, cell_floor, distance_floor
from navbench.scenarios import Scenario

#: Side of the squares in which two states with the same heading count as one (px).
RESOLUTION = 0.5
#: Cell side of a corridor's mask (px).
CORRIDOR_CELL = 2.0
#: Half-width of the corridor the tracker's refinement keeps to around a plan (px).
CORRIDOR_WIDTH = 12.0
#: A search gives up after generating this many states (about 30 bytes each).
MAX_STATES = 1 << 25
#: Cell side (px) of the table of boxes near each cell, which the swept test looks at.
NEAR_CELL = 16.0
#: The queue's f values run below this (a step cap above it is not searched further).
MAX_F = 4096


@dataclass(frozen=True)
class LatticePlan:
    """The fewest-steps actions to the goal, and what the search did to find them."""

    actions: np.ndarray
    """Actions 0 (forward), 1 (left), 2 (right), in order; empty if none was found."""
    centres: np.ndarray
    """The robot's centre after each action, ``(len(actions), 2)``."""
    expanded: int
    """States expanded (taken from the queue and stepped from)."""
    generated: int
    """States put on the queue."""
    complete: bool
    """The search ran to its end: it found the goal, or proved it unreachable (within the
    corridor and ``MAX_F`` steps). ``False``: it ran out of ``max_states``."""
    seconds: float = 0.0
    """Wall time of the search."""

    @property
    def found(self) -> bool:
        return self.actions.shape[0] > 0


def heading_count(turn_angle: float) -> int:
    """How many headings the robot can face: ``2 pi / turn_angle``, which must be a whole
    number (to 1e-9) for the heading lattice to close."""
    count = 2.0 * math.pi / turn_angle
    whole = round(count)
    if whole < 3 or abs(count - whole) > 1e-9 * count:
        raise ValueError(
            f"lattice needs a turn_angle that divides the circle (2 pi / turn_angle a whole "
            f"number of at least 3); turn_angle={turn_angle!r} gives {count:.6f}"
        )
    return whole


# The bound and the slot are plain kernels, which LLVM inlines where it pays: inlined by Numba
# itself, they made the first search compile in 15 s against 11 s, and search no faster.
@kernel
def _lower_bound(x, y, dx, dy, goal, step, turn, togo, around):
    """Steps still needed at least from ``(x, y)`` facing ``(dx, dy)``: forward steps to the
    goal disc, plus turns to face it. ``around`` (px) is a floor under the way to the disc
    around the rectangles (:mod:`navbench.planners.distance_floor`), which raises the forward
    count where they stand in the way. In a corridor, ``togo`` (the length of its path still
    to go, less the corridor's width) can raise it too: no longer a bound, but the guide that
    keeps a weighted search along a path that winds."""
    goal_x, goal_y, goal_inside = goal
    gx = goal_x - x
    gy = goal_y - y
    dist = math.hypot(gx, gy)
    gap = dist - goal_inside
    if gap <= 0.0:
        return 0
    gap = max(gap, around, togo - goal_inside - CORRIDOR_WIDTH)
    turns = 0
    off = abs(math.atan2(dx * gy - dy * gx, dx * gx + dy * gy)) - math.asin(goal_inside / dist)
    if off > 0.0:
        turns = int(math.ceil(off / turn - 1e-9))
    return int(math.ceil(gap / step - 1e-12)) + turns


@kernel
def _slot(keys, key):
    """Where ``key`` is, or the empty slot where it goes, in the open-addressing table
    ``keys`` (a power-of-two size, -1 marks an empty slot); ``key`` itself when the table is
    dense (``keys`` empty)."""
    if keys.shape[0] == 0:
        return key
    mask = keys.shape[0] - 1
    i = (key * 0x9E3779B97F4A7C15 >> 17) & mask
    while keys[i] != key and keys[i] != -1:
        i = (i + 1) & mask
    return i


@numba.njit(cache=True)
def _rehash(keys, values):
    """The table twice as large, with the same entries."""
    new_keys = np.full(2 * keys.shape[0], -1, dtype=np.int64)
    new_values = np.zeros(2 * keys.shape[0], dtype=np.int16)
    for i in range(keys.shape[0]):
        if keys[i] != -1:
            j = _slot(new_keys, keys[i])
            new_keys[j] = keys[i]
            new_values[j] = values[i]
    return new_keys, new_values


@numba.njit(cache=True)
def _near_boxes(boxes, n_boxes, width, height, reach):
    """For each :data:`NEAR_CELL` px cell, the boxes within ``reach`` of some point of it, as
    ``(first, index)``: cell ``c`` holds ``index[first[c]:first[c + 1]]``. Two passes (count,
    then fill), so that a map of many rectangles takes only the room its lists need."""
    cols = int(width / NEAR_CELL) + 1
    rows = int(height / NEAR_CELL) + 1
    first = np.zeros(rows * cols + 1, dtype=np.int64)
    corner = 0.5 * NEAR_CELL * math.sqrt(2.0)
    for fill in (False, True):
        if fill:
            index = np.empty(first[-1], dtype=np.int64)
        count = 0
        for r in range(rows):
            for c in range(cols):
                cx = (c + 0.5) * NEAR_CELL
                cy = (r + 0.5) * NEAR_CELL
                for b in range(n_boxes):
                    x0, y0, x1, y1 = boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]
                    if point_box_distance(cx, cy, x0, y0, x1, y1) <= reach + corner:
                        if fill:
                            index[count] = b
                        count += 1
                first[r * cols + c + 1] = count
    return first, index


@numba.njit(cache=True, inline="always")
def _room(x, y, dx, dy, world, near):
    """How far the disc can go from ``(x, y)`` along ``(dx, dy)``, up to the reach the near
    boxes were gathered for: the walls, and the boxes near the cell of ``(x, y)``."""
    boxes, _, width, height, radius = world
    first, index, cols = near
    t = ray_exit_box(x, y, dx, dy, radius, radius, width - radius, height - radius)
    cell = int(y / NEAR_CELL) * cols + int(x / NEAR_CELL)
    for j in range(first[cell], first[cell + 1]):
        b = index[j]
        t = min(
            t,
            disc_box_travel(
                x, y, dx, dy, radius, boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]
            ),
        )
    return t


@numba.njit(cache=True)
def _grow(arrays, capacity):
    nx, ny, nk, ng, parent, action, link = arrays
    n = nx.shape[0]
    out = (
        np.empty(capacity),
        np.empty(capacity),
        np.empty(capacity, dtype=np.int32),
        np.empty(capacity, dtype=np.int32),
        np.empty(capacity, dtype=np.int32),
        np.empty(capacity, dtype=np.int8),
        np.empty(capacity, dtype=np.int32),
    )
    out[0][:n] = nx
    out[1][:n] = ny
    out[2][:n] = nk
    out[3][:n] = ng
    out[4][:n] = parent
    out[5][:n] = action
    out[6][:n] = link
    return out


@numba.njit(cache=True)
def _search(world, start, goal, motion, resolution, corridor, floor, limits, best):
    """A* over (position square, heading). ``world`` is ``(boxes, n_boxes, width, height,
    radius)``, ``start`` ``(x, y)``, ``goal`` ``(x, y, radius inside)``, ``motion`` ``(unit
    directions per heading, step, turn)``; ``corridor`` a mask of allowed centres on
    :data:`CORRIDOR_CELL` px cells (shape (0, 0): anywhere); ``floor`` the cells and graph of
    :func:`~navbench.planners.distance_floor.cell_floor` (cells of shape (0, 0): the straight
    line only); ``limits`` ``(max_states, dense, weight)``; ``best`` the table of states, all
    zeros (see below). Returns ``(goal node or -1, node arrays, expanded, generated,
    complete)``."""
    boxes, n_boxes, width, height, radius = world
    # A forward step can only touch a box within a radius and a step of where it starts.
    first, index = _near_boxes(boxes, n_boxes, width, height, radius + motion[1] + 1.0)
    near = (first, index, int(width / NEAR_CELL) + 1)
    goal_x, goal_y, goal_inside = goal
    directions, step, turn = motion
    max_states, dense, weight = limits
    n_headings = directions.shape[0]
    cols = int(width / resolution) + 1
    limited = corridor.shape[0] > 0
    floor_cells, graph = floor
    around = floor_cells.shape[0] > 0
    # ``best`` holds the least steps g each state (square and heading) has been reached with:
    # g + 1, or -(g + 1) once it was expanded with them, and 0 for a state not met yet, so a
    # table of zeros is empty. Dense, it is indexed by the state; else it is the values of a
    # hash table whose size follows the states met, not the arena.
    keys = np.empty(0, dtype=np.int64) if dense else np.full(best.shape[0], -1, dtype=np.int64)
    used = 0
    capacity = 1 << 16
    nodes = (
        np.empty(capacity),  # x
        np.empty(capacity),  # y
        np.empty(capacity, dtype=np.int32),  # heading index, or n_headings + k at the goal
        np.empty(capacity, dtype=np.int32),  # steps from the start
        np.empty(capacity, dtype=np.int32),  # parent node
        np.empty(capacity, dtype=np.int8),  # the action that led here
        np.empty(capacity, dtype=np.int32),  # next node in the same f bucket
    )
    # A bucket queue on f = g + h, a stack per f: of equal f, the deepest state comes first.
    head = np.full(MAX_F, -1, dtype=np.int32)
    nodes[0][0] = start[0]
    nodes[1][0] = start[1]
    nodes[2][0] = 0
    nodes[3][0] = 0
    nodes[4][0] = -1
    nodes[5][0] = -1
    nodes[6][0] = -1
    least = cell_floor(start[0], start[1], floor_cells, graph, goal_inside) if around else 0.0
    f = _lower_bound(
        start[0], start[1], directions[0, 0], directions[0, 1], goal, step, turn, 0.0, least
    )
    if f >= MAX_F:
        return -1, nodes, 0, 1, True
    head[f] = 0
    count = 1
    expanded = 0
    while f < MAX_F:
        node = head[f]
        if node < 0:
            f += 1
            continue
        head[f] = nodes[6][node]
        k = nodes[2][node]
        if k >= n_headings:
            return node, nodes, expanded, count, True  # a goal state taken from the queue
        x = nodes[0][node]
        y = nodes[1][node]
        g = nodes[3][node]
        here = _slot(keys, (int(y / resolution) * cols + int(x / resolution)) * n_headings + k)
        seen = best[here]
        if (seen > 0 and g >= seen) or (seen < 0 and g >= -seen - 1):
            continue  # reached with fewer steps since, or expanded already
        best[here] = -(g + 1)
        expanded += 1
        corridor_here = 0.0
        if limited:
            corridor_here = corridor[int(y / CORRIDOR_CELL), int(x / CORRIDOR_CELL)]
        g += 1
        for a in range(3):
            cx = x
            cy = y
            ck = k
            togo = corridor_here
            if a == FORWARD:
                dx = directions[k, 0]
                dy = directions[k, 1]
                if _room(x, y, dx, dy, world, near) <= step + SAFETY:
                    continue
                cx = x + step * dx
                cy = y + step * dy
                if limited:
                    togo = corridor[int(cy / CORRIDOR_CELL), int(cx / CORRIDOR_CELL)]
                    if togo == np.inf:
                        continue
                if math.hypot(cx - goal_x, cy - goal_y) <= goal_inside:
                    ck = n_headings + k  # the goal: queued at f = g, as h = 0 there
                    child_f = g
                else:
                    child_f = -1
            else:
                ck = (k + 1) % n_headings if a == LEFT else (k - 1 + n_headings) % n_headings
                child_f = -1
            if ck < n_headings:
                key = (int(cy / resolution) * cols + int(cx / resolution)) * n_headings + ck
                there = _slot(keys, key)
                if dense:
                    if best[there] != 0 and g >= abs(best[there]) - 1:
                        continue
                elif keys[there] == -1:
                    if 2 * (used + 1) > keys.shape[0]:
                        keys, best = _rehash(keys, best)
                        there = _slot(keys, key)
                    keys[there] = key
                    used += 1
                elif g >= abs(best[there]) - 1:
                    continue
                best[there] = g + 1
                least = cell_floor(cx, cy, floor_cells, graph, goal_inside) if around else 0.0
                h = _lower_bound(
                    cx, cy, directions[ck, 0], directions[ck, 1], goal, step, turn, togo, least
                )
                child_f = g + int(weight * h)
                if child_f >= MAX_F:
                    continue
            if count >= capacity:
                if capacity >= max_states:
                    return -1, nodes, expanded, count, False
                capacity *= 2
                nodes = _grow(nodes, capacity)
            nodes[0][count] = cx
            nodes[1][count] = cy
            nodes[2][count] = ck
            nodes[3][count] = g
            nodes[4][count] = node
            nodes[5][count] = a
            nodes[6][count] = head[child_f]
            head[child_f] = count
            count += 1
            # An inconsistent heuristic can queue a state below the current f.
            f = min(f, child_f)
    return -1, nodes, expanded, count, True


def search(
    scenario: Scenario,
    config: EnvConfig,
    start: tuple[float, float, float] | None = None,
    corridor: np.ndarray | None = None,
    resolution: float = RESOLUTION,
    max_states: int = MAX_STATES,
    dense: bool = True,
    weight: float = 1.0,
    floor: bool | None = None,
) -> LatticePlan:
    """The fewest-steps actions from ``start`` (default: the scenario's start and heading) into
    the goal disc of ``scenario``, with the primitives of ``config``.

    ``corridor`` is an array over :data:`CORRIDOR_CELL` px cells (:func:`corridor_mask`): the
    robot's centre may enter the finite ones, whose values (length still to go along a path)
    guide the search; by default it may go anywhere. ``dense`` keeps the
    states' table as an array over the whole arena (fast for a search that may go anywhere;
    about 100 MB at 0.5 px), else as a hash table sized by the states met. ``weight`` above 1
    trades exactness for speed (weighted A*). ``floor`` raises the heuristic to the way
    around the rectangles (:mod:`navbench.planners.distance_floor`); by default it does so
    when there is no corridor (a corridor's own guide already knows the way, and its searches
    are too small to pay for the floor's graph) on a map of at most
    :data:`~navbench.planners.distance_floor.MAX_RECTANGLES` rectangles (on more, the floor
    costs more than it saves).
    """
    started = time.perf_counter()
    n_headings = heading_count(config.turn_angle)
    x0, y0, h0 = start if start is not None else (*scenario.start, scenario.start_heading)
    headings = h0 + config.turn_angle * np.arange(n_headings)
    directions = np.column_stack([np.cos(headings), np.sin(headings)])
    boxes = np.ascontiguousarray(scenario.boxes, dtype=np.float64).reshape(-1, 4)
    width, height = float(scenario.arena_width), float(scenario.arena_height)
    world = (boxes, boxes.shape[0], width, height, float(scenario.robot_radius))
    goal = (float(scenario.goal[0]), float(scenario.goal[1]), scenario.goal_radius - SAFETY)
    motion = (directions, float(config.forward_step), float(config.turn_angle))
    mask = np.zeros((0, 0)) if corridor is None else corridor
    if floor is None:
        floor = corridor is None and boxes.shape[0] <= MAX_RECTANGLES
    if floor:
        cells, graph = distance_floor(boxes, world[4], scenario.goal, goal[2], (width, height))
    else:
        cells, graph = np.zeros((0, 0)), (np.zeros((0, 4)), np.zeros((0, 2)), np.zeros(0))
    limits = (int(max_states), dense, float(weight))
    node, nodes, expanded, generated, complete = _search(
        world,
        (float(x0), float(y0)),
        goal,
        motion,
        float(resolution),
        mask,
        (cells, graph),
        limits,
        _empty_table(width, height, resolution, n_headings, dense),
    )
    nx, ny, _, _, parent, action, _ = nodes
    actions: list[int] = []
    centres: list[tuple[float, float]] = []
    while node > 0:
        actions.append(int(action[node]))
        centres.append((float(nx[node]), float(ny[node])))
        node = int(parent[node])
    return LatticePlan(
        np.asarray(actions[::-1], dtype=np.int64),
        np.asarray(centres[::-1], dtype=np.float64).reshape(-1, 2),
        int(expanded),
        int(generated),
        bool(complete),
        time.perf_counter() - started,
    )


def _empty_table(
    width: float, height: float, resolution: float, n_headings: int, dense: bool
) -> np.ndarray:
    """The states' table of :func:`_search`, all zeros. Made here rather than in the compiled
    search: NumPy's zeros are the system's zero pages, so the dense table over the whole arena
    (about 100 MB at 0.5 px) costs only the pages the search touches, where the compiled
    search's would be written through first (about 0.1 s a search). Zeros, not whatever the
    memory held: the start is looked up before it is stored, so a slot never written must read
    as "not met"."""
    if not dense:
        return np.zeros(1 << 16, dtype=np.int16)
    cells = (int(height / resolution) + 1) * (int(width / resolution) + 1)
    return np.zeros(cells * n_headings, dtype=np.int16)


def corridor_mask(
    path: np.ndarray, arena: tuple[float, float], half_width: float = CORRIDOR_WIDTH
) -> np.ndarray:
    """Over :data:`CORRIDOR_CELL` px cells, the length of ``path`` still to go from the point
    of it nearest each cell that lies within ``half_width`` of it (any point of the cell), and
    ``inf`` elsewhere: the corridor, and the search's sense of progress along it."""
    points = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    cols = int(arena[0] / CORRIDOR_CELL) + 1
    rows = int(arena[1] / CORRIDOR_CELL) + 1
    return _corridor(points, rows, cols, half_width + CORRIDOR_CELL * math.sqrt(0.5))


@numba.njit(cache=True)
def _corridor(points, rows, cols, reach):
    """For the cells whose centre lies within ``reach`` of a segment of ``points``, the least
    length to go from the segment's nearest point (only the cells of each segment's bounding
    box, grown by ``reach``, are looked at); ``inf`` elsewhere."""
    togo = np.full((rows, cols), np.inf)
    cell = CORRIDOR_CELL
    last = points.shape[0] - 1
    remaining = np.zeros(points.shape[0])
    for s in range(last - 1, -1, -1):
        step = math.hypot(points[s + 1, 0] - points[s, 0], points[s + 1, 1] - points[s, 1])
        remaining[s] = remaining[s + 1] + step
    for s in range(max(last, 1)):
        ax, ay = points[s, 0], points[s, 1]
        bx, by = points[min(s + 1, last), 0], points[min(s + 1, last), 1]
        ex, ey = bx - ax, by - ay
        length2 = ex * ex + ey * ey
        r0 = max(0, int((min(ay, by) - reach) / cell))
        r1 = min(rows - 1, int((max(ay, by) + reach) / cell) + 1)
        c0 = max(0, int((min(ax, bx) - reach) / cell))
        c1 = min(cols - 1, int((max(ax, bx) + reach) / cell) + 1)
        for r in range(r0, r1 + 1):
            py = (r + 0.5) * cell
            for c in range(c0, c1 + 1):
                px = (c + 0.5) * cell
                t = 0.0
                if length2 > 0.0:
                    t = min(max(((px - ax) * ex + (py - ay) * ey) / length2, 0.0), 1.0)
                if math.hypot(ax + t * ex - px, ay + t * ey - py) <= reach:
                    left = remaining[min(s + 1, last)] + (1.0 - t) * math.sqrt(length2)
                    togo[r, c] = min(togo[r, c], left)
    return togo
