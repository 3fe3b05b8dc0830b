"""PPO training throughput: the batched VecEnv against the thesis set-up, in one run.

Both use the thesis hyperparameters (4096 steps per rollout over all envs, batch 1024,
10 epochs, separate [128, 128] networks) and one PyTorch thread. The thesis set-up is one
``NavigationEnv`` in Stable-Baselines3's ``DummyVecEnv``; navbench's is the compiled
``NavigationVecEnv`` with several batch sizes, which is how the default ``n_envs`` was chosen.
The targets are at least 6x the thesis set-up (which ran at about 1,250 steps/s on the reference
machine) on one thread, and 20,000 steps/s with ``navbench train``'s defaults: 32 envs, the
rollout on one thread and the update on two (the environments are idle while it runs), resets
drawn from a pool of maps made ahead of time (``map_pool``) and PyTorch's argument checks of
the action distributions off. The last line is the same with a fresh map on every reset.

Usage: ``python benchmarks/train_throughput.py [--steps 40960] [--n-envs 8,16,32,64]``
"""

from __future__ import annotations

import argparse
import time

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from navbench.env.navigation import NavigationEnv
from navbench.env.sb3 import NavigationVecEnv
from navbench.training.callbacks import UpdateThreads
from navbench.training.config import TrainConfig, load_train_config
from navbench.training.suites import map_pool

TARGET_RATIO = 6.0
#: navbench train's defaults, in steps per second.
TARGET = 20_000


def steps_per_second(venv: VecEnv, steps: int, update_threads: int = 1) -> float:
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=4096 // venv.num_envs,
        batch_size=1024,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.01,
        n_epochs=10,
        policy_kwargs={"net_arch": {"pi": [128, 128], "vf": [128, 128]}},
        seed=0,
        device="cpu",
        verbose=0,
    )
    model.set_logger(Logger(folder=None, output_formats=[]))  # else SB3 makes a folder in /tmp
    threads = UpdateThreads(1, update_threads)
    model.learn(4096, callback=threads)  # warm up: compile the kernels, allocate the buffers
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False, callback=threads)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=40_960)
    parser.add_argument("--n-envs", default="8,16,32,64")
    args = parser.parse_args()
    torch.set_num_threads(1)
    reference = steps_per_second(DummyVecEnv([NavigationEnv]), args.steps)
    print(f"thesis set-up (DummyVecEnv, 1 env): {reference:8,.0f} steps/s (reference)")
    defaults = TrainConfig()
    n_default = load_train_config("ppo", "hard").n_envs
    for n in (int(v) for v in args.n_envs.split(",")):
        rate = steps_per_second(NavigationVecEnv(n), args.steps)
        verdict = "meets" if rate >= TARGET_RATIO * reference else "MISSES"
        print(
            f"batched NavigationVecEnv, {n:>3} envs, 1 thread: {rate:8,.0f} steps/s, "
            f"{rate / reference:4.1f}x ({verdict} the {TARGET_RATIO:g}x target)"
        )
    # navbench train's defaults: the update on update_threads, resets from a pool of maps and
    # no re-validation of the action distributions (as train() sets).
    torch.distributions.Distribution.set_default_validate_args(False)
    pool = map_pool(defaults, "hard", 0, None, defaults.env)
    for label, venv in (
        (f"a pool of {defaults.map_pool:,} maps", NavigationVecEnv(n_default, pool=pool)),
        ("fresh maps", NavigationVecEnv(n_default)),
    ):
        rate = steps_per_second(venv, args.steps, defaults.update_threads)
        verdict = "meets" if rate >= TARGET else "MISSES"
        print(
            f"navbench train's default ({n_default} envs, the update on "
            f"{defaults.update_threads} threads), {label}: {rate:8,.0f} steps/s, "
            f"{rate / reference:4.1f}x ({verdict} the {TARGET:,} target)"
        )


if __name__ == "__main__":
    main()
