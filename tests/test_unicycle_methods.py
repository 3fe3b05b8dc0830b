"""The field's controllers on the unicycle: Regulated Pure Pursuit, DWA in velocity space,
MPPI; the rows in metres and seconds; the refusals of a method or model of the other robot."""

import csv
import dataclasses
import math

import numpy as np
import pytest

from navbench.cli import main
from navbench.controllers.dwa_velocity import VelocityWindow
from navbench.controllers.pure_pursuit import RegulatedPurePursuit
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.geometry import clearance
from navbench.model_cards import shipped_model
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import Scenario, generate_suite

UNICYCLE = EnvConfig(action="unicycle")


def _drive(follower, scenario, config, steps=400):
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(follower.act(env.pose, env.velocity))
        x, y, _ = env.pose
        room = clearance(x, y, scenario.robot_radius, scenario.boxes, len(scenario.boxes),
                         *scenario.arena)  # fmt: skip
        assert room >= 0.0
        if terminated or truncated:
            return info["outcome"], env
    return "running", env


def test_pure_pursuit_follows_a_straight_plan_at_full_speed():
    scenario = Scenario("line", (40.0, 100.0), (600.0, 100.0), (), arena_width=640.0,
                        arena_height=200.0)  # fmt: skip
    follower = RegulatedPurePursuit([(40.0, 100.0), (600.0, 100.0)], scenario, UNICYCLE)
    outcome, env = _drive(follower, scenario, UNICYCLE)
    assert outcome == "goal"
    # Full speed (22 px/s) almost all the way: the approach slows only the last 30 cm.
    distance = 600.0 - 18.0 - 40.0
    assert env._robots.state.steps[0] * UNICYCLE.dt < 1.1 * distance / 22.0 + 2.0
    assert abs(env.pose[1] - 100.0) < 1e-6


def test_pure_pursuit_turns_a_right_angle_and_hugs_a_corner_without_touching_it():
    block = (100.0, 0.0, 100.0, 200.0)  # x, y, width, height
    # A 90-degree turn below the block, then up its face 2 px off the grown face.
    square = Scenario("square", (40.0, 230.0), (214.0, 40.0), (block,), arena_width=300.0,
                      arena_height=300.0)  # fmt: skip
    path = [(40.0, 230.0), (214.0, 230.0), (214.0, 40.0)]
    outcome, env = _drive(RegulatedPurePursuit(path, square, UNICYCLE), square, UNICYCLE)
    assert outcome == "goal" and env.pose[0] > 200.0 + 12.0  # up the face, not round it
    # The exact optimum's plan touches the grown corner: pursuit cuts toward the block, and
    # only its check of the granted arc keeps it clear (without it, it hits the corner).
    hug = Scenario("hug", (40.0, 230.0), (260.0, 40.0), (block,), arena_width=320.0,
                   arena_height=300.0)  # fmt: skip
    plan = make_method("optimal", MethodOptions()).plan(hug, 0, None)
    outcome, _ = _drive(RegulatedPurePursuit(plan.path, hug, UNICYCLE), hug, UNICYCLE)
    assert outcome == "goal"


def test_every_planner_reaches_the_goals_of_hard_maps_through_pure_pursuit():
    suite = generate_suite("hard", 6, 1000)
    for algo in ("optimal", "astar", "astar_replan"):
        method = make_method(algo, MethodOptions())
        outcomes = [run_episode(method, s, 0, UNICYCLE).outcome for s in suite.scenarios]
        assert outcomes.count("goal") >= 5, (algo, outcomes)


def test_the_dynamic_window_holds_only_reachable_velocities():
    config = dataclasses.replace(UNICYCLE, a_max=0.4, alpha_max=1.0, v_max=0.5, omega_max=2.0)
    window = VelocityWindow(config, 12.0, (400.0, 300.0), lambda x, y: math.hypot(x, y))
    px = 1 / config.metres_per_px
    for v, omega in [(0.0, 0.0), (20.0, 1.5), (50.0, -2.0), (45.0, 0.3)]:
        speeds, rates = window.window((v, omega))
        assert speeds.min() >= max(0.0, v - 0.4 * px * config.dt) - 1e-9
        assert speeds.max() <= min(0.5 * px, v + 0.4 * px * config.dt) + 1e-9
        assert rates.min() >= max(-2.0, omega - 1.0 * config.dt) - 1e-9
        assert rates.max() <= min(2.0, omega + 1.0 * config.dt) + 1e-9


def test_dwa_and_mppi_reach_the_goal_in_an_empty_arena_and_mppi_repeats_itself():
    scenario = Scenario("empty", (40.0, 150.0), (560.0, 150.0), (), arena_width=600.0,
                        arena_height=300.0)  # fmt: skip
    for algo in ("dwa", "mppi"):
        method = make_method(algo, MethodOptions())
        first = run_episode(method, scenario, 0, UNICYCLE)
        assert first.outcome == "goal", algo
    again = run_episode(make_method("mppi", MethodOptions()), scenario, 0, UNICYCLE)
    assert again.trail == first.trail  # seeded by the scenario, not the process


