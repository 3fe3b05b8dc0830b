"""Environment throughput among pedestrians: steps per second with 10 pedestrians against the
same environment without them, measured here in the same process.

The reference runs are navbench's own: one env (``gymnasium.make``, its wrappers included) and
a compiled batch of 64 on hard maps with no pedestrians, random actions from a fixed seed,
resetting whenever an episode ends. The same runs are then made with 10 pedestrians of each
crowd model (``orca``: the ``pyrvo`` package; ``social_force``: ``pysocialforce``) among the
rectangles (``pedestrian_layout = "free"``, the default) and in CrowdNav's circle crossing in
open space (the ``open`` profile).
Targets (issue 30): one env with 10 ORCA pedestrians at least 0.3x the env without them, and a
batch of 64 at least 0.3x the batch without them.

Each crowd model is called once a step per environment, from Python: ``pyrvo`` has no call
that steps several simulations at once, so a batch costs its size times one simulation's step.
The script also prints one ORCA ``do_step`` alone (the package's own cost) and the rest of a
crowd's step (navbench's Python around it), which bound what a batch can reach.

Usage: ``python benchmarks/crowd_throughput.py [--seconds 3] [--batch 64]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import navbench  # noqa: F401 (registers the environment)
from env_throughput import rate, single_env_runner, vector_runner
from navbench.env.batched import BatchedNavigationEnv
from navbench.env.navigation import NavigationEnv
from navbench.env.world.crowd import Crowd

TARGET_RATIO = 0.3
PEDESTRIANS = 10


def crowd_config(model: str, layout: str = "free") -> dict:
    return {"pedestrians": PEDESTRIANS, "pedestrian_model": model, "pedestrian_layout": layout}


def report(label: str, value: float, reference: float) -> None:
    ratio = value / reference
    verdict = "meets" if ratio >= TARGET_RATIO else "MISSES"
    print(
        f"{label:<44} {value:>10,.0f} steps/s   {ratio:5.2f}x without pedestrians "
        f"({verdict} the {TARGET_RATIO}x target)"
    )


class TimedSimulator:
    """Stands in for a crowd's pyrvo simulator, timing its ``do_step`` calls."""

    def __init__(self, sim: object) -> None:
        self.sim, self.seconds = sim, 0.0

    def do_step(self) -> None:
        started = time.perf_counter()
        self.sim.do_step()
        self.seconds += time.perf_counter() - started

    def __getattr__(self, name: str) -> object:
        return getattr(self.sim, name)


def crowd_step_costs(seconds: float) -> None:
    """One ORCA crowd's step, in open space and on a hard map: the whole of it, and pyrvo's
    ``do_step`` within it (the package's own cost, the floor of the crowd's)."""
    for difficulty, layout in (("open", "circle"), ("hard", "free")):
        env = NavigationEnv(difficulty=difficulty, config=crowd_config("orca", layout))
        env.reset(seed=0)
        crowd: Crowd = env.crowd
        timed = TimedSimulator(crowd.model.sim)
        crowd.model.sim = timed
        robot = np.asarray(env.pose[:2])
        steps, started = 0, time.perf_counter()
        while time.perf_counter() - started < seconds / 2:
            crowd.moved_to(crowd.positions + crowd.displacements(robot))
            steps += 1
        total = (time.perf_counter() - started) / steps
        print(
            f"one ORCA crowd of {PEDESTRIANS} ({difficulty}, {layout}): {total * 1e6:.0f} us a "
            f"step, of which pyrvo's do_step {timed.seconds / steps * 1e6:.0f} us"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    parser.add_argument("--batch", type=int, default=64, help="environments in the batch")
    args = parser.parse_args()
    single = rate(single_env_runner("navbench/Navigation-v0", 3), args.seconds)
    print(f"{'one env, no pedestrians':<44} {single:>10,.0f} steps/s   (the reference)")
    for model, layout, difficulty in (
        ("orca", "free", "hard"),
        ("social_force", "free", "hard"),
        ("orca", "circle", "open"),
    ):
        config = crowd_config(model, layout)
        runner = single_env_runner(
            "navbench/Navigation-v0", 3, difficulty=difficulty, config=config
        )
        label = f"one env, {PEDESTRIANS} {model} ({layout}, {difficulty})"
        report(label, rate(runner, args.seconds), single)
    batch = rate(vector_runner(BatchedNavigationEnv(args.batch, "hard"), 3), args.seconds)
    print(
        f"{f'batch of {args.batch}, no pedestrians':<44} {batch:>10,.0f} steps/s   (the reference)"
    )
    for model in ("orca", "social_force"):
        env = BatchedNavigationEnv(args.batch, "hard", config=crowd_config(model))
        report(
            f"batch of {args.batch}, {PEDESTRIANS} {model}",
            rate(vector_runner(env, 3), args.seconds),
            batch,
        )
    crowd_step_costs(args.seconds)


if __name__ == "__main__":
    main()
