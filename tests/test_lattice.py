"""The robot's own optimum in steps (lattice), the tracker's refinement, and optimal_steps."""

import math

import numpy as np
import pytest

from helpers import box_scenario
from navbench.controllers.tracker import PathTracker, ReplayTracker, make_tracker
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.planners import lattice, lattice_search
from navbench.planners.optimal import OptimalPlanner
from navbench.registry import MethodOptions, knowledge_conflict, make_method
from navbench.scenarios import Scenario, Suite, generate_suite


def small_scenario(obstacles=(), start=(30.0, 30.0), goal=(170.0, 120.0), heading=0.0):
    """A 200 x 150 arena, small enough for a search without a heuristic."""
    return Scenario(
        id="small",
        start=start,
        goal=goal,
        start_heading=heading,
        obstacles=tuple(obstacles),
        arena_width=200.0,
        arena_height=150.0,
    )


AROUND_ONE = small_scenario(
    start=(40.0, 75.0), goal=(120.0, 75.0), obstacles=[(70.0, 62.0, 14.0, 26.0)]
)
AROUND_A_WALL = small_scenario(
    start=(40.0, 75.0), goal=(130.0, 80.0), heading=2.5, obstacles=[(70.0, 50.0, 14.0, 50.0)]
)


@pytest.mark.parametrize("scenario", [AROUND_ONE, AROUND_A_WALL], ids=["box", "wall"])
def test_the_heuristic_never_cuts_a_way_that_breadth_first_search_finds(scenario):
    config = EnvConfig()
    guided = lattice.search(scenario, config)
    blind = lattice.search(scenario, config, weight=0.0)  # h = 0: breadth-first in steps
    # And with duplicates merged only 0.01 px apart, nearly no two states are one.
    fine = lattice.search(scenario, config, resolution=0.01, dense=False)
    assert guided.found and blind.found and fine.found
    assert len(guided.actions) == len(blind.actions) == len(fine.actions)
    assert guided.expanded * 20 < blind.expanded


def test_an_open_arena_costs_the_turns_to_face_the_goal_and_the_straight_steps():
    config = EnvConfig()
    scenario = small_scenario(start=(30.0, 75.0), goal=(170.0, 75.0), heading=math.pi / 2)
    plan = lattice.search(scenario, config)
    # Seven quarter-turns of pi/14 face the goal; then ceil((140 - 18) / 6) = 21 steps.
    assert len(plan.actions) == 7 + 21
    assert (plan.actions == 0).sum() == 21


def test_replayed_actions_do_in_the_environment_exactly_what_the_search_saw(hard_suite):
    config = EnvConfig()
    for scenario in list(hard_suite)[:4]:
        plan = lattice.search(scenario, config)
        env = NavigationEnv(config=config)
        env.reset(options={"scenario": scenario})
        for i, action in enumerate(plan.actions):
            _, _, terminated, truncated, info = env.step(int(action))
            assert env.pose[:2] == pytest.approx(tuple(plan.centres[i]), abs=1e-6)
            assert terminated == (i == len(plan.actions) - 1)
        assert info["is_success"] and not truncated


def test_no_method_takes_fewer_steps_than_the_lattice_found_on_this_suite():
    suite = generate_suite("hard-random", 6, 500)
    run = Evaluation(("lattice", "optimal", "astar", "rrtstar", "ppo"), suite)
    rows = evaluate(run)
    assert all(r["optimal_steps"] is not None for r in rows)
    for r in rows:
        if r["success"]:
            assert r["steps"] >= r["optimal_steps"]
            assert r["steps_ratio"] == pytest.approx(r["steps"] / r["optimal_steps"])
    lattice_rows = [r for r in rows if r["algorithm"] == "lattice"]
    assert all(r["success"] and r["steps_ratio"] == 1.0 for r in lattice_rows)


def test_the_refined_tracker_closes_most_of_the_steps_gap_of_pure_pursuit(hard_suite):
    config = EnvConfig()
    planner = OptimalPlanner()
    refined, pursuit, fewest = 0, 0, 0
    for scenario in list(hard_suite)[:5]:
        plan = planner.plan(scenario, 0)
        tracker = make_tracker(plan.path, scenario, config)
        assert isinstance(tracker, ReplayTracker)
        refined += run_episode(planner, scenario, 0, config).steps
        pursuit += _drive(PathTracker(plan.path, scenario, config), scenario, config)
        fewest += len(lattice.search(scenario, config).actions)
    assert fewest <= refined < pursuit
    assert refined - fewest < 0.25 * (pursuit - fewest)


def _drive(tracker, scenario, config):
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    for steps in range(1, config.max_steps + 1):
        _, _, terminated, truncated, info = env.step(tracker.act(env.pose))
        if terminated or truncated:
            assert info["is_success"]
            return steps
    raise AssertionError("the episode did not end")


