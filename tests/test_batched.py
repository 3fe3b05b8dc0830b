"""The batched environment reproduces single environments exactly, as Gymnasium and SB3 envs."""

import numpy as np
import pytest

from navbench.env.batched import BatchedNavigationEnv
from navbench.env.navigation import NavigationEnv
from navbench.errors import InputError
from navbench.scenarios import generate_suite

N = 6
STEPS = 400


def single_rollouts(seeds, actions):
    """Obs, rewards and dones of N single envs that reset themselves when an episode ends."""
    envs = [NavigationEnv() for _ in seeds]
    obs = np.stack([env.reset(seed=s)[0] for env, s in zip(envs, seeds)])
    trace = [obs]
    rewards, dones, final = [], [], []
    for step_actions in actions:
        row_obs, row_rew, row_done = [], [], []
        for i, (env, a) in enumerate(zip(envs, step_actions)):
            o, r, terminated, truncated, info = env.step(int(a))
            if terminated or truncated:
                final.append((len(rewards), i, o, info["outcome"]))
                o, _ = env.reset()
            row_obs.append(o)
            row_rew.append(r)
            row_done.append(terminated or truncated)
        trace.append(np.stack(row_obs))
        rewards.append(row_rew)
        dones.append(row_done)
    return np.stack(trace), np.array(rewards), np.array(dones), final


def test_batch_matches_single_environments_step_for_step():
    seeds = [11 * i + 3 for i in range(N)]
    actions = np.random.default_rng(1).integers(0, 3, (STEPS, N))
    expected_obs, expected_rew, expected_done, expected_final = single_rollouts(seeds, actions)

    batch = BatchedNavigationEnv(N)
    obs, _ = batch.reset(seed=seeds)
    trace, rewards, dones, final = [obs], [], [], []
    for t, step_actions in enumerate(actions):
        obs, reward, terminated, truncated, info = batch.step(step_actions)
        for i in np.flatnonzero(terminated | truncated):
            final.append((t, int(i), info["final_obs"][i]))
        trace.append(obs)
        rewards.append(reward)
        dones.append(terminated | truncated)
    assert expected_done.sum() > N  # several episodes ended and were reset
    assert np.array_equal(np.stack(trace), expected_obs)
    assert np.array_equal(np.array(rewards), expected_rew)
    assert np.array_equal(np.array(dones), expected_done)
    assert len(final) == len(expected_final)
    for (t, i, o), (te, ie, oe, _) in zip(final, expected_final):
        assert (t, i) == (te, ie) and np.array_equal(o, oe)


def test_integer_seed_seeds_each_sub_environment_like_gymnasium():
    batch = BatchedNavigationEnv(3)
    obs, _ = batch.reset(seed=100)
    for i in range(3):
        single, _ = NavigationEnv().reset(seed=100 + i)
        assert np.array_equal(obs[i], single)


def test_batch_infos_report_terms_success_and_final_observations():
    batch = BatchedNavigationEnv(4)
    batch.reset(seed=0)
    rng = np.random.default_rng(0)
    seen_final = False
    for _ in range(200):
        obs, reward, terminated, truncated, info = batch.step(rng.integers(0, 3, 4))
        total = sum(info["reward_terms"].values())
        assert np.allclose(total, reward)
        if (terminated | truncated).any():
            seen_final = True
            assert set(info["outcome"][info["_outcome"]]) <= {"goal", "collision", "timeout"}
            assert batch.observation_space.contains(obs)
    assert seen_final


def test_batch_refuses_bad_actions():
    batch = BatchedNavigationEnv(2)
    batch.reset(seed=0)
    with pytest.raises(InputError, match="shape"):
        batch.step(np.zeros(3, dtype=int))
    with pytest.raises(InputError, match="0 \\(forward\\)"):
        batch.step(np.array([0, 5]))
    with pytest.raises(InputError, match="0 \\(forward\\)"):
        batch.step(np.array([-1, 0]))  # a negative action, read as unsigned, is large


def test_sb3_vec_env_matches_single_environments():
    from navbench.env.sb3 import NavigationVecEnv

    seeds = [5, 6, 7]
    actions = np.random.default_rng(3).integers(0, 3, (150, 3))
    expected_obs, expected_rew, expected_done, ended = single_rollouts(seeds, actions)
    expected_outcome = {(t, i): outcome for t, i, _, outcome in ended}
    venv = NavigationVecEnv(3)
    venv.seed(5)
    trace = [venv.reset()]
    for t, step_actions in enumerate(actions):
        obs, reward, done, infos = venv.step(step_actions)
        trace.append(obs)
        assert np.allclose(reward, expected_rew[t]) and np.array_equal(done, expected_done[t])
        for i in np.flatnonzero(done):
            assert infos[i]["terminal_observation"].shape == (31,)
            # The outcome the info names is the one the episode ended in: the goal is a success.
            outcome = infos[i]["outcome"]
            assert outcome == expected_outcome[(t, i)]
            assert (outcome == "goal") == bool(infos[i]["is_success"])
    assert np.array_equal(np.stack(trace), expected_obs)


