"""Planners against known answers: A* and MovingAI, the exact optimum, OMPL, the tracker."""

import math
from pathlib import Path

import numpy as np
import pytest

from helpers import box_scenario
from navbench.cli import main
from navbench.converters.movingai import check_scen, load_scen
from navbench.env.config import EnvConfig
from navbench.env.robot.kinds import kind_names
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.model_cards import shipped_model
from navbench.planners.astar import GridAStar, grid_astar, occupancy_grid
from navbench.planners.optimal import OptimalPlanner, shortest_path
from navbench.plans import length_to_goal_disc
from navbench.registry import MethodOptions, make_method

MOVINGAI = Path(__file__).resolve().parents[1] / "data" / "movingai"
OMPL_NAMES = ["rrt", "rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prmstar"]


def test_length_to_goal_disc_stops_at_the_rim():
    assert length_to_goal_disc([(0, 0), (100, 0)], (100, 0), 18) == pytest.approx(82)
    assert length_to_goal_disc([(0, 0), (50, 0), (50, 50)], (50, 60), 18) == pytest.approx(92)
    assert length_to_goal_disc([(0, 0), (10, 0)], (5, 0), 18) == 0.0
    assert length_to_goal_disc([(0, 0), (10, 0)], (100, 0), 18) == pytest.approx(10)


def test_every_builtin_method_subclasses_the_base_of_its_kind_and_no_other():
    from navbench.methods import BASES, missing
    from navbench.registry import BUILTIN_METHODS, settings_class

    for spec in BUILTIN_METHODS:
        if spec.name in ("a2c", "dqn", "td3"):
            continue  # no model ships for them; ppo's class is theirs
        # A learned method's shipped model is of one robot kind (SAC's and BARN's: the unicycle).
        shipped = [k for k in kind_names() if shipped_model(spec.name, k).is_file()]
        robot = shipped[0] if spec.kind == "learned" else "primitives"
        method = make_method(spec.name, MethodOptions(action=robot))
        assert missing(type(method), spec.kind) == (), spec.name
        kinds = [k for k, base in BASES.items() if isinstance(method, base)]
        assert kinds == [spec.kind], spec.name
        # The registry's settings class is the method's own: --option checks what it builds.
        assert settings_class(spec) is type(method).settings_type, spec.name


def test_grid_astar_costs_and_the_corner_rule():
    free = np.ones((5, 5), dtype=bool)
    cost, path, expanded, _ = grid_astar(free, 0, 0, 4, 4, False)
    assert cost == pytest.approx(4 * math.sqrt(2)) and path.tolist()[0] == [0, 0]
    assert expanded == 4  # the start and three cells on the diagonal; the goal is not counted
    free[0, 1] = False  # a diagonal out of the corner now passes a blocked cell
    assert grid_astar(free, 0, 0, 1, 1, True)[0] == pytest.approx(math.sqrt(2))
    assert grid_astar(free, 0, 0, 1, 1, False)[0] == pytest.approx(2.0)
    free[:, 2] = False
    assert math.isinf(grid_astar(free, 0, 0, 4, 4, False)[0])


def test_occupancy_grid_inflates_round_or_square():
    s = box_scenario(obstacles=[(300, 300, 60, 60)])
    round_grid = occupancy_grid(s, 4.0, "round")
    square_grid = occupancy_grid(s, 4.0, "square")
    # Cell (x 290, y 290): 10 px from the corner diagonally (14.1 > 12) but within 12 on each axis.
    assert round_grid[72, 72] and not square_grid[72, 72]
    assert not round_grid[80, 76]  # inside the box
    assert not round_grid[:, 2].any()  # centre 10 px from the left wall: too close


@pytest.mark.parametrize("scen", sorted(p.name for p in MOVINGAI.glob("*.scen")))
def test_movingai_command_matches_every_published_length(scen, capsys):
    assert main(["scenarios", "check-movingai", str(MOVINGAI / scen)]) == 0
    out = capsys.readouterr().out
    problems = len(load_scen(MOVINGAI / scen))
    assert f"{problems} problems, {problems} match" in out


def test_movingai_refuses_malformed_files_and_reports_mismatches(tmp_path):
    (tmp_path / "tiny.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n")
    # Around the blocked cell without cutting its corners: up, across twice, down.
    (tmp_path / "good.scen").write_text("version 1\n0\ttiny.map\t3\t2\t0\t1\t2\t1\t4.0\n")
    assert check_scen(tmp_path / "good.scen").passed
    # The corner-cutting length is not the benchmark's.
    (tmp_path / "wrong.scen").write_text("version 1\n0\ttiny.map\t3\t2\t0\t1\t2\t1\t2.8284271\n")
    result = check_scen(tmp_path / "wrong.scen")
    assert not result.passed and result.max_relative_error > 0.4
    assert main(["scenarios", "check-movingai", str(tmp_path / "wrong.scen")]) == 1
    (tmp_path / "bad.scen").write_text("version 1\n0\ttiny.map\tthree\n")
    with pytest.raises(InputError, match="line 2"):
        check_scen(tmp_path / "bad.scen")


def analytic_length_around_a_wall():
    """Start (100, 300), goal (600, 300); a wall x 300-340 from the top to y = 400.
    The disc (r = 12) goes under it: tangent, arc, the flat bottom, arc, tangent into the
    goal disc (R = 18)."""
    r = 12.0
    total = 40.0 - 18.0
    for dx in (200.0, 260.0):
        d = math.hypot(dx, 100.0)
        total += math.sqrt(d * d - r * r) + r * (math.atan2(100.0, dx) + math.asin(r / d))
    return total