def test_the_tracker_pursues_where_a_replay_would_not_do_what_was_searched(hard_suite):
    scenario = hard_suite[0]
    plan = OptimalPlanner().plan(scenario, 0)
    for config in (
        EnvConfig(motion_noise_step=0.5),
        EnvConfig(pose_noise=1.0),
        EnvConfig(moving_obstacles=2),
        EnvConfig(turn_angle=0.3),
    ):
        assert isinstance(make_tracker(plan.path, scenario, config), PathTracker)


def test_a_refinement_does_not_depend_on_what_the_memory_held_before(monkeypatch):
    # The search looks its start up before it stores it, so its table of states must start
    # as "not met" (zeros). Memory that held -32768 reads as "expanded already": a search
    # handed such a table skips its start and finds nothing.
    scenario = generate_suite("hard-random", 10, 4242)[9]
    path = np.asarray(make_method("astar", MethodOptions()).plan(scenario, 0).path)
    clean = lattice.refine(path, scenario, EnvConfig())
    assert clean.found
    for dense in (True, False):
        assert not lattice_search._empty_table(768.0, 576.0, 0.5, 28, dense).any()
    # And the zeros are what it takes: the same refinement handed a poisoned table fails.
    real_table = lattice_search._empty_table

    def poisoned(*args):
        table = real_table(*args)
        table.fill(-32768)
        return table

    monkeypatch.setattr(lattice_search, "_empty_table", poisoned)
    assert not lattice.refine(path, scenario, EnvConfig()).found


def test_a_replay_hands_over_to_pursuit_when_the_robot_is_not_where_it_should_be(hard_suite):
    scenario = hard_suite[0]
    config = EnvConfig()
    plan = OptimalPlanner().plan(scenario, 0)
    tracker = make_tracker(plan.path, scenario, config)
    x, y = scenario.start
    first = tracker.act((x, y, scenario.start_heading))
    assert first == tracker.actions[0]
    pursuit = PathTracker(plan.path, scenario, config)
    moved = (x + 3.0, y, scenario.start_heading)
    assert tracker.act(moved) == pursuit.act(moved)
    assert tracker.next == len(tracker.actions)  # for good


def test_lattice_is_refused_where_its_replay_cannot_hold():
    assert knowledge_conflict("lattice", EnvConfig()) is None
    for config, word in (
        (EnvConfig(motion_noise_turn=0.02), "motion_noise_turn=0.02"),
        (EnvConfig(moving_obstacles=4), "moving_obstacles=4"),
        (EnvConfig(turn_angle=0.3), "turn_angle=0.3"),
    ):
        assert word in knowledge_conflict("lattice", config)
    sensed = MethodOptions(map_knowledge="sensed")
    assert "map_knowledge='sensed'" in knowledge_conflict("lattice", EnvConfig(), sensed)
    suite = Suite("one", (box_scenario(),))
    with pytest.raises(InputError, match="moving_obstacles=4"):
        Evaluation(("lattice",), suite, config=EnvConfig(moving_obstacles=4))
    with pytest.raises(ValueError, match="divides the circle"):
        lattice.heading_count(0.3)


def test_optimal_steps_only_where_asked_and_the_motion_is_exact(hard_suite):
    suite = Suite("three", tuple(hard_suite)[:3])
    plain = evaluate(Evaluation(("astar",), suite))
    asked = evaluate(Evaluation(("astar",), suite, optimal_steps=True))
    noisy = evaluate(
        Evaluation(("astar",), suite, optimal_steps=True, config=EnvConfig(motion_noise_step=0.5))
    )
    assert all(r["optimal_steps"] is None and r["steps_ratio"] is None for r in plain)
    assert all(r["optimal_steps"] > 0 and r["steps_ratio"] >= 1.0 for r in asked)
    assert all(r["optimal_steps"] is None for r in noisy)
    assert plain[0]["run_id"] != asked[0]["run_id"]  # the column is part of what the run is
    assert [r["steps"] for r in plain] == [r["steps"] for r in asked]


def test_a_corridor_keeps_the_search_near_the_path():
    scenario = small_scenario(start=(30.0, 75.0), goal=(170.0, 75.0))
    # A detour plan: up, across, down. The search keeps within 12 px of it.
    path = np.array([[30.0, 75.0], [30.0, 130.0], [170.0, 130.0], [170.0, 75.0]])
    refined = lattice.refine(path, scenario, EnvConfig())
    direct = lattice.search(scenario, EnvConfig())
    assert refined.found and len(refined.actions) > len(direct.actions)
    assert refined.centres[:, 1].max() > 110.0
    assert np.all(refined.centres[:, 0] >= 30.0 - 12.0 - 2 * lattice.CORRIDOR_CELL)
