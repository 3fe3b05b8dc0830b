"""How many steps the path tracker wastes, before and after its lattice refinement.

On hard maps (fixed task, seed 123, and random tasks, seed 123), each planner's plan is driven
twice: by the pure-pursuit follower alone (the tracker up to navbench 0.x), and by the replay
of its refinement (:func:`navbench.planners.lattice.refine`, what the tracker does now where
motion is exact). The figure is the mean steps over the episodes both solved, as a ratio to
the fewest the primitives allow (``lattice``); the gap closed is how much of pure pursuit's
excess the refinement removes. Times are the lattice search's per scenario and the
refinement's per episode, in the same run.

Usage: ``python benchmarks/steps_gap.py [--episodes 20]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from navbench.controllers.tracker import PathTracker
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.planners import lattice
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import generate_suite


def drive(tracker, scenario, config) -> int | None:
    """Steps the tracker takes to the goal, ``None`` if it does not get there."""
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    for steps in range(1, config.max_steps + 1):
        _, _, terminated, truncated, info = env.step(tracker.act(env.pose))
        if terminated or truncated:
            return steps if info["is_success"] else None
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    args = parser.parse_args()
    config = EnvConfig()
    lattice.search(generate_suite("warmup", 1, 0)[0], config)  # compile the kernels
    for difficulty in ("hard", "hard-random"):
        suite = list(generate_suite(difficulty, args.episodes, 123))
        started = time.perf_counter()
        fewest = [len(lattice.fewest_steps(s, config).actions) for s in suite]
        search_s = (time.perf_counter() - started) / len(suite)
        print(f"{difficulty}: lattice search {search_s * 1000:.0f} ms per scenario")
        for name in ("optimal", "astar", "rrtstar"):
            planner = make_method(name, MethodOptions())
            pursuit, refined, optimum, refine_s = [], [], [], []
            for s, least in zip(suite, fewest):
                plan = planner.plan(s, s.seed or 0)
                started = time.perf_counter()
                replay = lattice.refine(np.asarray(plan.path), s, config)
                refine_s.append(time.perf_counter() - started)
                a = drive(PathTracker(plan.path, s, config), s, config)
                b = len(replay.actions) if replay.found else None
                if a is not None and b is not None:
                    pursuit.append(a)
                    refined.append(b)
                    optimum.append(least)
            p = np.mean(pursuit) / np.mean(optimum)
            r = np.mean(refined) / np.mean(optimum)
            closed = (p - r) / (p - 1) if p > 1 else float("nan")
            print(
                f"  {name:8s} n={len(optimum):3d}  steps / fewest: pure pursuit {p:.3f}, "
                f"refined {r:.3f}  (gap closed {closed:.0%}; refinement "
                f"{np.mean(refine_s) * 1000:.1f} ms mean, {np.max(refine_s) * 1000:.0f} ms max)"
            )


if __name__ == "__main__":
    main()