def test_sb3_ppo_trains_on_the_batched_vec_env():
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecMonitor

    from navbench.env.sb3 import NavigationVecEnv

    venv = VecMonitor(NavigationVecEnv(4, difficulty="warmup"))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.set_logger(Logger(folder=None, output_formats=[]))  # else SB3 makes a folder in /tmp
    model.learn(total_timesteps=256)
    assert model.num_timesteps == 256
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4,)


def test_make_vec_builds_the_batched_env_with_the_spec_step_limit():
    import gymnasium as gym

    import navbench

    vec = gym.make_vec(navbench.ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")
    assert isinstance(vec, BatchedNavigationEnv) and vec.num_envs == N
    assert vec.config.max_steps == gym.spec(navbench.ENV_ID).max_episode_steps == 400
    seeds = [11 * i + 3 for i in range(N)]
    actions = np.random.default_rng(1).integers(0, 3, (50, N))
    direct = BatchedNavigationEnv(N)
    for env in (vec, direct):
        env.reset(seed=seeds)
    for step_actions in actions:
        assert np.array_equal(vec.step(step_actions)[0], direct.step(step_actions)[0])
    short = gym.make_vec(navbench.ENV_ID, 2, "vector_entry_point", max_episode_steps=5)
    short.reset(seed=0)
    for _ in range(4):
        assert not short.step(np.array([1, 2]))[3].any()
    assert short.step(np.array([1, 2]))[3].all()  # truncated at the fifth turn


def test_a_pool_of_scenarios_replaces_map_making_on_reset():
    pool = generate_suite("hard", 3, 77).scenarios
    runs = []
    for _ in range(2):
        env = BatchedNavigationEnv(4, "hard", pool=pool)
        env.reset(seed=5)
        played = [s.id for s in env.scenarios]
        for _ in range(60):
            env.step(np.zeros(4, dtype=np.int64))  # driving straight ends episodes soon
            played += [s.id for s in env.scenarios]
        runs.append(played)
    assert runs[0] == runs[1]
    assert set(runs[0]) <= {s.id for s in pool} and len(set(runs[0])) > 1
    with pytest.raises(InputError, match="pool"):
        BatchedNavigationEnv(2, "hard", pool=[])


@pytest.mark.parametrize(
    "config",
    [{}, {"action": "unicycle"}, {"ray_noise": 0.05, "motion_noise_step": 0.3}],
    ids=["primitives", "unicycle", "noisy"],
)
def test_resets_from_a_packed_pool_write_what_a_row_by_row_load_writes(config):
    from navbench.env.config import resolve_config
    from navbench.env.robot.dynamics import RobotBatch

    pool = generate_suite("hard", 40, 1_000_000).scenarios
    cfg = resolve_config(config)
    packed, by_row = RobotBatch(8, cfg), RobotBatch(8, cfg)
    packed.use_pool(pool)
    rng = np.random.default_rng(4)
    for step in range(30):
        size = 8 if step == 0 else int(rng.integers(1, 9))  # every robot placed first
        rows = np.sort(rng.choice(8, size=size, replace=False))
        picks = rng.integers(0, len(pool), rows.size)
        packed.load_from_pool(rows, picks)
        for row, pick in zip(rows, picks, strict=True):
            by_row.load(int(row), pool[int(pick)])
        assert_same_robots(packed, by_row)
        actions = packed.config.kind.action_buffer(8)
        actions[:] = (
            rng.uniform(-1, 1, actions.shape) if actions.ndim == 2 else rng.integers(0, 3, 8)
        )
        for robots in (packed, by_row):
            robots.step(actions)
        assert_same_robots(packed, by_row)


def assert_same_robots(mine, theirs):
    """Every array of two batches' structures equal (NaN where NaN)."""
    for name in ("state", "world", "movers", "sensing", "noise", "result"):
        ours, others = getattr(mine, name), getattr(theirs, name)
        for field, a, b in zip(ours._fields, ours, others, strict=True):
            assert np.array_equal(a, b, equal_nan=True), f"{name}.{field}"
