"""Training: typed configuration, every algorithm for a few hundred steps, resume, Ctrl-C,
curriculum, and loading models back with clear errors."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import navbench
from conftest import wait_for
from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.registry import load_learned
from navbench.training.config import load_train_config
from navbench.training.loop import latest_checkpoint, read_evaluations, train

ROOT = Path(__file__).resolve().parents[1]
TINY = ["n_envs=4", "eval_freq=200", "eval_episodes=2", "checkpoint_freq=128", "map_pool=20"]
TINY_HYPER = {
    "ppo": ["hyperparams.n_steps_total=64", "hyperparams.batch_size=32", "hyperparams.n_epochs=1"],
    "recurrent_ppo": [
        "hyperparams.n_steps_total=64",
        "hyperparams.batch_size=32",
        "hyperparams.n_epochs=1",
        "hyperparams.lstm_hidden_size=8",
    ],
    "a2c": ["hyperparams.n_steps_total=32"],
    "dqn": ["hyperparams.learning_starts=50", "hyperparams.buffer_size=1000"],
}


def tiny_config(algo, steps=256, extra=()):
    return load_train_config(
        algo, "warmup", overrides=[f"total_timesteps={steps}", *TINY, *TINY_HYPER[algo], *extra]
    )


def test_defaults_are_the_thesis_hyperparameters():
    config = load_train_config("ppo", "medium")
    params = config.algo_params()
    assert (params.n_steps_total, params.batch_size, params.learning_rate) == (4096, 1024, 3e-4)
    assert (params.gamma, params.gae_lambda, params.clip_range) == (0.99, 0.95, 0.2)
    assert (params.ent_coef, params.n_epochs) == (0.01, 10)
    assert params.policy_layers == params.value_layers == (128, 128)


def test_the_hard_recipe_is_the_shipped_models_so_one_command_retrains_it():
    from conftest import shipped_card

    card, config, _ = shipped_card("ppo_hard", "ppo", "--difficulty hard ")
    assert [d.name for d in config.domains] == ["fixed", "random", "noisy"]
    assert len(card["privileged_inputs"]) == 3 and set(card["suites"]) == {
        "training",
        "development",
        "test",
    }


#: The shipped recipes whose every training seed ships (``recipe_seeds`` on the shipped card):
#: the shipped model's name, the algorithm, the command's flags and the recipe's overrides.
RECIPES = (
    ("ppo_hard", "ppo", "--difficulty hard ", (), "primitives"),
    ("ppo_unicycle", "ppo", "--env action=unicycle ", ("env.action=unicycle",), "unicycle"),
    ("sac_unicycle", "sac", "--env action=unicycle ", ("env.action=unicycle",), "unicycle"),
    ("ppo_crowd_hard", "ppo_crowd", "", (), "primitives"),
    ("ppo_crowd_states_hard", "ppo_crowd_states", "", (), "primitives"),
    ("ppo_crowd_attention_hard", "ppo_crowd_attention", "", (), "primitives"),
    (
        "ppo_barn_unicycle",
        "ppo_barn",
        "--difficulty barn --env action=unicycle ",
        ("env.action=unicycle",),
        "unicycle",
    ),
)


@pytest.mark.parametrize(("shipped", "algo", "flags", "overrides", "action"), RECIPES)
def test_every_seed_of_a_shipped_recipe_ships_with_a_card_that_retrains_it(
    shipped, algo, flags, overrides, action
):
    import json

    from conftest import shipped_card
    from navbench.model_cards import models_folder, recipe_models

    card = json.loads((models_folder() / f"{shipped}.json").read_text())
    seeds = card["recipe_seeds"]
    assert len(seeds) >= 3 and seeds[str(card["training_seed"])] == f"{shipped}.pt"
    difficulty = "barn" if "--difficulty barn" in flags else "hard"
    for seed, file in seeds.items():
        name = file.removesuffix(".pt")
        own, _, trained = shipped_card(name, algo, flags, overrides, difficulty)
        assert trained == int(seed) == own["training_seed"]
    models = recipe_models(algo, action)
    assert [s for s, _ in models] == sorted(int(s) for s in seeds)
    assert {p.name for _, p in models} == set(seeds.values())


def test_resets_draw_from_a_pool_of_training_maps_made_ahead_of_time():
    from navbench.env.navigation import TRAIN_SEED_MIN
    from navbench.training.loop import training_envs

    config = load_train_config(
        "ppo", "hard", overrides=["map_pool=5", "demonstrations=0", "seed=3"]
    )
    venv = training_envs(config, "hard")
    pools = [group.batch.pool for group in venv.groups]
    assert [len(p) for p in pools] == [5, 5, 5]
    assert all(s.seed >= TRAIN_SEED_MIN for p in pools for s in p)
    assert pools[0] != pools[1]  # each domain its own maps (and its own task)
    assert {s.start for s in pools[0]} == {pools[0][0].start}  # the fixed task's domain
    # The pool is a function of the run's seed.
    again = [g.batch.pool for g in training_envs(config, "hard").groups]
    assert [s.content_hash for s in again[2]] == [s.content_hash for s in pools[2]]
    venv.seed(0)
    venv.reset()
    hashes = {s.content_hash for p in pools for s in p}
    for _ in range(300):
        venv.step(np.random.default_rng(0).integers(3, size=venv.num_envs))
    assert {s.content_hash for g in venv.groups for s in g.batch.scenarios} <= hashes
    with pytest.raises(InputError, match="map_pool must be in"):
        load_train_config("ppo", "hard", overrides=["map_pool=-1"])


def test_the_memory_comparison_gives_both_networks_one_recipe():
    path = Path(__file__).parents[1] / "examples" / "memory.yaml"
    mlp = load_train_config("ppo", "hard", path=path)
    lstm = load_train_config("recurrent_ppo", "hard", path=path, overrides=["frame_stack=1"])
    assert (mlp.frame_stack, lstm.frame_stack) == (2, 1)
    assert mlp.domains == lstm.domains and len(mlp.domains) == 4
    assert mlp.env == lstm.env and mlp.total_timesteps == lstm.total_timesteps == 2_000_000
    shared = {k: v for k, v in lstm.to_dict()["hyperparams"].items() if k in mlp.hyperparams}
    assert shared == {k: mlp.to_dict()["hyperparams"][k] for k in shared}


def test_the_shipped_recurrent_model_is_its_recipe_and_runs_with_memory():
    import hashlib

    models = Path(navbench.__file__).parent / "models"
    card = json.loads((models / "recurrent_ppo_hard.json").read_text())
    config = load_train_config("recurrent_ppo", "hard", overrides=["seed=0"])
    assert config.to_dict() == card["config"]
    weights = (models / "recurrent_ppo_hard.pt").read_bytes()
    assert hashlib.sha256(weights).hexdigest() == card["model_sha256"]
    policy = load_learned("recurrent_ppo")
    assert policy.recurrent and policy.frames == 1
    result = run_episode(policy, load_suite_scenario(), 0, EnvConfig())
    assert result.outcome == "goal"


def test_unknown_keys_and_wrong_types_are_errors_naming_the_key(tmp_path):
    with pytest.raises(InputError, match="unknown key 'learning_rat'"):
        load_train_config("ppo", "hard", overrides=["hyperparams.learning_rat=1"])
    with pytest.raises(InputError, match="batch_size must be an integer"):
        load_train_config("ppo", "hard", overrides=["hyperparams.batch_size=big"])
    bad = tmp_path / "bad.yaml"
    bad.write_text("hard:\n  total_timestep: 5\n")
    with pytest.raises(InputError, match="bad.yaml\\[hard\\]: unknown key 'total_timestep'"):
        load_train_config("ppo", "hard", path=bad)
    with pytest.raises(InputError, match="unknown algorithm 'trpo'"):
        load_train_config("trpo", "hard")
    with pytest.raises(InputError, match="sac learns continuous actions"):
        load_train_config("sac", "hard")
    with pytest.raises(InputError, match="dqn learns discrete actions"):
        load_train_config("dqn", "hard", overrides=["env.action=unicycle"])


@pytest.mark.parametrize("algo", ["ppo", "recurrent_ppo", "a2c", "dqn"])
def test_each_algorithm_trains_briefly_and_evaluates(algo, tmp_path):
    path = train(tiny_config(algo), tmp_path / algo, progress_bar=False)
    assert path.name == "model.pt"
    policy = load_learned(algo, path)
    # The weights-only file acts exactly as the archive SB3 saved.
    archive = load_learned(algo, tmp_path / algo / "model.zip", trust=True)
    assert archive.model.num_timesteps >= 256
    observations = np.random.default_rng(0).uniform(0, 1, (500, 31)).astype(np.float32)
    assert np.array_equal(
        policy.model.predict(observations, deterministic=True)[0],
        archive.model.predict(observations, deterministic=True)[0],
    )
    result = run_episode(policy, load_suite_scenario(), 0, EnvConfig())
    # A timeout is the episode that ran to the cap; anything else ended before it.
    assert (result.outcome == "timeout") == (result.steps == EnvConfig().max_steps)
    assert result.decision_time_s > 0
    saved = json.loads((tmp_path / algo / "config.json").read_text())
    assert saved["config"]["algo"] == algo and saved["state"]["timesteps"] >= 256
    assert read_evaluations(tmp_path / algo)[0]["difficulty"] == "warmup"
    assert list((tmp_path / algo / "tb").iterdir())  # TensorBoard events were written


def test_a_recurrent_policy_clones_the_teacher_and_carries_its_memory_through_an_episode(
    tmp_path,
):
    config = tiny_config("recurrent_ppo", extra=["demonstrations=3", "clone_epochs=2"])
    path = train(config, tmp_path / "lstm", progress_bar=False)
    cloned = json.loads((tmp_path / "lstm" / "config.json").read_text())["state"]["cloned"]
    assert cloned["samples"] > 0 and len(cloned["cross_entropy"]) == 2
    assert cloned["cross_entropy"][1] < cloned["cross_entropy"][0]  # it learned something
    policy = load_learned("recurrent_ppo", path)
    assert policy.recurrent and not load_learned("ppo").recurrent
    observation = np.random.default_rng(1).uniform(0, 1, 31).astype(np.float32)

    def memories(steps):
        out = []
        for step in range(steps):
            policy.predict(observation, episode_start=np.array([step == 0]))
            out.append(np.concatenate([np.ravel(m) for m in policy._memory]))
        return out

    first, again = memories(4), memories(4)
    # The memory moves from step to step, and a new episode starts it afresh.
    assert not np.allclose(first[0], first[3])
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    # Through the one episode loop, twice on one scenario: the same episode.
    runs = [run_episode(policy, load_suite_scenario(), 0, EnvConfig()) for _ in range(2)]
    assert runs[0].steps == runs[1].steps and runs[0].outcome == runs[1].outcome


def load_suite_scenario():
    from navbench.scenarios import generate_scenario

    return generate_scenario("warmup", 5)


def test_resume_continues_with_the_step_count_intact(tmp_path):
    run = tmp_path / "run"
    train(tiny_config("ppo", steps=256), run, progress_bar=False)
    assert latest_checkpoint(run).name == "model_256_steps.zip"
    with pytest.raises(InputError, match="already holds a run"):
        train(tiny_config("ppo", steps=512), run, progress_bar=False)
    path = train(tiny_config("ppo", steps=512), run, resume=True, progress_bar=False)
    assert path == run / "model.pt"
    model = load_learned("ppo", run / "model.zip", trust=True).model
    assert model.num_timesteps == 512
    state = json.loads((run / "config.json").read_text())["state"]
    assert state["timesteps"] == 512 and state["resumes"] == 1
    with pytest.raises(InputError, match="nothing to resume"):
        train(tiny_config("ppo"), tmp_path / "empty", resume=True, progress_bar=False)


def test_curriculum_promotes_on_a_toy_threshold(tmp_path):
    config = load_train_config(
        "ppo",
        "hard",
        overrides=[
            "total_timesteps=640",
            *TINY,
            *TINY_HYPER["ppo"],
            "curriculum=true",
            "curriculum_threshold=0.0",
            "demonstrations=0",
            "domains=[]",  # the hard recipe's domains do not combine with a curriculum
        ],
    )
    train(config, tmp_path / "run", progress_bar=False)
    state = json.loads((tmp_path / "run" / "config.json").read_text())["state"]
    assert state["stages"] == ["warmup", "medium", "hard"]
    assert [p["to"] for p in state["promotions"]] == ["medium", "hard"]
    rows = read_evaluations(tmp_path / "run")
    assert [r["difficulty"] for r in rows][:3] == ["warmup", "medium", "hard"]
    assert rows[0]["promoted"] == "True"


def test_a_promotion_fills_the_pool_with_the_next_stages_maps(tmp_path):
    from navbench.training.callbacks import SuiteEvalCallback
    from navbench.training.loop import training_envs
    from navbench.training.state import RunState

    overrides = [*TINY, "curriculum=true", "demonstrations=0", "domains=[]", "map_pool=5"]
    config = load_train_config("ppo", "hard", overrides=overrides)
    venv = training_envs(config, "warmup")
    assert {len(s.obstacles) for s in venv.batch.pool} == {4}  # warmup maps
    callback = SuiteEvalCallback(config, tmp_path, RunState(stages=["warmup", "medium", "hard"]))
    # What the callback reads of a model: its environment and its logger.
    logger = SimpleNamespace(record=lambda *args: None)
    callback.model = SimpleNamespace(get_env=lambda: venv, logger=logger)
    callback._promote({"success_rate": 1.0})
    assert {len(s.obstacles) for s in venv.batch.pool} == {6}  # medium maps, no warmup left
    venv.seed(0)
    venv.reset()
    assert {len(s.obstacles) for s in venv.batch.scenarios} == {6}


def test_ctrl_c_saves_the_model_before_exiting(tmp_path):
    run = tmp_path / "run"
    argv = [
        sys.executable,
        "-m",
        "navbench.cli",
        "train",
        "--difficulty",
        "warmup",
        "--timesteps",
        "10000000",
        "--n-envs",
        "4",
        "--out",
        str(run),
        "--no-progress",
        "--set",
        "hyperparams.n_steps_total=64",
        "--set",
        "hyperparams.batch_size=32",
        "--set",
        "hyperparams.n_epochs=1",
        "--set",
        "eval_freq=100000000",
        "--set",
        "checkpoint_freq=256",
    ]
    process = subprocess.Popen(
        argv,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "SDL_VIDEODRIVER": "dummy"},
        # A job started in the background ignores SIGINT, and so would this child.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # Interrupted once it has trained: its first checkpoint is written.
    wait_for(lambda: latest_checkpoint(run) is not None, "the run's first checkpoint")
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "interrupted" in err and (run / "model.zip").exists()
    state = json.loads((run / "config.json").read_text())["state"]
    assert state["interrupted"] and state["timesteps"] > 0
    assert latest_checkpoint(run).name == f"model_{state['timesteps']}_steps.zip"


def test_bad_model_files_get_clear_errors(tmp_path):
    with pytest.raises(InputError, match="no such model file"):
        load_learned("ppo", tmp_path / "missing.zip")
    (tmp_path / "junk.zip").write_bytes(b"not a model")
    with pytest.raises(InputError, match="not a model"):
        load_learned("ppo", tmp_path / "junk.zip")
    (tmp_path / "junk.pt").write_bytes(b"not a model")
    with pytest.raises(InputError, match="not a navbench.policy/1 policy file"):
        load_learned("ppo", tmp_path / "junk.pt")
    narrow = tiny_config("ppo", extra=["env.n_rays=12"])
    path = train(narrow, tmp_path / "narrow", progress_bar=False)
    # Without an environment, a run's model is checked against the run's own (config.json).
    assert load_learned("ppo", path).model.observation_space.shape == (19,)
    with pytest.raises(
        InputError, match=r"observation Box\(19,\) float32 in \[-1, 1\] vs Box\(31,\)"
    ):
        load_learned("ppo", path, config=EnvConfig())
    (tmp_path / "narrow" / "config.json").unlink()  # then its robot kind's defaults
    with pytest.raises(InputError, match=r"observation Box\(19,\)"):
        load_learned("ppo", path)


def test_evaluate_runs_a_trained_policy_through_the_cli(tmp_path, capsys):
    path = train(tiny_config("ppo"), tmp_path / "run", progress_bar=False)
    out = tmp_path / "results"
    assert (
        main(
            [
                "evaluate",
                "--algo",
                "ppo,astar",
                "--model",
                str(path),
                "--difficulty",
                "warmup",
                "--episodes",
                "2",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    text = (out / "episodes.csv").read_text().splitlines()
    ppo_rows = [line for line in text if ",ppo," in line]
    assert len(ppo_rows) == 2
    assert (
        main(
            [
                "evaluate",
                "--algo",
                "ppo",
                "--model",
                str(tmp_path / "none.zip"),
                "--episodes",
                "1",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 2
    )
    assert "no such model file" in capsys.readouterr().err


def test_goal_frame_features_rotate_the_goal_into_the_robot_frame(tmp_path):
    import math

    import numpy as np
    import torch

    from navbench.agents.features import GoalFrameFeatures
    from navbench.env.navigation import observation_space

    space = observation_space(EnvConfig())
    obs = np.zeros((2, 31), dtype=np.float32)
    obs[0, [2, 3, 5, 6]] = [1, 0, 0, 1]  # heading +x, goal along +y: to the left (+angle)
    h = math.pi / 2
    obs[1, [2, 3, 5, 6]] = [math.cos(h), math.sin(h), 0, 1]  # facing the goal
    features = GoalFrameFeatures(space)(torch.as_tensor(obs)).numpy()
    assert features.shape == (2, 33) and np.array_equal(features[:, :31], obs)
    assert features[0, 31:] == pytest.approx([0, 1]) and features[1, 31:] == pytest.approx([1, 0])
    path = train(
        tiny_config("ppo", extra=["hyperparams.features=goal_frame"]),
        tmp_path / "r",
        progress_bar=False,
    )
    policy = load_learned("ppo", path)
    assert isinstance(policy.model.features_extractor, GoalFrameFeatures)
    with pytest.raises(InputError, match="features must be one of"):
        tiny_config("ppo", extra=["hyperparams.features=pixels"])


SWEEP_COMMON = [
    "--set",
    "total_timesteps=128",
    "--set",
    "n_envs=2",
    "--set",
    "eval_freq=64",
    "--set",
    "eval_episodes=1",
    "--set",
    "checkpoint_freq=64",
    "--set",
    "hyperparams.n_steps_total=32",
    "--set",
    "hyperparams.batch_size=16",
    "--set",
    "hyperparams.n_epochs=1",
]


def test_sweep_trains_one_run_per_seed_and_combination(tmp_path, capsys):
    from navbench.training.sweep import members

    plan = members([0, 1], ["hyperparams.learning_rate=1e-4,3e-4"])
    assert [name for name, _ in plan] == [
        "seed0_learning_rate-1e-4",
        "seed0_learning_rate-3e-4",
        "seed1_learning_rate-1e-4",
        "seed1_learning_rate-3e-4",
    ]
    out = tmp_path / "sweep"
    assert (
        main(
            [
                "sweep",
                "--difficulty",
                "warmup",
                "--seeds",
                "0,1",
                "--grid",
                "hyperparams.learning_rate=1e-4,3e-4",
                "--out",
                str(out),
                *SWEEP_COMMON,
            ]
        )
        == 0
    )
    rows = (out / "sweep.csv").read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("run,overrides,timesteps")
    saved = json.loads((out / "seed1_learning_rate-3e-4" / "config.json").read_text())
    assert saved["config"]["seed"] == 1
    assert saved["config"]["hyperparams"]["learning_rate"] == 3e-4
    assert (
        main(
            [
                "sweep",
                "--seeds",
                "0",
                "--grid",
                "hyperparams.learning_rat=1",
                "--out",
                str(tmp_path / "bad"),
            ]
        )
        == 2
    )
    assert "unknown key 'learning_rat'" in capsys.readouterr().err


@pytest.mark.slow
def test_sweep_runs_on_ray(tmp_path, local_ray):
    assert (
        main(
            [
                "sweep",
                "--difficulty",
                "warmup",
                "--seeds",
                "3,4",
                "--backend",
                "ray",
                "--out",
                str(tmp_path),
                *SWEEP_COMMON,
            ]
        )
        == 0
    )
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_dir()) == ["seed3", "seed4"]


def test_demonstrations_teach_the_teacher_and_warm_start_a_run(tmp_path):
    import numpy as np
    import torch

    from navbench.env.navigation import TRAIN_SEED_MIN
    from navbench.env.sb3 import NavigationVecEnv
    from navbench.scenarios import get_profile
    from navbench.training.demonstrations import DEMO_SEED_OFFSET, clone, collect
    from navbench.training.loop import build_model

    config = tiny_config("ppo")
    demos = collect(get_profile("warmup"), config.env, 12, seed=1, gamma=0.99, noise=0.0)
    assert demos.successes == 12  # the noiseless teacher drives every map to the goal
    assert demos.observations.shape == (demos.actions.shape[0], 31)
    assert set(np.unique(demos.actions)) == {0, 1, 2}
    # Returns are discounted sums of the recorded rewards: the last step's is its reward.
    assert demos.returns.shape == demos.actions.shape
    assert TRAIN_SEED_MIN + DEMO_SEED_OFFSET > 10**8  # far from every test and eval seed

    model = build_model(config, NavigationVecEnv(2), tmp_path / "clone")

    def agreement():
        with torch.no_grad():
            chosen, _ = model.predict(demos.observations, deterministic=True)
        return float(np.mean(chosen == demos.actions))

    before = agreement()
    history = clone(model, demos, epochs=30, batch_size=128)
    assert history[-1] < 0.75 * history[0]
    assert agreement() > max(0.7, before + 0.3)  # from about 0.13 to about 0.75

    run = tiny_config("ppo", extra=["demonstrations=3", "clone_epochs=2"])
    train(run, tmp_path / "run", progress_bar=False)
    cloned = json.loads((tmp_path / "run" / "config.json").read_text())["state"]["cloned"]
    assert cloned["episodes"] == 3 and len(cloned["cross_entropy"]) == 2
    with pytest.raises(InputError, match="not dqn"):
        tiny_config("dqn", extra=["demonstrations=3"])


def test_frame_stack_feeds_the_policy_what_vec_frame_stack_fed_it_in_training(tmp_path):
    import numpy as np
    import torch
    from stable_baselines3.common.vec_env import VecFrameStack

    from navbench.agents.features import GoalFrameFeatures
    from navbench.agents.policies import FrameStack
    from navbench.env.navigation import NavigationEnv
    from navbench.env.sb3 import NavigationVecEnv
    from navbench.scenarios import generate_scenario

    # Training sees SB3's wrapper on the batched env; evaluation, navbench's FrameStack fed
    # one observation at a time. They agree step by step, across episode ends.
    venv = VecFrameStack(NavigationVecEnv(1, "warmup"), 2)
    venv.seed(4)
    stacked = venv.reset()
    frames = FrameStack(2, 31)
    np.testing.assert_array_equal(frames.push(stacked[0, 31:], True), stacked[0])
    assert not stacked[0, :31].any()  # nothing before the first observation
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(600):
        stacked, _, dones, _ = venv.step(rng.integers(3, size=1))
        np.testing.assert_array_equal(frames.push(stacked[0, 31:], bool(dones[0])), stacked[0])
        ends += bool(dones[0])
    assert ends >= 2

    # The goal-frame features read the newest of the stacked observations.
    features = GoalFrameFeatures(venv.observation_space, frame_size=31)
    single = GoalFrameFeatures(NavigationEnv().observation_space)
    batch = torch.as_tensor(stacked)
    assert torch.allclose(features(batch)[:, -2:], single(batch[:, 31:])[:, -2:])

    run = tiny_config("ppo", extra=["frame_stack=2", "hyperparams.features=goal_frame"])
    policy = load_learned("ppo", train(run, tmp_path / "stacked", progress_bar=False))
    assert policy.frames == 2 and policy.model.observation_space.shape == (62,)
    result = run_episode(policy, generate_scenario("warmup", 1), 0, EnvConfig())
    assert result.steps > 0


def test_sb3_evaluate_policy_drives_the_shipped_model_as_the_episode_loop_does():
    import gymnasium as gym
    from stable_baselines3.common.evaluation import evaluate_policy

    import navbench
    from navbench.agents.policies import wrap_for_model

    policy = load_learned("ppo")
    assert policy.frames == 2
    played = []

    class RecordScenario(gym.Wrapper):
        def reset(self, **kwargs):
            result = super().reset(**kwargs)
            played.append(self.unwrapped.scenario)
            return result

    env = wrap_for_model(RecordScenario(gym.make(navbench.ENV_ID)), policy)
    assert env.observation_space == policy.model.observation_space
    env.reset(seed=5)
    rewards, lengths = evaluate_policy(
        policy.model, env, n_eval_episodes=3, return_episode_rewards=True, warn=False
    )
    # evaluate_policy resets once more before its first episode.
    for scenario, reward, length in zip(played[1:], rewards, lengths):
        result = run_episode(policy, scenario, 0, EnvConfig())
        assert result.steps == length
        assert result.reward == pytest.approx(reward, rel=1e-5)  # SB3 sums float32 rewards


def test_the_learned_policy_acts_as_sb3s_predict_even_from_training_mode():
    policy = load_learned("ppo")
    rng = np.random.default_rng(3)
    observations = rng.uniform(-1, 1, size=(64, policy.model.observation_space.shape[0]))
    observations = observations.astype(np.float32)
    expected = [policy.model.predict(o, deterministic=True)[0] for o in observations]
    policy.model.set_training_mode(True)  # as a model mid-training is left
    actions = [policy._predict(o) for o in observations]
    assert not policy.model.training
    assert [(a.shape, int(a)) for a in actions] == [(a.shape, int(a)) for a in expected]
    assert len({int(a) for a in expected}) == 3


def test_run_state_round_trips_and_refuses_unknown_keys(tmp_path):
    from navbench.training.state import RunState

    state = RunState(stages=["warmup", "hard"], stage=1, timesteps=4096, best={"ratio": 1.1})
    state.save(tmp_path, {"algo": "ppo"})
    assert RunState.load(tmp_path) == state
    assert RunState.load(tmp_path).difficulty == "hard"
    blob = json.loads((tmp_path / "config.json").read_text())
    blob["state"]["stray"] = 1
    (tmp_path / "config.json").write_text(json.dumps(blob))
    with pytest.raises(InputError, match="unknown key 'stray'"):
        RunState.load(tmp_path)


def test_model_files_cannot_run_code(tmp_path):
    """A crafted SB3 archive, or a .pt holding a pickled object, runs nothing when loaded."""
    import pickle
    import zipfile

    import torch

    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    shipped = load_learned("ppo")
    crafted = tmp_path / "crafted.zip"
    with zipfile.ZipFile(crafted, "w") as archive:
        archive.writestr("data", pickle.dumps(Payload()))
        archive.writestr("policy.pth", b"")
    with pytest.raises(InputError, match="--trust-model"):
        load_learned("ppo", crafted)
    assert not marker.exists()
    crafted_pt = tmp_path / "crafted.pt"
    torch.save(
        {"format": "navbench.policy/1", "description": Payload(), "state_dict": {}}, crafted_pt
    )
    with pytest.raises(InputError, match="not a navbench.policy/1 policy file"):
        load_learned("ppo", crafted_pt)
    assert not marker.exists()
    # A description may only name the classes navbench builds.
    blob = torch.load(shipped.path, weights_only=True)
    description = json.loads(blob["description"])
    description["activation"] = "os.system"
    blob["description"] = json.dumps(description)
    torch.save(blob, tmp_path / "renamed.pt")
    with pytest.raises(InputError, match="unknown part"):
        load_learned("ppo", tmp_path / "renamed.pt")


def test_evaluate_refuses_an_archive_without_trust_and_warns_with_it(tmp_path, capsys):
    path = train(tiny_config("ppo"), tmp_path / "run", progress_bar=False)
    args = ["evaluate", "--algo", "ppo", "--model", str(path.with_suffix(".zip"))]
    args += ["--difficulty", "warmup", "--episodes", "1", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "refused")]) == 2
    assert "--trust-model" in capsys.readouterr().err
    assert not (tmp_path / "refused").exists()
    assert main([*args, "--out", str(tmp_path / "trusted"), "--trust-model"]) == 0
    assert "warning: --trust-model" in capsys.readouterr().err


DOMAINS = [
    "domains=[{name: fixed, envs: 2}, {name: random, envs: 1, task: random},"
    " {name: noisy, envs: 1, task: random, env: {ray_noise: 2.0, motion_noise_step: 0.5}}]"
]


def test_domains_split_the_environments_demonstrations_and_evaluations(tmp_path):
    from navbench.env.sb3 import MixedVecEnv
    from navbench.training.loop import training_envs

    config = tiny_config("ppo", steps=256, extra=[*DOMAINS, "demonstrations=3"])
    venv = training_envs(config, "warmup")
    assert isinstance(venv, MixedVecEnv) and venv.num_envs == 4
    fixed, random, noisy = venv.groups
    assert fixed.batch.profile.task == "fixed" and random.batch.profile.task == "random"
    assert noisy.batch.config.ray_noise == 2.0 and random.batch.config.ray_noise == 0.0
    assert noisy.batch.config.reward == config.env.reward  # the run's reward in every domain
    venv.seed(5)
    obs = venv.reset()
    assert obs.shape == (4, *fixed.observation_space.shape)
    starts = [b.batch.scenarios[0].start for b in venv.groups]
    assert starts[0] == (22.0, 288.0) and starts[1] != starts[0]  # the random task moves it
    obs, rewards, dones, infos = venv.step(np.zeros(4, dtype=np.int64))
    assert rewards.shape == dones.shape == (4,) and len(infos) == 4
    train(config, tmp_path / "run", progress_bar=False)
    rows = read_evaluations(tmp_path / "run")
    assert rows and [d.split(":")[0] for d in rows[0]["domains"].split()] == [
        "fixed",
        "random",
        "noisy",
    ]
    state = json.loads((tmp_path / "run" / "config.json").read_text())["state"]
    assert state["cloned"]["episodes"] == 3  # 3 split 2:1:1 in whole episodes: 1, 1, 1


@pytest.mark.parametrize(
    ("domains", "message"),
    [
        ("[{name: a, envs: 3}]", "must add up to n_envs"),
        ("[{name: a, envs: 2}, {name: a, envs: 2}]", "different names"),
        ("[{name: a, envs: 4, env: {n_rays: 12}}]", "changes the observation.s size"),
        ("[{name: a, envs: 4, env: {ray_noise: -1}}]", "ray_noise"),
        ("[{name: a, envs: 4, task: circle}]", "task"),
        ("[{name: a, envs: 4, colour: red}]", "colour"),
    ],
)
def test_bad_domains_are_refused_naming_what_is_wrong(domains, message):
    with pytest.raises(InputError, match=message):
        tiny_config("ppo", extra=[f"domains={domains}"])


def test_a_suites_domain_trains_on_its_worlds_and_is_judged_on_the_held_out_ones(
    tmp_path, monkeypatch
):
    """BARN's recipe: every reset draws one of the training suite's worlds, the teacher drives
    training worlds, and each evaluation runs the development suite's first scenarios."""
    from navbench.scenarios import load_suite
    from navbench.training.loop import training_envs
    from navbench.training.suites import eval_suite

    monkeypatch.chdir(ROOT)  # the recipe's suite paths are the repository's
    config = load_train_config(
        "ppo_barn",
        "barn",
        overrides=[
            "env.action=unicycle",
            "total_timesteps=128",
            "n_envs=4",
            "domains=[{name: barn, envs: 4, suite: data/barn/barn-training.json, "
            "eval_suite: data/barn/barn-development.json}]",
            "eval_freq=64",
            "eval_episodes=2",
            "demonstrations=2",
            *TINY_HYPER["ppo"],
        ],
    )
    training = load_suite(ROOT / "data" / "barn" / "barn-training.json")
    development = load_suite(ROOT / "data" / "barn" / "barn-development.json")
    (group,) = training_envs(config, "barn").groups
    assert group.batch.pool == training.scenarios  # the 150 worlds, whatever map_pool says
    group.seed(3)
    group.reset()
    assert all(s in training.scenarios for s in group.batch.scenarios)
    assert eval_suite(config, "barn", config.domains[0]).scenarios == development.scenarios[:2]
    train(config, tmp_path / "run", progress_bar=False)
    rows = read_evaluations(tmp_path / "run")
    assert rows and rows[0]["episodes"] == "2" and rows[0]["difficulty"] == "barn"
    state = json.loads((tmp_path / "run" / "config.json").read_text())["state"]
    assert state["cloned"]["episodes"] == 2


