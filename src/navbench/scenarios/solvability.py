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

from navbench.compiled import kernel

#: Side of a grid cell in px.
PROOF_RESOLUTION = 4.0


@kernel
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


@kernel
def _mark_free(free, boxes, n_boxes, width, height, radius, cell):
    """Fill the boolean grid ``free`` (rows = y) with the cells whose every point is a free
    centre for the disc."""
    n_rows, n_cols = free.shape
    free[:, :] = False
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
            gy = max(by0 - (y0 + cell), 0.0, y0 - by1)
            for col in range(col_lo, col_hi + 1):
                x0 = col * cell
                gx = max(bx0 - (x0 + cell), 0.0, x0 - bx1)
                if gx * gx + gy * gy <= r2:
                    free[row, col] = False


@numba.njit(cache=True, inline="always")
def _before(sa, a, sb, b):
    """Whether move ``a`` (ending ``sa`` from the goal, squared) is pushed before move ``b``:
    the farther first, and of two as far the earlier."""
    return sa > sb or (sa == sb and a < b)


@numba.njit(cache=True, inline="always")
def _order_moves(cx, cy, cell):
    """The four moves (down, up, right, left in rows and columns) from a cell ``(cx, cy)`` px
    from the goal, farthest from the goal first, packed two bits each (the first lowest): the
    search pushes them in this order, so it takes the nearest first. A sorting network of
    four, on numbers only (a kernel allocates nothing)."""
    s0, s1 = cx * cx + (cy + cell) ** 2, cx * cx + (cy - cell) ** 2
    s2, s3 = (cx + cell) ** 2 + cy * cy, (cx - cell) ** 2 + cy * cy
    m0, m1, m2, m3 = 0, 1, 2, 3
    if not _before(s0, m0, s1, m1):
        s0, m0, s1, m1 = s1, m1, s0, m0
    if not _before(s2, m2, s3, m3):
        s2, m2, s3, m3 = s3, m3, s2, m2
    if not _before(s0, m0, s2, m2):
        s0, m0, s2, m2 = s2, m2, s0, m0
    if not _before(s1, m1, s3, m3):
        s1, m1, s3, m3 = s3, m3, s1, m1
    if not _before(s1, m1, s2, m2):
        s1, m1, s2, m2 = s2, m2, s1, m1
    return m0 | (m1 << 2) | (m2 << 4) | (m3 << 6)


@kernel
def _reachable(free, seen, stack, cell, start_x, start_y, goal_x, goal_y, goal_radius):
    """Depth-first search from the start's cell to any free cell centred in the goal disc.

    Neighbours are pushed so that the one nearest the goal is explored first, which reaches the
    goal after a few hundred cells on open maps; the search is still exhaustive when it must be.
    ``seen`` (the grid's shape) and ``stack`` (a cell each) are scratch. Returns the number of
    cells expanded when the goal is reached, or -1 when it is not.
    """
    n_rows, n_cols = free.shape
    col = int(start_x // cell)
    row = int(start_y // cell)
    if not (0 <= row < n_rows and 0 <= col < n_cols) or not free[row, col]:
        return -1
    seen[:, :] = False
    stack[0] = row * n_cols + col
    seen[row, col] = True
    top = 1
    expanded = 0
    g2 = goal_radius * goal_radius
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
        order = _order_moves(cx, cy, cell)
        for k in range(4):
            m = (order >> (2 * k)) & 3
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
    free, seen, stack = proof_scratch(width, height, cell)
    return proof(
        free,
        seen,
        stack,
        boxes,
        n_boxes,
        width,
        height,
        radius,
        start_x,
        start_y,
        goal_x,
        goal_y,
        goal_radius,
        cell,
    )


@numba.njit(cache=True)
def proof_scratch(width, height, cell):
    """The grids a proof on a ``width`` x ``height`` arena works in: reuse them across the
    proofs of one arena (allocating them cost as much as the search)."""
    shape = (int(height // cell), int(width // cell))
    free = np.zeros(shape, dtype=np.bool_)
    return free, np.zeros(shape, dtype=np.bool_), np.empty(shape[0] * shape[1], dtype=np.int64)


@kernel
def proof(
    free,
    seen,
    stack,
    boxes,
    n_boxes,
    width,
    height,
    radius,
    start_x,
    start_y,
    goal_x,
    goal_y,
    goal_radius,
    cell,
):
    """:func:`path_exists` in the scratch grids of :func:`proof_scratch`."""
    _mark_free(free, boxes, n_boxes, width, height, radius, cell)
    return _reachable(free, seen, stack, cell, start_x, start_y, goal_x, goal_y, goal_radius) > 0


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
