"""The geodesic progress option: the distance field against the exact solver, and the reward."""

import math
from pathlib import Path

import numba
import numpy as np
import pytest

from helpers import box_scenario
from navbench.env.config import EnvConfig, RewardWeights, resolve_config
from navbench.env.navigation import NavigationEnv
from navbench.env.world.geodesic import (
    _MOVES,
    distance_field,
    field_distance,
    free_cells,
    goal_field,
)
from navbench.errors import InputError
from navbench.planners.optimal import shortest_path
from navbench.scenarios import generate_suite
from navbench.search.heap import pop, push

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"

GEODESIC = EnvConfig(reward=RewardWeights(progress_distance="geodesic"))

# A cup open toward the start: the goal lies beyond its back wall.
CUP = [(200, 180, 200, 20), (200, 376, 200, 20), (400, 180, 20, 216)]


def field_of(scenario, cell=8.0):
    return goal_field(scenario, cell)


@pytest.mark.parametrize("cell", [4.0, 8.0])
def test_field_matches_the_exact_shortest_path_on_hard_maps(cell):
    for scenario in generate_suite("hard", 20, 500).scenarios:
        exact = shortest_path(scenario)
        # The exact length ends on the goal disc; the field measures to the goal point.
        estimate = field_distance(field_of(scenario, cell), cell, *scenario.start)
        estimate -= scenario.goal_radius
        assert exact.lower_bound - cell <= estimate <= 1.05 * exact.length, scenario.id


def test_field_is_blocked_inside_obstacles_and_zero_at_the_goal():
    scenario = box_scenario(obstacles=CUP)
    field = field_of(scenario)
    assert field_distance(field, 8.0, 410.0, 288.0) == math.inf  # inside the back wall
    assert field_distance(field, 8.0, *scenario.goal) <= 8.0  # within a cell
    # Around the cup, not through it: from inside, the way out and around is much longer.
    inside = field_distance(field, 8.0, 380.0, 288.0)
    assert inside > 1.5 * math.dist((380.0, 288.0), scenario.goal)


def test_driving_into_a_dead_end_earns_progress_only_in_a_straight_line():
    scenario = box_scenario(obstacles=CUP, start=(300.0, 288.0))
    progress = {}
    for metric, config in (("euclidean", EnvConfig()), ("geodesic", GEODESIC)):
        env = NavigationEnv(config=config)
        env.reset(options={"scenario": scenario})
        _, _, _, _, info = env.step(0)  # forward, deeper into the cup
        progress[metric] = info["reward_terms"]["progress"]
    assert progress["euclidean"] == pytest.approx(0.25 * 6)
    # The way out runs back past the cup's rim, at about 45 degrees to the step: a loss.
    assert -0.25 * 6 <= progress["geodesic"] < -0.25 * 6 * 0.6


def test_geodesic_progress_telescopes_and_leaves_the_observation_alone():
    scenario = generate_suite("hard", 1, 77).scenarios[0]
    plain, geodesic = NavigationEnv(), NavigationEnv(config=GEODESIC)
    obs_a, _ = plain.reset(options={"scenario": scenario})
    obs_b, _ = geodesic.reset(options={"scenario": scenario})
    field = field_of(scenario)
    before = field_distance(field, 8.0, *scenario.start)
    total = 0.0
    rng = np.random.default_rng(0)
    for _ in range(150):
        action = int(rng.choice(3, p=[0.6, 0.2, 0.2]))
        obs_a, _, done, truncated, _ = plain.step(action)
        obs_b, _, done_b, _, info = geodesic.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert done == done_b
        total += info["reward_terms"]["progress"]
        if done or truncated:
            break
    after = field_distance(field, 8.0, *geodesic.unwrapped.pose[:2])
    assert total == pytest.approx(0.25 * (before - after))


def test_bad_geodesic_settings_are_refused_by_name():
    with pytest.raises(InputError, match="progress_distance"):
        resolve_config({"reward": {"progress_distance": "manhattan"}})
    with pytest.raises(InputError, match="geodesic_cell"):
        RewardWeights(geodesic_cell=0.0)


def test_geodesic_heading_pays_for_turning_toward_the_shortest_path():
    # A wall straight ahead with a gap below: the shortest path leaves down and to the right
    # (+y), so a left turn (+angle) turns toward it and a right turn away.
    scenario = box_scenario(obstacles=[(200, 60, 40, 300)], start=(100.0, 288.0))
    weights = RewardWeights(progress_distance="geodesic", geodesic_heading=1.0, alignment=0.0)
    env = NavigationEnv(config=EnvConfig(reward=weights))
    env.reset(options={"scenario": scenario})
    terms = [env.step(action)[4]["reward_terms"]["alignment"] for action in (1, 1, 2, 2)]
    assert terms[0] > 0.01 and terms[1] > 0.01
    assert terms[2] < -0.01 and terms[3] < -0.01
    assert sum(terms) == pytest.approx(0.0, abs=1e-9)  # potential-based: back where it began
    plain = NavigationEnv(
        config=EnvConfig(reward=RewardWeights(alignment=0.0, geodesic_heading=1.0))
    )
    plain.reset(options={"scenario": scenario})
    assert plain.step(1)[4]["reward_terms"]["alignment"] == 0.0  # off unless geodesic


