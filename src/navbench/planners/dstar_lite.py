"""D* Lite (Koenig and Likhachev, 2002) on an 8-connected grid that changes as it is sensed.

The search runs backwards, from the goal to the robot, keeping for every cell ``g`` (the cost
to the goal found so far) and ``rhs`` (a one-step lookahead of it). When cells turn out to be
blocked, only the cells whose outgoing moves changed are updated, and the next query repairs
the previous search instead of starting again: that, and the key modifier ``km`` that lets the
robot move without re-sorting the queue, is what incremental replanning buys over A* from
scratch (:mod:`navbench.planners.sensed`). Moves cost 1 and sqrt(2) (to six decimals: see
:data:`UNIT`); a move into a blocked
cell, or a diagonal past a blocked cell, is not allowed, exactly as in
:func:`navbench.planners.astar.grid_astar`, so both find paths of equal cost on one grid.

This is the optimised version of the paper's Figure 4. The priority queue is a binary heap with
lazy deletion: a cell's current key is kept beside it, and stale entries are skipped.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.compiled import kernel

#: Costs are whole numbers of micro-cells (a side 10^6, a diagonal round(10^6 sqrt 2)), so
#: every sum is exact in floating point and two keys that are equal compare equal: the order
#: in which costs were added never decides when the search stops.
UNIT = 1_000_000.0
DIAG = float(round(UNIT * math.sqrt(2.0)))
_DR = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_DC = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)


@numba.njit(cache=True, inline="always")
def _h(a, b, cols):
    return _h_rc(a // cols, a % cols, b // cols, b % cols)


@numba.njit(cache=True, inline="always")
def _h_rc(ar, ac, br, bc):
    """The octile distance between two cells, in micro-cells."""
    dr = abs(ar - br)
    dc = abs(ac - bc)
    return (DIAG - UNIT) * min(dr, dc) + UNIT * max(dr, dc)


@kernel
def move_cost(free, u, v, cols):
    """Cost in micro-cells of the move from cell ``u`` to its neighbour ``v`` (``inf`` if the
    move is not allowed)."""
    return _cost(free, u // cols, u % cols, v // cols, v % cols)


@kernel
def _cost(free, ur, uc, vr, vc):
    """:func:`move_cost` between cells given by row and column (the searches' inner loops
    know them, and integer division is what a move would otherwise cost most)."""
    if not free[vr, vc]:
        return np.inf
    if ur != vr and uc != vc:
        if not free[ur, vc] or not free[vr, uc]:
            return np.inf
        return DIAG
    return UNIT


@numba.njit(cache=True, inline="always")
def _less(a1, a2, b1, b2):
    return a1 < b1 or (a1 == b1 and a2 < b2)


@kernel
def _push(heap_k1, heap_k2, heap_cell, size, k1, k2, cell):
    i = size
    heap_k1[i], heap_k2[i], heap_cell[i] = k1, k2, cell
    while i > 0:
        parent = (i - 1) // 2
        if _less(heap_k1[i], heap_k2[i], heap_k1[parent], heap_k2[parent]):
            heap_k1[i], heap_k1[parent] = heap_k1[parent], heap_k1[i]
            heap_k2[i], heap_k2[parent] = heap_k2[parent], heap_k2[i]
            heap_cell[i], heap_cell[parent] = heap_cell[parent], heap_cell[i]
            i = parent
        else:
            break
    return size + 1


@kernel
def _pop(heap_k1, heap_k2, heap_cell, size):
    size -= 1
    heap_k1[0], heap_k2[0], heap_cell[0] = heap_k1[size], heap_k2[size], heap_cell[size]
    i = 0
    while True:
        left, right, best = 2 * i + 1, 2 * i + 2, i
        if left < size and _less(heap_k1[left], heap_k2[left], heap_k1[best], heap_k2[best]):
            best = left
        if right < size and _less(heap_k1[right], heap_k2[right], heap_k1[best], heap_k2[best]):
            best = right
        if best == i:
            return size
        heap_k1[i], heap_k1[best] = heap_k1[best], heap_k1[i]
        heap_k2[i], heap_k2[best] = heap_k2[best], heap_k2[i]
        heap_cell[i], heap_cell[best] = heap_cell[best], heap_cell[i]
        i = best


class DStarLite:
    """The search state of D* Lite toward one goal cell on a grid of ``free`` cells."""

    def __init__(self, free: np.ndarray, start: int, goal: int) -> None:
        self.free = free
        self.rows, self.cols = free.shape
        n = self.rows * self.cols
        self.g = np.full(n, np.inf)
        self.rhs = np.full(n, np.inf)
        self.key1 = np.full(n, np.inf)  # the key a cell is queued with (inf: not queued)
        self.key2 = np.full(n, np.inf)
        capacity = 16 * n + 16
        self.heap_k1 = np.empty(capacity)
        self.heap_k2 = np.empty(capacity)
        self.heap_cell = np.empty(capacity, dtype=np.int64)
        self.state = np.array([0, start, start, goal], dtype=np.int64)  # size, start, last, goal
        self.km = np.zeros(1)
        self._seen = np.zeros(n, dtype=np.bool_)  # scratch of the repair, kept all False
        self.rhs[goal] = 0.0
        self._queue(goal)

    def _queue(self, cell: int) -> None:
        k2 = min(self.g[cell], self.rhs[cell])
        k1 = k2 + _h(self.state[1], cell, self.cols) + self.km[0]
        self.key1[cell], self.key2[cell] = k1, k2
        self.state[0] = _push(
            self.heap_k1, self.heap_k2, self.heap_cell, self.state[0], k1, k2, cell
        )

    def repair(self, start: int, changed: np.ndarray) -> tuple[float, int, np.ndarray]:
        """Move to ``start``, take in the ``changed`` cells and replan, in one compiled call:
        the cost in cell sides, the cells expanded and the path's row/column cells."""
        cost, expanded, path = _repair(
            self.free,
            changed,
            start,
            self.g,
            self.rhs,
            self.key1,
            self.key2,
            self.heap_k1,
            self.heap_k2,
            self.heap_cell,
            self.state,
            self.km,
            self.cols,
            self._seen,
        )
        return cost / UNIT, int(expanded), path

    def replan(self) -> tuple[float, int]:
        """Search (or repair the search) from where the robot is; the cost in cell sides and
        the number of cells expanded."""
        cost, expanded, _ = self.repair(int(self.state[1]), np.zeros(0, dtype=np.int64))
        return cost, expanded

    def path(self) -> np.ndarray:
        """The ``(n, 2)`` row/column cells of the shortest path from the start to the goal."""
        return _extract(self.free, self.g, self.state[1], self.state[3], self.cols)


