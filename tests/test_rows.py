"""What a row says: slow or lost, the trajectory metrics, the certified floor on steps, the seed
family, what a policy sees under pose noise; and a results folder whose files agree."""

import csv
import dataclasses
import math

import numpy as np
import pytest

from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.env.sensing.pose import PoseSensor
from navbench.errors import InputError
from navbench.evaluation.episode import EpisodeResult, run_episode
from navbench.evaluation.orchestration import run_into
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.geometry import disc_clearance
from navbench.io import STALE_BANNER, load_episodes
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import Suite, generate_suite
from navbench.scenarios.scenario import save_suite


def _suite(count=3, seed=123, profile="hard-random"):
    return generate_suite(profile, count, seed)


def test_an_episode_past_the_cap_is_the_capped_episode_until_the_cap():
    scenario = _suite(1)[0]
    method = make_method("dwa", MethodOptions())
    capped = run_episode(method, scenario, 1, EnvConfig(max_steps=40))
    extended = run_episode(method, scenario, 1, EnvConfig(max_steps=40), cap_multiplier=3.0)
    longer = run_episode(method, scenario, 1, EnvConfig(max_steps=120))
    assert capped.outcome == extended.outcome == "timeout"
    for name in ("steps", "path_length", "reward", "min_clearance", "final_pose", "trail"):
        assert getattr(extended, name) == getattr(capped, name), name
    assert extended.final_distance == capped.final_distance > 0
    # Driving on is the same as a run with the longer cap.
    assert extended.extended_success == longer.success
    assert extended.extended_steps == (longer.steps if longer.success else None)
    assert capped.extended_success is False and capped.extended_steps is None


def test_the_trajectory_metrics_are_what_their_formulas_say():
    scenario = _suite(1)[0]
    result = run_episode(make_method("astar", MethodOptions()), scenario, 1, EnvConfig())
    assert result.success and result.final_distance == 0.0
    clearances = [
        disc_clearance(p, scenario.robot_radius, scenario.boxes, scenario.arena)
        for p in result.trail
    ]
    assert result.mean_clearance == pytest.approx(np.mean(clearances))
    assert result.mean_clearance >= result.min_clearance
    # Exact motion turns by pi/14 or not at all: the heading changes sum to total_turning.
    assert result.angle_over_length == pytest.approx(result.total_turning / result.path_length)
    assert result.max_turn == pytest.approx(math.pi / 14)
    assert result.min_mover_distance is None and result.near_miss_steps is None


def test_near_misses_are_counted_among_moving_obstacles():
    config = EnvConfig(moving_obstacles=6, obstacle_speed=3.0)
    rows = evaluate(Evaluation(("dwa", "ppo"), _suite(4), config=config, cap_multiplier=1.0))
    assert all(r["min_mover_distance"] is not None for r in rows)
    for r in rows:
        if r["outcome"] == "collision" and r["min_mover_distance"] <= 0:
            assert r["near_miss_steps"] >= 1
    assert any(r["near_miss_steps"] for r in rows)


def test_the_certified_floor_on_steps_and_no_barn_score_off_barns_worlds():
    rows = evaluate(Evaluation(("lattice", "astar", "ppo"), _suite(4)))
    for r in rows:
        floor = r["optimal_steps_lower_bound"]
        assert floor is not None and floor > 0
        assert r["optimal_steps"] >= floor
        if r["success"]:
            assert r["steps"] >= floor  # no method ever beats the floor
        # With OT from the robot's own top speed the clip would saturate (every solved
        # episode 0.5): BARN's score is BARN's worlds' alone.
        assert r["barn_score"] is None
        assert r["seed_family"] == "test"


