"""D* Lite (Koenig and Likhachev, 2002) on an 8-connected grid that changes as it is sensed.

The search runs backwards, from the goal to the robot, keeping for every cell ``g`` (the cost
to the goal found so far) and ``rhs`` (a one-step lookahead of it). When cells turn out to be
blocked, only the cells whose outgoing moves changed are updated, and the next query repairs
the previous search instead of starting again: that, and the key modifier ``km`` that lets the
robot move without re-sorting the queue, is what incremental replanning buys over A* from
scratch (:mod:`navbench.replanners.sensed`). Moves cost 1 and sqrt(2) (to six decimals: see
:data:`UNIT`); a move into a blocked
cell, or a diagonal past a blocked cell, is not allowed, exactly as in
:func:`navbench.planners.astar.grid_astar`, so both find paths of equal cost on one grid.

This is the optimised version of the paper's Figure 4, with a tie-break of our own (see
:func:`_key`). The priority queue is :mod:`navbench.search.heap`'s, one entry a cell: a key is
changed or a cell taken out in place (the paper's ``U.Update`` and ``U.Remove``). The moves,
the corner rule and the octile distance are :mod:`navbench.search.grid`'s, A*'s too.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.compiled import kernel
from navbench.search.grid import MOVE_COLS, MOVE_ROWS, corners_free, octile
from navbench.search.heap import less, remove, set_key

#: Costs are whole numbers of micro-cells (a side 10^6, a diagonal round(10^6 sqrt 2)), so
#: every sum is exact in floating point and two keys that are equal compare equal: the order
#: in which costs were added never decides when the search stops.
UNIT = 1_000_000.0
DIAG = float(round(UNIT * math.sqrt(2.0)))
#: The order in which the path's extraction tries the moves: see :func:`_extract`.
_DIAGONALS_FIRST = np.array([4, 5, 6, 7, 0, 1, 2, 3], dtype=np.int64)


@numba.njit(cache=True, inline="always")
def _h(a, b, cols):
    return _h_rc(a // cols, a % cols, b // cols, b % cols)


@numba.njit(cache=True, inline="always")
def _h_rc(ar, ac, br, bc):
    """The octile distance between two cells, in micro-cells."""
    return octile(ar - br, ac - bc, UNIT, DIAG)


@kernel
def _cost(free, ur, uc, vr, vc):
    """Cost in micro-cells of the move from cell (ur, uc) to its neighbour (vr, vc), ``inf``
    if the move is not allowed (cells by row and column: the searches' inner loops know them,
    and integer division is what a move would otherwise cost most)."""
    if not free[vr, vc]:
        return np.inf
    if ur != vr and uc != vc:
        if not corners_free(free, ur, uc, vr, vc):
            return np.inf
        return DIAG
    return UNIT


#: Below every tie-break of an overconsistent cell (which is at least 0): see :func:`_key`.
UNDER = -(2.0**50)


@numba.njit(cache=True, inline="always")
def _key(g, rhs, h, km):
    """A cell's key: ``min(g, rhs) + h + km`` first, as in the paper, then a tie-break of our
    own. Among cells of equal first key, an underconsistent cell (``g < rhs``: its ``g`` is
    stale and too low) comes first, by its ``g`` as in the paper, and an overconsistent cell
    (``g > rhs``) comes by its distance to the robot, ``h + km``, the nearest first.

    Why: the paper's tie-break, by the smaller ``min(g, rhs)``, makes the search expand every
    cell of equal first key before it may stop, and on an open grid that is the whole band of
    equally short paths (279 cells where one path's worth would do). Taking the overconsistent
    cells nearest the robot first runs one path straight to it, and the robot's own key (``h``
    is 0 there) then comes before the rest of the band, so the search stops. It stays exact:
    an overconsistent cell left behind offers no path shorter than the one found (its first
    key bounds every path through it from below), and an underconsistent cell that could have
    lowered the robot's cost wrongly has a first key at most the robot's, and is taken first.
    All terms are whole micro-cells below 2^50, so the keys are exact."""
    if g < rhs:
        return g + h + km, g + UNDER
    return rhs + h + km, h + km


class DStarLite:
    """The search state of D* Lite toward one goal cell on a grid of ``free`` cells.

    :meth:`sense` is the entry point of a robot that senses as it goes: it takes in each
    step's changed cells and repairs only when they can change the shortest path (one of them
    opened, or one that the plan's moves need closed); the rest wait, in the search's own
    buffer, for the next repair. The test is one small compiled call, and a repair a second.
    """

    def __init__(self, free: np.ndarray, start: int, goal: int) -> None:
        self.free = free
        self.rows, self.cols = free.shape
        n = self.rows * self.cols
        self.g = np.full(n, np.inf)
        self.rhs = np.full(n, np.inf)
        # The queue (navbench.search.heap): one entry a cell, indexed by where.
        self.keys = np.empty(n)
        self.ties = np.empty(n)
        self.cells = np.empty(n, dtype=np.int64)
        self.where = np.full(n, -1, dtype=np.int64)
        # size, start, last start, goal, changes waiting, path length
        self.state = np.array([0, start, start, goal, 0, 0], dtype=np.int64)
        self.km = np.zeros(1)
        self._seen = np.zeros(n, dtype=np.bool_)  # scratch of the repair, kept all False
        #: The last repair's path (row/column cells, ``state[5]`` of them) and the cells its
        #: moves need free (its own, and the two a diagonal passes between).
        self.path_cells = np.empty((n, 2), dtype=np.int64)
        self.plan = np.zeros(n, dtype=np.bool_)
        self._waiting = np.empty(n, dtype=np.int64)  # changed cells not yet taken in
        self._is_waiting = np.zeros(n, dtype=np.bool_)
        self.rhs[goal] = 0.0
        h = _h(start, goal, self.cols)
        k1, k2 = _key(self.g[goal], self.rhs[goal], h, 0.0)
        set_key(self.keys, self.ties, self.cells, self.where, self.state, goal, k1, k2)

    def sense(
        self, start: int, changed: np.ndarray, force: bool = False
    ) -> tuple[float, int, np.ndarray] | None:
        """Take in the ``changed`` cells, and if they can change the shortest path (or if
        ``force``), move to ``start`` and repair: the cost in cell sides, the cells expanded
        and the path's row/column cells. ``None`` when the plan in hand stands.

        The test is a compiled call of its own, apart from the repair's, as most steps end
        there and a call's cost grows with its arguments."""
        matters = _take(self.free, changed, self.plan, self._waiting, self._is_waiting, self.state)
        if not (matters or force):
            return None
        cost, expanded, length = _repair(
            self.free,
            start,
            self.g,
            self.rhs,
            self.keys,
            self.ties,
            self.cells,
            self.where,
            self.state,
            self.km,
            self._seen,
            self.path_cells,
            self.plan,
            self._waiting,
            self._is_waiting,
        )
        return cost / UNIT, int(expanded), self.path_cells[:length].copy()

    def repair(self, start: int, changed: np.ndarray) -> tuple[float, int, np.ndarray]:
        """Move to ``start``, take in the ``changed`` cells and replan: the cost in cell sides,
        the cells expanded and the path's row/column cells."""
        repaired = self.sense(start, changed, force=True)
        assert repaired is not None  # a forced repair always runs
        return repaired

    def replan(self) -> tuple[float, int]:
        """Search (or repair the search) from where the robot is; the cost in cell sides and
        the number of cells expanded."""
        cost, expanded, _ = self.repair(int(self.state[1]), np.zeros(0, dtype=np.int64))
        return cost, expanded

    def path(self) -> np.ndarray:
        """The ``(n, 2)`` row/column cells of the last repair's shortest path."""
        return self.path_cells[: self.state[5]].copy()


