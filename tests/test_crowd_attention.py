"""The attention over pedestrians (navbench.agents.crowd_attention): a set function of who is
seen, which PPO trains through SB3's policy_kwargs and a weights-only file rebuilds."""

import numpy as np
import pytest
import torch

from navbench.agents.crowd_attention import CrowdAttention
from navbench.env.config import EnvConfig
from navbench.env.layout import SLOT_SIZE
from navbench.env.navigation import NavigationEnv

SLOTS = 4


def _extractor(env):
    torch.manual_seed(0)
    return CrowdAttention(env.observation_space, SLOTS, len(env.config.kind.features))


def _observations(env, count=32, seed=0):
    """Real observations among pedestrians, with between none and all slots filled."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    rows = []
    while len(rows) < count:
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(3)))
        rows.append(obs)
        if terminated or truncated:
            env.reset(seed=int(rng.integers(1000)))
    return torch.as_tensor(np.array(rows))


@pytest.fixture(scope="module")
def env():
    return NavigationEnv(config=EnvConfig(pedestrians=6, observed_pedestrians=SLOTS))


def test_the_crowd_is_a_set_of_who_is_seen(env):
    extractor = _extractor(env)
    obs = _observations(env)
    robot = env.observation_space.shape[0] - SLOTS * SLOT_SIZE
    seen = obs[:, robot:].reshape(-1, SLOTS, SLOT_SIZE)[:, :, -1] > 0.5
    assert seen.any(dim=1).sum() >= 8 and (~seen).any()  # crowds seen, and empty slots
    out = extractor(obs)
    attention = extractor.attention
    assert out.shape == (len(obs), robot + 64) and torch.isfinite(out).all()
    assert torch.equal(out[:, :robot], obs[:, :robot])  # the robot's part passes unchanged
    # Weights: a softmax over those seen, none on an empty slot.
    assert torch.all(attention[~seen] == 0)
    sums = attention.sum(dim=1)
    assert torch.allclose(sums[seen.any(dim=1)], torch.ones(int(seen.any(dim=1).sum())))
    # The slots' order does not matter, nor what an empty slot holds.
    slots = obs[:, robot:].reshape(-1, SLOTS, SLOT_SIZE)
    shuffled = slots[:, torch.tensor([2, 0, 3, 1])]
    junk = shuffled.clone()
    empty = junk[:, :, -1] < 0.5
    junk[..., :-1][empty] = 0.7
    for variant in (shuffled, junk):
        again = extractor(torch.cat([obs[:, :robot], variant.reshape(len(obs), -1)], dim=1))
        assert torch.allclose(again, out, atol=1e-6)
    # With no one seen the crowd's vector is zero, whatever the slots hold.
    alone = obs.clone()
    alone[:, robot:] = 0.3
    alone[:, robot + SLOT_SIZE - 1 :: SLOT_SIZE] = 0.0
    assert torch.equal(extractor(alone)[:, robot:], torch.zeros(len(obs), 64))


@pytest.fixture(scope="module")
def trained(env):
    from stable_baselines3 import PPO

    kwargs = {"slots": SLOTS, "robot_features": len(env.config.kind.features)}
    extractor = {"features_extractor_class": CrowdAttention, "features_extractor_kwargs": kwargs}
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=128,
        batch_size=64,
        n_epochs=2,
        seed=0,
        device="cpu",
        policy_kwargs=extractor,
    )
    before = {k: v.clone() for k, v in model.policy.state_dict().items() if "score" in k}
    model.learn(256)
    return model, before


def test_ppo_trains_with_it_and_a_weights_file_rebuilds_it(env, trained, tmp_path):
    from navbench.agents.weights import export_policy, load_weights

    model, before = trained
    after = model.policy.state_dict()
    assert any(not torch.equal(before[k], after[k]) for k in before)  # attention learned
    path = export_policy(model, "ppo", tmp_path / "policy.pt", SLOTS)
    policy = load_weights(path, "ppo")
    assert type(policy.features_extractor).__name__ == "CrowdAttention"
    obs = _observations(env, 16, seed=3).numpy()
    theirs, _ = model.predict(obs, deterministic=True)
    ours, _ = policy.predict(obs, deterministic=True)
    assert np.array_equal(theirs, ours) and policy.observed_pedestrians == SLOTS


def test_it_refuses_an_observation_without_room_for_its_slots(env):
    with pytest.raises(ValueError, match="holds no 40 slots"):
        CrowdAttention(env.observation_space, 40, 7)


def test_a_recipe_asks_for_it_by_name_and_needs_slots(tmp_path):
    from navbench.env.sb3 import NavigationVecEnv
    from navbench.errors import InputError
    from navbench.training.config import load_train_config
    from navbench.training.loop import build_model

    base = ["n_envs=2", "hyperparams.features=crowd_attention"]
    config = load_train_config(
        "ppo", "warmup", overrides=[*base, "env.pedestrians=3", f"env.observed_pedestrians={SLOTS}"]
    )
    model = build_model(config, NavigationVecEnv(2, config=config.env), tmp_path / "a")
    assert isinstance(model.policy.features_extractor, CrowdAttention)
    assert model.policy.features_extractor.slots == SLOTS
    # The recipe is refused as it is read, before any run folder is made.
    with pytest.raises(InputError, match="needs pedestrians' slots"):
        load_train_config("ppo", "warmup", overrides=base)
    with pytest.raises(InputError, match="needs pedestrians' slots"):
        load_train_config("ppo", "warmup", overrides=[*base, "frame_stack=2"])
    crowded = [*base, f"env.observed_pedestrians={SLOTS}", f"env.pedestrians={SLOTS + 1}"]
    with pytest.raises(InputError, match=rf"pedestrians={SLOTS + 1} is more than .* holds"):
        load_train_config("ppo", "warmup", overrides=crowded)


def test_the_attention_recipe_holds_every_domains_pedestrians():
    from navbench.training.config import load_train_config

    config = load_train_config("ppo_crowd_attention", "hard")
    assert config.algo_params().features == "crowd_attention"
    assert config.frame_stack == 1 and config.env.pedestrians_occluded
    counts = [env.pedestrians for _, env in config.domain_envs()]
    assert max(counts) == config.env.observed_pedestrians and min(counts) == 2
    models = {env.pedestrian_model for _, env in config.domain_envs()}
    seen = {env.pedestrians_see_robot for _, env in config.domain_envs()}
    assert models == {"orca", "social_force"} and seen == {True, False}


def test_evaluate_refuses_a_crowd_larger_than_its_set_or_a_file_of_another_layout(
    trained, tmp_path, capsys
):
    from navbench.agents.weights import export_policy
    from navbench.cli import main

    model, _ = trained
    path = export_policy(model, "ppo", tmp_path / "policy.pt", SLOTS)
    out = tmp_path / "results"
    argv = ["evaluate", "--algo", "ppo", "--model", str(path), "--episodes", "1", "--out", str(out)]
    assert main([*argv, "--env", f"pedestrians={SLOTS}"]) == 0 and out.is_dir()
    out = tmp_path / "crowded"
    argv[-1] = str(out)
    assert main([*argv, "--env", f"pedestrians={SLOTS + 2}"]) == 2 and not out.exists()
    assert f"pedestrians={SLOTS + 2}: more than the {SLOTS} slots" in capsys.readouterr().err
    # A file that says its observation holds 2 slots, about an extractor of 4.
    wrong = export_policy(model, "ppo", tmp_path / "wrong.pt", 2)
    bad = ["evaluate", "--algo", "ppo", "--model", str(wrong), "--episodes", "1"]
    assert main([*bad, "--out", str(out), "--env", "pedestrians=2"]) == 2
    err = capsys.readouterr().err
    assert "observation layout does not match" in err and "observed_pedestrians=2" in err
    assert not out.exists()