def test_barn_score_is_run_py_by_hand():
    from navbench.evaluation.measures import BARN_REFERENCE_KEY, barn_formula, barn_score

    # A 12 m reference path: OT = 6 s. AT is clipped to [12 s, 48 s].
    assert barn_formula(True, 12.0, 20.0) == pytest.approx(6 / 20)
    assert barn_formula(True, 12.0, 5.0) == pytest.approx(0.5)  # faster than 2 OT: the cap
    assert barn_formula(True, 12.0, 100.0) == pytest.approx(6 / 48)  # slower than 8 OT
    assert barn_formula(False, 12.0, 20.0) == 0.0
    # Solved episodes of different times score differently: the score tells methods apart.
    assert barn_formula(True, 10.2, 15.0) != barn_formula(True, 10.2, 25.0)
    scenario = dataclasses.replace(_suite(1)[0], extras={BARN_REFERENCE_KEY: 12.0})
    config = EnvConfig(action="unicycle")
    solved = EpisodeResult("goal", steps=100)
    time_s = 100 * config.dt
    assert 12 < time_s < 48
    assert barn_score(solved, scenario, config) == pytest.approx(6 / time_s)
    assert barn_score(solved, _suite(1)[0], config) is None


def test_rows_say_their_seed_family_and_the_summary_flags_development_maps(tmp_path, capsys):
    out = tmp_path / "dev"
    args = ["evaluate", "--algo", "astar", "--episodes", "2", "--seed", "900000"]
    assert main([*args, "--out", str(out), "--no-progress"]) == 0
    rows = load_episodes(str(out / "episodes.csv"))
    assert {r["seed_family"] for r in rows} == {"development"}
    capsys.readouterr()
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0
    assert "2 on development maps: not test results" in capsys.readouterr().err
    assert main(["summary", "--rows", str(out / "episodes.csv"), "--seed-family", "test"]) == 2
    with pytest.raises(SystemExit) as stop:
        main(["summary", "--rows", str(out / "episodes.csv"), "--seed-family", "holdout"])
    assert stop.value.code == 2 and "holdout" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("flag", "value", "named"),
    [
        ("--success-margin", "-0.1", "success equivalence margin"),
        ("--spl-margin", "nan", "spl equivalence margin"),
        ("--cap-multiplier", "0.5", "cap_multiplier"),
    ],
)
def test_a_bad_margin_or_cap_is_refused_before_anything_is_written(
    tmp_path, capsys, flag, value, named
):
    out = tmp_path / "out"
    if flag == "--cap-multiplier":
        command = ["evaluate", "--algo", "astar", "--episodes", "1", "--out", str(out)]
    else:
        command = ["benchmark", "--out", str(out)]
    assert main([*command, flag, value]) == 2
    assert named in capsys.readouterr().err
    assert not (out / "episodes.csv").exists()


def test_a_policy_sees_the_noisy_pose_its_rivals_trackers_are_given():
    scenario = _suite(1)[0]
    config = EnvConfig(pose_noise=3.0, max_steps=5)
    seen = []

    class Recorder:
        def predict(self, obs, episode_start=None, deterministic=True):
            seen.append(obs.copy())
            return 0, None

    result = run_episode(Recorder(), scenario, 1, config)
    sensed = PoseSensor(scenario, config.pose_noise)
    width, height = scenario.arena
    true = [scenario.start, *result.trail[1:]]
    for obs, (x, y) in zip(seen, true):
        nx, ny, _ = sensed((x, y, 0.0))
        assert obs[0] == pytest.approx(2 * nx / width - 1, abs=1e-6)
        assert obs[1] == pytest.approx(2 * ny / height - 1, abs=1e-6)
        assert abs(obs[0] - (2 * x / width - 1)) > 0  # not the true pose
    rows = evaluate(Evaluation(("ppo",), _suite(1), config=config))
    assert "pose: noisy (3 px, the trackers' draws)" in rows[0]["knowledge"]
    assert "training domain: none (nearest:" in rows[0]["knowledge"]


