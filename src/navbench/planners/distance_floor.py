"""A floor under the distance the robot's centre must still travel to the goal disc, around the
rectangles: the lattice search's heuristic (:mod:`navbench.planners.lattice_search`).

The straight-line distance knows nothing of obstacles, so on a map whose rectangles stand
between start and goal the search fills every state that looks closer than it is. The floor
here is a shortest path around the rectangles, made smaller at every step where a doubt could
make it too large, so that it stays a lower bound:

- **The robot is a point among smaller boxes.** The centre of a disc of radius ``r`` can never
  be within ``r`` of a rectangle. That forbidden shape (a rectangle with rounded corners)
  contains a cross of two boxes, the rectangle grown by ``r`` across and the rectangle grown
  by ``r`` up and down, and a point that avoids the rounded shape avoids the cross. Walls are
  left out, and so is any box that reaches into the goal disc: fewer obstacles only shorten
  the way.
- **It is exact at cell centres, for boxes shrunk by the cells' half-diagonal ``d``.** The
  floor is kept on cells of :data:`FLOOR_CELL` px. From any point ``p`` of a cell, a way to the
  goal that avoids the crosses, with the segment from the cell's centre to ``p`` put before it,
  avoids the crosses shrunk by ``d`` (every point of that segment is within ``d`` of ``p``, which
  is outside them). So the shortest way from the centre among the shrunk boxes, less ``d``, is
  at most the way from ``p``. Among boxes, a shortest way bends only at box corners that lie
  outside the other boxes, so it is a shortest path in the graph of those corners and the goal,
  joined where they see each other (a visibility graph).
- **Doubtful sight counts as sight.** Whether a segment meets a box is asked of the box
  shrunk by a further :data:`SIGHT_MARGIN` px, so that a segment that only touches a corner or
  runs along a side, as the ways between corners do, is never taken as blocked by rounding.

The floor of a cell is that distance less ``d`` (and the margin) and less the radius of the
goal disc (a way may end anywhere in it, and the disc holds no box), and never below zero. It
is computed the first time the search asks for it: a search that stays near its start needs
few cells.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.geometry import point_box_distance, ray_box_entry

#: Cell side of the floor (px): a finer cell costs more cells, a coarser one a weaker floor
#: (its half-diagonal is taken off every value) that stays flat over more of a step. At 4, 1
#: and 0.5 px the main job's searches took about as long as at 2; at 8 px, flat over more than
#: a 6 px step, 30 of them took 16x as long as with the straight line alone.
FLOOR_CELL = 2.0
#: How much further the boxes are shrunk for the test of sight (px): see the module's text.
SIGHT_MARGIN = 1e-6
#: The lattice search takes the floor by default on maps of at most this many rectangles. A
#: cell's floor costs time in proportion to the corners (about 5 us a cell for 8 rectangles,
#: 40 for 64), and on generated maps of 32 small rectangles the searches took longer with it
#: than without (2.9 s against 2.4 s for 8 maps; 1.1 s against 1.7 s with 16 rectangles).
MAX_RECTANGLES = 24
#: How much the crosses are shrunk, and so what a cell's floor is less than the way from its
#: centre: the cells' half-diagonal, and the margin (see the module's text).
SHRINK = FLOOR_CELL * math.sqrt(0.5) + SIGHT_MARGIN
#: Marks a cell whose floor is not computed yet.
UNKNOWN = -1.0


@numba.njit(cache=True, inline="always")
def _sees(ax, ay, bx, by, sight):
    """Whether the segment from ``(ax, ay)`` to ``(bx, by)`` misses every box of ``sight``.
    With the direction ``b - a``, a box's entry along the ray is a fraction of the segment."""
    for b in range(sight.shape[0]):
        x0, y0, x1, y1 = sight[b, 0], sight[b, 1], sight[b, 2], sight[b, 3]
        if ray_box_entry(ax, ay, bx - ax, by - ay, x0, y0, x1, y1) <= 1.0:
            return False
    return True


