"""Policies among pedestrians: the observation's slots hold the nearest pedestrians' states in
the robot's frame, a policy trained with them runs with its own slots wherever it is
evaluated, the crowd recipes train across their own profiles, and each variant declares what
it sees."""

import dataclasses
import math

import numpy as np
import pytest

from navbench.env.config import EnvConfig
from navbench.env.layout import OBSERVATION_FEATURES, SLOT_SIZE, observation_size
from navbench.env.navigation import NavigationEnv
from navbench.env.robot.kinds import robot_kind
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.knowledge import knowledge_of
from navbench.registry import MethodOptions, load_learned
from navbench.scenarios import generate_scenario, get_profile
from navbench.training.config import load_train_config
from navbench.training.loop import train, training_envs

CROWD = {"pedestrians": 8, "pedestrian_layout": "circle"}


def _expected_slots(env: NavigationEnv, slots: int, hidden: list | None = None) -> np.ndarray:
    """The slots as the docs define them, from the env's public state, in plain Python (and
    shapely's segments: with occlusion, a pedestrian whose centre a rectangle hides is not
    seen; ``hidden`` collects those that were in range)."""
    from shapely.geometry import LineString, box

    x, y, heading = env.pose
    reach, scale = env.config.ray_range, 2.0 * env.config.step_reach
    radius = env.pedestrian_radius
    walls = [box(*b) for b in env.scenario.boxes]
    people = []
    for (px, py), (vx, vy) in zip(env.pedestrians, env.pedestrian_velocities):
        distance = math.hypot(px - x, py - y) - radius
        sight = LineString([(x, y), (px, py)])
        if env.config.pedestrians_occluded and any(sight.crosses(w) for w in walls):
            if hidden is not None and distance <= reach:
                hidden.append((px, py))
            continue
        if distance <= reach:
            people.append((distance, px - x, py - y, vx, vy))
    people.sort(key=lambda p: p[0])
    c, s = math.cos(heading), math.sin(heading)
    out = np.zeros(SLOT_SIZE * slots)

    def unit(v: float) -> float:
        return min(max(v, -1.0), 1.0)

    for k, (_, dx, dy, vx, vy) in enumerate(people[:slots]):
        out[k * SLOT_SIZE : (k + 1) * SLOT_SIZE] = (
            unit((dx * c + dy * s) / reach),
            unit((dy * c - dx * s) / reach),
            unit((vx * c + vy * s) / scale),
            unit((vy * c - vx * s) / scale),
            1.0,
        )
    return out


@pytest.mark.parametrize("action", ["primitives", "unicycle"])
def test_the_slots_hold_the_nearest_pedestrians_states_in_the_robots_frame(action):
    config = {**CROWD, "observed_pedestrians": 3, "action": action}
    env = NavigationEnv(difficulty="open", config=config)
    assert env.observation_space.shape == (observation_size(24, robot_kind(action).features, 3),)
    rng = np.random.default_rng(4)
    filled = empty = 0
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            slots = obs[-3 * SLOT_SIZE :]
            assert np.allclose(slots, _expected_slots(env, 3), atol=1e-5)
            assert env.observation_space.contains(obs)
            filled += int(slots[SLOT_SIZE - 1])
            empty += int(slots[-1] == 0)
            act = rng.uniform((0.2, -0.5), (1.0, 0.5)) if action == "unicycle" else 0
            obs, _, terminated, truncated, _ = env.step(act)
            done = terminated or truncated
    assert filled > 20 and empty > 0  # people came within range, and some slots stayed empty


def test_with_occlusion_the_slots_hold_only_the_pedestrians_in_sight():
    config = {"pedestrians": 10, "observed_pedestrians": 4, "pedestrians_occluded": True}
    env = NavigationEnv(difficulty="hard", config=config)
    rng = np.random.default_rng(2)
    hidden: list = []
    filled = 0
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            slots = obs[-4 * SLOT_SIZE :]
            assert np.allclose(slots, _expected_slots(env, 4, hidden), atol=1e-5)
            filled += int(slots[SLOT_SIZE - 1])
            obs, _, terminated, truncated, _ = env.step(int(rng.choice(3, p=(0.6, 0.2, 0.2))))
            done = terminated or truncated
    assert filled > 20 and len(hidden) > 20  # seen ones, and ones in range a rectangle hid


def test_the_slots_leave_the_rays_and_the_pose_as_they_were():
    scenario = generate_scenario(get_profile("hard"), 7)
    plain = NavigationEnv(config={"pedestrians": 5, "pedestrians_see_robot": False})
    slotted = NavigationEnv(
        config={"pedestrians": 5, "pedestrians_see_robot": False, "observed_pedestrians": 2}
    )
    a, _ = plain.reset(options={"scenario": scenario})
    b, _ = slotted.reset(options={"scenario": scenario})
    for step in range(40):
        assert np.array_equal(a, b[: a.shape[0]])
        a = plain.step(step % 3)[0]
        b = slotted.step(step % 3)[0]