@numba.njit(cache=True)
def _heap_dijkstra(free, goal_x, goal_y, goal_radius, cell, moves, field):
    """The reference: the field's search before its bucket queue (commit d2c09d5), Dijkstra on
    the grid searches' binary heap."""
    rows, cols = free.shape
    field[:, :] = np.inf
    capacity = rows * cols * (moves.shape[0] + 1)
    keys = np.empty(capacity)
    items = np.empty(capacity, dtype=np.int64)
    size = 0
    reach = goal_radius + 1.5 * cell
    r0 = max(0, int((goal_y - reach) / cell))
    r1 = min(rows - 1, int((goal_y + reach) / cell))
    c0 = max(0, int((goal_x - reach) / cell))
    c1 = min(cols - 1, int((goal_x + reach) / cell))
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if free[r, c]:
                d = math.hypot((c + 0.5) * cell - goal_x, (r + 0.5) * cell - goal_y)
                if d <= reach:
                    field[r, c] = d
                    size = push(keys, None, items, None, size, d, 0.0, r * cols + c)
    lengths = np.empty(moves.shape[0])
    for m in range(moves.shape[0]):
        lengths[m] = cell * math.hypot(moves[m, 0], moves[m, 1])
    while size > 0:
        d = keys[0]
        item, size = pop(keys, None, items, None, size)
        r, c = divmod(item, cols)
        if d > field[r, c]:
            continue
        for m in range(moves.shape[0]):
            nr = r + moves[m, 0]
            nc = c + moves[m, 1]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or not free[nr, nc]:
                continue
            if not free[r + moves[m, 2], c + moves[m, 3]]:
                continue
            if not free[r + moves[m, 4], c + moves[m, 5]]:
                continue
            nd = d + lengths[m]
            if nd < field[nr, nc]:
                field[nr, nc] = nd
                size = push(keys, None, items, None, size, nd, 0.0, nr * cols + nc)


def _both(scenario, goal, radius, goal_radius, cell):
    free = free_cells(scenario.boxes, scenario.arena, radius, cell)
    ours = distance_field(scenario.boxes, scenario.arena, goal, radius, goal_radius, cell, free)
    theirs = np.empty_like(ours)
    _heap_dijkstra(free, float(goal[0]), float(goal[1]), float(goal_radius), float(cell),
                   _MOVES, theirs)  # fmt: skip
    return ours, theirs


@pytest.mark.parametrize("difficulty", ["medium", "hard"])
def test_the_bucket_queue_finds_the_heaps_field_to_the_bit(difficulty):
    """The robot's fields (4 px cells, its goal disc) and pedestrians' (half a radius, a
    point goal; goals drawn anywhere, some walled in), and a goal disc wider than the queue's
    circle of buckets (its seeds out of order)."""
    rng = np.random.default_rng(11)
    for scenario in generate_suite(difficulty, 12, seed=5):
        ours, theirs = _both(scenario, scenario.goal, scenario.robot_radius,
                             scenario.goal_radius, 4.0)  # fmt: skip
        assert np.array_equal(ours, theirs) and np.isfinite(ours).sum() > 1000
        for _ in range(4):
            goal = tuple(rng.uniform((0, 0), scenario.arena))
            ours, theirs = _both(scenario, goal, 15.0, 10.0, 10.0)
            assert np.array_equal(ours, theirs)
        ours, theirs = _both(scenario, scenario.goal, scenario.robot_radius, 60.0, 4.0)
        assert np.array_equal(ours, theirs)


def test_the_bucket_queue_on_a_real_maps_mazes():
    from navbench.converters.movingai import suite_from_movingai

    for name in ("maze-32-32-2", "room-32-32-4"):
        suite, _ = suite_from_movingai(
            DATA / f"{name}.map", DATA / f"{name}-even-10.scen", cell=32.0, count=3
        )
        for scenario in suite.scenarios:
            ours, theirs = _both(scenario, scenario.goal, scenario.robot_radius,
                                 scenario.goal_radius, 4.0)  # fmt: skip
            assert np.array_equal(ours, theirs) and np.isfinite(ours).any()
