"""The environment contract: checkers, determinism, dynamics, reward terms and the card."""

import dataclasses
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import navbench
from helpers import box_scenario, ray_grazes, ray_march
from navbench.env.config import REWARD_TERMS, EnvConfig, RewardWeights
from navbench.env.layout import OBS_RAYS
from navbench.env.navigation import NavigationEnv
from navbench.errors import InputError
from navbench.scenarios import PROFILES, generate_scenario

PROFILE_NAMES = list(PROFILES)


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("difficulty", PROFILE_NAMES)
def test_gymnasium_env_checker_passes_without_warnings(difficulty, render_mode):
    env = gym.make(navbench.ENV_ID, difficulty=difficulty, render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


@pytest.mark.parametrize("difficulty", PROFILE_NAMES)
def test_sb3_env_checker_passes_without_warnings(difficulty):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(NavigationEnv(difficulty=difficulty), warn=True)


def test_registered_id_builds_every_profile():
    for difficulty in PROFILE_NAMES:
        env = gym.make(navbench.ENV_ID, difficulty=difficulty)
        obs, info = env.reset(seed=0)
        assert obs.shape == (31,) and obs.dtype == np.float32
        assert len(info["scenario"].obstacles) == PROFILES[difficulty].obstacle_count


def rollout(env, seed, actions):
    obs, info = env.reset(seed=seed)
    frames = [(obs.copy(), 0.0, False, False, info["scenario"].content_hash)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        frames.append((obs.copy(), reward, terminated, truncated, None))
        if terminated or truncated:
            obs, info = env.reset()
            frames.append((obs.copy(), 0.0, False, False, info["scenario"].content_hash))
    return frames


def test_same_seed_gives_identical_trajectories():
    actions = np.random.default_rng(7).integers(0, 3, 600)
    a = rollout(NavigationEnv(), 42, actions)
    b = rollout(NavigationEnv(), 42, actions)
    assert len(a) == len(b)
    for fa, fb in zip(a, b):
        assert np.array_equal(fa[0], fb[0]) and fa[1:] == fb[1:]
    c = rollout(NavigationEnv(), 43, actions)
    assert a[0][4] != c[0][4]


def test_reset_scenario_option_plays_that_scenario(hard_suite):
    env = NavigationEnv()
    scenario = hard_suite[3]
    obs, info = env.reset(options={"scenario": scenario})
    assert info["scenario"] is scenario
    assert env.pose == (*scenario.start, scenario.start_heading)
    assert obs[0] == pytest.approx(2 * scenario.start[0] / 768 - 1)
    with pytest.raises(InputError, match="Scenario"):
        env.reset(options={"scenario": "hard-3"})


def test_generated_maps_are_regenerated_from_their_recorded_seed():
    env = NavigationEnv(difficulty="medium")
    _, info = env.reset(seed=5)
    scenario = info["scenario"]
    assert generate_scenario("medium", scenario.seed) == scenario


def test_observation_layout_follows_the_design():
    env = NavigationEnv()
    scenario = box_scenario(start=(100.0, 288.0), goal=(400.0, 288.0))
    obs, _ = env.reset(options={"scenario": scenario})
    assert obs[:7] == pytest.approx([2 * 100 / 768 - 1, 0.0, 1.0, 0.0, 300 / 960, 1.0, 0.0])
    rays = obs[7:] * 240
    assert rays[12] == pytest.approx(100.0)  # straight back to the left wall
    assert rays[0] == pytest.approx(240.0)  # nothing within range ahead
    assert rays[6] == pytest.approx(240.0)  # 90 degrees: y + 240 < 576
    assert env.observation_space.contains(obs)


def test_forward_moves_one_step_and_turns_rotate():
    env = NavigationEnv()
    env.reset(options={"scenario": box_scenario()})
    env.step(0)
    assert env.pose[:2] == pytest.approx((106.0, 288.0))
    env.step(1)
    assert env.pose[2] == pytest.approx(math.pi / 14)
    env.step(2)
    env.step(2)
    assert env.pose[2] == pytest.approx(-math.pi / 14)


def test_collision_stops_at_contact_and_terminates():
    env = NavigationEnv()
    env.reset(options={"scenario": box_scenario(obstacles=[(130, 250, 40, 80)])})
    outcomes = []
    for _ in range(10):
        _, _, terminated, truncated, info = env.step(0)
        outcomes.append(info["outcome"])
        if terminated:
            break
    assert terminated and not truncated and info["outcome"] == "collision"
    assert env.pose[0] == pytest.approx(130 - 12, abs=1e-5)
    assert info["clearance"] >= 0 and info["clearance"] < 1e-5
    assert info["reward_terms"]["terminal"] == -1.0
    assert not info["is_success"]


def test_reaching_the_goal_terminates_with_success():
    env = NavigationEnv()
    env.reset(options={"scenario": box_scenario(start=(100.0, 288.0), goal=(130.0, 288.0))})
    steps = 0
    while True:
        steps += 1
        _, _, terminated, truncated, info = env.step(0)
        if terminated or truncated:
            break
    # The centre must come within 18 px of x = 130: after two 6 px steps it is at 112.
    assert steps == 2 and terminated and info["is_success"] and info["outcome"] == "goal"
    assert info["reward_terms"]["terminal"] == 1.0


def test_truncated_at_the_step_limit():
    env = NavigationEnv(config=EnvConfig(max_steps=5))
    env.reset(options={"scenario": box_scenario()})
    results = [env.step(1) for _ in range(5)]
    assert [r[2:4] for r in results] == [(False, False)] * 4 + [(False, True)]
    assert [r[4]["outcome"] for r in results] == [None] * 4 + ["timeout"]


def test_reward_is_the_sum_of_its_reported_terms():
    env = NavigationEnv()
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(int(rng.integers(3)))
        assert tuple(info["reward_terms"]) == REWARD_TERMS
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
        if terminated or truncated:
            env.reset()


def test_reward_terms_follow_their_weights():
    env = NavigationEnv()
    env.reset(options={"scenario": box_scenario()})
    _, _, _, _, info = env.step(0)
    terms = info["reward_terms"]
    assert terms["progress"] == pytest.approx(0.25 * 6)
    assert terms["time"] == pytest.approx(-0.01)
    assert terms["alignment"] == pytest.approx(0.02)
    assert terms["safety"] == 0 and terms["directional"] == 0 and terms["oscillation"] == 0
    env.step(1)
    _, _, _, _, info = env.step(2)
    assert info["reward_terms"]["oscillation"] == pytest.approx(-0.02)
    assert info["reward_terms"]["time"] == pytest.approx(-0.005)


def test_directional_heuristic_penalises_driving_into_a_blocked_front():
    env = NavigationEnv()
    # A wall 40 px ahead (front ray reads 0.17 < 0.25) with free space above, blocked below.
    env.reset(
        options={"scenario": box_scenario(obstacles=[(140, 200, 30, 300)], start=(100.0, 420.0))}
    )
    _, _, _, _, info = env.step(0)
    assert info["reward_terms"]["directional"] == pytest.approx(-0.02)


def test_configuration_and_profile_can_be_plain_mappings():
    env = gym.make(
        navbench.ENV_ID,
        config={"max_steps": 50, "n_rays": 12, "reward": {"progress": 1.0}},
        profile={
            "name": "pair",
            "obstacle_count": 2,
            "width_range": [40, 60],
            "height_range": [40, 60],
            "min_margin": 30,
        },
    )
    obs, info = env.reset(seed=0)
    assert obs.shape == (19,) and len(info["scenario"].obstacles) == 2
    assert env.unwrapped.config.reward.progress == 1.0
    with pytest.raises(InputError, match="config: unknown key 'max_step'"):
        NavigationEnv(config={"max_step": 50})


def test_reward_weights_are_configurable():
    config = EnvConfig(reward=RewardWeights(progress=1.0, time_forward=0.0, alignment=0.0))
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": box_scenario()})
    _, reward, _, _, _ = env.step(0)
    assert reward == pytest.approx(6.0)


def test_bad_actions_and_arguments_are_refused():
    env = NavigationEnv()
    env.reset(seed=0)
    with pytest.raises(InputError, match="action"):
        env.step(3)
    with pytest.raises(InputError, match="difficulty"):
        NavigationEnv(difficulty="extreme")
    with pytest.raises(InputError, match="render_mode"):
        NavigationEnv(render_mode="ascii")


def test_the_class_opens_with_an_environment_card():
    card = NavigationEnv.__doc__
    for section in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert section in card


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 2),
    difficulty=st.sampled_from(PROFILE_NAMES),
    actions=st.lists(st.sampled_from([0, 0, 0, 1, 2]), min_size=1, max_size=300),
)
def test_robot_never_overlaps_or_leaves_and_rays_match_a_march(seed, difficulty, actions):
    env = NavigationEnv(difficulty=difficulty)
    obs, info = env.reset(seed=seed)
    scenario = info["scenario"]
    boxes = scenario.boxes
    r = scenario.robot_radius
    for i, action in enumerate(actions):
        obs, _, terminated, truncated, info = env.step(action)
        x, y, heading = env.pose
        assert info["clearance"] >= -1e-9
        assert r - 1e-9 <= x <= 768 - r + 1e-9 and r - 1e-9 <= y <= 576 - r + 1e-9
        assert np.all((obs[7:] >= 0) & (obs[7:] <= 1))
        if i % 10 == 0 or terminated:
            for k in range(0, 24, 3):
                angle = heading + k * 2 * math.pi / 24
                if ray_grazes(x, y, angle, boxes, 240.0):
                    continue  # touching a corner or an edge: hit or miss is rounding
                marched = ray_march(x, y, angle, boxes, 768.0, 576.0, 240.0)
                assert abs(obs[7 + k] * 240 - marched) < 0.5
        if terminated or truncated:
            break


