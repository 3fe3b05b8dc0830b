"""Real maps on defaults that fit them: the grid planners' cell, the sampling planners' budget
and step, what the rows say of them, a goal the disc cannot stand on, and real-map suites as a
benchmark's condition."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from helpers import box_scenario
from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.benchmark import BenchmarkSpec, Condition, evaluations
from navbench.evaluation.episode import run_episode
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.geometry import disc_clearance
from navbench.planners.astar import GridAStar
from navbench.planners.ompl import goal_state
from navbench.registry import MethodOptions, fit_to_suite
from navbench.scenarios import generate_suite, load_suite

ROOT = Path(__file__).resolve().parents[1]
ROOM = ROOT / "examples" / "suites" / "room-32-32-4.json"
ROS = ROOT / "data" / "ros"


def test_defaults_fit_a_grid_born_map_and_leave_generated_maps_as_they_were():
    room = load_suite(ROOM)  # 32 px cells, a 1,024 px square arena
    fitted = fit_to_suite(MethodOptions(), room)
    assert fitted.resolution == 4.0  # a third of the 12 px radius, finer than the cells
    assert fitted.extension == 24.0  # the robot's diameter
    # Twice the area's share of the tuned budget: a grid map's passages are narrow.
    assert math.isclose(fitted.budget_scale, 2 * 1024 * 1024 / (768 * 576))
    # What the user sets stays.
    assert fit_to_suite(MethodOptions(resolution=8.0), room).resolution == 8.0
    # A generated map keeps the tuned defaults, so its rows keep their configuration hashes.
    hard = generate_suite("hard", 2, 5)
    assert fit_to_suite(MethodOptions(), hard) == MethodOptions()
    run = Evaluation(("astar", "rrtconnect"), hard)
    explicit = Evaluation(("astar", "rrtconnect"), hard, options=MethodOptions(resolution=12.0))
    assert run.config_hash("astar") == explicit.config_hash("astar")


def test_rows_and_summaries_say_which_grid_and_budget_each_method_used():
    room = load_suite(ROOM)
    suite = type(room)(room.name, room.scenarios[:2], room.extras)
    rows = evaluate(Evaluation(("astar", "rrtconnect", "optimal"), suite))
    settings = {r["algorithm"]: r["settings"] for r in rows}
    budget = round(1500 * 2 * 1024 * 1024 / (768 * 576))
    assert settings == {
        "astar": "grid 4 px",
        "rrtconnect": f"budget {budget}; step 24 px",
        "optimal": "",
    }
    # A* on the fitted grid solves the README's room example, which 12 px cells could not.
    assert all(r["success"] for r in rows if r["algorithm"] == "astar")


def test_a_goal_the_disc_cannot_stand_on_is_reached_through_its_goal_disc():
    # A wall 6 px right of the goal point: the 12 px disc cannot centre on it, but the 18 px
    # goal disc reaches out to where it can.
    scenario = box_scenario([(706, 200, 40, 176)], goal=(700.0, 288.0))
    assert disc_clearance(scenario.goal, scenario.robot_radius, scenario.boxes, scenario.arena) < 0
    (x, y), threshold = goal_state(scenario, np.array(scenario.boxes))
    assert disc_clearance((x, y), scenario.robot_radius, scenario.boxes, scenario.arena) >= 0
    assert math.dist((x, y), scenario.goal) + threshold <= scenario.goal_radius + 1e-9
    for planner in (GridAStar(4.0), GridAStar(12.0)):
        plan = planner.plan(scenario, 0)
        assert plan.success, plan.reason
        result = run_episode(planner, scenario, 0, EnvConfig())
        assert result.success
    # With no free cell within the goal disc, the refusal says so.
    # A slot 10 px wide around the goal point, closed at both ends: nowhere in the goal disc
    # does the disc fit.
    slot = [(680, 262, 15, 52), (705, 262, 15, 52), (695, 262, 10, 10), (695, 304, 10, 10)]
    walled = box_scenario(slot, goal=(700.0, 288.0))
    plan = GridAStar(4.0).plan(walled, 0)
    assert not plan.success and "goal cell is blocked" in plan.reason


def test_a_condition_runs_suite_files_instead_of_its_profile(tmp_path):
    sensed = {"map_knowledge": "sensed"}
    spec = BenchmarkSpec(
        difficulties=(),
        conditions=(
            Condition("real-known", ("optimal", "astar"), suites=(str(ROOM),)),
            Condition("real-unknown", ("dstar_lite",), env=sensed, suites=(str(ROOM),)),
        ),
    )
    runs = evaluations(spec, tmp_path)
    assert [label for label, _ in runs] == [
        "movingai-room-32-32-4 / real-known",
        "movingai-room-32-32-4 / real-unknown",
    ]
    assert runs[0][1].options.resolution == 4.0  # fitted to the suite's cells


def test_a_clearance_keeps_only_problems_a_wider_disc_could_solve(tmp_path, capsys):
    from navbench.cli import main
    from navbench.converters.movingai import suite_from_movingai
    from navbench.planners.optimal import has_slack

    data = ROOT / "data" / "movingai"
    args = (data / "room-32-32-4.map", data / "room-32-32-4-even-10.scen")
    # The room map's doors are one 32 px cell for a 24 px robot: 4 px a side to spare.
    plain, _ = suite_from_movingai(*args, cell=32, count=6)
    kept, _ = suite_from_movingai(*args, cell=32, count=6, clearance=3.0)
    assert kept.extras["source"]["clearance_px"] == 3.0
    assert all(has_slack(s, 3.0) for s in kept)
    assert [s.id for s in kept] == [s.id for s in plain]  # 3 px fits through every door
    # 5 px does not: of the 130 problems only one needs no door.
    out = tmp_path / "tight.json"
    argv = ["scenarios", "from-movingai", *map(str, args), "--cell", "32", "--count", "6"]
    assert main([*argv, "--clearance", "5", "-o", str(out)]) == 0
    assert "wrote 1 solvable scenarios of 130 tried" in capsys.readouterr().out
    tight = load_suite(out)
    assert has_slack(tight[0], 5.0) and not all(has_slack(s, 5.0) for s in plain)
    assert main([*argv, "--clearance", "-1", "-o", str(out)]) == 2


def test_a_warehouse_map_needs_no_flag_for_its_goals_to_be_reachable_in_time(tmp_path, capsys):
    # Nav2's depot, 3,020 x 1,535 px: its paths run past 1,000 px, where a cap of 400 steps
    # (2,400 px) turned the longest into timeouts for every method at once.
    suite_path = tmp_path / "depot.json"
    argv = ["scenarios", "from-ros", str(ROS / "depot.yaml"), "--count", "10", "--seed", "7"]
    assert main([*argv, "-o", str(suite_path)]) == 0
    out = tmp_path / "out"
    run = ["evaluate", "--algo", "optimal", "--scenarios", str(suite_path), "--out", str(out)]
    assert main([*run, "--no-progress"]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert sum(r["outcome"] == "goal" for r in rows) >= 0.95 * len(rows)
    # The cap that applied: four times the optimum's steps at top speed, never under 400.
    for r in rows:
        expected = max(400, math.ceil(4 * float(r["optimal_length"]) / 6.0))
        assert int(r["step_cap"]) == expected
    assert any(int(r["step_cap"]) > 400 for r in rows)


def test_a_generated_map_keeps_its_cap_and_its_run_id():
    from navbench.evaluation.caps import step_cap
    from navbench.evaluation.runner import Evaluation

    suite = generate_suite("hard", 2, 123)
    run = Evaluation(("astar",), suite)
    assert run.cap_multiple is None
    assert Evaluation(("astar",), suite, cap_per_optimum=None).run_id() == run.run_id()
    assert step_cap(EnvConfig(), None, 5000.0) == 400
    assert step_cap(EnvConfig(), 4.0, 300.0) == 400 and step_cap(EnvConfig(), 4.0, 900.0) == 600
    for bad in (0, -1.0, float("nan"), True):
        with pytest.raises(InputError, match="cap_per_optimum must be a number above 0"):
            Evaluation(("astar",), suite, cap_per_optimum=bad)
