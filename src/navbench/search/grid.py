"""The 8-connected grid the grid searches move on (A*, A* replanning and D* Lite): its moves,
the rule for a diagonal, and the octile distance.

Move ``m`` goes from cell ``(r, c)`` to ``(r + MOVE_ROWS[m], c + MOVE_COLS[m])``: the four
sides first, then from :data:`FIRST_DIAGONAL` on the four diagonals. A move into a blocked
cell is not allowed, and neither is a diagonal past one (:func:`corners_free`) unless a search
allows corner cutting, so every search finds paths of the same cost on one grid.
"""

from __future__ import annotations

import numba
import numpy as np

MOVE_ROWS = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
MOVE_COLS = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
#: Moves from this one on are diagonals.
FIRST_DIAGONAL = 4


@numba.njit(cache=True, inline="always")
def corners_free(free, r, c, nr, nc):
    """Whether the diagonal from ``(r, c)`` to ``(nr, nc)`` passes no blocked cell: both cells
    it cuts between are free."""
    return free[r, nc] and free[nr, c]


@numba.njit(cache=True, inline="always")
def octile(dr, dc, side, diagonal):
    """The octile distance of ``dr`` rows and ``dc`` columns with moves of cost ``side`` and
    ``diagonal``: the length of the shortest way on an open grid."""
    dr = abs(dr)
    dc = abs(dc)
    return (diagonal - side) * min(dr, dc) + side * max(dr, dc)
