"""The obstacles of ORCA (:mod:`navbench.env.world.orca`) as RVO2 keeps them: polygons' vertices
in single precision, each the start of an edge, and the obstacle tree that RVO2 builds over the
edges, which splits an edge that crosses a splitting edge's line. A split point is a convex
vertex of its own, and the tree's order is the order in which an agent meets edges at equal
distances, so both are built here as RVO2 builds them, to agree with ``pyrvo``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numba
import numpy as np

if TYPE_CHECKING:
    from navbench.scenarios import Scenario

#: RVO2's tolerance of its geometric tests (``RVO_EPSILON``).
EPSILON = 1e-5
_EPS = np.float32(EPSILON)
#: ORCA's settings for the crowd (CrowdNav's): neighbours within 10 m, at most 10, a 5 s
#: horizon for agents and obstacles alike.
ORCA_NEIGHBOUR_DIST = 10.0
ORCA_MAX_NEIGHBOURS = 10
ORCA_TIME_HORIZON = 5.0
ORCA_TIME_HORIZON_OBST = 5.0


class Obstacles(NamedTuple):
    """The obstacle vertices as the ORCA kernel takes them, splits included (they come last):
    each vertex starts the edge to its ``following`` one."""

    point: np.ndarray
    """``(V, 2)`` float32, metres."""
    following: np.ndarray
    """``(V,)``: the vertex that ends its edge."""
    previous: np.ndarray
    """``(V,)``: the vertex whose edge ends at it."""
    direction: np.ndarray
    """``(V, 2)`` float32: its edge's unit direction."""
    convex: np.ndarray
    """``(V,)`` bool."""
    tree: np.ndarray
    """``(nodes, 3)``: RVO2's obstacle tree, each node's vertex and its left and right
    subtrees (-1: none); node 0 is the root."""


def obstacle_polygons(scenario: Scenario, scale: float) -> list[list[tuple[float, float]]]:
    """The rectangles as counter-clockwise polygons in metres (ORCA's)."""
    return [
        [(x0 * scale, y0 * scale), (x1 * scale, y0 * scale), (x1 * scale, y1 * scale),
         (x0 * scale, y1 * scale)]
        for x0, y0, x1, y1 in scenario.boxes.tolist()
    ]  # fmt: skip


def rvo2_vertices(polygons: Sequence[Sequence[tuple[float, float]]]) -> Obstacles:
    """The obstacle vertices of counter-clockwise ``polygons`` (metres) once RVO2's obstacle
    tree is built over their edges (RVO2's ``addObstacle`` and ``buildObstacleTreeRecursive``):
    each node takes the edge that splits the rest most evenly, and an edge that crosses its
    line is split there."""
    corners = [np.asarray(p, dtype=np.float32).reshape(-1, 2) for p in polygons]
    corners = [c for c in corners if len(c) >= 2]
    count = sum(len(c) for c in corners)
    capacity = 8 * count + 16
    while True:
        point = np.zeros((capacity, 2), np.float32)
        following = np.zeros(capacity, np.int64)
        previous = np.zeros(capacity, np.int64)
        direction = np.zeros((capacity, 2), np.float32)
        convex = np.zeros(capacity, np.bool_)
        first = 0
        for polygon in corners:
            _add_polygon(polygon, first, point, following, previous, direction, convex)
            first += len(polygon)
        used = np.array([count, 0])
        tree = np.full((max(capacity, 1), 3), -1, np.int64)
        edges = np.arange(count, dtype=np.int64)
        if _build(edges, point, following, previous, direction, convex, used, tree) != -2:
            break
        capacity *= 4  # more splits than room: again, with more
    size, nodes = used
    return Obstacles(
        point[:size].copy(),
        following[:size].copy(),
        previous[:size].copy(),
        direction[:size].copy(),
        convex[:size].copy(),
        tree[:nodes].copy(),
    )


def _add_polygon(corners, first, point, following, previous, direction, convex) -> None:
    """A polygon's vertices from index ``first``, as RVO2 adds them: a vertex is convex when
    its polygon turns left there (a two-point obstacle's both are)."""
    count = len(corners)
    for k in range(count):
        corner, before, after = corners[k], corners[k - 1], corners[(k + 1) % count]
        point[first + k] = corner
        following[first + k] = first + (k + 1) % count
        previous[first + k] = first + (k - 1) % count
        edge = after - corner
        # RVO2 normalises as it divides a vector: times the inverse of the length.
        length = np.sqrt(edge[0] * edge[0] + edge[1] * edge[1])
        direction[first + k] = edge * (np.float32(1.0) / length)
        turn = _left_of(before[0], before[1], corner[0], corner[1], after[0], after[1])
        convex[first + k] = count == 2 or turn >= 0