def test_exact_optimum_brackets_the_analytic_length():
    s = box_scenario(obstacles=[(300, 0, 40, 400)], start=(100.0, 300.0), goal=(600.0, 300.0))
    exact = analytic_length_around_a_wall()
    solution = shortest_path(s)
    assert solution.feasible
    assert solution.lower_bound <= exact + 1e-9 <= solution.length + 2e-9
    assert (solution.length - solution.lower_bound) / exact < 1e-3
    assert solution.length == pytest.approx(length_to_goal_disc(solution.path, s.goal, 18))


def test_exact_optimum_in_open_space_and_proof_of_infeasibility():
    open_space = box_scenario(start=(100.0, 288.0), goal=(700.0, 288.0))
    assert shortest_path(open_space).length == pytest.approx(600 - 18)
    walled = box_scenario(obstacles=[(300, 0, 40, 576)])
    assert not shortest_path(walled).feasible
    result = OptimalPlanner().plan(walled, 0)
    assert result.outcome == "infeasible" and "no collision-free path" in result.reason


@pytest.fixture(scope="module")
def suite_and_optima():
    from navbench.scenarios import generate_suite

    suite = generate_suite("hard", 30, 500)
    return suite, [shortest_path(s) for s in suite]


def test_exact_optimum_bounds_every_planner_and_astar_lands_3_to_7_percent_above(
    suite_and_optima,
):
    suite, optima = suite_and_optima
    astar = GridAStar()
    ratios = []
    for s, opt in zip(suite, optima):
        assert opt.feasible and len(s.obstacles) == 8
        plan = astar.plan(s, 0)
        assert plan.planned_length >= opt.lower_bound
        ratios.append(plan.planned_length / opt.length)
    assert 1.03 <= np.mean(ratios) <= 1.07


@pytest.mark.slow
def test_rrtstar_with_a_generous_budget_lands_within_2_percent(suite_and_optima):
    suite, optima = suite_and_optima
    planner = make_method("rrtstar", MethodOptions())
    for s, opt in list(zip(suite, optima))[:4]:
        plan = planner.plan(s, s.seed, budget=6000)
        assert plan.success and opt.lower_bound <= plan.planned_length <= 1.02 * opt.length


@pytest.mark.parametrize("name", OMPL_NAMES)
def test_ompl_planners_solve_and_are_reproducible_per_seed(name, suite_and_optima):
    suite, optima = suite_and_optima
    planner = make_method(name, MethodOptions())
    budget = 400 if name == "prmstar" else 1500
    first = planner.plan(suite[0], 7, budget)
    again = planner.plan(suite[0], 7, budget)
    other = planner.plan(suite[0], 8, budget)
    assert first.success and first.path == again.path and first.path != other.path
    assert first.planned_length >= optima[0].lower_bound
    assert first.nodes_expanded > 0 and first.collision_checks > 0
    assert first.path[0] == suite[0].start


def test_an_ompl_motion_grazing_a_corner_between_two_pixels_is_refused():
    """OMPL's default motion check tested states a pixel apart, and passed a disc that grazes
    a corner between two of them; navbench's sweeps the disc along the whole motion."""
    from navbench.geometry import disc_clearance
    from navbench.planners.ompl import problem

    scenario = box_scenario(obstacles=[(100, 100, 100, 100)])  # the corner (200, 200)
    r = scenario.robot_radius
    setup, checks = problem(scenario)
    space = setup.getStateSpace()
    normal, along = np.array([1.0, 1.0]) / math.sqrt(2), np.array([1.0, -1.0]) / math.sqrt(2)

    def motion(gap):
        """Past the corner at ``r + gap``, the nearest point of the way half a pixel from the
        two nearest of the states a pixel apart along it."""
        nearest = np.array([200.0, 200.0]) + (r + gap) * normal
        ends = nearest - 20.5 * along, nearest + 20.5 * along
        states = space.allocState(), space.allocState()
        for state, (x, y) in zip(states, ends):
            state[0], state[1] = x, y
        pixels = [ends[0] + k * along for k in range(42)]
        free = [disc_clearance(p, r, scenario.boxes, scenario.arena) >= 0 for p in pixels]
        return setup.getSpaceInformation().checkMotion(*states), all(free)

    assert motion(-0.005) == (False, True)  # every pixel free, the way between two is not
    assert motion(+0.005) == (True, True)
    assert checks[0] == 2  # one test a motion


def test_ompl_budget_exhaustion_is_a_budget_outcome():
    plan = make_method("rrt", MethodOptions()).plan(
        box_scenario(obstacles=[(300, 0, 40, 560)]), 1, 30
    )
    assert plan.outcome == "budget" and "30 iterations" in plan.reason


@pytest.mark.parametrize("planner", [OptimalPlanner(), GridAStar(), GridAStar(inflation="square")])
def test_tracker_drives_plans_to_the_goal_without_collisions(planner, suite_and_optima):
    suite, optima = suite_and_optima
    for s, opt in list(zip(suite, optima))[:10]:
        result = run_episode(planner, s, 0, EnvConfig())
        assert result.outcome == "goal" and result.min_clearance >= 0
        assert result.path_length >= opt.lower_bound
        assert result.planned_length is not None and result.decision_time_s > 0


def test_a_ctrl_c_lost_during_the_planners_fork_stops_the_query_at_once():
    # Ctrl-C during os.fork raises inside an at-fork hook, where CPython prints it as ignored;
    # the handler's flag still says so, and the parent must not then wait on the query.
    import time

    from navbench import interrupt
    from navbench.planners.ompl import run_forked

    interrupt.REQUESTED.set()
    try:
        with pytest.raises(KeyboardInterrupt):  # a query waited on would return None
            run_forked(time.sleep, 5.0)
    finally:
        interrupt.REQUESTED.clear()
    assert run_forked(sum, [1, 2, 3]) == 6  # and with no Ctrl-C, a query answers
