"""The unicycle's controllers: wall time per control step of ``mppi``, ``dwa`` and Regulated
Pure Pursuit, on hard random tasks, in one process on one core.

``mppi`` must take at most 20 ms a step at its default settings (256 samples, a horizon of 12)
and never more than the control period ``dt`` (250 ms). Every step's decision is timed (the
method's ``act``, or the pursuit's), after one untimed episode that loads PyTorch and compiles
the kernels; the figures are the mean, the median, the 99th percentile and the largest, each
with its ratio to the 20 ms target, and the pursuit's mean as the reference of the same run.

Usage: ``python benchmarks/controllers.py [--episodes 10]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from navbench.controllers.pure_pursuit import RegulatedPurePursuit
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.planners.optimal import shortest_path
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import generate_suite, get_profile, with_task
from navbench.scenarios.seeds import DEVELOPMENT_SEED_MIN

TARGET_S = 0.020
CONFIG = EnvConfig(action="unicycle")


def step_times(name: str, scenarios: list, timed: bool = True) -> list[float]:
    """Seconds of every decision of ``name`` (``pursuit`` for Regulated Pure Pursuit on the
    exact optimum's plan) over ``scenarios``."""
    times = []
    for scenario in scenarios:
        env = NavigationEnv(config=CONFIG)
        obs, _ = env.reset(options={"scenario": scenario})
        if name == "pursuit":
            follower = RegulatedPurePursuit(shortest_path(scenario).path, scenario, CONFIG)
        else:
            method = make_method(name, MethodOptions(action="unicycle"))
            method.begin(scenario, CONFIG)
        for _ in range(CONFIG.max_steps):
            started = time.perf_counter()
            if name == "pursuit":
                action = follower.act(env.pose, env.velocity)
            else:
                action = method.act(env.pose, obs)
            times.append(time.perf_counter() - started)
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
    return times if timed else []


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10, help="tasks per controller")
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    profile = with_task(get_profile("hard"), "random")
    scenarios = list(generate_suite(profile, args.episodes + 1, DEVELOPMENT_SEED_MIN).scenarios)
    warm, tasks = scenarios[:1], scenarios[1:]
    reference = None
    for name in ("pursuit", "dwa", "mppi"):
        step_times(name, warm, timed=False)  # PyTorch's import, the kernels' compilation
        seconds = np.asarray(step_times(name, tasks))
        if reference is None:
            reference = seconds.mean()
        figures = {
            "mean": seconds.mean(),
            "median": np.median(seconds),
            "p99": np.percentile(seconds, 99),
            "max": seconds.max(),
        }
        text = ", ".join(
            f"{k} {v * 1000:.2f} ms ({v / TARGET_S:.2f}x the 20 ms target)"
            for k, v in figures.items()
        )
        print(f"{name:<8} {len(seconds):>5} steps: {text}")
        print(f"{'':<8} mean {seconds.mean() / reference:.1f}x the pursuit's; max over dt "
              f"{seconds.max() / CONFIG.dt:.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
