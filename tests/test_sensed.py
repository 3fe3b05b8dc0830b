"""Planners of partially known maps: D* Lite against A* on the same grids, and the two sensed
planners side by side through whole episodes."""

import math

import numpy as np
import pytest

from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.env.records import condition_settings
from navbench.evaluation.episode import run_episode
from navbench.planners.astar import grid_astar, occupancy_grid
from navbench.registry import MethodOptions, make_method, with_settings
from navbench.replanners.dstar_lite import DStarLite
from navbench.replanners.sensed import SensedPlanner
from navbench.scenarios import Scenario, generate_suite


def cell_of(point, resolution=12.0):
    return int(point[1] // resolution), int(point[0] // resolution)


def test_dstar_lite_on_the_full_map_finds_a_path_of_astars_length(hard_suite):
    for scenario in hard_suite:
        free = occupancy_grid(scenario, 12.0)
        cols = free.shape[1]
        (sr, sc), (gr, gc) = cell_of(scenario.start), cell_of(scenario.goal)
        expected, *_ = grid_astar(free, sr, sc, gr, gc, False)
        search = DStarLite(free.copy(), sr * cols + sc, gr * cols + gc)
        cost, expanded = search.replan()
        assert cost == pytest.approx(expected, rel=1e-6) and expanded > 0
        path = search.path()
        assert tuple(path[0]) == (sr, sc) and tuple(path[-1]) == (gr, gc)
        steps = np.abs(np.diff(path, axis=0))
        assert steps.max() == 1 and free[path[:, 0], path[:, 1]].all()


def test_dstar_lite_repairs_to_astars_cost_as_cells_close_and_the_robot_moves():
    rng = np.random.default_rng(7)
    for _ in range(400):
        rows, cols = rng.integers(5, 14, 2)
        free = np.ones((rows, cols), dtype=bool)
        start, goal = 0, rows * cols - 1
        search = DStarLite(free, start, goal)
        search.replan()
        closing = rng.permutation(np.arange(1, rows * cols - 1))[
            : rng.integers(3, rows * cols // 3)
        ]
        for batch in np.array_split(closing, 4):
            path = search.path()
            if len(path) > 2:
                start = int(path[2][0] * cols + path[2][1])
            batch = batch[batch != start].astype(np.int64)
            free.ravel()[batch] = False
            cost, _, _ = search.repair(start, batch)
            expected, *_ = grid_astar(free, start // cols, start % cols, rows - 1, cols - 1, False)
            assert cost == pytest.approx(expected, rel=1e-6) or (
                np.isinf(cost) and np.isinf(expected)
            )


def test_dstar_lite_runs_down_one_path_of_an_open_grid_not_the_band_of_equal_ones():
    # With the paper's tie-break (the smaller g first) the first search expands every cell of
    # equal key, the whole band of equally short paths; ours expands the path's own cells.
    rng = np.random.default_rng(3)
    free = np.ones((48, 64), dtype=bool)
    for start, goal in rng.integers(0, free.size, (50, 2)):
        search = DStarLite(free, int(start), int(goal))
        cost, expanded = search.replan()
        expected, *_ = grid_astar(free, start // 64, start % 64, goal // 64, goal % 64, False)
        assert cost == pytest.approx(expected, rel=1e-6)
        assert expanded <= len(search.path())


def test_dstar_lite_repairs_to_astars_cost_as_cells_open_and_close_anywhere():
    # Random grids, random goals, the robot moving one to three cells along its path or
    # jumping, cells closing and opening (moving obstacles clear), checked at every repair.
    rng = np.random.default_rng(11)
    for _ in range(300):
        rows, cols = rng.integers(4, 20, 2)
        free = rng.random((rows, cols)) > rng.random() * 0.4
        start, goal = (int(c) for c in rng.integers(0, rows * cols, 2))
        free.ravel()[[start, goal]] = True
        search = DStarLite(free, start, goal)
        search.replan()
        for _ in range(6):
            path = search.path()
            if len(path) > 1:
                step = path[rng.integers(1, min(len(path), 4))]
                start = int(step[0] * cols + step[1])
            cells = rng.integers(0, rows * cols, rng.integers(1, 12))
            cells = cells[(cells != start) & (cells != goal)].astype(np.int64)
            free.ravel()[cells] = rng.random(len(cells)) < 0.35
            cost, _, path = search.repair(start, cells)
            expected, *_ = grid_astar(
                free, start // cols, start % cols, goal // cols, goal % cols, False
            )
            if np.isinf(expected):
                assert np.isinf(cost) and len(path) == 0
                continue
            assert cost == pytest.approx(expected, rel=1e-6)
            moves = np.abs(np.diff(path, axis=0)).sum(axis=1)
            assert tuple(path[0]) == divmod(start, cols) and tuple(path[-1]) == divmod(goal, cols)
            assert free[path[:, 0], path[:, 1]].all()
            assert (moves == 1).sum() + np.sqrt(2) * (moves == 2).sum() == pytest.approx(expected)


def test_dstar_lite_keeps_its_plan_when_only_cells_off_it_close():
    free = np.ones((20, 30), dtype=bool)
    search = DStarLite(free, 10 * 30 + 1, 10 * 30 + 28)
    search.replan()
    plan = search.path()
    off = np.array([2 * 30 + 5, 3 * 30 + 5], dtype=np.int64)  # far from the straight row
    free.ravel()[off] = False
    assert search.sense(10 * 30 + 3, off) is None  # kept: the plan is still a shortest path
    on = np.array([10 * 30 + 15], dtype=np.int64)
    free.ravel()[on] = False
    cost, _, path = search.sense(10 * 30 + 3, on)  # the plan needs it: repaired
    expected, *_ = grid_astar(free, 10, 3, 10, 28, False)
    assert cost == pytest.approx(expected) and cost > 25  # a detour round the closed cell
    assert tuple(path[0]) == (10, 3) and on[0] not in path[:, 0] * 30 + path[:, 1]
    assert len(plan) == 28 and search.plan[path[:, 0] * 30 + path[:, 1]].all()
    assert not search.plan[on].any() and not search.plan[off].any()


@pytest.mark.parametrize(
    "fields",
    [
        {},
        {"moving_obstacles": 4, "obstacle_speed": 2.0},
        {"moving_obstacles": 3, "obstacle_speed": 4.0, "map_knowledge": "full"},
    ],
)
def test_both_sensed_planners_replan_to_equal_costs_on_the_same_sensed_grid(fields):
    config, extras = condition_settings(fields, "the condition")
    for scenario in generate_suite("hard-random", 4, 4242):
        planners = [SensedPlanner("astar_replan", False), SensedPlanner("dstar_lite", True)]
        for planner in planners:
            planner.map_knowledge = extras["map_knowledge"]  # as the registry hands it
            planner.begin(scenario, config)
        env = NavigationEnv(config=config)
        obs, _ = env.reset(options={"scenario": scenario})
        done = False
        while not done:
            actions = [p.act(env.pose, obs) for p in planners]
            # The plan D* Lite keeps between repairs never crosses a closed cell.
            if planners[1].tracker is not None:
                assert planners[1].free.ravel()[planners[1].search.plan].all()
            obs, _, terminated, truncated, _ = env.step(actions[0])  # A*'s drives both
            done = terminated or truncated
        # Whenever D* Lite repairs, A* searched again on the same grid: the costs agree.
        astar, dstar = planners
        by_step = dict(zip(astar.cost_steps, astar.costs))
        assert set(dstar.cost_steps) <= set(by_step)
        a = np.array([by_step[step] for step in dstar.cost_steps])
        d = np.array(dstar.costs)
        # With the map to start from, only moving obstacles change the grid.
        assert len(d) >= (1 if "map_knowledge" in fields else 4)
        assert np.allclose(a, d, rtol=1e-6, atol=0)
        assert dstar.replans <= astar.replans
        if not fields:
            assert planners[1].nodes_expanded < planners[0].nodes_expanded
        grid = planners[0].grid
        # The grid is what its hits say: base, or covered by a confirmed hit.
        assert np.array_equal(grid.blocked, grid.base | (grid.cover > 0))
        assert (grid.cover >= 0).all() and grid.cover.sum() > 0


def test_rays_clear_where_a_moving_obstacle_was_seen_and_a_prior_is_the_map():
    scenario = generate_suite("hard-random", 1, 4242)[0]
    config = EnvConfig(moving_obstacles=4, obstacle_speed=3.0)
    planner = SensedPlanner("astar_replan", False)
    planner.begin(scenario, config)
    env = NavigationEnv(config=config)
    obs, _ = env.reset(options={"scenario": scenario})
    cleared, done = 0, False
    while not done:
        before = len(planner.grid._hits)
        action = planner.act(env.pose, obs)
        cleared += len(planner.grid._hits) < before
        _assert_cover_is_the_shields_hits(planner.grid)
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    assert cleared > 0
    # On a static map nothing clears.
    static = SensedPlanner("astar_replan", False)
    static.begin(scenario, EnvConfig())
    assert not static.grid.clears
    # With the prior, the grid starts as the map's occupancy grid.
    known = SensedPlanner("dstar_lite", True)
    known.map_knowledge = "full"
    known.begin(scenario, EnvConfig())
    assert np.array_equal(known.grid.blocked, ~occupancy_grid(scenario, 12.0))


def _assert_cover_is_the_shields_hits(grid):
    """Each cell's cover counts the shield's hit points within a radius of its centre: the
    grid and the shield agree, through every hit confirmed and cleared."""
    points = grid.shield()[len(grid.prior_boxes) :, :2]
    assert len(points) == len(grid._hits)
    dy = grid.ys[:, None, None] - points[None, None, :, 1]
    dx = grid.xs[None, :, None] - points[None, None, :, 0]
    near = (np.abs(dy) < grid.radius) & (np.abs(dx) < grid.radius)
    near &= dy * dy + dx * dx < grid.radius**2
    assert np.array_equal(grid.cover, near.sum(axis=2))
    assert np.array_equal(grid.blocked, grid.base | (grid.cover > 0))


def test_sensed_planners_are_not_given_the_map_and_drive_through_the_loop(hard_suite):
    scenario = hard_suite[0]
    planner = make_method("dstar_lite", MethodOptions())
    planner.begin(scenario, EnvConfig())
    walls_only = Scenario("walls", scenario.start, scenario.goal)
    assert np.array_equal(planner.grid.blocked, ~occupancy_grid(walls_only, 12.0))
    assert planner.options()["map"] == "sensed by its own rays"
    result = run_episode(make_method("astar_replan", MethodOptions()), scenario, 0, EnvConfig())
    assert result.outcome == "goal"
    assert result.replans > 1 and result.nodes_expanded > 0 and result.planning_time_s > 0


def test_of_equally_short_paths_d_star_lite_drives_the_one_a_star_finds():
    # The extraction on exact costs to the goal (an open grid: the octile distance) takes the
    # diagonals first, as A* does; straight moves first was a path the tracker collided on
    # more often.
    from navbench.replanners.dstar_lite import DIAG, UNIT, _extract

    free = np.ones((8, 14), dtype=bool)
    rows, cols = np.divmod(np.arange(free.size), free.shape[1])
    dr, dc = np.abs(rows - 3), np.abs(cols - 10)
    to_goal = (DIAG - UNIT) * np.minimum(dr, dc) + UNIT * np.maximum(dr, dc)
    out = np.zeros((free.size, 2), dtype=np.int64)
    length = _extract(free, to_goal, 0, 3 * free.shape[1] + 10, free.shape[1], out)
    _, astar_path, _, _ = grid_astar(free, 0, 0, 3, 10, False)
    assert out[:length].tolist() == np.asarray(astar_path).tolist()
    assert out[1].tolist() == [1, 1]


def test_a_corner_between_two_rays_is_kept_off_by_the_shields_margin():
    # A development map on which astar_replan, with no margin, sideswipes a rectangle's corner
    # that stands between two of its rays (the rays hit the faces beside it) after 17 steps:
    # the margin that the grid and the shield keep from every hit covers the corner.
    from navbench.scenarios import generate_scenario

    scenario = generate_scenario("hard-random", 900042)
    config = EnvConfig()
    sensed = MethodOptions(map_knowledge="sensed")
    bare = run_episode(
        make_method("astar_replan", with_settings(sensed, "astar_replan", shield_margin=0.0)),
        scenario,
        900042,
        config,
    )
    assert bare.outcome == "collision"
    x, y, heading = bare.final_pose
    contact = min(
        (
            (math.hypot(max(b[0] - x, 0, x - b[2]), max(b[1] - y, 0, y - b[3])), b)
            for b in scenario.boxes
        ),
        key=lambda t: t[0],
    )[1]
    # The contact is a corner (outside both of the box's spans), met side-on.
    assert not (contact[0] <= x <= contact[2]) and not (contact[1] <= y <= contact[3])
    corner = (min(max(x, contact[0]), contact[2]), min(max(y, contact[1]), contact[3]))
    bearing = abs(math.remainder(math.atan2(corner[1] - y, corner[0] - x) - heading, 2 * math.pi))
    assert bearing > math.radians(45)
    kept = run_episode(make_method("astar_replan", sensed), scenario, 900042, config)
    assert kept.outcome == "goal"
