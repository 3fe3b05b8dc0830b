"""The exact optimum: the shortest collision-free path of the disc into the goal disc.

The robot's centre must stay outside every rectangle grown by the robot radius (a rounded
rectangle) and at least the radius inside the walls. Shortest paths among convex obstacles are
polylines that bend only at obstacle vertices and leave each vertex along a line tangent to its
obstacle, so the search runs on a *tangent visibility graph*: nodes are the start and the
obstacles' vertices, edges are the obstacles' sides and the free segments tangent to the
obstacles at both ends (shapely tests them against every obstacle), and Dijkstra (scipy) finds
the shortest path to the goal disc, whose last leg heads straight for the goal point.

Each rounded corner is replaced by a polygon twice: a *circumscribed* one (tangent to the arc,
so it contains the true obstacle) gives a feasible path and an upper bound, an *inscribed* one
(vertices on the arc, contained in the obstacle) gives a lower bound. With 8 segments per
quarter circle the two bounds are within about 0.02 % of each other on hard maps; the reported
``optimal_length`` is the upper bound, the length of a path the robot can really take. A map is
proven infeasible when even the smaller, inscribed obstacles leave the goal unreachable.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from navbench.planners.base import PlanResult
from navbench.scenarios import Scenario
from navbench.validation import check_count

#: Segments per quarter circle of a rounded corner.
SEGMENTS_PER_CORNER = 8


@dataclass(frozen=True)
class ShortestPath:
    """The exact solver's answer for one scenario."""

    feasible: bool
    """Whether any collision-free path into the goal disc exists."""
    length: float
    """Length of the shortest path found around the circumscribed corners (upper bound); inf
    when infeasible."""
    lower_bound: float
    """Length around the inscribed corners: no path of the disc is shorter."""
    path: tuple[tuple[float, float], ...]
    """Waypoints of the upper-bound path, ending on the goal disc's boundary."""
    nodes: int
    """Number of graph nodes (start plus obstacle vertices in free space)."""


def rounded_box_polygons(
    boxes: np.ndarray, radius: float, segments: int, circumscribed: bool
) -> np.ndarray:
    """``(K, V, 2)`` convex polygons (counter-clockwise in x-right, y-up terms) that bound each
    box grown by ``radius`` with rounded corners, from outside or from inside."""
    step = (math.pi / 2) / segments
    if circumscribed:
        angles = (np.arange(segments) + 0.5) * step
        reach = radius / math.cos(step / 2)
    else:
        angles = np.arange(segments + 1) * step
        reach = radius
    quads = []
    for q in range(4):
        theta = q * math.pi / 2 + angles
        quads.append(np.column_stack([np.cos(theta), np.sin(theta)]) * reach)
    # Corner centres for the quadrants [0, pi/2], [pi/2, pi], [pi, 3pi/2], [3pi/2, 2pi].
    x0, y0, x1, y1 = (boxes[:, i, None] for i in range(4))
    centres = [(x1, y1), (x0, y1), (x0, y0), (x1, y0)]
    parts = [
        np.stack([cx + quad[None, :, 0], cy + quad[None, :, 1]], axis=-1)
        for (cx, cy), quad in zip(centres, quads)
    ]
    return np.concatenate(parts, axis=1)


def shortest_path(scenario: Scenario, segments: int = SEGMENTS_PER_CORNER) -> ShortestPath:
    """Solve ``scenario`` exactly (to the tolerance of ``segments`` per rounded corner)."""
    check_count("segments", segments)
    upper, path, nodes = _solve(scenario, segments, circumscribed=True)
    lower, _, _ = _solve(scenario, segments, circumscribed=False)
    if math.isinf(lower):
        return ShortestPath(False, math.inf, math.inf, (), nodes)
    return ShortestPath(True, upper, lower, path, nodes)


