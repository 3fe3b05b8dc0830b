"""The one episode loop, the records it writes, and identical rows for any number of workers."""

import csv
import json

import numpy as np
import pytest

from helpers import box_scenario
from navbench.agents.scripted import GapFollower
from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.plans import PlanResult
from navbench.registry import MethodOptions, make_method, parse_algorithms
from navbench.scenarios import Suite, generate_suite, get_profile, save_suite
from navbench.schema import BASELINE_COLUMNS, EPISODE_COLUMNS
from navbench.stats import baseline_row as summarise

DESIGN_EPISODE_COLUMNS = [
    "run_id",
    "suite",
    "scenario_id",
    "scenario_hash",
    "seed",
    "algorithm",
    "difficulty",
    "success",
    "outcome",
    "path_length",
    "planned_length",
    "optimal_length",
    "optimality_ratio",
    "steps",
    "reward",
    "nodes_expanded",
    "planning_time_s",
    "decision_time_s",
    "min_clearance",
    "total_turning",
    "config_hash",
    "navbench_version",
]
THESIS_COLUMNS = [
    "algorithm",
    "difficulty",
    "episodes",
    "success_rate",
    "mean_path_length",
    "median_path_length",
    "mean_steps",
    "mean_reward",
    "mean_nodes_expanded",
]


def test_results_schemas_start_with_the_design_columns():
    assert list(EPISODE_COLUMNS[: len(DESIGN_EPISODE_COLUMNS)]) == DESIGN_EPISODE_COLUMNS
    assert list(BASELINE_COLUMNS[: len(THESIS_COLUMNS)]) == THESIS_COLUMNS


def test_a_policy_runs_through_the_same_loop(hard_suite):
    result = run_episode(GapFollower(), hard_suite[0], 0, EnvConfig())
    assert result.outcome == "goal"
    assert result.decision_time_s > 0 and result.planned_length is None
    assert result.nodes_expanded is None and result.steps > 0


class Exploding:
    name = "exploding"

    def plan(self, scenario, seed, budget=None):
        raise ValueError("boom on " + scenario.id)

    def options(self):
        return {}


class Hopeless:
    name = "hopeless"

    def plan(self, scenario, seed, budget=None):
        return PlanResult("no_path", nodes_expanded=3, reason="gave up")

    def options(self):
        return {}


def test_planner_failures_are_rows_not_crashes(hard_suite):
    error = run_episode(Exploding(), hard_suite[0], 0, EnvConfig())
    assert error.outcome == "error" and error.message == "ValueError: boom on hard-123"
    no_path = run_episode(Hopeless(), hard_suite[0], 0, EnvConfig())
    assert no_path.outcome == "no_path" and no_path.nodes_expanded == 3 and no_path.steps is None


def small_run(**kwargs):
    suite = generate_suite("hard", 6, 123)
    return Evaluation(("optimal", "astar", "rrtconnect"), suite, **kwargs)


def strip_timing(rows):
    return [{k: v for k, v in r.items() if not k.endswith("time_s")} for r in rows]


def test_rows_are_identical_for_one_and_two_workers_and_across_runs():
    run = small_run()
    serial = evaluate(run, workers=1)
    parallel = evaluate(run, workers=2)
    again = evaluate(small_run(), workers=1)
    assert strip_timing(serial) == strip_timing(parallel) == strip_timing(again)
    assert [r["algorithm"] for r in serial] == ["optimal"] * 6 + ["astar"] * 6 + ["rrtconnect"] * 6
    optimal_rows = serial[:6]
    assert all(r["planned_ratio"] == pytest.approx(1.0) for r in optimal_rows)
    for r in serial:
        assert r["optimal_length"] <= r["planned_length"] * (1 + 1e-3)
        assert r["optimal_lower_bound"] <= r["optimal_length"]
        assert r["decision_time_s"] > 0  # the tracker's time per step, its refinement included


def test_an_unsolvable_scenario_becomes_an_infeasible_row():
    walled = box_scenario(obstacles=[(300, 0, 40, 576)])
    run = Evaluation(("astar", "optimal"), Suite("walled", (walled,)))
    rows = evaluate(run)
    assert [r["outcome"] for r in rows] == ["infeasible", "infeasible"]
    assert rows[0]["optimal_length"] is None and rows[0]["success"] is False