@pytest.mark.parametrize(
    ("domain", "message"),
    [
        ("{name: b, envs: 4, suite: data/barn/barn-training.json}", "go together"),
        (
            "{name: b, envs: 4, suite: data/barn/barn-test.json, "
            "eval_suite: data/barn/barn-test.json}",
            "held out",
        ),
        (
            "{name: b, envs: 4, task: random, suite: data/barn/barn-training.json, "
            "eval_suite: data/barn/barn-development.json}",
            "drop difficulty and task",
        ),
    ],
)
def test_bad_suite_domains_are_refused_naming_what_is_wrong(domain, message):
    with pytest.raises(InputError, match=message):
        tiny_config("ppo", extra=[f"domains=[{domain}]"])


def test_a_missing_suite_file_is_named_with_the_folder_it_was_looked_for_in(tmp_path, monkeypatch):
    from navbench.training.loop import training_envs

    monkeypatch.chdir(tmp_path)
    config = tiny_config(
        "ppo",
        extra=[
            "domains=[{name: b, envs: 4, suite: nowhere/training.json, "
            "eval_suite: nowhere/development.json}]"
        ],
    )
    with pytest.raises(InputError, match=r"domains\[b\]\.suite: nowhere/training.json is not"):
        training_envs(config, "warmup")


