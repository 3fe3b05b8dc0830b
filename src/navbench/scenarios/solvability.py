"""A proof that the robot can reach the goal: a search over a conservative grid of free space.

The arena is cut into square cells. A cell is *free* only if the robot's disc is collision-free
at every point of the cell, which holds exactly when the square is farther than the robot radius
from every rectangle and at least the radius inside every wall. Two edge-adjacent free cells
form a free rectangle, so the straight segment between their centres is a collision-free motion;
a chain of such cells from the start's cell to a cell whose centre lies in the goal disc is
therefore a real path for the disc. The test is sound (it never calls an unsolvable map
solvable) but conservative: a gap narrower than the disc's diameter plus about two cells may be
missed. With every gap at least ``min_margin`` wide (docs/design.md) and a 4 px grid, every
generated map with a path is proven.

The exact visibility-graph solver (a later planner) gives the shortest path itself; this check
only has to be fast, because it runs on every newly generated map.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.geometry import box_gap2

#: Side of a grid cell in px.
PROOF_RESOLUTION = 4.0


@numba.njit(cache=True)
def _inside(n, cell, radius, length):
    """The range ``[lo, hi)`` of the ``n`` cells along an axis of ``length`` px whose every
    point is at least ``radius`` from both walls."""
    lo = 0
    while lo < n and lo * cell < radius:
        lo += 1
    hi = lo
    while hi < n and hi * cell + cell <= length - radius:
        hi += 1
    return lo, hi


@numba.njit(cache=True)
def _cells_wholly_free(boxes, n_boxes, width, height, radius, cell):
    """Boolean grid (rows = y) of cells whose every point is a free centre for the disc."""
    n_cols = int(width // cell)
    n_rows = int(height // cell)
    free = np.zeros((n_rows, n_cols), dtype=np.bool_)
    # The cells at least a radius inside every wall form one block: set it row by row.
    col_lo, col_hi = _inside(n_cols, cell, radius, width)
    for row in range(*_inside(n_rows, cell, radius, height)):
        free[row, col_lo:col_hi] = True
    r2 = radius * radius
    for k in range(n_boxes):
        bx0 = boxes[k, 0]
        by0 = boxes[k, 1]
        bx1 = boxes[k, 2]
        by1 = boxes[k, 3]
        col_lo = max(int((bx0 - radius) // cell) - 1, 0)
        col_hi = min(int((bx1 + radius) // cell) + 1, n_cols - 1)
        row_lo = max(int((by0 - radius) // cell) - 1, 0)
        row_hi = min(int((by1 + radius) // cell) + 1, n_rows - 1)
        for row in range(row_lo, row_hi + 1):
            y0 = row * cell
            for col in range(col_lo, col_hi + 1):
                x0 = col * cell
                if box_gap2(x0, y0, x0 + cell, y0 + cell, bx0, by0, bx1, by1) <= r2:
                    free[row, col] = False
    return free


@numba.njit(cache=True)
def _reachable(free, cell, start_x, start_y, goal_x, goal_y, goal_radius):
    """Depth-first search from the start's cell to any free cell centred in the goal disc.

    Neighbours are pushed so that the one nearest the goal is explored first, which reaches the
    goal after a few hundred cells on open maps; the search is still exhaustive when it must be.
    Returns the number of cells expanded when the goal is reached, or -1 when it is not.
    """
    n_rows, n_cols = free.shape
    col = int(start_x // cell)
    row = int(start_y // cell)
    if not (0 <= row < n_rows and 0 <= col < n_cols) or not free[row, col]:
        return -1
    seen = np.zeros((n_rows, n_cols), dtype=np.bool_)
    stack = np.empty(n_rows * n_cols, dtype=np.int64)
    stack[0] = row * n_cols + col
    seen[row, col] = True
    top = 1
    expanded = 0
    g2 = goal_radius * goal_radius
    order = np.empty(4, dtype=np.int64)
    score = np.empty(4)
    moves = ((1, 0), (-1, 0), (0, 1), (0, -1))
    while top > 0:
        top -= 1
        index = stack[top]
        expanded += 1
        row = index // n_cols
        col = index % n_cols
        cx = (col + 0.5) * cell - goal_x
        cy = (row + 0.5) * cell - goal_y
        if cx * cx + cy * cy <= g2:
            return expanded
        for m in range(4):
            # Squared distance to the goal after the move; the farthest is pushed first, so
            # the nearest is popped first. Insertion sort: four items, no allocation.
            nx = cx + moves[m][1] * cell
            ny = cy + moves[m][0] * cell
            score[m] = nx * nx + ny * ny
            order[m] = m
            j = m
            while j > 0 and score[order[j - 1]] < score[order[j]]:
                order[j - 1], order[j] = order[j], order[j - 1]
                j -= 1
        for m in order:
            r = row + moves[m][0]
            c = col + moves[m][1]
            if 0 <= r < n_rows and 0 <= c < n_cols and free[r, c] and not seen[r, c]:
                seen[r, c] = True
                stack[top] = r * n_cols + c
                top += 1
    return -1


@numba.njit(cache=True)
def path_exists(
    boxes, n_boxes, width, height, radius, start_x, start_y, goal_x, goal_y, goal_radius, cell
):
    """Compiled core of :func:`proven_solvable`, callable from other compiled code."""
    free = _cells_wholly_free(boxes, n_boxes, width, height, radius, cell)
    return _reachable(free, cell, start_x, start_y, goal_x, goal_y, goal_radius) > 0


def proven_solvable(
    boxes: np.ndarray,
    arena: tuple[float, float],
    robot_radius: float,
    start: tuple[float, float],
    goal: tuple[float, float],
    goal_radius: float,
    resolution: float = PROOF_RESOLUTION,
) -> bool:
    """Whether a collision-free path for the disc from ``start`` into the goal disc is proven.

    Args:
        boxes: ``(K, 4)`` obstacle boxes ``(x0, y0, x1, y1)``.
        arena: ``(width, height)`` in px.
        robot_radius: Radius of the disc robot.
        start: The robot's starting centre.
        goal: The goal point.
        goal_radius: The goal is reached within this distance of ``goal``.
        resolution: Cell side in px; smaller proves narrower gaps and costs more.
    """
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be a positive number, got {resolution!r}")
    boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4)
    return bool(
        path_exists(
            boxes,
            boxes.shape[0],
            float(arena[0]),
            float(arena[1]),
            float(robot_radius),
            float(start[0]),
            float(start[1]),
            float(goal[0]),
            float(goal[1]),
            float(goal_radius),
            float(resolution),
        )
    )
