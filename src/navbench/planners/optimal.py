"""The exact optimum: the shortest collision-free path of the disc into the goal disc.

The robot's centre must stay outside every rectangle grown by the robot radius (a rounded
rectangle) and at least the radius inside the walls. Shortest paths among convex obstacles are
polylines that bend only at obstacle vertices and leave each vertex along a line tangent to its
obstacle, so the search runs on a *tangent visibility graph*: nodes are the start and the
obstacles' vertices, edges are the obstacles' sides and the free segments tangent to the
obstacles at both ends, and the shortest path to the goal disc, whose last leg heads straight
for the goal point, is found by A* in :mod:`navbench.search.visibility` (compiled; it tests
an edge only when it would use it, so a street map of 2,000 rectangles takes tens of
milliseconds a query rather than minutes).

Each rounded corner is replaced by a polygon twice: a *circumscribed* one (tangent to the arc,
so it contains the true obstacle) gives a feasible path and an upper bound, an *inscribed* one
(vertices on the arc, contained in the obstacle) gives a lower bound. With 8 segments per
quarter circle the two bounds are within about 0.02 % of each other on hard maps; the reported
``optimal_length`` is the upper bound, the length of a path the robot can really take. A map is
proven infeasible when even the smaller, inscribed obstacles leave the goal unreachable.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from navbench.methods import PlannerMethod
from navbench.plans import PlanResult
from navbench.scenarios import Scenario
from navbench.search.visibility import VisibilityGraph, graph_for, search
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
    # The lower bound first: when even the inscribed corners leave the goal unreachable, the
    # map is proven infeasible and the (as exhaustive) upper search is not needed.
    lower, _, _ = _solve(scenario, segments, circumscribed=False)
    if math.isinf(lower):
        nodes = _graph(scenario, segments, circumscribed=True).vertices.shape[0] + 1
        return ShortestPath(False, math.inf, math.inf, (), nodes)
    upper, path, nodes = _solve(scenario, segments, circumscribed=True)
    return ShortestPath(True, upper, lower, path, nodes)


def has_slack(scenario: Scenario, clearance: float) -> bool:
    """Whether a disc ``clearance`` px wider a side than the robot could solve ``scenario``
    too: the converters' test that a real map's passage is not the robot's width to a hair
    (``--clearance``). The scenario keeps its own robot and optimum."""
    if clearance <= 0:
        return True
    try:
        wider = dataclasses.replace(scenario, robot_radius=scenario.robot_radius + clearance)
    except ValueError:  # the wider disc does not fit at the start
        return False
    return shortest_path(wider).feasible


def proven_length(scenario: Scenario, clearance: float = 0.0) -> float | None:
    """The exact optimum's length when ``scenario`` is proven solvable by a path the robot can
    take (the upper bound is finite: not only between the two bounds' corners) and, with
    ``clearance``, by a disc that much wider a side too; else None. The converters keep a
    problem on this proof."""
    length = shortest_path(scenario).length
    if not math.isfinite(length) or not has_slack(scenario, clearance):
        return None
    return length


def _solve(
    scenario: Scenario, segments: int, circumscribed: bool
) -> tuple[float, tuple[tuple[float, float], ...], int]:
    if math.dist(scenario.start, scenario.goal) <= scenario.goal_radius:
        return 0.0, (scenario.start,), 1
    graph = _graph(scenario, segments, circumscribed)
    answer = search(graph, scenario.start, scenario.goal, scenario.goal_radius)
    return answer.length, answer.waypoints, answer.nodes


def _graph(scenario: Scenario, segments: int, circumscribed: bool) -> VisibilityGraph:
    polygons = rounded_box_polygons(scenario.boxes, scenario.robot_radius, segments, circumscribed)
    return graph_for(polygons, scenario.arena, scenario.robot_radius, scenario.goal_radius)


@dataclass(frozen=True)
class OptimalSettings:
    """``optimal``'s settings (``--option optimal.FIELD=VALUE``)."""

    segments: int = SEGMENTS_PER_CORNER
    """Polygon segments per quarter circle of a rounded corner."""

    def __post_init__(self) -> None:
        check_count("optimal.segments", self.segments)


class OptimalPlanner(PlannerMethod):
    """The exact solver as a planner (``optimal``): its plan is the shortest path itself.

    ``nodes_expanded`` counts the nodes of the visibility graph (the start and the obstacle
    vertices in free space); ``collision_checks`` is not defined for it and left empty.
    """

    name = "optimal"
    settings_type = OptimalSettings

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
        if not math.isfinite(solution.length):
            return PlanResult(
                "no_path",
                nodes_expanded=solution.nodes,
                planning_time_s=elapsed,
                reason="a path exists only through gaps narrower than the corners' polygons "
                f"resolve ({self.segments} segments a quarter circle)",
            )
        return PlanResult(
            "planned",
            path=solution.path,
            planned_length=solution.length,
            nodes_expanded=solution.nodes,
            planning_time_s=elapsed,
            details={"lower_bound": solution.lower_bound},
        )
