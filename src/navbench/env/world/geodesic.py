"""Geodesic distance to the goal: the length of the shortest collision-free way there.

The thesis rewards progress in straight-line distance, which pays a robot for driving into the
face of an obstacle that stands between it and the goal and charges it for the detour around.
That is a local optimum a reactive policy learns to sit in. The geodesic option rewards progress
along the shortest collision-free path instead, so every step that follows such a path pays and
no dead end does. Only the reward uses it; the observation keeps the thesis's straight-line goal
distance and direction, so a policy trained this way sees nothing at test time that others do not.

The distance field is computed once per scenario, by Dijkstra on a grid of ``cell`` px over the
free space of the robot's centre (a cell is free when a disc of the robot's radius at its centre
touches nothing), with the 16 moves of the 8 neighbours and the 8 knight moves. Knight moves
bring the worst-case overestimate of a straight line from 8 % (8-connected) down to under 3 %.
A point's distance is the smallest (cell value + straight distance to the cell centre) over the
free cells around it, which is continuous in the point.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from navbench.compiled import kernel
from navbench.geometry import clearance

#: Grid spacing, px. The hard profile's narrowest passage leaves the robot's centre 32 px.
DEFAULT_CELL = 4.0

# The 16 moves and, for each, the two cells a straight segment between the centres crosses
# (both must be free, so no move cuts a blocked corner).
_MOVES = np.array(
    [
        # di, dj, first crossed (di, dj), second crossed (di, dj)
        [1, 0, 1, 0, 1, 0],
        [-1, 0, -1, 0, -1, 0],
        [0, 1, 0, 1, 0, 1],
        [0, -1, 0, -1, 0, -1],
        [1, 1, 1, 0, 0, 1],
        [1, -1, 1, 0, 0, -1],
        [-1, 1, -1, 0, 0, 1],
        [-1, -1, -1, 0, 0, -1],
        [2, 1, 1, 0, 1, 1],
        [2, -1, 1, 0, 1, -1],
        [-2, 1, -1, 0, -1, 1],
        [-2, -1, -1, 0, -1, -1],
        [1, 2, 0, 1, 1, 1],
        [-1, 2, 0, 1, -1, 1],
        [1, -2, 0, -1, 1, -1],
        [-1, -2, 0, -1, -1, -1],
    ],
    dtype=np.int64,
)


@numba.njit(cache=True)
def _free_centres(boxes, n_boxes, width, height, radius, cell, rows, cols):
    """Boolean grid (rows = y) of cells whose centre is a free centre for the disc (the
    solvability proof's cells are free in every point: ``_cells_wholly_free``)."""
    free = np.zeros((rows, cols), dtype=np.bool_)
    for r in range(rows):
        y = (r + 0.5) * cell
        for c in range(cols):
            x = (c + 0.5) * cell
            free[r, c] = clearance(x, y, radius, boxes, n_boxes, width, height) >= 0.0
    return free


#: Buckets of the search's circular queue: more than the widest move (the knight's, sqrt(5)
#: cells) spans in bucket widths, with room for a key rounded into the bucket below.
_BUCKETS = 8


@numba.njit(cache=True)
def _dijkstra(free, goal_x, goal_y, goal_radius, cell, moves, field):
    """Fill ``field`` with the geodesic distance of every free cell to the goal disc.

    The field is the one solution of its equations: each cell's value is the least of its seed
    (a cell at the goal) and, over the moves into it, the source's value plus the move's
    length, in floating point. Any search that relaxes every move out of every cell at its
    final value, and again whenever a value falls, ends at that solution, whatever its order
    (a test holds it to the binary heap's Dijkstra, bit for bit). This one is Dial's: a
    circular queue of buckets one cell's length wide, the shortest move, so that a cell is
    almost always taken out once, at its final value, without a heap's sifting. Entries are
    lazy, as the heap's were: a cell is queued again when a shorter way reaches it, and an
    entry whose key is above the cell's value is skipped."""
    rows, cols = free.shape
    field[:, :] = np.inf
    # A cell is queued about once per move into it and once as a seed (in order of the keys:
    # a bucket is one cell wide); a search out of order could queue more, which is refused
    # below rather than written past the end.
    capacity = rows * cols * (moves.shape[0] + 1)
    keys = np.empty(capacity)
    cells = np.empty(capacity, dtype=np.int64)
    after = np.empty(capacity, dtype=np.int64)  # the next entry of the same bucket
    head = np.full(_BUCKETS, -1, dtype=np.int64)
    size = 0
    queued = 0
    lowest = np.iinfo(np.int64).max  # the lowest bucket (absolute) that may hold entries
    # Seed every free cell whose centre lies within the goal disc plus one diagonal, at its
    # straight distance from the goal point: the field is zero at the goal, as it should be.
    reach = goal_radius + 1.5 * cell
    r0 = max(0, int((goal_y - reach) / cell))
    r1 = min(rows - 1, int((goal_y + reach) / cell))
    c0 = max(0, int((goal_x - reach) / cell))
    c1 = min(cols - 1, int((goal_x + reach) / cell))
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if free[r, c]:
                d = math.hypot((c + 0.5) * cell - goal_x, (r + 0.5) * cell - goal_y)
                if d <= reach:
                    field[r, c] = d
                    b = int(d / cell)
                    lowest = min(lowest, b)
                    keys[size], cells[size], after[size] = d, r * cols + c, head[b % _BUCKETS]
                    head[b % _BUCKETS] = size
                    size += 1
                    queued += 1
    lengths = np.empty(moves.shape[0])
    for m in range(moves.shape[0]):
        lengths[m] = cell * math.hypot(moves[m, 0], moves[m, 1])
    bucket = lowest
    while queued > 0:
        slot = bucket % _BUCKETS
        entry = head[slot]
        if entry < 0:
            bucket += 1
            continue
        head[slot] = after[entry]
        queued -= 1
        d = keys[entry]
        r, c = divmod(cells[entry], cols)
        if d > field[r, c]:
            continue
        for m in range(moves.shape[0]):
            nr = r + moves[m, 0]
            nc = c + moves[m, 1]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or not free[nr, nc]:
                continue
            if not free[r + moves[m, 2], c + moves[m, 3]]:
                continue
            if not free[r + moves[m, 4], c + moves[m, 5]]:
                continue
            nd = d + lengths[m]
            if nd < field[nr, nc]:
                field[nr, nc] = nd
                # At or above this bucket (a key rounded below it goes in this one), and
                # within the widest move above: inside the circle.
                b = max(int(nd / cell), bucket)
                if size == capacity:
                    raise RuntimeError("the geodesic search queued more cells than it has room for")
                keys[size], cells[size], after[size] = nd, nr * cols + nc, head[b % _BUCKETS]
                head[b % _BUCKETS] = size
                size += 1
                queued += 1


@kernel
def field_distance(field, cell, x, y):
    """Geodesic distance of the point ``(x, y)``: the least (cell value + straight distance to
    the cell centre) over the free cells within two cells of it; ``inf`` when there are none."""
    rows, cols = field.shape
    u = x / cell - 0.5
    v = y / cell - 0.5
    c0 = int(math.floor(u))
    r0 = int(math.floor(v))
    best = np.inf
    for r in range(max(0, r0 - 1), min(rows, r0 + 3)):
        for c in range(max(0, c0 - 1), min(cols, c0 + 3)):
            value = field[r, c]
            if value < np.inf:
                d = value + math.hypot((c + 0.5) * cell - x, (r + 0.5) * cell - y)
                if d < best:
                    best = d
    return best


@numba.njit(cache=True)
def _slope(minus, here, plus, h):
    if plus < np.inf and minus < np.inf:
        return (plus - minus) / (2.0 * h)
    if plus < np.inf and here < np.inf:
        return (plus - here) / h
    if minus < np.inf and here < np.inf:
        return (here - minus) / h
    return 0.0


@kernel
def field_direction(field, cell, x, y):
    """Unit vector of steepest descent of the geodesic distance at ``(x, y)`` (the way the
    shortest path leaves the point), by differences over one cell; ``(0, 0)`` where the field
    has no value around the point."""
    here = field_distance(field, cell, x, y)
    gx = _slope(
        field_distance(field, cell, x - cell, y),
        here,
        field_distance(field, cell, x + cell, y),
        cell,
    )
    gy = _slope(
        field_distance(field, cell, x, y - cell),
        here,
        field_distance(field, cell, x, y + cell),
        cell,
    )
    norm = math.hypot(gx, gy)
    if norm == 0.0:
        return 0.0, 0.0
    return -gx / norm, -gy / norm


def free_cells(
    boxes: np.ndarray, arena: tuple[float, float], robot_radius: float, cell: float
) -> np.ndarray:
    """Which cells of the grid a disc of ``robot_radius`` centred on them fits in: the grid a
    field is searched on, the same for every goal of one map."""
    boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4)
    width, height = float(arena[0]), float(arena[1])
    rows, cols = int(math.ceil(height / cell)), int(math.ceil(width / cell))
    return _free_centres(
        boxes, boxes.shape[0], width, height, float(robot_radius), cell, rows, cols
    )


