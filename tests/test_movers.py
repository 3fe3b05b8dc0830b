"""Moving obstacles: exact bounces, no tunnelling, no overlap, the same motions for every
method, solvable at the start."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import box_scenario
from navbench.env.config import EnvConfig
from navbench.env.layout import OBS_RAYS
from navbench.env.navigation import NavigationEnv
from navbench.errors import InputError
from navbench.geometry import point_box_distance
from navbench.scenarios import generate_scenario, get_profile
from navbench.scenarios.solvability import proven_solvable

RANDOM_HARD = get_profile("hard-random")


def _env(count: int, speed: float, **fields: float) -> NavigationEnv:
    return NavigationEnv(config={"moving_obstacles": count, "obstacle_speed": speed, **fields})


def _gaps(env: NavigationEnv) -> list[float]:
    """The robot's surface distance to every moving obstacle, computed here from the boxes."""
    x, y, _ = env.pose
    r = env.scenario.robot_radius
    return [point_box_distance(x, y, *b) - r for b in env.moving_obstacles]


def _inside_rectangle(box: np.ndarray, obstacles: np.ndarray) -> bool:
    """Whether ``box`` overlaps the interior of a rectangle by more than rounding."""
    for o in obstacles:
        depth_x = min(box[2], o[2]) - max(box[0], o[0])
        depth_y = min(box[3], o[3]) - max(box[1], o[1])
        if depth_x > 1e-6 and depth_y > 1e-6:
            return True
    return False


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    seed=st.integers(0, 10_000),
    speed=st.sampled_from([0.5, 2.0, 7.0, 23.0, 61.0, 150.0]),
    actions=st.lists(st.integers(0, 2), min_size=50, max_size=200),
)
def test_robot_never_overlaps_a_moving_obstacle_and_squares_stay_clear(seed, speed, actions):
    env = _env(4, speed)
    env.reset(options={"scenario": generate_scenario(RANDOM_HARD, seed)})
    boxes = env.scenario.boxes
    width, height = env.scenario.arena
    for action in actions:
        before = env.moving_obstacles
        _, _, terminated, truncated, info = env.step(action)
        gaps = _gaps(env)
        assert min(gaps) >= -1e-9, "the robot overlaps a moving obstacle"
        for box in env.moving_obstacles:
            assert not _inside_rectangle(box, boxes), "a square entered a rectangle"
            assert box[0] >= -1e-9 and box[1] >= -1e-9
            assert box[2] <= width + 1e-9 and box[3] <= height + 1e-9
        # No square moves farther than its speed in a step (bounces only fold the path).
        travel = np.hypot(*(env.moving_obstacles[:, :2] - before[:, :2]).T)
        assert travel.max() <= speed + 1e-9
        if info["outcome"] == "collision":
            # A collision is a contact, with a wall, a rectangle or a moving obstacle.
            assert info["clearance"] == pytest.approx(0.0, abs=1e-4)
        if terminated or truncated:
            break


@pytest.mark.parametrize("speed", [5.0, 40.0, 100.0, 1000.0])
def test_a_fast_square_hits_a_turning_robot_rather_than_jump_over_it(speed):
    env = _env(1, speed)
    env.reset(options={"scenario": box_scenario(start=(400.0, 288.0), goal=(700.0, 500.0))})
    robots = env._robots
    # A square 60 px to the left of the robot heading straight at it: at speeds above 60 + 24
    # + 24 it would be past the robot after one step if motion were not swept.
    robots.movers.boxes[0, 0] = (328.0, 276.0, 352.0, 300.0)
    robots.movers.velocity[0, 0] = (speed, 0.0)
    outcome = None
    for _ in range(100):
        _, _, terminated, _, info = env.step(1)  # turning in place
        assert min(_gaps(env)) >= -1e-9
        if terminated:
            outcome = info["outcome"]
            break
    assert outcome == "collision"
    assert min(_gaps(env)) == pytest.approx(0.0, abs=1e-4)
    assert env.pose[:2] == (400.0, 288.0)


def test_a_square_bounces_off_a_rectangle_and_a_wall_exactly():
    env = _env(1, 10.0)
    scenario = box_scenario([(500, 200, 40, 200)], start=(60.0, 60.0), goal=(60.0, 500.0))
    env.reset(options={"scenario": scenario})
    robots = env._robots
    robots.movers.boxes[0, 0] = (400.0, 276.0, 424.0, 300.0)  # centre (412, 288), heading +x
    robots.movers.velocity[0, 0] = (10.0, 0.0)
    centres = []
    for _ in range(20):
        env.step(1)
        box = env.moving_obstacles[0]
        centres.append(0.5 * (box[0] + box[2]))
    # The face at x = 500 stops the square's right edge at 500 (centre 488): 412 -> 482 in 7
    # steps, then 6 px on to the face and 4 px back within the 8th step.
    assert centres[6] == pytest.approx(482.0)
    assert centres[7] == pytest.approx(484.0)
    assert max(centres) <= 488.0 + 1e-9
    assert env.obstacle_velocities[0, 0] == pytest.approx(-10.0)