@kernel
def _update_vertex(cell, r, c, sr, sc, g, rhs, keys, ties, cells, where, state, km):
    """Queue the cell at ``(r, c)`` with its key if it is inconsistent (the robot at
    ``(sr, sc)``), or take it out of the queue if it is consistent."""
    if g[cell] != rhs[cell]:
        k1, k2 = _key(g[cell], rhs[cell], _h_rc(sr, sc, r, c), km)
        i = where[cell]
        if i < 0 or keys[i] != k1 or ties[i] != k2:
            set_key(keys, ties, cells, where, state, cell, k1, k2)
    else:
        remove(keys, ties, cells, where, state, cell)


@kernel
def _best_successor(free, r, c, g, cols, rows):
    """min over the moves out of the cell at ``(r, c)`` of their cost plus the neighbour's g."""
    best = np.inf
    for m in range(8):
        nr, nc = r + MOVE_ROWS[m], c + MOVE_COLS[m]
        if 0 <= nr < rows and 0 <= nc < cols:
            best = min(best, _cost(free, r, c, nr, nc) + g[nr * cols + nc])
    return best


@kernel
def _update_cells(free, changed, g, rhs, keys, ties, cells, where, state, km, cols, seen):
    rows = free.shape[0]
    goal = state[3]
    sr, sc = state[1] // cols, state[1] % cols
    # The moves that changed leave a changed cell or one of its neighbours (a diagonal past a
    # cell joins two of them): each such cell is repaired once, however many changes touch it.
    # ``seen`` is all False on entry and left so (only the cells touched are reset).
    # When no cell has opened since the last repair (only a changed cell that is free now can
    # have), every move costs at least what it did, so a cell with no way to the goal (rhs inf)
    # still has none, and is skipped: most cells the rays reveal lie off the search.
    opened = False
    for v in changed:
        if free[v // cols, v % cols]:
            opened = True
            break
    touched = 0
    for v in changed:
        r, c = v // cols, v % cols
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                nr, nc = r + dr, c + dc
                if 0 <= nr < rows and 0 <= nc < cols:
                    u = nr * cols + nc
                    if seen[u]:
                        continue
                    seen[u] = True
                    touched += 1
                    if u == goal or (not opened and rhs[u] == np.inf):
                        continue
                    best = _best_successor(free, nr, nc, g, cols, rows)
                    if best != rhs[u]:  # else nothing of it changed (see the search)
                        rhs[u] = best
                        _update_vertex(
                            u, nr, nc, sr, sc, g, rhs, keys, ties, cells, where, state, km[0]
                        )
    if touched:
        for v in changed:
            r, c = v // cols, v % cols
            for nr in range(max(r - 1, 0), min(r + 2, rows)):
                for nc in range(max(c - 1, 0), min(c + 2, cols)):
                    seen[nr * cols + nc] = False


@kernel
def _compute_shortest_path(free, g, rhs, keys, ties, cells, where, state, km, cols):
    rows = free.shape[0]
    start, goal = state[1], state[3]
    # Keys are computed from rows and columns: integer division is what they would otherwise
    # cost most.
    sr, sc = start // cols, start % cols
    offset = km[0]
    expanded = 0
    while state[0] > 0:
        k1, k2, u = keys[0], ties[0], cells[0]
        # The robot's key (h is 0 there); while it is underconsistent the search goes on.
        if not (less(k1, k2, min(g[start], rhs[start]) + offset, offset) or rhs[start] > g[start]):
            break
        r, c = u // cols, u % cols
        new1, new2 = _key(g[u], rhs[u], _h_rc(sr, sc, r, c), offset)
        if less(k1, k2, new1, new2):
            set_key(keys, ties, cells, where, state, u, new1, new2)  # queued before the robot moved
            continue
        expanded += 1
        if g[u] > rhs[u]:
            g[u] = rhs[u]
            remove(keys, ties, cells, where, state, u)
            for m in range(8):
                nr, nc = r + MOVE_ROWS[m], c + MOVE_COLS[m]
                if 0 <= nr < rows and 0 <= nc < cols:
                    s = nr * cols + nc
                    through = _cost(free, nr, nc, r, c) + g[u]
                    # A neighbour whose rhs this does not lower is left as it is: its queued
                    # key, if any, is still a lower bound of its key (the paper would refresh
                    # it, at the cost of a sift, for nothing).
                    if s != goal and through < rhs[s]:
                        rhs[s] = through
                        _update_vertex(
                            s, nr, nc, sr, sc, g, rhs, keys, ties, cells, where, state, offset
                        )
        else:
            g_old = g[u]
            g[u] = np.inf
            for m in range(9):
                if m == 8:
                    nr, nc = r, c
                else:
                    nr, nc = r + MOVE_ROWS[m], c + MOVE_COLS[m]
                    if not (0 <= nr < rows and 0 <= nc < cols):
                        continue
                s = nr * cols + nc
                cost = 0.0 if s == u else _cost(free, nr, nc, r, c)
                if s != goal and (s == u or rhs[s] == cost + g_old):
                    rhs[s] = _best_successor(free, nr, nc, g, cols, rows)
                elif s != u:
                    continue  # its rhs did not rest on u: nothing of it changed
                _update_vertex(s, nr, nc, sr, sc, g, rhs, keys, ties, cells, where, state, offset)
    return expanded


@kernel
def _take(free, changed, plan, waiting, is_waiting, state):
    """Keep the ``changed`` cells for the next repair (each once); whether one of them can
    change the shortest path: it opened (a way may have got cheaper) or the plan needs it."""
    cols = free.shape[1]
    matters = False
    for cell in changed:
        if free[cell // cols, cell % cols] or plan[cell]:
            matters = True
        if not is_waiting[cell]:
            is_waiting[cell] = True
            waiting[state[4]] = cell
            state[4] += 1
    return matters


@kernel
def _repair(
    free, start, g, rhs, keys, ties, cells, where, state, km, seen, path, plan, waiting, is_waiting
):
    """Move to ``start``, take in the waiting changes and repair; the cost, the cells
    expanded and the path's length."""
    cols = free.shape[1]
    count = state[4]
    km[0] += _h(state[2], start, cols)
    state[1] = start
    state[2] = start
    _update_cells(free, waiting[:count], g, rhs, keys, ties, cells, where, state, km, cols, seen)
    for k in range(count):
        is_waiting[waiting[k]] = False
    state[4] = 0
    expanded = _compute_shortest_path(free, g, rhs, keys, ties, cells, where, state, km, cols)
    _mark(plan, path, state[5], cols, False)
    cost = rhs[start]
    state[5] = _extract(free, g, start, state[3], cols, path) if np.isfinite(cost) else 0
    _mark(plan, path, state[5], cols, True)
    return cost, expanded, state[5]


@kernel
def _mark(plan, path, length, cols, value):
    """Set the cells the moves of the first ``length`` cells of ``path`` need free to
    ``value``: each cell, and for a diagonal the two cells it passes between."""
    for k in range(length):
        plan[path[k, 0] * cols + path[k, 1]] = value
        if k + 1 < length:
            plan[path[k, 0] * cols + path[k + 1, 1]] = value
            plan[path[k + 1, 0] * cols + path[k, 1]] = value


@kernel
def _extract(free, g, start, goal, cols, out):
    """Write the shortest path's row/column cells from ``start`` into ``out``; their number
    (0 if there is none). The buffer is the search's own: a repair allocates nothing.

    Of equally short moves out of a cell, a diagonal is taken before a straight one (where the
    search has costed both): the path turns toward the goal first, as A*'s do (its tie-break
    runs toward the goal). Which of the equal paths the tracker drives matters: the order of
    the moves changes how often the robot collides (docs/experiments/2026-12-17-replanners.md).
    """
    rows = free.shape[0]
    r, c = start // cols, start % cols
    out[0, 0], out[0, 1] = r, c
    length = 1
    goal_r, goal_c = goal // cols, goal % cols
    while (r != goal_r or c != goal_c) and length < rows * cols:
        best_r, best_c, best_cost = -1, -1, np.inf
        for m in _DIAGONALS_FIRST:
            nr, nc = r + MOVE_ROWS[m], c + MOVE_COLS[m]
            if 0 <= nr < rows and 0 <= nc < cols:
                cost = _cost(free, r, c, nr, nc) + g[nr * cols + nc]
                if cost < best_cost:
                    best_r, best_c, best_cost = nr, nc, cost
        if best_r < 0 or not np.isfinite(best_cost):
            return 0
        r, c = best_r, best_c
        out[length, 0], out[length, 1] = r, c
        length += 1
    return length
