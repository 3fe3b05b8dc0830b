"""The floor under the way to the goal (the lattice search's heuristic), against the exact
solver: never above the shortest way, and close to it where the straight line is not."""

import dataclasses
import math

import numpy as np

from helpers import box_scenario
from navbench.env.config import EnvConfig
from navbench.geometry import SAFETY, point_box_distance
from navbench.planners import lattice
from navbench.planners.distance_floor import MAX_RECTANGLES, cell_floor, distance_floor
from navbench.planners.optimal import shortest_path
from navbench.scenarios import generate_suite


def floor_at(scenario, points):
    inside = scenario.goal_radius - SAFETY
    cells, graph = distance_floor(
        scenario.boxes.reshape(-1, 4), scenario.robot_radius, scenario.goal, inside, scenario.arena
    )
    return np.array([cell_floor(x, y, cells, graph, inside) for x, y in points])


def free_points(scenario, rng, count):
    """Centres the disc can stand on, drawn uniformly over the arena."""
    r = scenario.robot_radius
    width, height = scenario.arena
    boxes = scenario.boxes.reshape(-1, 4)
    points = []
    while len(points) < count:
        x, y = rng.uniform([r, r], [width - r, height - r])
        if min(point_box_distance(x, y, *box) for box in boxes) >= r + 0.5:
            points.append((float(x), float(y)))
    return points


def test_the_floor_is_never_above_the_exact_shortest_way_and_close_where_the_line_is_not():
    rng = np.random.default_rng(7)
    maps = list(generate_suite("hard", 6, 77)) + list(generate_suite("hard-random", 6, 77))
    floors, exact, straight = [], [], []
    for scenario in maps:
        points = free_points(scenario, rng, 15)
        for point, value in zip(points, floor_at(scenario, points)):
            way = shortest_path(dataclasses.replace(scenario, start=point))
            if not way.feasible or way.lower_bound == 0.0:
                continue
            floors.append(value)
            exact.append(way.lower_bound)
            line = math.dist(point, scenario.goal) - scenario.goal_radius
            straight.append(max(line, 0.0))
    floors, exact, straight = map(np.array, (floors, exact, straight))
    assert len(floors) > 150
    # A bound: no disc gets to the goal disc in less (the exact solver's own lower bound,
    # around inscribed corners; the floor's goal disc is SAFETY smaller).
    assert (floors <= exact + SAFETY).all()
    # And a useful one: where rectangles make the straight line 5 % short or more, the floor
    # recovers nearly all of the way.
    blocked = straight < 0.95 * exact
    assert blocked.sum() > 30
    assert (floors[blocked] / exact[blocked]).mean() > 0.97
    assert (floors[blocked] / exact[blocked]).mean() > (straight / exact)[blocked].mean() + 0.05


def test_behind_a_wall_the_floor_is_the_way_around_its_end():
    scenario = box_scenario(
        obstacles=[(300, 100, 20, 376)], start=(101.0, 289.0), goal=(501.0, 289.0)
    )
    (value,) = floor_at(scenario, [scenario.start])
    exact = shortest_path(scenario).lower_bound
    line = 400.0 - scenario.goal_radius
    assert line + 150 < value <= exact
    # Below it by the cell's half-diagonal and what the crossed boxes cut off the rounded
    # corners, a little over 1 %.
    assert value > 0.985 * exact


def test_the_floor_lets_the_lattice_search_expand_fewer_states_for_the_same_answer():
    config = EnvConfig()
    scenario = box_scenario(
        obstacles=[(300, 150, 20, 276)], start=(200.0, 288.0), goal=(420.0, 288.0)
    )
    plain = lattice.search(scenario, config, floor=False)
    floored = lattice.search(scenario, config)
    assert plain.found and floored.found
    assert len(floored.actions) == len(plain.actions)
    assert floored.expanded * 3 < plain.expanded


def test_on_a_map_of_many_rectangles_the_search_keeps_the_straight_line():
    # 25 small rectangles in a row below the way: more than the floor pays for.
    row = [(100.0 + 24 * i, 450.0, 12.0, 12.0) for i in range(MAX_RECTANGLES + 1)]
    scenario = box_scenario(obstacles=row, start=(200.0, 288.0), goal=(420.0, 288.0))
    default = lattice.search(scenario, EnvConfig())
    plain = lattice.search(scenario, EnvConfig(), floor=False)
    assert default.found and default.expanded == plain.expanded
