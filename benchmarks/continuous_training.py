"""Training throughput of the continuous learners on the unicycle robot, each against the same
learner on Gymnasium's Pendulum-v1 in the same run; the PPO update's time; and what an
activation equal to ``tanh`` but cheaper, or ``torch.compile``, would give the shipped recipe.

- SAC, TD3 and a Gaussian PPO, SB3's defaults but for the networks of navbench's recipes, on
  8 batched unicycle environments (navbench's ``NavigationVecEnv``, resets from a pool of maps)
  and on 8 Pendulum-v1 environments in SB3's ``DummyVecEnv``, one PyTorch thread: steps/s and
  the ratio.
- The PPO update (10 epochs over 4,096 samples, batches of 1,024): seconds per update.
- ``tanh`` against ``relu`` and ``2 sigmoid(2x) - 1`` (the same function) on a 1024 x 128
  batch, then the shipped discrete recipe's rollout-and-update throughput with each of
  ``nn.Tanh``, the sigmoid form, and ``torch.compile`` of the policy's forward pass.

Usage: ``python benchmarks/continuous_training.py [--steps 4000]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import gymnasium as gym
import torch
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from torch import nn

from navbench.env.config import EnvConfig
from navbench.env.sb3 import NavigationVecEnv
from navbench.scenarios import generate_suite, get_profile, with_task
from navbench.scenarios.seeds import TRAIN_SEED_MIN

UNICYCLE = EnvConfig(action="unicycle")


class SigmoidTanh(nn.Module):
    """``tanh`` as ``2 sigmoid(2x) - 1``: the same function, a cheaper kernel here."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return 2.0 * torch.sigmoid(2.0 * x) - 1.0


def quiet(model: object) -> object:
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def learner(algo: str, venv: VecEnv) -> object:
    common = {"seed": 0, "device": "cpu", "verbose": 0}
    if algo == "ppo":
        return quiet(
            PPO(
                "MlpPolicy",
                venv,
                n_steps=4096 // venv.num_envs,
                batch_size=1024,
                **common,
                policy_kwargs={"net_arch": {"pi": [128, 128], "vf": [128, 128]}},
            )
        )
    cls = SAC if algo == "sac" else TD3
    arch = {"net_arch": {"pi": [256, 256], "qf": [256, 256]}}
    return quiet(cls("MlpPolicy", venv, learning_starts=500, policy_kwargs=arch, **common))


def rate(model: object, steps: int) -> float:
    model.learn(1000)  # warm up: compile, allocate, fill the first buffer
    started = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - started)


def unicycle_envs(n: int) -> VecEnv:
    pool = generate_suite(with_task(get_profile("hard"), "random"), 200, TRAIN_SEED_MIN).scenarios
    return NavigationVecEnv(n, config=UNICYCLE, pool=pool)


def pendulum_envs(n: int) -> VecEnv:
    return DummyVecEnv([lambda: gym.make("Pendulum-v1") for _ in range(n)])


def timed(run: Callable[[], object], repeats: int) -> float:
    run()
    started = time.perf_counter()
    for _ in range(repeats):
        run()
    return (time.perf_counter() - started) / repeats


def activations() -> None:
    x = torch.randn(1024, 128)
    seconds = {
        "tanh": timed(lambda: torch.tanh(x), 200),
        "relu": timed(lambda: torch.relu(x), 200),
        "2 sigmoid(2x) - 1": timed(lambda: 2.0 * torch.sigmoid(2.0 * x) - 1.0, 200),
    }
    for name, s in seconds.items():
        print(f"  {name:<18} {s * 1e6:8.1f} us on 1024 x 128   {s / seconds['tanh']:.2f}x tanh")


def recipe_rate(activation: type, compiled: bool, steps: int) -> float:
    from navbench.env.config import RewardWeights

    pool = generate_suite("hard", 500, TRAIN_SEED_MIN).scenarios
    config = EnvConfig(reward=RewardWeights(progress_distance="geodesic"))
    venv = NavigationVecEnv(32, config=config, pool=pool)
    model = quiet(
        PPO(
            "MlpPolicy",
            venv,
            n_steps=4096 // 32,
            batch_size=1024,
            seed=0,
            device="cpu",
            verbose=0,
            policy_kwargs={
                "net_arch": {"pi": [128, 128], "vf": [128, 128]},
                "activation_fn": activation,
            },
        )
    )
    if compiled:
        model.policy.mlp_extractor = torch.compile(model.policy.mlp_extractor)
    return rate(model, steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000, help="timed steps per learner")
    args = parser.parse_args()
    torch.set_num_threads(1)
    print("steps/s on 8 environments, one thread (the ratio: unicycle over Pendulum-v1)")
    for algo in ("sac", "td3", "ppo"):
        steps = args.steps if algo != "ppo" else max(args.steps, 8192)
        ours = rate(learner(algo, unicycle_envs(8)), steps)
        theirs = rate(learner(algo, pendulum_envs(8)), steps)
        print(
            f"  {algo:<4} unicycle {ours:8,.0f}   Pendulum-v1 {theirs:8,.0f}   {ours / theirs:.2f}x"
        )
    model = learner("ppo", unicycle_envs(8))
    model.learn(4096)
    update = timed(model.train, 3)
    print(f"the PPO update (10 epochs over 4,096 samples): {update:.2f} s")
    print("activations:")
    activations()
    print("the shipped recipe's networks, 32 envs, rollout and update, steps/s:")
    base = recipe_rate(nn.Tanh, False, 16384)
    for label, activation, compiled in (
        ("2 sigmoid(2x) - 1", SigmoidTanh, False),
        ("tanh, torch.compile", nn.Tanh, True),
    ):
        value = recipe_rate(activation, compiled, 16384)
        print(f"  {label:<22} {value:8,.0f}   {value / base:.2f}x nn.Tanh ({base:,.0f})")


if __name__ == "__main__":
    main()
