"""PRM* (Karaman and Frazzoli 2011): a roadmap whose connection radius shrinks as it grows.

OMPL's PRM answers queries on a second thread that calls back into Python, which deadlocks
under the GIL, and its growth until "a solution is found" depends on thread timing. So the
roadmap is grown here by OMPL on this thread for exactly the budget, and the query is answered
as PRM does: the start and the goal point are joined to their nearest roadmap vertices by valid
motions, and Dijkstra finds the shortest path through the roadmap into the goal disc.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from navbench.scenarios import Scenario


def solve_on_roadmap(
    setup: Any, ompl_planner: Any, ptc: Any, scenario: Scenario
) -> tuple[list[tuple[float, float]] | None, str]:
    """Grow ``ompl_planner``'s roadmap until ``ptc`` and find the shortest path through it from
    the start into the goal disc: the path's points (``None`` if none) and a status."""
    from ompl import base as ob

    ompl_planner.growRoadmapPtc(ptc)
    info = setup.getSpaceInformation()
    data = ob.PlannerData(info)
    ompl_planner.getPlannerData(data)
    n = int(data.numVertices())
    if n == 0:
        return None, "empty roadmap"
    states = [data.getVertex(i).getState() for i in range(n)]
    xy = np.array([(s[0], s[1]) for s in states], dtype=np.float64)
    edges = [(i, int(j)) for i in range(n) for j in data.getEdges(i)]
    # Join the start and the goal point to their nearest vertices, as PRM* connects a new
    # milestone: the k = e (1 + 1/d) log n nearest (d = 2), by valid straight motions.
    k = min(n, math.ceil(math.e * 1.5 * math.log(max(n, 2))))
    space = setup.getStateSpace()
    points = np.vstack([xy, scenario.start, scenario.goal])
    for index, (x, y) in ((n, scenario.start), (n + 1, scenario.goal)):
        state = space.allocState()
        state[0], state[1] = x, y
        if not info.isValid(state):
            continue
        nearest = np.argsort(np.hypot(*(xy - (x, y)).T), kind="stable")[:k]
        edges += [(index, int(j)) for j in nearest if info.checkMotion(state, states[j])]
    a, b = np.array(edges, dtype=np.int64).reshape(-1, 2).T
    lengths = np.hypot(*(points[a] - points[b]).T)
    graph = coo_matrix(
        (np.concatenate([lengths, lengths]), (np.concatenate([a, b]), np.concatenate([b, a]))),
        shape=(n + 2, n + 2),
    ).tocsr()
    distance, predecessor = dijkstra(graph, indices=n, return_predecessors=True)
    in_goal = np.hypot(*(points - np.array(scenario.goal)).T) <= scenario.goal_radius
    cost = np.where(in_goal & np.isfinite(distance), distance, np.inf)
    best = int(np.argmin(cost))
    if not np.isfinite(cost[best]):
        return None, "the roadmap does not reach the goal disc"
    chain = [best]
    while chain[-1] != n:
        chain.append(int(predecessor[chain[-1]]))
    return [tuple(map(float, points[i])) for i in reversed(chain)], "Exact solution"