def test_summary_means_only_successes_and_leaves_non_applicable_values_empty():
    rows = evaluate(small_run())
    astar = summarise([r for r in rows if r["algorithm"] == "astar"])
    assert astar["episodes"] == 6 and astar["success_rate"] == 1.0
    assert astar["mean_decision_time_s"] > 0
    fake = [dict(rows[0], success=False, outcome="timeout", path_length=5.0), *rows[1:6]]
    summary = summarise(fake)
    assert summary["mean_path_length"] == pytest.approx(
        sum(r["path_length"] for r in rows[1:6]) / 5
    )
    assert summary["timeouts"] == 1 and summary["success_rate"] == pytest.approx(5 / 6)


def test_unknown_algorithms_are_refused_listing_the_known_ones():
    with pytest.raises(
        InputError,
        match="unknown algorithm 'dijkstra'; known algorithms are astar, optimal, lattice, rrt",
    ):
        parse_algorithms("astar,dijkstra")


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_evaluate_command_writes_episodes_and_appends_baselines(tmp_path, capsys):
    suite_path = tmp_path / "suite.json"
    save_suite(generate_suite("hard", 4, 123), suite_path)
    out = tmp_path / "results"
    argv = [
        "evaluate",
        "--algo",
        "astar,optimal",
        "--scenarios",
        str(suite_path),
        "--out",
        str(out),
        "--no-progress",
    ]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "astar" in printed and "optimal" in printed
    episodes = read_csv(out / "episodes.csv")
    assert len(episodes) == 8 and {r["algorithm"] for r in episodes} == {"astar", "optimal"}
    assert all(r["optimal_steps"] == "" for r in episodes)  # not asked for: empty, never 0
    assert main([*argv[:2], "rrtconnect", *argv[3:]]) == 0
    assert len(read_csv(out / "episodes.csv")) == 12
    baselines = read_csv(out / "baselines.csv")
    assert [b["algorithm"] for b in baselines] == ["astar", "optimal", "rrtconnect"]
    assert baselines[0]["mean_steps_ratio"] == ""
    assert main(argv) == 0  # re-running replaces its own rows rather than duplicating them
    assert len(read_csv(out / "episodes.csv")) == 12 and len(read_csv(out / "baselines.csv")) == 3
    runs = [json.loads(p.read_text()) for p in out.glob("run-*.json")]
    assert len(runs) == 2  # the first run and the rrtconnect run; the re-run is the first
    assert any(r["algorithms"].get("astar", {}).get("resolution") == 12.0 for r in runs)


def test_evaluate_refuses_a_csv_with_another_header_and_leaves_it(tmp_path, capsys):
    out = tmp_path / "results"
    out.mkdir()
    (out / "baselines.csv").write_text("algorithm,score\nppo,3\n")
    assert (
        main(["evaluate", "--algo", "astar", "--episodes", "2", "--out", str(out), "--no-progress"])
        == 2
    )
    assert "different header" in capsys.readouterr().err
    assert (out / "baselines.csv").read_text() == "algorithm,score\nppo,3\n"
    assert not (out / "episodes.csv").exists()


def test_evaluate_summary_to_another_file_and_bad_arguments(tmp_path, capsys):
    target = tmp_path / "summary.csv"
    assert (
        main(
            [
                "evaluate",
                "--algo",
                "astar",
                "--episodes",
                "2",
                "--out",
                str(tmp_path / "r"),
                "--csv",
                str(target),
                "--no-progress",
            ]
        )
        == 0
    )
    assert read_csv(target)[0]["algorithm"] == "astar"
    assert not (tmp_path / "r" / "baselines.csv").exists()
    assert main(["evaluate", "--algo", "astra", "--episodes", "2", "--no-progress"]) == 2
    assert "known algorithms are astar" in capsys.readouterr().err
    assert main(["evaluate", "--algo", "astar", "--workers", "0", "--no-progress"]) == 2