def test_the_gymnasium_environment_observes_the_noisy_pose_the_episode_loop_gives():
    # A user who trains through gym.make with pose noise trains on what evaluation feeds a
    # policy: the same draws, from the scenario's own stream.
    import gymnasium as gym

    scenario = _suite(1)[0]
    config = EnvConfig(pose_noise=3.0, max_steps=6)
    seen = []

    class Recorder:
        def predict(self, obs, episode_start=None, deterministic=True):
            seen.append(obs.copy())
            return 0, None

    run_episode(Recorder(), scenario, 1, config)
    env = gym.make("navbench/Navigation-v0", config=config)
    exact = NavigationEnv(config=dataclasses.replace(config, pose_noise=0.0))
    obs, _ = env.reset(options={"scenario": scenario})
    true, _ = exact.reset(options={"scenario": scenario})
    made = [obs]
    for _ in range(len(seen) - 1):
        made.append(env.step(0)[0])
        true = exact.step(0)[0]
    assert np.array_equal(np.asarray(made), np.asarray(seen))
    assert not np.allclose(made[-1][:2], true[:2])  # the position entries are not the pose's
    assert np.array_equal(made[-1][7:], true[7:])  # the rays are measured from the true pose
    env.close()
    # The batched environment that training steps draws the same.
    from navbench.env.batched import BatchedNavigationEnv

    batch = BatchedNavigationEnv(2, config=config)
    obs, _ = batch.reset(options={"scenarios": [scenario, scenario]})
    rows = [obs]
    for _ in range(len(seen) - 1):
        rows.append(batch.step(np.zeros(2, dtype=np.int64))[0])
    assert np.array_equal(np.asarray(rows)[:, 0], np.asarray(seen))
    assert np.array_equal(np.asarray(rows)[:, 1], np.asarray(seen))


def test_a_second_suite_with_the_same_maps_keeps_the_first_suites_rows(tmp_path):
    suite = _suite(2)
    out = tmp_path / "out"
    for name in ("first", "second"):
        run = Evaluation(("astar",), Suite(name, suite.scenarios))
        run_into(run, out, out / "baselines.csv", 1, False)
    rows = load_episodes(str(out / "episodes.csv"))
    assert sorted(r["suite"] for r in rows) == ["first", "first", "second", "second"]
    summaries = list(csv.DictReader((out / "baselines.csv").open()))
    assert sorted(s["suite"] for s in summaries) == ["first", "second"]


def test_a_replacement_keeps_the_fewest_steps_and_marks_the_report_stale(tmp_path):
    out = tmp_path / "out"
    suite = _suite(2)
    run_into(
        Evaluation(("astar",), suite, optimal_steps=True), out, out / "baselines.csv", 1, False
    )
    before = {r["scenario_id"]: r for r in load_episodes(str(out / "episodes.csv"))}
    (out / "report.html").write_text("<html><body><h1>navbench report</h1></body></html>")
    # The same method on the same maps, without --optimal-steps: the rows are replaced (another
    # run), but what the scenario's search found stays.
    run_into(Evaluation(("astar",), suite), out, out / "baselines.csv", 1, False)
    after = {r["scenario_id"]: r for r in load_episodes(str(out / "episodes.csv"))}
    assert len(after) == 2
    for sid, row in after.items():
        assert row["run_id"] != before[sid]["run_id"]
        assert row["optimal_steps"] == before[sid]["optimal_steps"] is not None
        assert row["steps_ratio"] == pytest.approx(before[sid]["steps_ratio"])
    # The first run's rows are all replaced: baselines.csv holds only the second's summary.
    summaries = list(csv.DictReader((out / "baselines.csv").open()))
    assert [s["run_id"] for s in summaries] == [next(iter(after.values()))["run_id"]]
    page = (out / "report.html").read_text()
    assert page.count(STALE_BANNER) == 1 and "navbench report --rows" in page