def _solve(
    scenario: Scenario, segments: int, circumscribed: bool
) -> tuple[float, tuple[tuple[float, float], ...], int]:
    r = scenario.robot_radius
    width, height = scenario.arena
    start = np.array(scenario.start, dtype=np.float64)
    goal = np.array(scenario.goal, dtype=np.float64)
    if np.linalg.norm(start - goal) <= scenario.goal_radius:
        return 0.0, (scenario.start,), 1
    boxes = scenario.boxes
    polygons = rounded_box_polygons(boxes, r, segments, circumscribed)
    k, v = polygons.shape[:2]
    # Interiors shrunk by a hair, so that touching a boundary (sliding along a side, leaving a
    # vertex tangentially) is allowed and only entering an obstacle is not.
    centres = polygons.mean(axis=1, keepdims=True)
    shrunk = shapely.polygons(centres + (polygons - centres) * (1 - 1e-9))
    tree = shapely.STRtree(shrunk)

    points = polygons.reshape(-1, 2)
    owner = np.repeat(np.arange(k), v)
    index = np.arange(k * v).reshape(k, v)
    prev = np.roll(index, 1, axis=1).reshape(-1)
    nxt = np.roll(index, -1, axis=1).reshape(-1)
    inside_arena = (
        (points[:, 0] >= r)
        & (points[:, 0] <= width - r)
        & (points[:, 1] >= r)
        & (points[:, 1] <= height - r)
    )
    covered = np.zeros(points.shape[0], dtype=bool)
    hits = tree.query(shapely.points(points), predicate="intersects")
    covered[hits[0][owner[hits[0]] != hits[1]]] = True
    keep = inside_arena & ~covered

    # Node 0 is the start; nodes 1.. are the obstacle vertices kept.
    vertex_ids = np.flatnonzero(keep)
    coords = np.vstack([start, points[vertex_ids]])
    n = coords.shape[0]
    tangent_ok = np.ones((n, n), dtype=bool)
    if vertex_ids.size:
        nb_prev = points[prev[vertex_ids]]
        nb_next = points[nxt[vertex_ids]]
        here = coords[1:]
        # For each vertex i and every other node j: are both neighbours of i on one side of
        # the line i -> j?
        direction = coords[None, :, :] - here[:, None, :]
        side_prev = _cross(direction, (nb_prev - here)[:, None, :])
        side_next = _cross(direction, (nb_next - here)[:, None, :])
        supporting = side_prev * side_next >= -1e-9
        tangent_ok[1:, :] &= supporting
        tangent_ok[:, 1:] &= supporting.T
    iu, ju = np.triu_indices(n, k=1)
    candidates = tangent_ok[iu, ju]
    iu, ju = iu[candidates], ju[candidates]
    segments_free = _free_segments(tree, coords[iu], coords[ju])
    iu, ju = iu[segments_free], ju[segments_free]
    lengths = np.hypot(*(coords[iu] - coords[ju]).T)
    graph = coo_matrix(
        (np.concatenate([lengths, lengths]), (np.concatenate([iu, ju]), np.concatenate([ju, iu]))),
        shape=(n, n),
    ).tocsr()
    distance, predecessor = dijkstra(graph, indices=0, return_predecessors=True)

    return _into_goal_disc(scenario, tree, coords, distance, predecessor)


def _into_goal_disc(
    scenario: Scenario,
    tree: shapely.STRtree,
    coords: np.ndarray,
    distance: np.ndarray,
    predecessor: np.ndarray,
) -> tuple[float, tuple[tuple[float, float], ...], int]:
    """The last leg: from a graph node straight to the nearest point of the goal disc; the
    shortest total over the nodes, its waypoints and the number of nodes."""
    goal = np.array(scenario.goal, dtype=np.float64)
    n = coords.shape[0]
    offset = coords - goal
    to_goal = np.hypot(offset[:, 0], offset[:, 1])
    within = to_goal <= scenario.goal_radius
    entry = goal + offset * (scenario.goal_radius / np.maximum(to_goal, 1e-12))[:, None]
    entry[within] = coords[within]
    reachable = np.isfinite(distance)
    last_leg_free = np.zeros(n, dtype=bool)
    candidates = np.flatnonzero(reachable & ~within)
    last_leg_free[candidates] = _free_segments(tree, coords[candidates], entry[candidates])
    last_leg_free |= within & reachable
    total = np.where(
        last_leg_free, distance + np.maximum(to_goal - scenario.goal_radius, 0), np.inf
    )
    best = int(np.argmin(total))
    if not np.isfinite(total[best]):
        return math.inf, (), n
    chain = [best]
    while chain[-1] != 0:
        chain.append(int(predecessor[chain[-1]]))
    waypoints = [tuple(map(float, coords[i])) for i in reversed(chain)]
    if not within[best]:
        waypoints.append(tuple(map(float, entry[best])))
    return float(total[best]), tuple(waypoints), n


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _free_segments(tree: shapely.STRtree, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Which segments ``a[i] -> b[i]`` stay out of every (shrunk) obstacle interior."""
    free = np.ones(a.shape[0], dtype=bool)
    if a.shape[0] == 0:
        return free
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    hits = tree.query(lines, predicate="intersects")
    free[hits[0]] = False
    return free


class OptimalPlanner:
    """The exact solver as a planner (``optimal``): its plan is the shortest path itself.

    ``nodes_expanded`` counts the nodes of the visibility graph (the start and the obstacle
    vertices in free space); ``collision_checks`` is not defined for it and left empty.
    """

    name = "optimal"

    def __init__(self, segments: int = SEGMENTS_PER_CORNER) -> None:
        check_count("segments", segments)
        self.segments = segments

    def options(self) -> dict[str, Any]:
        return {"segments": self.segments}

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        started = time.perf_counter()
        solution = shortest_path(scenario, self.segments)
        elapsed = time.perf_counter() - started
        if not solution.feasible:
            return PlanResult(
                "infeasible",
                nodes_expanded=solution.nodes,
                planning_time_s=elapsed,
                reason="no collision-free path into the goal disc exists",
            )
        return PlanResult(
            "planned",
            path=solution.path,
            planned_length=solution.length,
            nodes_expanded=solution.nodes,
            planning_time_s=elapsed,
            details={"lower_bound": solution.lower_bound},
        )