def test_bad_slot_counts_are_refused_naming_the_field():
    with pytest.raises(InputError, match="observed_pedestrians must be"):
        EnvConfig(observed_pedestrians=-1)
    with pytest.raises(InputError, match="observed_pedestrians must be at most 64"):
        EnvConfig(observed_pedestrians=65)


def test_the_states_recipe_is_the_rays_recipe_with_slots():
    rays = load_train_config("ppo_crowd", "hard")
    states = load_train_config("ppo_crowd_states", "hard")
    assert states.env.observed_pedestrians == 4 and rays.env.observed_pedestrians == 0
    assert states.domains == rays.domains and states.env.reward == rays.env.reward
    assert [d.difficulty for d in rays.domains] == ["open", "open", "medium", None]


@pytest.mark.parametrize("algo", ["ppo_crowd", "ppo_crowd_states"])
def test_each_shipped_crowd_policy_is_its_recipes_best_seed_on_development_suites(algo):
    # One command retrains the shipped model (its card's configuration is the recipe's with
    # that seed), and of the recipe's three seeds it had the highest mean development success
    # over the four conditions its card lists: the choice the card says was made.
    from conftest import shipped_card

    card, _, seed = shipped_card(f"{algo}_hard", algo)
    seeds = card["seeds"]["per seed"]
    assert len(seeds) == 3 and f"seed {seed} (shipped)" in seeds
    best = max(seeds, key=lambda s: seeds[s]["mean success over the four"])
    assert best == f"seed {seed} (shipped)"
    conditions = [c for c in card["seeds"] if c not in ("note", "per seed")]
    for name, figures in seeds.items():
        mean = sum(figures[c] for c in conditions) / len(conditions)
        assert len(conditions) == 4 and figures["mean success over the four"] == pytest.approx(
            mean, abs=1e-4
        ), name


def test_a_policy_trained_with_slots_runs_with_them_wherever_it_is_evaluated(tmp_path):
    config = load_train_config(
        "ppo_crowd_states",
        "hard",
        overrides=[
            "total_timesteps=128",
            "n_envs=32",
            "map_pool=4",
            "eval_freq=10000",
            "demonstrations=0",
            "hyperparams.n_steps_total=64",
            "hyperparams.batch_size=32",
            "hyperparams.n_epochs=1",
        ],
    )
    venv = training_envs(config, "hard")
    profiles = [group.batch.profile.name for group in venv.groups]
    assert profiles == ["open", "open", "medium", "hard-random"]
    assert venv.observation_space.shape == (observation_size(24, OBSERVATION_FEATURES, 4),)
    path = train(config, tmp_path / "run", progress_bar=False)
    policy = load_learned("ppo_crowd_states", path)
    assert policy.observed_pedestrians == 4
    # The condition's environment has no slots; the policy brings its own.
    condition = EnvConfig(pedestrians=5)
    policy.check_environment(condition)
    assert policy.environment(condition).observed_pedestrians == 4
    result = run_episode(policy, generate_scenario(get_profile("hard"), 3), 0, condition)
    assert result.steps > 0
    # A timeout is the episode that ran to the cap; anything else ended before it.
    assert (result.outcome == "timeout") == (result.steps == condition.max_steps)


def test_each_crowd_policy_declares_what_it_sees_of_the_pedestrians():
    condition = EnvConfig(pedestrians=5)
    rays = knowledge_of("ppo_crowd", condition, MethodOptions())
    states = knowledge_of("ppo_crowd_states", condition, MethodOptions())
    assert "pedestrians: through its rays only" in rays
    assert "exact positions and velocities of the nearest 4 within their range" in states
    assert "(trained in this environment)" in states  # random-crowd is one of its domains


def test_the_attention_policy_is_matched_to_its_domains_as_it_runs():
    # It was trained on the compiled engine with occlusion; an evaluation's condition names
    # neither (`auto` is the compiled ORCA, and the policy brings its own occlusion), so the
    # question's two conditions are two of its domains.
    reacting = EnvConfig(pedestrians=5)
    invisible = EnvConfig(pedestrians=5, pedestrian_layout="circle", pedestrians_see_robot=False)
    for condition, domain in ((reacting, "random-crowd"), (invisible, "circle-invisible")):
        given = knowledge_of("ppo_crowd_attention", condition, MethodOptions())
        assert f"training domain: {domain} (trained in this environment)" in given
        assert "those it sees (occluded by the rectangles)" in given
    # pyrvo steps the same ORCA, but it is another engine than the one it trained on.
    other = dataclasses.replace(invisible, pedestrian_engine="pyrvo")
    given = knowledge_of("ppo_crowd_attention", other, MethodOptions())
    assert "nearest: circle-invisible, which differs in pedestrian_engine" in given
