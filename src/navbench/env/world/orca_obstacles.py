"""The obstacles of ORCA (:mod:`navbench.env.world.orca`) as RVO2 keeps them: polygons' vertices
in single precision, each the start of an edge, and the obstacle tree that RVO2 builds over the
edges, which splits an edge that crosses a splitting edge's line. A split point is a convex
vertex of its own, and the tree's order is the order in which an agent meets edges at equal
distances, so both are built here as RVO2 builds them, to agree with ``pyrvo``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: RVO2's tolerance of its geometric tests (``RVO_EPSILON``).
EPSILON = 1e-5


class Vertices:
    """The obstacles as RVO2 keeps them: vertices in polygon order, each the start of the edge
    to its ``next`` (counter-clockwise polygons, metres), with the edge's unit ``direction``
    and whether the vertex is convex. Split points that the obstacle tree adds come last."""

    def __init__(self, polygons: Sequence[Sequence[tuple[float, float]]]) -> None:
        points: list[np.ndarray] = []
        self.next: list[int] = []
        self.previous: list[int] = []
        self.direction: list[np.ndarray] = []
        self.convex: list[bool] = []
        for polygon in polygons:
            first, count = len(points), len(polygon)
            if count < 2:
                continue
            # RVO2 stores single-precision coordinates: so are these, to split where it does.
            corners = [np.array(p, dtype=np.float32) for p in polygon]
            for k, corner in enumerate(corners):
                before, after = corners[k - 1], corners[(k + 1) % count]
                points.append(corner)
                self.next.append(first + (k + 1) % count)
                self.previous.append(first + (k - 1) % count)
                edge = after - corner
                # RVO2 normalises as it divides: times the inverse of the length.
                length = np.sqrt(edge[0] * edge[0] + edge[1] * edge[1])
                self.direction.append(edge * (np.float32(1.0) / length))
                self.convex.append(count == 2 or _left_of(before, corner, after) >= 0)
        self.point = points
        #: RVO2's obstacle tree: each node's vertex (its edge) and its left and right subtrees
        #: (-1: none); node 0 is the root.
        self.node_vertex: list[int] = []
        self.node_left: list[int] = []
        self.node_right: list[int] = []

    def add_split(self, start: int, at: np.ndarray) -> int:
        """A vertex at ``at`` on the edge from ``start``, which the edge now ends at."""
        new = len(self.point)
        end = self.next[start]
        self.point.append(at)
        self.next.append(end)
        self.previous.append(start)
        self.direction.append(self.direction[start])
        self.convex.append(True)
        self.next[start] = new
        self.previous[end] = new
        return new

    def arrays(self) -> tuple[np.ndarray, ...]:
        """``(point, next, previous, direction, convex, tree)`` as the kernel takes them, the
        tree ``(nodes, 3)``: each node's vertex, left and right."""
        count = len(self.point)
        point = np.array(self.point, dtype=np.float32).reshape(count, 2)
        direction = np.array(self.direction, dtype=np.float32).reshape(count, 2)
        tree = np.array([self.node_vertex, self.node_left, self.node_right], dtype=np.int64)
        return (
            point,
            np.array(self.next, dtype=np.int64),
            np.array(self.previous, dtype=np.int64),
            direction,
            np.array(self.convex, dtype=np.bool_),
            np.ascontiguousarray(tree.T.reshape(-1, 3)),
        )


def _cross(a: np.ndarray, b: np.ndarray) -> np.float32:
    return a[0] * b[1] - a[1] * b[0]


def _left_of(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.float32:
    """Positive when ``c`` is left of the line from ``a`` to ``b``."""
    return _cross(a - c, b - a)


def rvo2_vertices(polygons: Sequence[Sequence[tuple[float, float]]]) -> Vertices:
    """The obstacle vertices of ``polygons`` once RVO2's obstacle tree is built: each node
    takes the edge that splits the rest most evenly, and an edge that crosses its line is
    split there (RVO2's ``buildObstacleTreeRecursive``)."""
    vertices = Vertices(polygons)
    _split_tree(vertices, list(range(len(vertices.point))))
    return vertices


def _sides(vertices: Vertices, i: int, j: int) -> tuple[np.float32, np.float32]:
    """How far left of edge ``i``'s line edge ``j``'s two ends lie."""
    a, b = vertices.point[i], vertices.point[vertices.next[i]]
    return (
        _left_of(a, b, vertices.point[j]),
        _left_of(a, b, vertices.point[vertices.next[j]]),
    )


def _balance(left: int, right: int) -> tuple[int, int]:
    return max(left, right), min(left, right)


def _split_tree(vertices: Vertices, edges: list[int]) -> int:
    """The node of the tree of ``edges`` (-1 for none), its subtrees built first."""
    if not edges:
        return -1
    best, fewest = 0, (len(edges), len(edges))
    for i, edge in enumerate(edges):
        left = right = 0
        for j, other in enumerate(edges):
            if j == i:
                continue
            first, second = _sides(vertices, edge, other)
            if first >= -EPSILON and second >= -EPSILON:
                left += 1
            elif first <= EPSILON and second <= EPSILON:
                right += 1
            else:
                left, right = left + 1, right + 1
            if _balance(left, right) >= fewest:
                break
        if _balance(left, right) < fewest:
            best, fewest = i, _balance(left, right)
    splitter = edges[best]
    a, b = vertices.point[splitter], vertices.point[vertices.next[splitter]]
    lefts, rights = [], []
    for j, other in enumerate(edges):
        if j == best:
            continue
        first, second = _sides(vertices, splitter, other)
        if first >= -EPSILON and second >= -EPSILON:
            lefts.append(other)
        elif first <= EPSILON and second <= EPSILON:
            rights.append(other)
        else:
            start, end = vertices.point[other], vertices.point[vertices.next[other]]
            t = _cross(b - a, start - a) / _cross(b - a, start - end)
            new = vertices.add_split(other, start + t * (end - start))
            (lefts if first > 0 else rights).append(other)
            (rights if first > 0 else lefts).append(new)
    node = len(vertices.node_vertex)
    vertices.node_vertex.append(splitter)
    vertices.node_left.append(-1)
    vertices.node_right.append(-1)
    vertices.node_left[node] = _split_tree(vertices, lefts)
    vertices.node_right[node] = _split_tree(vertices, rights)
    return node