@numba.njit(cache=True)
def _left_of(ax, ay, bx, by, cx, cy):
    """How far left of the line from ``a`` to ``b`` the point ``c`` is (RVO2's ``leftOf``)."""
    return (ax - cx) * (by - ay) - (ay - cy) * (bx - ax)


@numba.njit(cache=True)
def _sides(point, following, edge, other):
    """How far left of ``edge``'s line ``other``'s two ends lie."""
    a, b = edge, following[edge]
    c, d = other, following[other]
    ax, ay, bx, by = point[a, 0], point[a, 1], point[b, 0], point[b, 1]
    return (
        _left_of(ax, ay, bx, by, point[c, 0], point[c, 1]),
        _left_of(ax, ay, bx, by, point[d, 0], point[d, 1]),
    )


@numba.njit(cache=True)
def _worse_or_equal(left, right, most, least):
    """Whether a split into ``left`` and ``right`` is no better than the best so far."""
    high, low = max(left, right), min(left, right)
    return high > most or (high == most and low >= least)


@numba.njit(cache=True)
def _splitter(edges, point, following):
    """The index in ``edges`` of the edge whose line splits the others most evenly (the
    larger side smallest, then the smaller), the first of equals."""
    m = len(edges)
    best, most, least = 0, m, m
    for i in range(m):
        left = right = 0
        for j in range(m):
            if j == i:
                continue
            first, second = _sides(point, following, edges[i], edges[j])
            if first >= -_EPS and second >= -_EPS:
                left += 1
            elif first <= _EPS and second <= _EPS:
                right += 1
            else:
                left += 1
                right += 1
            if _worse_or_equal(left, right, most, least):
                break  # the counts only grow: this edge cannot be the best
        if not _worse_or_equal(left, right, most, least):
            best, most, least = i, max(left, right), min(left, right)
    return best


@numba.njit(cache=True)
def _build(edges, point, following, previous, direction, convex, used, tree):
    """The node of RVO2's tree over ``edges``, its subtrees built first (-1 for no edges; -2
    when the arrays have no room for another split). ``used`` holds the vertices and nodes
    taken so far."""
    m = len(edges)
    if m == 0:
        return -1
    splitter = edges[_splitter(edges, point, following)]
    a, b = splitter, following[splitter]
    lefts = np.empty(m, np.int64)
    rights = np.empty(m, np.int64)
    n_left = n_right = 0
    for other in edges:
        if other == splitter:
            continue
        first, second = _sides(point, following, splitter, other)
        if first >= -_EPS and second >= -_EPS:
            lefts[n_left] = other
            n_left += 1
        elif first <= _EPS and second <= _EPS:
            rights[n_right] = other
            n_right += 1
        else:
            new = used[0]
            if new >= len(point):
                return -2
            used[0] += 1
            c, d = other, following[other]
            ux, uy = point[b, 0] - point[a, 0], point[b, 1] - point[a, 1]
            numerator = ux * (point[c, 1] - point[a, 1]) - uy * (point[c, 0] - point[a, 0])
            denominator = ux * (point[c, 1] - point[d, 1]) - uy * (point[c, 0] - point[d, 0])
            t = numerator / denominator
            point[new, 0] = point[c, 0] + t * (point[d, 0] - point[c, 0])
            point[new, 1] = point[c, 1] + t * (point[d, 1] - point[c, 1])
            following[new], previous[new] = d, c
            direction[new] = direction[c]
            convex[new] = True  # a split point is a vertex of its own, not a corner
            following[c], previous[d] = new, new
            if first > 0:
                lefts[n_left], rights[n_right] = c, new
            else:
                rights[n_right], lefts[n_left] = c, new
            n_left += 1
            n_right += 1
    node = used[1]
    used[1] += 1
    tree[node, 0] = splitter
    left = _build(lefts[:n_left], point, following, previous, direction, convex, used, tree)
    right = _build(rights[:n_right], point, following, previous, direction, convex, used, tree)
    if left == -2 or right == -2:
        return -2
    tree[node, 1], tree[node, 2] = left, right
    return node