def test_evaluate_does_not_write_into_the_main_jobs_folder_by_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    save_suite(_suite(1), tmp_path / "suite.json")
    args = ["evaluate", "--algo", "astar", "--scenarios", "suite.json", "--no-progress"]
    assert main(args) == 0
    assert (tmp_path / "results" / "evaluate" / "episodes.csv").exists()
    assert not (tmp_path / "results" / "episodes.csv").exists()


@pytest.mark.slow
def test_a_first_run_times_the_method_not_the_compiler():
    # A cold Numba cache: the first run compiles every kernel (seconds, for D* Lite), the
    # second finds them cached. Each worker's untimed warm-up keeps the compile out of the
    # timing columns, so the means agree within noise (a compile would make them differ a
    # thousandfold).
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[1] / "benchmarks" / "first_run.py"
    spec = importlib.util.spec_from_file_location("first_run", path)
    first_run = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(first_run)
    timings = first_run.compare("dstar_lite,lattice", 3, [])
    for column, methods in timings.items():
        assert set(methods) == {"dstar_lite", "lattice"}, column
        for method, (first, warm) in methods.items():
            assert first[1] < 5 * warm[1] + 0.05, (column, method, first, warm)


def test_a_recipe_runs_each_training_seed_and_its_rows_say_which(tmp_path):
    suite = _suite(2)
    shipped = Evaluation(("ppo", "astar"), suite)
    recipe = Evaluation(("ppo", "astar"), suite, training_seeds="all")
    # One model by default: the run and its rows are what they always were.
    assert [e[0] for e in shipped.entries()] == ["ppo", "astar"]
    assert len(recipe.entries()) == 4 and recipe.run_id() != shipped.run_id()
    rows = evaluate(recipe)
    seeds = [r["training_seed"] for r in rows if r["algorithm"] == "ppo"]
    assert seeds == [3, 3, 4, 4, 5, 5]
    hashes = {r["training_seed"]: r["config_hash"] for r in rows if r["algorithm"] == "ppo"}
    assert len(set(hashes.values())) == 3 and hashes[4] == shipped.config_hash("ppo")
    assert all(r["training_seed"] is None for r in rows if r["algorithm"] == "astar")
    # The shipped seed's rows are the default run's.
    again = {
        (r["scenario_id"], r["success"], r["path_length"])
        for r in evaluate(shipped)
        if r["algorithm"] == "ppo"
    }
    assert again == {
        (r["scenario_id"], r["success"], r["path_length"])
        for r in rows
        if r["algorithm"] == "ppo" and r["training_seed"] == 4
    }
    # A results folder takes both: the seeds pool under one label by design.
    out = tmp_path / "out"
    assert (
        main(["evaluate", "--algo", "ppo", "--episodes", "2", "--out", str(out), "--no-progress"])
        == 0
    )
    argv = ["evaluate", "--algo", "ppo", "--episodes", "2", "--training-seeds", "all"]
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    written = load_episodes(str(out / "episodes.csv"))
    assert sorted(r["training_seed"] for r in written) == [3, 3, 4, 4, 5, 5]
    with pytest.raises(InputError, match="training_seeds must be one of shipped, all"):
        Evaluation(("ppo",), suite, training_seeds="some")


def test_a_results_folder_refuses_rows_of_another_protocol_version(tmp_path, capsys):
    from navbench.schema import PROTOCOL_VERSION

    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "astar", "--episodes", "2", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    episodes = out / "episodes.csv"
    rows = list(csv.DictReader(episodes.open()))
    assert {r["protocol_version"] for r in rows} == {str(PROTOCOL_VERSION)}
    # The same folder written by a navbench whose rows were of another protocol.
    header = list(rows[0])
    with episodes.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=header, lineterminator="\n")
        writer.writeheader()
        writer.writerows(dict(r, protocol_version="1") for r in rows)
    older = episodes.read_text()
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "protocol version 1" in err and f"writes protocol version {PROTOCOL_VERSION}" in err
    assert episodes.read_text() == older  # left untouched