def test_env_overrides_set_the_run_environment_and_name_its_variation(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "astar", "--episodes", "2", "--no-progress", "--out", str(out)]
    assert main([*argv, "--env", "ray_range=360", "--env", "reward.goal=10"]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert {r["variation"] for r in rows} == {"ray_range=360,reward.goal=10"}
    resolved = json.loads(next(out.glob("run-*.json")).read_text())
    assert resolved["env"]["ray_range"] == 360 and resolved["env"]["reward"]["goal"] == 10
    assert resolved["variation"] == "ray_range=360,reward.goal=10"
    capsys.readouterr()
    for bad, message in (
        ("ray_rang=3", "unknown key 'ray_rang'"),
        ("ray_range=-3", "ray_range must be a positive finite number"),
        ("n_rays=1.5", "n_rays must be an integer"),
        ("oops", "--env takes FIELD=VALUE"),
    ):
        assert main([*argv[:-1], str(tmp_path / "bad"), "--env", bad]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_pose_noise_feeds_every_planner_the_same_draws(hard_suite):
    from navbench.env.sensing.pose import PoseSensor

    config = EnvConfig(pose_noise=3.0)
    sensors = [PoseSensor(hard_suite[0], config.pose_noise) for _ in range(2)]
    readings = [[s((100.0, 200.0, 0.5)) for _ in range(50)] for s in sensors]
    assert readings[0] == readings[1]
    offsets = np.array([(x - 100.0, y - 200.0) for x, y, _ in readings[0]])
    assert 1.5 < offsets.std() < 4.5 and all(h == 0.5 for *_, h in readings[0])
    assert PoseSensor(hard_suite[0], 0.0)((1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
    # A planner still drives on noisy poses, through the same loop into the same rows.
    noisy = run_episode(make_method("astar", MethodOptions()), hard_suite[0], 0, config)
    exact = run_episode(make_method("astar", MethodOptions()), hard_suite[0], 0, EnvConfig())
    # Told a pose 3 px off, the tracker drives off the plan it was given: into a rectangle here.
    assert exact.outcome == "goal" and noisy.outcome == "collision"
    assert noisy.trail != exact.trail


def test_the_first_tasks_of_a_run_start_at_different_methods_and_run_them_all():
    from navbench.evaluation.warming import entry_order

    assert entry_order(0, 7, 1) == entry_order(5, 7, 1) == list(range(7))  # one process
    starts = [entry_order(i, 7, 2)[0] for i in range(4)]
    assert starts == [0, 3, 0, 3]  # two processes begin with different methods
    for i in range(6):
        assert sorted(entry_order(i, 7, 3)) == list(range(7))  # every method, once
    assert entry_order(4, 1, 2) == [0] and entry_order(0, 0, 2) == []


def test_before_a_run_its_workers_each_compile_another_group_of_the_kernels_it_needs():
    from types import SimpleNamespace

    from navbench.evaluation.pool import WorkerPool
    from navbench.evaluation.warming import warm_apart, warm_group
    from navbench.planners.lattice import fewest_steps

    class Recording(WorkerPool):
        def map_unordered(self, function, items):
            self.asked.append([group for group, _ in items])
            return iter([function(item) for item in items])

    scenario = generate_suite(get_profile("hard"), 1, 11).scenarios[0]
    task = SimpleNamespace(scenario=scenario, seed=11, config=EnvConfig(), steps_optimum=True)
    pool = Recording(2)
    pool.asked = []
    warm_apart(pool, [task, task])
    assert pool.asked == [["environment", "shortest path, fewest steps"]]
    assert fewest_steps.cache_info().currsize == 0  # no task finds a warm-up's results
    warm_apart(pool, [task, task])  # compiled already: nothing to share
    unicycle = SimpleNamespace(**{**vars(task), "config": EnvConfig(action="unicycle")})
    warm_apart(pool, [unicycle, unicycle])
    assert len(pool.asked) == 2 and len(pool.compiled) == 4
    alone = Recording(1)
    alone.asked = []
    warm_apart(alone, [task, task])
    assert alone.asked == []
    # A group that fails (a scenario the solver refuses) leaves it to the tasks to record.
    broken = SimpleNamespace(**{**vars(task), "scenario": None})
    for group in ("environment", "shortest path, fewest steps"):
        warm_group((group, broken))