def test_clearance_margin_adds_a_penalty_from_the_exact_clearance():
    # The robot drives along a box's top edge with 3 px to spare. The clearance ramp adds
    # 0.1 * (6 - 3) / 6 to whatever the rays' term says (rays can pass a corner by).
    scenario = box_scenario(obstacles=[(200, 303, 40, 40)], start=(200.0, 288.0))
    margin = EnvConfig(reward=RewardWeights(safety=0.1, clearance_margin=6.0))
    env = NavigationEnv(config=margin)
    env.reset(options={"scenario": scenario})
    _, _, _, _, info = env.step(0)
    assert info["clearance"] == pytest.approx(3.0, abs=0.05)
    assert info["reward_terms"]["safety"] <= -0.05 + 1e-9
    plain = NavigationEnv(config=EnvConfig(reward=RewardWeights(safety=0.1)))
    plain.reset(options={"scenario": scenario})
    _, _, _, _, info_plain = plain.step(0)
    assert info["reward_terms"]["safety"] - info_plain["reward_terms"]["safety"] == (
        pytest.approx(-0.05)
    )


def test_the_safety_and_alignment_terms_are_their_formulas_of_the_observation():
    """Safety is -w (threshold - r) / threshold for the nearest ray's reading r under the
    threshold; alignment is w cos(error) for the heading's error from the goal's bearing,
    both read from the observation the step returns."""
    from navbench.env.layout import ray_distances

    config = EnvConfig()
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": box_scenario(obstacles=[(125, 250, 40, 80)])})
    obs, _, _, _, info = env.step(0)
    rays = ray_distances(obs, config.n_rays, config.ray_range, config.kind.features)
    nearest = float(rays.min()) / config.ray_range
    assert nearest < 0.1  # 19 px from the box's face: under the threshold
    expected = -0.05 * (0.1 - nearest) / 0.1
    assert info["reward_terms"]["safety"] == pytest.approx(expected, rel=1e-4)
    # Heading 0.5 rad off the goal's bearing: the term is the cosine's share, not its inverse.
    env.reset(options={"scenario": box_scenario(heading=0.5)})
    _, _, _, _, info = env.step(0)
    x, y, heading = env.pose
    error = math.atan2(288.0 - y, 700.0 - x) - heading
    assert info["reward_terms"]["alignment"] == pytest.approx(0.02 * math.cos(error), rel=1e-4)