@kernel
def _update_vertex(cell, r, c, sr, sc, g, rhs, key1, key2, hk1, hk2, hc, state, km):
    """Queue the cell at ``(r, c)`` with its key if it is inconsistent (the robot at
    ``(sr, sc)``), or take it out of the queue if it is consistent."""
    if g[cell] != rhs[cell]:
        k2 = min(g[cell], rhs[cell])
        k1 = k2 + _h_rc(sr, sc, r, c) + km
        if key1[cell] != k1 or key2[cell] != k2:
            key1[cell], key2[cell] = k1, k2
            state[0] = _push(hk1, hk2, hc, state[0], k1, k2, cell)
    else:
        key1[cell] = np.inf  # out of the queue: its heap entries are stale
        key2[cell] = np.inf


@kernel
def _best_successor(free, r, c, g, cols, rows):
    """min over the moves out of the cell at ``(r, c)`` of their cost plus the neighbour's g."""
    best = np.inf
    for m in range(8):
        nr, nc = r + _DR[m], c + _DC[m]
        if 0 <= nr < rows and 0 <= nc < cols:
            best = min(best, _cost(free, r, c, nr, nc) + g[nr * cols + nc])
    return best


@kernel
def _update_cells(free, changed, g, rhs, key1, key2, hk1, hk2, hc, state, km, cols, seen):
    rows = free.shape[0]
    goal = state[3]
    sr, sc = state[1] // cols, state[1] % cols
    # The moves that changed leave a changed cell or one of its neighbours (a diagonal past a
    # cell joins two of them): each such cell is repaired once, however many changes touch it.
    # ``seen`` is all False on entry and left so (only the cells touched are reset).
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
                    if u != goal:
                        rhs[u] = _best_successor(free, nr, nc, g, cols, rows)
                    _update_vertex(
                        u, nr, nc, sr, sc, g, rhs, key1, key2, hk1, hk2, hc, state, km[0]
                    )
    if touched:
        for v in changed:
            r, c = v // cols, v % cols
            for nr in range(max(r - 1, 0), min(r + 2, rows)):
                for nc in range(max(c - 1, 0), min(c + 2, cols)):
                    seen[nr * cols + nc] = False


