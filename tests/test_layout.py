"""The compiled step's layouts: each named index reads what its name says, the card agrees,
and the step's trajectories are the ones recorded before the kernel's inputs had names."""

import hashlib
import math
import re

import numpy as np
import pytest

from navbench.env import parameters
from navbench.env.batched import BatchedNavigationEnv
from navbench.env.config import REWARD_TERMS, WEIGHT_FIELDS, EnvConfig, RewardWeights
from navbench.env.layout import (
    FEATURE_NAMES,
    OBS_COS,
    OBS_GOAL_DISTANCE,
    OBS_GOAL_X,
    OBS_GOAL_Y,
    OBS_RAYS,
    OBS_SIN,
    OBS_X,
    OBS_Y,
    observation_low,
)
from navbench.env.navigation import NavigationEnv
from navbench.scenarios import Scenario


def test_each_parameter_index_reads_the_configuration_field_it_names():
    # Every field a distinct value, so that two swapped entries cannot both read right.
    config = EnvConfig(
        forward_step=6.25,
        turn_angle=0.3,
        ray_range=250.0,
        max_steps=333,
        ray_noise=1.5,
        ray_dropout=0.07,
        motion_noise_step=0.4,
        motion_noise_turn=0.03,
        obstacle_size=30.0,
        reward=RewardWeights(progress_distance="geodesic", geodesic_cell=5.0, geodesic_heading=1),
        action="unicycle",
        v_min=-0.1,
        v_max=0.5,
        omega_max=1.5,
        a_max=2.0,
        alpha_max=3.0,
        dt=0.2,
        metres_per_px=0.025,
        pedestrians_occluded=True,
    )
    vector = parameters.parameter_vector(config)
    assert vector.shape == (len(parameters.PARAMETERS),)
    expected = {
        "P_FORWARD": 6.25,
        "P_TURN": 0.3,
        "P_RANGE": 250.0,
        "P_MAX_STEPS": 333.0,
        "P_GEODESIC": 1.0,
        "P_CELL": 5.0,
        "P_HEADING": 1.0,
        "P_NOISY": 1.0,
        "P_RAY_NOISE": 1.5,
        "P_DROPOUT": 0.07,
        "P_STEP_NOISE": 0.4,
        "P_TURN_NOISE": 0.03,
        "P_HALF_SIZE": 15.0,
        # The unicycle's limits in px and seconds: 0.5 m/s at 2.5 cm/px is 20 px/s.
        "P_STEP_REACH": 4.0,
        "P_ROBOT_FRAME": 1.0,
        "P_V_MIN": -4.0,
        "P_V_MAX": 20.0,
        "P_SPEED": 20.0,
        "P_OMEGA_MAX": 1.5,
        "P_A_MAX": 80.0,
        "P_ALPHA_MAX": 3.0,
        "P_DT": 0.2,
        "P_OCCLUDED": 1.0,
    }
    indices = {name: getattr(parameters, name) for name in dir(parameters) if name[:2] == "P_"}
    assert indices.keys() == expected.keys()
    assert sorted(indices.values()) == list(range(len(parameters.PARAMETERS)))
    for name, value in expected.items():
        assert vector[indices[name]] == value, name


def test_each_weight_and_term_index_is_the_position_of_its_name():
    # Distinct values, each a fraction (two of them must be).
    weights = RewardWeights(**{name: (k + 1) / 64 for k, name in enumerate(WEIGHT_FIELDS)})
    vector = weights.as_array()
    for attr in dir(parameters):
        if attr.startswith("W_"):
            name = attr[2:].lower()
            assert vector[getattr(parameters, attr)] == getattr(weights, name), attr
        elif attr.startswith("T_"):
            assert REWARD_TERMS[getattr(parameters, attr)] == attr[2:].lower(), attr
    named = {a for a in dir(parameters) if a.startswith("W_")}
    assert len(named) == len(WEIGHT_FIELDS)