def test_the_clearance_ramp_charges_a_fraction_of_a_px_as_it_is():
    # Half a px from the box's top edge: the ramp is 0.1 * (6 - 0.5) / 6 beyond the rays'.
    scenario = box_scenario(obstacles=[(200, 303, 40, 40)], start=(200.0, 290.5))
    terms = {}
    for margin in (6.0, 0.0):
        config = EnvConfig(reward=RewardWeights(safety=0.1, clearance_margin=margin))
        env = NavigationEnv(config=config)
        env.reset(options={"scenario": scenario})
        _, _, _, _, info = env.step(0)
        terms[margin] = info["reward_terms"]["safety"]
    assert info["clearance"] == pytest.approx(0.5, abs=0.01)
    assert terms[6.0] - terms[0.0] == pytest.approx(-0.1 * (6 - 0.5) / 6, rel=1e-3)


def test_reward_weight_indices_follow_the_dataclass_fields():
    from navbench.env import parameters
    from navbench.env.config import WEIGHT_FIELDS, RewardWeights

    # Distinct weights: a swapped index would read another field's value.
    weights = RewardWeights(**{name: 0.01 * (k + 1) for k, name in enumerate(WEIGHT_FIELDS)})
    vector = weights.as_array()
    indices = {n[2:].lower(): getattr(parameters, n) for n in dir(parameters) if n.startswith("W_")}
    assert set(indices) == set(WEIGHT_FIELDS)
    for name, index in indices.items():
        assert vector[index] == getattr(weights, name), name
    # And the kernel pays each term by its own weight.
    env = NavigationEnv(config={"reward": dataclasses.asdict(weights)})
    env.reset(options={"scenario": box_scenario()})
    terms = env.step(0)[4]["reward_terms"]
    assert terms["progress"] == pytest.approx(weights.progress * 6)
    assert terms["time"] == pytest.approx(-weights.time_forward)
    assert terms["alignment"] == pytest.approx(weights.alignment)
    env.step(1)
    terms = env.step(2)[4]["reward_terms"]
    assert terms["time"] == pytest.approx(-weights.time_turn)
    assert terms["oscillation"] == pytest.approx(-weights.oscillation)


