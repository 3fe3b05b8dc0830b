"""The exact solver's compiled A* over the tangent visibility graph: the same answers as the
shapely/Dijkstra solver it replaced, and a segment test that agrees with shapely's."""

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import box_scenario
from navbench.converters.movingai import suite_from_movingai
from navbench.planners.optimal import SEGMENTS_PER_CORNER, rounded_box_polygons, shortest_path
from navbench.scenarios import generate_suite
from navbench.search.visibility import SHRINK, _blocked, build_graph
from optimal_reference import reference_bounds

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"


def _same_as_reference(scenario):
    solution = shortest_path(scenario)
    upper, lower, nodes = reference_bounds(scenario)
    assert solution.feasible == math.isfinite(lower), scenario.id
    assert solution.nodes == nodes, scenario.id
    if solution.feasible:
        assert solution.length == pytest.approx(upper, rel=1e-12, abs=1e-9), scenario.id
        assert solution.lower_bound == pytest.approx(lower, rel=1e-12, abs=1e-9), scenario.id
        # The path is one the robot can take: its length is the reported one.
        legs = zip(solution.path, solution.path[1:])
        assert sum(math.dist(a, b) for a, b in legs) == pytest.approx(solution.length)
    return solution


def test_the_compiled_search_gives_the_reference_solvers_lengths_and_nodes():
    for scenario in generate_suite("hard", 25, 4100):
        _same_as_reference(scenario)
    room, _ = suite_from_movingai(
        DATA / "room-32-32-4.map", DATA / "room-32-32-4-even-10.scen", cell=24, count=12
    )
    for scenario in room:
        _same_as_reference(scenario)


def test_infeasible_maps_agree_and_a_start_in_the_goal_disc_is_a_zero_path():
    walled = box_scenario([(380, 0, 20, 576)])
    solution = _same_as_reference(walled)
    assert not solution.feasible and solution.length == math.inf
    # A gap narrower than the robot: infeasible too.
    gap = box_scenario([(380, 0, 20, 280), (380, 300, 20, 276)])
    assert not _same_as_reference(gap).feasible
    at_goal = box_scenario(start=(690.0, 288.0))
    assert shortest_path(at_goal).length == 0.0


def _hard_map_graph():
    scenario = next(iter(generate_suite("hard", 1, 77)))
    polygons = rounded_box_polygons(scenario.boxes, 12.0, SEGMENTS_PER_CORNER, True)
    return scenario, polygons, build_graph(polygons, scenario.arena, 12.0, 18.0)


SCENARIO, POLYGONS, GRAPH = _hard_map_graph()
_centres = POLYGONS.mean(axis=1, keepdims=True)
SHAPES = shapely.STRtree(shapely.polygons(_centres + (POLYGONS - _centres) * (1 - SHRINK)))


@settings(max_examples=300, deadline=None)
@given(
    st.floats(0, 768),
    st.floats(0, 576),
    st.floats(0, 768),
    st.floats(0, 576),
)
def test_the_segment_test_agrees_with_shapely(ax, ay, bx, by):
    line = shapely.linestrings([[ax, ay], [bx, by]]) if (ax, ay) != (bx, by) else None
    expected = (
        bool(SHAPES.query(line, predicate="intersects").size)
        if line is not None
        else (bool(SHAPES.query(shapely.points(ax, ay), predicate="intersects").size))
    )
    stamps = np.zeros(POLYGONS.shape[0], dtype=np.int64)
    got = _blocked(
        ax, ay, bx, by, GRAPH.normals, GRAPH.offsets, GRAPH.bounds, GRAPH.grid,
        GRAPH.cell_start, GRAPH.cell_items, stamps, 1,
    )  # fmt: skip
    assert got == expected