def test_the_observation_holds_each_feature_at_its_named_index():
    scenario = Scenario(
        "layout",
        start=(100.0, 400.0),
        goal=(500.0, 100.0),
        obstacles=((300.0, 250.0, 40.0, 40.0),),
        start_heading=0.7,
    )
    env = NavigationEnv()
    obs, _ = env.reset(options={"scenario": scenario})
    width, height = scenario.arena
    gx, gy = 400.0, -300.0
    assert obs[OBS_X] == np.float32(2 * 100.0 / width - 1)
    assert obs[OBS_Y] == np.float32(2 * 400.0 / height - 1)
    assert obs[OBS_COS] == np.float32(math.cos(0.7))
    assert obs[OBS_SIN] == np.float32(math.sin(0.7))
    assert obs[OBS_GOAL_DISTANCE] == np.float32(500.0 / math.hypot(width, height))
    assert obs[OBS_GOAL_X] == np.float32(gx / 500.0)
    assert obs[OBS_GOAL_Y] == np.float32(gy / 500.0)
    assert np.array_equal(env.rays, obs[OBS_RAYS:].astype(np.float64) * 240.0)
    assert obs.shape == (OBS_RAYS + 24,)
    assert np.array_equal(env.observation_space.low, observation_low(24))


def test_the_card_lists_the_observation_in_the_layout_order():
    card = NavigationEnv.__doc__
    section = card.split("## Observation Space")[1].split("## Rewards")[0]
    rows = re.findall(r"^\s*\| (\d+(?: \+ i)?) \| (.+?) \|", section, flags=re.M)
    assert [index for index, _ in rows] == [*map(str, range(OBS_RAYS)), f"{OBS_RAYS} + i"]
    words = {
        "x": "x, scaled",
        "y": "y, scaled",
        "cos_heading": "cos(heading)",
        "sin_heading": "sin(heading)",
        "goal_distance": "distance to the goal",
        "goal_x": "x of the unit vector to the goal",
        "goal_y": "y of the unit vector to the goal",
    }
    for (_, meaning), name in zip(rows, FEATURE_NAMES):
        assert meaning.startswith(words[name]), (name, meaning)


#: Random-action rollouts of the batched step, hashed: observations, rewards, flags, poses,
#: terms and clearances. Recorded before the kernel's inputs were grouped and named; a change
#: of any bit of any trajectory changes them. (They hold on the x86-64 machines navbench is
#: measured on; another platform's libm may round a cosine differently.)
ROLLOUTS = {
    "default": ({}, None, "e8feddfc836bf943"),
    "noise and movers": (
        {
            "ray_noise": 2.0,
            "ray_dropout": 0.05,
            "motion_noise_step": 0.5,
            "motion_noise_turn": 0.02,
            "moving_obstacles": 4,
            "obstacle_speed": 2.0,
        },
        None,
        "266d5d59abdad16c",
    ),
    "geodesic, random tasks": (
        {
            "reward": {
                "progress_distance": "geodesic",
                "geodesic_heading": 0.1,
                "clearance_margin": 6.0,
            }
        },
        "random",
        "414043fb442372ed",
    ),
}


@pytest.mark.parametrize("name", ROLLOUTS)
def test_the_step_gives_the_recorded_trajectories_bit_for_bit(name):
    overrides, task, expected = ROLLOUTS[name]
    env = BatchedNavigationEnv(4, config=overrides or None, task=task)
    obs, _ = env.reset(seed=[5, 6, 7, 8])
    rng = np.random.default_rng(3)
    digest = hashlib.sha256(obs.tobytes())
    robots = env.robots
    for _ in range(500):
        obs, reward, terminated, truncated, _ = env.step(rng.integers(0, 3, 4))
        for array in (obs, reward, terminated, truncated):
            digest.update(np.ascontiguousarray(array).tobytes())
        for array in (robots.state.pose, robots.result.terms, robots.state.clearance):
            digest.update(np.ascontiguousarray(array).tobytes())
    assert digest.hexdigest()[:16] == expected


def test_a_batch_copied_or_pickled_steps_on_its_own_arrays():
    import copy
    import pickle

    env = BatchedNavigationEnv(2)
    env.reset(seed=[1, 2])
    robots = env.robots
    for duplicate in (copy.deepcopy, lambda r: pickle.loads(pickle.dumps(r))):
        twin = duplicate(robots)
        before = robots.state.pose.copy()
        twin.step(np.zeros(2, dtype=np.int64))
        assert np.array_equal(robots.state.pose, before)  # the original did not move
        robots.step(np.zeros(2, dtype=np.int64))
        assert np.array_equal(robots.state.pose, twin.state.pose)