def distance_field(
    boxes: np.ndarray,
    arena: tuple[float, float],
    goal: tuple[float, float],
    robot_radius: float,
    goal_radius: float,
    cell: float = DEFAULT_CELL,
    free: np.ndarray | None = None,
) -> np.ndarray:
    """The ``(rows, cols)`` grid of geodesic distances to ``goal`` (``inf`` where blocked or cut
    off); the value of row ``r``, column ``c`` belongs to the point ``((c + .5) cell, (r + .5)
    cell)``. ``free`` is :func:`free_cells` of the same map, disc and cell, when the caller
    keeps it for several goals."""
    if free is None:
        free = free_cells(boxes, arena, robot_radius, cell)
    rows, cols = free.shape
    field = np.empty((rows, cols))
    _dijkstra(free, float(goal[0]), float(goal[1]), float(goal_radius), float(cell), _MOVES, field)
    return field


def goal_field(scenario: Any, cell: float = DEFAULT_CELL) -> np.ndarray:
    """:func:`distance_field` to ``scenario``'s goal disc for its robot: the static map as a
    navigation function (``dwa``'s, the crowd robots')."""
    return distance_field(
        scenario.boxes,
        scenario.arena,
        scenario.goal,
        scenario.robot_radius,
        scenario.goal_radius,
        cell,
    )