@numba.njit(cache=True)
def _prepare(boxes, radius, goal_x, goal_y, goal_inside, shrink):
    """The boxes (crosses shrunk by ``shrink``) tested for sight, and the graph's corners with
    their shortest distances to the goal: ``(sight, corners, distance)``."""
    n = boxes.shape[0]
    crosses = np.empty((2 * n, 4))
    m = 0
    for b in range(n):
        x0, y0, x1, y1 = boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]
        for across in (True, False):
            gx = radius if across else 0.0
            gy = 0.0 if across else radius
            c0, c1 = x0 - gx + shrink, x1 + gx - shrink
            r0, r1 = y0 - gy + shrink, y1 + gy - shrink
            if not (c0 < c1 and r0 < r1):
                continue
            # A box that reaches into the goal disc is dropped: a way ends anywhere in it.
            if point_box_distance(goal_x, goal_y, c0, r0, c1, r1) <= goal_inside:
                continue
            crosses[m, 0], crosses[m, 1], crosses[m, 2], crosses[m, 3] = c0, r0, c1, r1
            m += 1
    crosses = crosses[:m]
    sight = crosses.copy()
    sight[:, 0] += SIGHT_MARGIN
    sight[:, 1] += SIGHT_MARGIN
    sight[:, 2] -= SIGHT_MARGIN
    sight[:, 3] -= SIGHT_MARGIN
    # The corners outside every other box (a shortest way never bends elsewhere); the goal is
    # node 0.
    corners = np.empty((4 * m + 1, 2))
    corners[0, 0], corners[0, 1] = goal_x, goal_y
    k = 1
    for b in range(m):
        for cx in (crosses[b, 0], crosses[b, 2]):
            for cy in (crosses[b, 1], crosses[b, 3]):
                inside = False
                for o in range(m):
                    if (
                        o != b
                        and crosses[o, 0] < cx < crosses[o, 2]
                        and crosses[o, 1] < cy < crosses[o, 3]
                    ):
                        inside = True
                        break
                if not inside:
                    corners[k, 0], corners[k, 1] = cx, cy
                    k += 1
    corners = corners[:k]
    # Dijkstra from the goal over the corners that see each other (a dense graph of a few
    # dozen nodes: the quadratic form is the fast one).
    distance = np.full(k, np.inf)
    distance[0] = 0.0
    done = np.zeros(k, dtype=np.bool_)
    for _ in range(k):
        u = -1
        for v in range(k):
            if not done[v] and (u < 0 or distance[v] < distance[u]):
                u = v
        if u < 0 or distance[u] == np.inf:
            break
        done[u] = True
        for v in range(k):
            if done[v]:
                continue
            through = distance[u] + math.hypot(
                corners[v, 0] - corners[u, 0], corners[v, 1] - corners[u, 1]
            )
            if through < distance[v] and _sees(
                corners[u, 0], corners[u, 1], corners[v, 0], corners[v, 1], sight
            ):
                distance[v] = through
    return sight, corners, distance


@numba.njit(cache=True)
def cell_floor(x, y, floor, graph, goal_inside):
    """The floor at ``(x, y)`` (px): its cell's, computed into ``floor`` on the first call."""
    rows, cols = floor.shape
    r = min(max(int(y / FLOOR_CELL), 0), rows - 1)
    c = min(max(int(x / FLOOR_CELL), 0), cols - 1)
    value = floor[r, c]
    if value != UNKNOWN:
        return value
    sight, corners, distance = graph
    cx = (c + 0.5) * FLOOR_CELL
    cy = (r + 0.5) * FLOOR_CELL
    # The shortest way from the centre: straight to the goal, or to a corner it sees and on.
    # Corners are tried by the length of the way through them, so the first one seen is it.
    k = corners.shape[0]
    through = np.empty(k)
    for v in range(k):
        through[v] = distance[v] + math.hypot(corners[v, 0] - cx, corners[v, 1] - cy)
    best = 0.0  # no way found (the centre is inside a box): no floor
    for v in np.argsort(through):
        if through[v] == np.inf:
            break
        if _sees(cx, cy, corners[v, 0], corners[v, 1], sight):
            best = through[v]
            break
    value = max(best - SHRINK - goal_inside, 0.0)
    floor[r, c] = value
    return value


def distance_floor(
    boxes: np.ndarray,
    radius: float,
    goal: tuple[float, float],
    goal_inside: float,
    arena: tuple[float, float],
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The floor's cells, none computed yet, and the graph they are computed from, for
    :func:`cell_floor`: the centre of the disc of ``radius`` px among ``boxes`` ``(n, 4)``
    needs at least ``cell_floor(x, y, ...)`` px more to reach the disc of ``goal_inside`` px
    around ``goal``."""
    graph = _prepare(
        np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4),
        float(radius),
        float(goal[0]),
        float(goal[1]),
        float(goal_inside),
        SHRINK,
    )
    rows = int(arena[1] / FLOOR_CELL) + 1
    cols = int(arena[0] / FLOOR_CELL) + 1
    return np.full((rows, cols), UNKNOWN), graph