def test_two_methods_meet_identical_obstacle_motions_and_noise():
    scenario = generate_scenario(RANDOM_HARD, 77)
    fields = {"ray_noise": 2.0, "motion_noise_step": 0.5}
    envs = [_env(4, 3.0, **fields), _env(4, 3.0, **fields)]
    for env in envs:
        env.reset(options={"scenario": scenario})
    rng = np.random.default_rng(1)
    steps = 0
    for _ in range(150):
        done = False
        for env, action in zip(envs, (1, int(rng.integers(0, 3)))):  # different actions
            _, _, terminated, truncated, _ = env.step(action)
            done |= terminated or truncated
        if done:
            break
        steps += 1
        assert np.array_equal(envs[0].moving_obstacles, envs[1].moving_obstacles)
        assert envs[0]._robots.noise.keys[0] == envs[1]._robots.noise.keys[0]
    assert steps > 20
    # Another scenario moves its squares differently.
    other = _env(4, 3.0)
    other.reset(options={"scenario": generate_scenario(RANDOM_HARD, 78)})
    assert not np.array_equal(other.moving_obstacles, envs[0].moving_obstacles)


def test_moving_obstacles_start_where_the_map_stays_solvable():
    env = _env(6, 2.0)
    for seed in range(40):
        scenario = generate_scenario(RANDOM_HARD, seed)
        env.reset(options={"scenario": scenario})
        frozen = np.vstack([scenario.boxes, env.moving_obstacles])
        assert proven_solvable(
            frozen,
            scenario.arena,
            scenario.robot_radius,
            scenario.start,
            scenario.goal,
            scenario.goal_radius,
        ), seed
        assert min(_gaps(env)) > 2 * scenario.robot_radius


def test_the_rays_see_moving_obstacles():
    env = _env(1, 0.0)
    env.reset(options={"scenario": box_scenario(start=(400.0, 288.0), goal=(700.0, 500.0))})
    env._robots.movers.boxes[0, 0] = (450.0, 276.0, 474.0, 300.0)
    obs, *_ = env.step(1)
    obs, *_ = env.step(2)  # back to heading 0: the first ray looks at the square
    assert obs[OBS_RAYS] * 240.0 == pytest.approx(50.0, abs=1e-4)


@pytest.mark.parametrize(
    "fields, named",
    [
        ({"moving_obstacles": -1}, "moving_obstacles"),
        ({"moving_obstacles": 2.5}, "moving_obstacles"),
        ({"moving_obstacles": 1000}, "moving_obstacles"),
        ({"moving_obstacles": 4, "obstacle_speed": math.nan}, "obstacle_speed"),
        ({"moving_obstacles": 4, "obstacle_speed": -2.0}, "obstacle_speed"),
        ({"moving_obstacles": 4, "obstacle_size": math.inf}, "obstacle_size"),
        ({"moving_obstacles": 30, "obstacle_size": 200.0}, "do not fit"),
    ],
)
def test_bad_moving_obstacle_settings_are_refused(fields, named):
    with pytest.raises(InputError, match=named):
        EnvConfig(**fields)


def test_a_crowded_scenario_names_what_does_not_fit():
    env = _env(32, 2.0, obstacle_size=40.0)
    with pytest.raises(InputError, match="moving_obstacles=32: only"):
        env.reset(options={"scenario": generate_scenario("hard", 1)})


def test_a_suite_too_crowded_for_its_moving_obstacles_is_refused_before_any_work(tmp_path, capsys):
    from navbench.cli import main

    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "dwa", "--episodes", "3", "--no-progress", "--out", str(out)]
    crowded = ["--env", "moving_obstacles=32", "--env", "obstacle_size=40"]
    assert main([*argv, *crowded]) == 2
    assert "moving_obstacles=32: only" in capsys.readouterr().err
    assert not out.exists()


def test_the_check_before_any_work_places_the_movers_as_a_stepping_batch_does():
    # The check builds a batch that only places (its step is never compiled): it must place
    # every mover where the episode's own batch does, so that what it refuses is what fails.
    from navbench.env.robot.dynamics import RobotBatch

    config = EnvConfig(moving_obstacles=6, obstacle_size=24.0)
    placing, stepping = RobotBatch(1, config, stepping=False), RobotBatch(1, config)
    assert not hasattr(placing, "_step") and hasattr(stepping, "_step")
    for seed in range(5):
        scenario = generate_scenario("hard", seed)
        for robots in (placing, stepping):
            robots._load_boxes(0, scenario)
            robots._place_movers(0, scenario)
        np.testing.assert_array_equal(placing.movers.boxes, stepping.movers.boxes)
        assert placing.movers.count[0] == stepping.movers.count[0] == 6