def test_demonstrations_are_apportioned_in_whole_episodes_that_add_up():
    from navbench.training.loop import apportion

    assert apportion(3, [2, 1, 1]) == [1, 1, 1]
    assert apportion(2000, [16, 8, 8]) == [1000, 500, 500]
    assert apportion(7, [1, 1]) == [4, 3]
    assert sum(apportion(101, [5, 3, 3, 1])) == 101


#: A few hundred steps of each continuous learner on the unicycle robot.
CONTINUOUS = {
    "ppo": TINY_HYPER["ppo"],
    "sac": ["hyperparams.learning_starts=50", "hyperparams.buffer_size=1000"],
    "td3": ["hyperparams.learning_starts=50", "hyperparams.buffer_size=1000"],
}


@pytest.mark.parametrize("algo", sorted(CONTINUOUS))
def test_each_continuous_learner_trains_resumes_and_loads_on_the_unicycle(algo, tmp_path):
    run = tmp_path / algo
    # The recipe's own environments, which its domains split.
    tiny = [t for t in TINY if not t.startswith("n_envs")]
    overrides = ["env.action=unicycle", *tiny, "demonstrations=4", *CONTINUOUS[algo]]
    config = load_train_config(algo, "hard", overrides=["total_timesteps=256", *overrides])
    assert config.env.kind.continuous and config.domains  # the hard-unicycle recipe, its domains
    train(config, run, progress_bar=False)
    longer = load_train_config(algo, "hard", overrides=["total_timesteps=512", *overrides])
    path = train(longer, run, resume=True, progress_bar=False)
    state = json.loads((run / "config.json").read_text())["state"]
    assert state["timesteps"] >= 512 and state["resumes"] == 1
    assert state["cloned"]["episodes"] == 4  # warm-started from the pursuit-driven optimum
    policy = load_learned(algo, path, action="unicycle")
    archive = load_learned(algo, run / "model.zip", trust=True, action="unicycle")
    observations = np.random.default_rng(0).uniform(-1, 1, (200, 2 * 29)).astype(np.float32)
    actions = policy.model.predict(observations, deterministic=True)[0]
    assert actions.shape == (200, 2) and np.all(np.abs(actions) <= 1)
    assert np.allclose(actions, archive.model.predict(observations, deterministic=True)[0])
    result = run_episode(policy, load_suite_scenario(), 0, EnvConfig(action="unicycle"))
    assert (result.outcome == "timeout") == (result.steps == EnvConfig().max_steps)
    with pytest.raises(InputError, match="trained for action=unicycle"):
        load_learned(algo, path)  # on the primitives


@pytest.mark.parametrize("algo", ["sac", "ppo"])
def test_the_unicycle_recipe_is_the_shipped_continuous_models_and_it_drives_the_unicycle(algo):
    from conftest import shipped_card

    card, config, _ = shipped_card(
        f"{algo}_unicycle", algo, "--env action=unicycle ", overrides=("env.action=unicycle",)
    )
    assert card["action"] == "unicycle"
    assert [d.name for d in config.domains] == ["random", "noisy", "moving"]
    # The default model of the learner on the unicycle is this one, and it drives that robot.
    policy = load_learned(algo, action="unicycle")
    assert policy.path.name == f"{algo}_unicycle.pt"
    result = run_episode(policy, load_suite_scenario(), 0, EnvConfig(action="unicycle"))
    assert result.outcome == "goal"