def test_gymnasium_make_carries_the_spec_step_limit():
    env = gym.make(navbench.ENV_ID)
    assert env.spec.max_episode_steps == 400
    env.reset(seed=1, options={"scenario": box_scenario()})
    for step in range(1, 401):
        _, _, terminated, truncated, _ = env.step(1)  # turning in place never ends otherwise
        assert truncated == (step == 400) and not terminated


NOISY = {"ray_noise": 2.0, "ray_dropout": 0.1, "motion_noise_step": 0.5, "motion_noise_turn": 0.02}


def test_noise_draws_come_from_the_scenario_not_from_the_actions():
    from navbench.env.sensing.noise import STEP_CHANNEL, normal, uniform
    from navbench.geometry import ray_distance

    scenario = generate_scenario("hard", 5)
    envs = [NavigationEnv(config=NOISY) for _ in range(2)]
    for env in envs:
        env.reset(options={"scenario": scenario})
    key = envs[0]._robots.noise.keys[0]
    assert key == envs[1]._robots.noise.keys[0]
    other = NavigationEnv(config=NOISY)
    other.reset(options={"scenario": generate_scenario("hard", 6)})
    assert other._robots.noise.keys[0] != key
    config = EnvConfig(**NOISY)
    rng = np.random.default_rng(0)
    travelled, dropped = [], 0
    for step in range(1, 120):
        actions = [int(rng.integers(0, 3)) for _ in envs]  # each env drives differently
        for env, action in zip(envs, actions):
            before = env.pose
            obs, _, terminated, _, _ = env.step(action)
            x, y, heading = env.pose
            if action == 0 and not terminated:
                travelled.append(math.dist(before[:2], (x, y)))
                step_noise = normal(key, step, STEP_CHANNEL)
                assert travelled[-1] == pytest.approx(max(6 + 0.5 * step_noise, 0))
            for k in range(24):
                angle = heading + k * 2 * math.pi / 24
                true = ray_distance(
                    x,
                    y,
                    math.cos(angle),
                    math.sin(angle),
                    scenario.boxes,
                    len(scenario.boxes),
                    768.0,
                    576.0,
                    240.0,
                )
                if uniform(key, step, 48 + k) < 0.1:
                    expected, dropped = 240.0, dropped + 1
                else:
                    expected = min(max(true + 2.0 * normal(key, step, k), 0.0), 240.0)
                assert obs[OBS_RAYS + k] == np.float32(expected / 240.0)
        if any(env._robots.result.terminated[0] for env in envs):
            break
    assert dropped > 0 and len(travelled) > 5 and np.std(travelled) > 0.1
    assert config.noisy


def test_the_counter_based_draws_are_uniform_and_normal():
    from scipy import stats

    from navbench.env.sensing.noise import normal, uniform

    key = np.uint64(123456789)
    u = np.array([uniform(key, step, channel) for step in range(400) for channel in range(25)])
    z = np.array([normal(key, step, 7) for step in range(10_000)])
    assert u.min() > 0 and u.max() < 1
    assert stats.kstest(u, "uniform").pvalue > 0.01
    assert stats.kstest(z, "norm").pvalue > 0.01
    # Neighbouring channels and counters are not correlated.
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 0.05


def test_noise_settings_are_checked():
    for field, value in (
        ("ray_noise", -1.0),
        ("ray_dropout", 1.5),
        ("motion_noise_turn", math.nan),
    ):
        with pytest.raises(InputError, match=field):
            EnvConfig(**{field: value})
