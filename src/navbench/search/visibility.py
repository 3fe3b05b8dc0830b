"""The exact solver's search, compiled: A* over the tangent visibility graph, built lazily.

:mod:`navbench.planners.optimal` defines the graph: its nodes are the start and the vertices
of the polygons around the grown rectangles that lie in free space; an edge joins two nodes
when the line between them is tangent to the polygon at each end that is a vertex, and enters
no (shrunk) polygon. Building every edge costs a segment test for each of the n² pairs, which
is what made a street map of 2,000 rectangles take minutes a query. This module searches the
same graph with A* instead, guided by the straight-line distance to the goal disc (consistent,
so the first time the goal is taken off the queue its cost is the shortest), and tests an
edge only when A* would use it: from a node it expands, to a node it would reach more
cheaply. A segment is tested against the polygons of the grid cells it crosses, nearest
first, and stops at the first it enters.

What depends on the map alone (the polygons, which vertices are free, the grid over them) is
built once per map and kept (:func:`graph_for`); each query only searches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
import shapely

from navbench.compiled import kernel
from navbench.search.heap import pop, push

#: Interiors shrunk by this fraction toward their centre, so that touching a boundary (sliding
#: along a side, leaving a vertex tangentially) is allowed and only entering is not.
SHRINK = 1e-9


@dataclass(frozen=True)
class VisibilityGraph:
    """The map's part of the graph, in arrays for the compiled search."""

    vertices: np.ndarray
    """``(M, 2)`` the free polygon vertices, the graph's nodes 1..M."""
    before: np.ndarray
    """``(M, 2)`` each vertex's neighbour before it on its polygon."""
    after: np.ndarray
    """``(M, 2)`` and after it."""
    normals: np.ndarray
    """``(K, V, 2)`` each shrunk polygon's outward edge normals."""
    offsets: np.ndarray
    """``(K, V)``: a point x is inside edge v's half-plane when ``normals[k, v] . x <=
    offsets[k, v]``."""
    bounds: np.ndarray
    """``(K, 4)`` each shrunk polygon's ``x0, y0, x1, y1``."""
    grid: np.ndarray
    """``[x0, y0, cell, columns, rows]`` of the grid of polygon lists."""
    cell_start: np.ndarray
    """``(columns * rows + 1,)``: cell c lists ``cell_items[cell_start[c]:cell_start[c+1]]``."""
    cell_items: np.ndarray


def build_graph(
    polygons: np.ndarray, arena: tuple[float, float], radius: float, margin: float
) -> VisibilityGraph:
    """The graph's map part for ``polygons`` (``(K, V, 2)``, convex) in ``arena``; vertices
    closer than ``radius`` to a wall are not nodes. The grid covers the polygons and the
    arena grown by ``margin`` (where the goal disc may reach)."""
    k, v = polygons.shape[:2]
    width, height = arena
    centres = polygons.mean(axis=1, keepdims=True)
    shrunk = centres + (polygons - centres) * (1 - SHRINK)
    tree = shapely.STRtree(shapely.polygons(shrunk))
    points = polygons.reshape(-1, 2)
    owner = np.repeat(np.arange(k), v)
    index = np.arange(k * v).reshape(k, v)
    before = np.roll(index, 1, axis=1).reshape(-1)
    after = np.roll(index, -1, axis=1).reshape(-1)
    inside = (
        (points[:, 0] >= radius)
        & (points[:, 0] <= width - radius)
        & (points[:, 1] >= radius)
        & (points[:, 1] <= height - radius)
    )
    covered = np.zeros(points.shape[0], dtype=bool)
    if k:
        hits = tree.query(shapely.points(points), predicate="intersects")
        covered[hits[0][owner[hits[0]] != hits[1]]] = True
    kept = np.flatnonzero(inside & ~covered)
    normals, offsets = _half_planes(shrunk, centres)
    bounds = (
        np.column_stack(
            [
                shrunk[..., 0].min(1),
                shrunk[..., 1].min(1),
                shrunk[..., 0].max(1),
                shrunk[..., 1].max(1),
            ]
        )
        if k
        else np.zeros((0, 4))
    )
    grid, cell_start, cell_items = _grid(bounds, arena, radius, margin)
    return VisibilityGraph(
        np.ascontiguousarray(points[kept]),
        np.ascontiguousarray(points[before[kept]]),
        np.ascontiguousarray(points[after[kept]]),
        normals,
        offsets,
        bounds,
        grid,
        cell_start,
        cell_items,
    )