@kernel
def _compute_shortest_path(free, g, rhs, key1, key2, hk1, hk2, hc, state, km, cols):
    rows = free.shape[0]
    start, goal = state[1], state[3]
    # Keys are computed from rows and columns: integer division is what they would otherwise
    # cost most.
    sr, sc = start // cols, start % cols
    offset = km[0]
    expanded = 0
    while state[0] > 0:
        k1, k2, u = hk1[0], hk2[0], hc[0]
        if key1[u] != k1 or key2[u] != k2:
            state[0] = _pop(hk1, hk2, hc, state[0])  # a stale entry
            continue
        s2 = min(g[start], rhs[start])
        if not (_less(k1, k2, s2 + offset, s2) or rhs[start] > g[start]):
            break
        r, c = u // cols, u % cols
        new2 = min(g[u], rhs[u])
        new1 = new2 + _h_rc(sr, sc, r, c) + offset
        if _less(k1, k2, new1, new2):
            key1[u], key2[u] = new1, new2
            state[0] = _pop(hk1, hk2, hc, state[0])
            state[0] = _push(hk1, hk2, hc, state[0], new1, new2, u)
            continue
        state[0] = _pop(hk1, hk2, hc, state[0])
        key1[u] = np.inf
        key2[u] = np.inf
        expanded += 1
        if g[u] > rhs[u]:
            g[u] = rhs[u]
            for m in range(8):
                nr, nc = r + _DR[m], c + _DC[m]
                if 0 <= nr < rows and 0 <= nc < cols:
                    s = nr * cols + nc
                    if s != goal:
                        rhs[s] = min(rhs[s], _cost(free, nr, nc, r, c) + g[u])
                    _update_vertex(
                        s, nr, nc, sr, sc, g, rhs, key1, key2, hk1, hk2, hc, state, offset
                    )
        else:
            g_old = g[u]
            g[u] = np.inf
            for m in range(9):
                if m == 8:
                    nr, nc = r, c
                else:
                    nr, nc = r + _DR[m], c + _DC[m]
                    if not (0 <= nr < rows and 0 <= nc < cols):
                        continue
                s = nr * cols + nc
                cost = 0.0 if s == u else _cost(free, nr, nc, r, c)
                if s != goal and (s == u or rhs[s] == cost + g_old):
                    rhs[s] = _best_successor(free, nr, nc, g, cols, rows)
                _update_vertex(s, nr, nc, sr, sc, g, rhs, key1, key2, hk1, hk2, hc, state, offset)
    return expanded


@numba.njit(cache=True)
def _repair(free, changed, start, g, rhs, key1, key2, hk1, hk2, hc, state, km, cols, seen):
    km[0] += _h(state[2], start, cols)
    state[1] = start
    state[2] = start
    _update_cells(free, changed, g, rhs, key1, key2, hk1, hk2, hc, state, km, cols, seen)
    expanded = _compute_shortest_path(free, g, rhs, key1, key2, hk1, hk2, hc, state, km, cols)
    cost = rhs[start]
    if not np.isfinite(cost):
        return cost, expanded, np.zeros((0, 2), dtype=np.int64)
    return cost, expanded, _extract(free, g, start, state[3], cols)


@numba.njit(cache=True)
def _extract(free, g, start, goal, cols):
    rows = free.shape[0]
    out = np.empty((rows * cols, 2), dtype=np.int64)
    r, c = start // cols, start % cols
    out[0, 0], out[0, 1] = r, c
    length = 1
    goal_r, goal_c = goal // cols, goal % cols
    while (r != goal_r or c != goal_c) and length < rows * cols:
        best_r, best_c, best_cost = -1, -1, np.inf
        for m in range(8):
            nr, nc = r + _DR[m], c + _DC[m]
            if 0 <= nr < rows and 0 <= nc < cols:
                cost = _cost(free, r, c, nr, nc) + g[nr * cols + nc]
                if cost < best_cost:
                    best_r, best_c, best_cost = nr, nc, cost
        if best_r < 0 or not np.isfinite(best_cost):
            return out[:0]
        r, c = best_r, best_c
        out[length, 0], out[length, 1] = r, c
        length += 1
    return out[:length].copy()