def test_unicycle_rows_are_in_metres_and_seconds(tmp_path):
    out = tmp_path / "out"
    args = ["evaluate", "--algo", "astar,dwa", "--episodes", "2", "--no-progress"]
    assert main([*args, "--env", "action=unicycle", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert {r["length_unit"] for r in rows} == {"m"} and {r["action"] for r in rows} == {"unicycle"}
    for r in rows:
        assert r["outcome"] == "goal"
        # The 7.68 m arena: paths of a few metres, times of tens of seconds.
        assert 3.0 < float(r["path_length"]) < 12.0
        assert float(r["time_s"]) == pytest.approx(int(r["steps"]) * 0.25)
        optimal_time = float(r["optimal_length"]) / 0.22
        assert float(r["time_ratio"]) == pytest.approx(float(r["time_s"]) / optimal_time)
        assert float(r["optimality_ratio"]) == pytest.approx(
            float(r["path_length"]) / float(r["optimal_length"])
        )
    primitives = tmp_path / "primitives"
    assert main([*args, "--out", str(primitives)]) == 0
    row = next(csv.DictReader((primitives / "episodes.csv").open()))
    assert row["length_unit"] == "px" and float(row["time_s"]) == int(row["steps"]) * 0.25


@pytest.mark.parametrize(
    ("algo", "env", "message"),
    [
        # The primitives' shipped model, given the unicycle.
        (
            "ppo",
            ["--env", "action=unicycle", "--model", str(shipped_model("ppo"))],
            "trained for action=primitives",
        ),
        ("mppi", [], "action=unicycle"),
        ("lattice", ["--env", "action=unicycle"], "no unicycle variant"),
    ],
)
def test_a_method_of_the_other_robot_is_refused_before_anything_is_written(
    tmp_path, capsys, algo, env, message
):
    out = tmp_path / "out"
    args = ["evaluate", "--algo", algo, "--episodes", "1", "--no-progress", "--out", str(out)]
    assert main([*args, *env]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_named_robots_and_lidars_fill_fields_beneath_the_ones_set():
    env = NavigationEnv(config={"robot": "turtlebot3_burger", "lidar": "ust_10lx", "v_max": 0.15})
    cfg = env.config
    assert cfg.action == "unicycle" and cfg.v_max == 0.15 and cfg.omega_max == 2.84
    assert cfg.n_rays == 1081 and cfg.ray_range == pytest.approx(1000.0)
    assert cfg.lidar_fov == pytest.approx(math.radians(270))
    obs, _ = env.reset(seed=1)
    assert obs.shape == (5 + 1081,) and np.all((obs >= -1) & (obs <= 1))
    with pytest.raises(Exception, match="robot must be one of"):
        NavigationEnv(config={"robot": "tank"})


def test_the_jackal_runs_at_barns_dwa_limits_and_is_no_primitives_robot():
    env = NavigationEnv(config={"robot": "jackal", "lidar": "jackal_lms1xx"})
    cfg = env.config
    assert (cfg.action, cfg.v_min, cfg.v_max, cfg.omega_max) == ("unicycle", 0.0, 0.5, 1.57)
    assert (cfg.a_max, cfg.alpha_max) == (10.0, 20.0)
    assert cfg.n_rays == 720 and cfg.ray_range == pytest.approx(2000.0)
    assert cfg.lidar_fov == pytest.approx(math.radians(270))
    with pytest.raises(InputError, match="robot=jackal is a unicycle robot"):
        NavigationEnv(config={"robot": "jackal", "action": "primitives"})


@pytest.mark.parametrize(
    ("flag", "message"),
    [
        ("--mppi-samples=0", "mppi.samples"),
        ("--mppi-horizon=0", "mppi.horizon"),
        ("--mppi-temperature=-1", "mppi.temperature"),
    ],
)
def test_impossible_mppi_settings_are_refused_before_anything_is_written(
    tmp_path, capsys, flag, message
):
    out = tmp_path / "out"
    args = ["evaluate", "--algo", "mppi", "--env", "action=unicycle", "--episodes", "1"]
    assert main([*args, flag, "--no-progress", "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_a_unicycle_failure_is_replayed_with_the_unicycle_s_own_policy():
    from navbench.evaluation.replay import replay

    scenario = generate_suite("hard", 1, 71).scenarios[0]
    replayed = replay(scenario, ("ppo",), MethodOptions(), UNICYCLE)["ppo"]
    assert replayed.outcome == "goal" and len(replayed.trail) > 1