def _half_planes(shrunk: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    edge = np.roll(shrunk, -1, axis=1) - shrunk
    normals = np.stack([edge[..., 1], -edge[..., 0]], axis=-1)
    # Outward: away from the centre, whatever the polygon's orientation.
    flip = np.einsum("kvi,kvi->kv", normals, centres - shrunk) > 0
    normals[flip] *= -1
    offsets = np.einsum("kvi,kvi->kv", normals, shrunk)
    return np.ascontiguousarray(normals), np.ascontiguousarray(offsets)


def _grid(
    bounds: np.ndarray, arena: tuple[float, float], radius: float, margin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x0 = min(-margin, float(bounds[:, 0].min()) if len(bounds) else 0.0) - 1.0
    y0 = min(-margin, float(bounds[:, 1].min()) if len(bounds) else 0.0) - 1.0
    x1 = max(arena[0] + margin, float(bounds[:, 2].max()) if len(bounds) else 0.0) + 1.0
    y1 = max(arena[1] + margin, float(bounds[:, 3].max()) if len(bounds) else 0.0) + 1.0
    # Cells of about a grown rectangle's corner region: few polygons each, few cells a segment.
    cell = max(4.0 * radius, 8.0)
    columns = max(1, math.ceil((x1 - x0) / cell))
    rows = max(1, math.ceil((y1 - y0) / cell))
    eps = 1e-6
    c0 = np.floor((bounds[:, 0] - x0) / cell - eps).astype(np.int64).clip(0, columns - 1)
    c1 = np.floor((bounds[:, 2] - x0) / cell + eps).astype(np.int64).clip(0, columns - 1)
    r0 = np.floor((bounds[:, 1] - y0) / cell - eps).astype(np.int64).clip(0, rows - 1)
    r1 = np.floor((bounds[:, 3] - y0) / cell + eps).astype(np.int64).clip(0, rows - 1)
    cells, items = [], []
    for polygon in range(len(bounds)):
        cs, rs = np.meshgrid(
            np.arange(c0[polygon], c1[polygon] + 1), np.arange(r0[polygon], r1[polygon] + 1)
        )
        flat = (rs * columns + cs).ravel()
        cells.append(flat)
        items.append(np.full(flat.size, polygon))
    cell_ids = np.concatenate(cells) if cells else np.zeros(0, np.int64)
    item_ids = np.concatenate(items) if items else np.zeros(0, np.int64)
    order = np.argsort(cell_ids, kind="stable")
    counts = np.bincount(cell_ids, minlength=columns * rows)
    cell_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    grid = np.array([x0, y0, cell, columns, rows], dtype=np.float64)
    return grid, cell_start, item_ids[order].astype(np.int64)


@lru_cache(maxsize=8)
def _cached(key: tuple, polygons_bytes: bytes, shape: tuple[int, ...]) -> VisibilityGraph:
    arena, radius, margin = key
    polygons = np.frombuffer(polygons_bytes, dtype=np.float64).reshape(shape)
    return build_graph(polygons, arena, radius, margin)


def graph_for(
    polygons: np.ndarray, arena: tuple[float, float], radius: float, margin: float
) -> VisibilityGraph:
    """:func:`build_graph`, kept for the last few maps (a suite's scenarios share one)."""
    polygons = np.ascontiguousarray(polygons, dtype=np.float64)
    return _cached((tuple(arena), float(radius), float(margin)), polygons.tobytes(), polygons.shape)


@dataclass(frozen=True)
class Answer:
    """One search's result."""

    length: float
    """The shortest path's length into the goal disc; inf when the goal cannot be reached."""
    waypoints: tuple[tuple[float, float], ...]
    """From the start, ending on the disc's boundary (or at a node inside it); empty when
    unreachable."""
    nodes: int
    """The graph's nodes: the start and the free vertices."""


def search(
    graph: VisibilityGraph,
    start: tuple[float, float],
    goal: tuple[float, float],
    goal_radius: float,
) -> Answer:
    """The shortest path from ``start`` into the goal disc over ``graph``."""
    total, chain, entry_x, entry_y = _astar(
        graph.vertices,
        graph.before,
        graph.after,
        graph.normals,
        graph.offsets,
        graph.bounds,
        graph.grid,
        graph.cell_start,
        graph.cell_items,
        float(start[0]),
        float(start[1]),
        float(goal[0]),
        float(goal[1]),
        float(goal_radius),
    )
    nodes = graph.vertices.shape[0] + 1
    if not math.isfinite(total):
        return Answer(math.inf, (), nodes)
    waypoints = [
        (float(start[0]), float(start[1])) if i == 0 else tuple(map(float, graph.vertices[i - 1]))
        for i in chain[::-1]
    ]
    if not math.isnan(entry_x):
        waypoints.append((float(entry_x), float(entry_y)))
    return Answer(float(total), tuple(waypoints), nodes)  # type: ignore[arg-type]


@numba.njit(cache=True)
def _astar(
    vertices, before, after, normals, offsets, bounds, grid, cell_start, cell_items,
    sx, sy, gx, gy, goal_radius,
):  # fmt: skip
    n = vertices.shape[0] + 1
    xs = np.empty(n)
    ys = np.empty(n)
    xs[0], ys[0] = sx, sy
    xs[1:] = vertices[:, 0]
    ys[1:] = vertices[:, 1]
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    heuristic = np.empty(n)
    for i in range(n):
        heuristic[i] = max(math.hypot(xs[i] - gx, ys[i] - gy) - goal_radius, 0.0)
    stamps = np.zeros(bounds.shape[0], dtype=np.int64)
    capacity = 1024
    keys = np.empty(capacity)
    cells = np.empty(capacity, dtype=np.int64)
    size = push(keys, None, cells, None, 0, heuristic[0], 0.0, 0)
    g[0] = 0.0
    # ``tests`` numbers each segment test: a polygon met twice in one test is stamped with it.
    best, best_node, tests = np.inf, -1, 0
    while size > 0:
        if keys[0] >= best:
            break
        u, size = pop(keys, None, cells, None, size)
        if closed[u]:
            continue
        closed[u] = True
        # The last leg: straight into the goal disc, at its nearest point.
        dx, dy = xs[u] - gx, ys[u] - gy
        to_goal = math.hypot(dx, dy)
        if to_goal <= goal_radius:
            leg = 0.0
        else:
            scale = goal_radius / to_goal
            tests += 1
            leg = to_goal - goal_radius
            if _blocked(xs[u], ys[u], gx + dx * scale, gy + dy * scale, normals, offsets,
                        bounds, grid, cell_start, cell_items, stamps, tests):  # fmt: skip
                leg = np.inf
        if g[u] + leg < best:
            best, best_node = g[u] + leg, u
        for j in range(1, n):
            # The cheapest refusals first: a vertex's tangent lines leave it within its
            # polygon's exterior angle, so most nodes fail the first test.
            if closed[j]:
                continue
            if u != 0 and not _supporting(xs, ys, before, after, u, j):
                continue
            cost = g[u] + math.hypot(xs[j] - xs[u], ys[j] - ys[u])
            if cost >= g[j] or cost + heuristic[j] >= best:
                continue
            if not _supporting(xs, ys, before, after, j, u):
                continue
            tests += 1
            if _blocked(xs[u], ys[u], xs[j], ys[j], normals, offsets, bounds, grid,
                        cell_start, cell_items, stamps, tests):  # fmt: skip
                continue
            g[j] = cost
            parent[j] = u
            if size == capacity:
                capacity *= 2
                keys = _grown(keys, capacity)
                cells = _grown(cells, capacity)
            size = push(keys, None, cells, None, size, cost + heuristic[j], 0.0, j)
    if best_node < 0:
        return np.inf, np.zeros(0, dtype=np.int64), np.nan, np.nan
    length = 0
    node = best_node
    while node >= 0:
        length += 1
        node = parent[node]
    chain = np.empty(length, dtype=np.int64)
    node = best_node
    for i in range(length):
        chain[i] = node
        node = parent[node]
    dx, dy = xs[best_node] - gx, ys[best_node] - gy
    to_goal = math.hypot(dx, dy)
    if to_goal <= goal_radius:
        return best, chain, np.nan, np.nan
    scale = goal_radius / to_goal
    return best, chain, gx + dx * scale, gy + dy * scale


@numba.njit(cache=True)
def _grown(array, capacity):
    grown = np.empty(capacity, dtype=array.dtype)
    grown[: array.shape[0]] = array
    return grown


@kernel
def _supporting(xs, ys, before, after, i, j):
    """Whether the line from node ``i`` (a vertex) to node ``j`` leaves both of i's polygon
    neighbours on one side: tangent to i's polygon there."""
    dx, dy = xs[j] - xs[i], ys[j] - ys[i]
    bx, by = before[i - 1, 0] - xs[i], before[i - 1, 1] - ys[i]
    ax, ay = after[i - 1, 0] - xs[i], after[i - 1, 1] - ys[i]
    return (dx * by - dy * bx) * (dx * ay - dy * ax) >= -1e-9


@kernel
def _blocked(ax, ay, bx, by, normals, offsets, bounds, grid, cell_start, cell_items, stamps,
             stamp):  # fmt: skip
    """Whether the segment a -> b enters a shrunk polygon: the cells it crosses, from a."""
    x0, y0, cell = grid[0], grid[1], grid[2]
    columns, rows = int(grid[3]), int(grid[4])
    dx, dy = bx - ax, by - ay
    col = min(max(int(math.floor((ax - x0) / cell)), 0), columns - 1)
    row = min(max(int(math.floor((ay - y0) / cell)), 0), rows - 1)
    end_col = min(max(int(math.floor((bx - x0) / cell)), 0), columns - 1)
    end_row = min(max(int(math.floor((by - y0) / cell)), 0), rows - 1)
    step_col = 1 if dx > 0 else -1
    step_row = 1 if dy > 0 else -1
    if dx != 0:
        next_x = ((col + (1 if dx > 0 else 0)) * cell + x0 - ax) / dx
        delta_x = cell / abs(dx)
    else:
        next_x, delta_x = np.inf, np.inf
    if dy != 0:
        next_y = ((row + (1 if dy > 0 else 0)) * cell + y0 - ay) / dy
        delta_y = cell / abs(dy)
    else:
        next_y, delta_y = np.inf, np.inf
    for _ in range(columns + rows + 2):
        c = row * columns + col
        for item in range(cell_start[c], cell_start[c + 1]):
            k = cell_items[item]
            if stamps[k] == stamp:
                continue
            stamps[k] = stamp
            if _enters(ax, ay, dx, dy, k, normals, offsets, bounds):
                return True
        if col == end_col and row == end_row:
            return False
        if next_x < next_y:
            if next_x > 1.0:
                return False
            col += step_col
            next_x += delta_x
        else:
            if next_y > 1.0:
                return False
            row += step_row
            next_y += delta_y
        if col < 0 or col >= columns or row < 0 or row >= rows:
            return False
    return False


@kernel
def _enters(ax, ay, dx, dy, k, normals, offsets, bounds):
    """Whether the segment a + t d, t in [0, 1], meets polygon k (closed, convex)."""
    if max(ax, ax + dx) < bounds[k, 0] or min(ax, ax + dx) > bounds[k, 2]:
        return False
    if max(ay, ay + dy) < bounds[k, 1] or min(ay, ay + dy) > bounds[k, 3]:
        return False
    low, high = 0.0, 1.0
    for v in range(normals.shape[1]):
        nx, ny = normals[k, v, 0], normals[k, v, 1]
        along = nx * dx + ny * dy
        room = offsets[k, v] - (nx * ax + ny * ay)
        if along == 0.0:
            if room < 0.0:
                return False
        elif along > 0.0:
            high = min(high, room / along)
        else:
            low = max(low, room / along)
        if low > high:
            return False
    return True
