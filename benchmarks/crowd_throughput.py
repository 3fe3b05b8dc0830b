"""Environment throughput among pedestrians: steps per second with 10 pedestrians against the
same environment without them, measured here in the same process.

The reference runs are navbench's own: one env (``gymnasium.make``, its wrappers included) and
a compiled batch of 64 on hard maps with no pedestrians, random actions from a fixed seed,
resetting whenever an episode ends. The same runs are then made with 10 pedestrians of each
crowd model and engine (``pedestrian_engine``: navbench's compiled kernels, or the reference
packages ``pyrvo`` and ``pysocialforce``) among the rectangles (``pedestrian_layout =
"free"``, the default) and in CrowdNav's circle crossing in open space (the ``open`` profile).
Targets (issue 40), relative to no pedestrians: one env with 10 ORCA pedestrians on hard maps
at least 0.3x, in open space 0.5x, a batch of 64 with 10 ORCA pedestrians each 0.3x, and the
social force 0.3x.

Each crowd is stepped once a step per environment, from Python (its preferred velocities along
the ways, then its engine). The script also prints one ORCA crowd's step and its engine's own
share, which bound what removing the Python around the engine could reach.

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

#: The targets of issue 40, relative to no pedestrians; open space's is higher.
TARGET_RATIO = 0.3
OPEN_TARGET_RATIO = 0.5
PEDESTRIANS = 10


def crowd_config(model: str, layout: str = "free") -> dict:
    return {"pedestrians": PEDESTRIANS, "pedestrian_model": model, "pedestrian_layout": layout}


def report(label: str, value: float, reference: float, target: float | None = TARGET_RATIO):
    ratio = value / reference
    line = f"{label:<52} {value:>10,.0f} steps/s   {ratio:5.2f}x without pedestrians"
    if target is not None:
        verdict = "meets" if ratio >= target else "MISSES"
        line += f" ({verdict} the {target}x target)"
    print(line)


class TimedModel:
    """Stands in for a crowd's engine, timing its ``step`` calls (the model's own work, the
    package's or the kernel's, with the conversions around it)."""

    def __init__(self, model: object) -> None:
        self.model, self.seconds = model, 0.0
        if hasattr(model, "displace"):  # the compiled engine's one call a step
            self.displace = self._timed(model.displace)
        else:
            self.step = self._timed(model.step)

    def _timed(self, call: object) -> object:
        def timed(*args: object) -> object:
            started = time.perf_counter()
            moved = call(*args)
            self.seconds += time.perf_counter() - started
            return moved

        return timed

    def __getattr__(self, name: str) -> object:
        return getattr(self.model, name)


def crowd_step_costs(seconds: float) -> None:
    """One ORCA crowd's step with each engine, in open space and on a hard map: the whole of
    it, and the engine's own step within it (the rest is the preferred velocities along the
    ways, in Python)."""
    for engine in ("compiled", "pyrvo"):
        for difficulty, layout in (("open", "circle"), ("hard", "free")):
            config = {**crowd_config("orca", layout), "pedestrian_engine": engine}
            env = NavigationEnv(difficulty=difficulty, config=config)
            env.reset(seed=0)
            crowd: Crowd = env.crowd
            timed = TimedModel(crowd.model)
            crowd.model = timed
            robot = np.asarray(env.pose[:2])
            steps, started = 0, time.perf_counter()
            while time.perf_counter() - started < seconds / 4:
                crowd.moved_to(crowd.positions + crowd.displacements(robot))
                steps += 1
            total = (time.perf_counter() - started) / steps
            own = timed.seconds / steps
            print(
                f"one ORCA crowd of {PEDESTRIANS} ({difficulty}, {layout}, {engine}): "
                f"{total * 1e6:.0f} us a step, of which the engine's {own * 1e6:.0f} us"
            )


def training_envs_rate(seconds: float) -> None:
    """The attention recipe's training environments (training/hyperparams/
    ppo_crowd_attention.yaml: 32 envs in seven domains of 2 to 20 pedestrians, a pool of maps
    for each) under random actions, against the same batch with the pedestrians taken out: the
    rate PPO's rollouts draw on, beside which the learner's own cost is printed by
    benchmarks/train_throughput.py."""
    import dataclasses

    from navbench.training.config import load_train_config
    from navbench.training.loop import training_envs

    config = load_train_config("ppo_crowd_attention", "hard")
    config = dataclasses.replace(config, map_pool=50)  # a smaller pool: less to make first
    bare = dataclasses.replace(
        config,
        domains=tuple(
            dataclasses.replace(d, env={**d.env, "pedestrians": 0}) for d in config.domains
        ),
        env=dataclasses.replace(config.env, pedestrians=0),
    )
    rates = []
    for each in (bare, config):
        venv = training_envs(each, "hard")
        venv.seed(1_000_000)
        venv.reset()
        rng = np.random.default_rng(0)
        steps, started = 0, time.process_time()
        while time.process_time() - started < seconds:
            venv.step_async(rng.integers(3, size=venv.num_envs))
            venv.step_wait()
            steps += venv.num_envs
        rates.append(steps / (time.process_time() - started))
    label = "the attention recipe's 32 training envs, no pedestrians"
    print(f"{label:<52} {rates[0]:>10,.0f} steps/s")
    report("the same with its pedestrians (2 to 20)", rates[1], rates[0], None)


def reset_costs(seconds: float) -> None:
    """A reset on a fresh hard map with and without 10 pedestrians: their starts, goals and
    geodesic fields (one a pedestrian among rectangles), and the engine's obstacles."""
    for model in ("none", "orca", "social_force"):
        config = crowd_config(model) if model != "none" else {}
        env = NavigationEnv(difficulty="hard", config=config)
        env.reset(seed=0)
        resets, started = 0, time.perf_counter()
        while time.perf_counter() - started < seconds / 3:
            env.reset(seed=1 + resets)
            resets += 1
        each = (time.perf_counter() - started) / resets
        print(f"a reset on a fresh hard map, pedestrians: {model:<12} {each * 1e3:6.2f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    parser.add_argument("--batch", type=int, default=64, help="environments in the batch")
    args = parser.parse_args()
    single = rate(single_env_runner("navbench/Navigation-v0", 3), args.seconds)
    print(f"{'one env, no pedestrians':<52} {single:>10,.0f} steps/s   (the reference)")
    for model, engine, layout, difficulty in (
        ("orca", "compiled", "free", "hard"),
        ("orca", "pyrvo", "free", "hard"),
        ("social_force", "compiled", "free", "hard"),
        ("social_force", "pysocialforce", "free", "hard"),
        ("orca", "compiled", "circle", "open"),
        ("orca", "pyrvo", "circle", "open"),
    ):
        config = {**crowd_config(model, layout), "pedestrian_engine": engine}
        runner = single_env_runner(
            "navbench/Navigation-v0", 3, difficulty=difficulty, config=config
        )
        label = f"one env, {PEDESTRIANS} {model}/{engine} ({layout}, {difficulty})"
        target = OPEN_TARGET_RATIO if difficulty == "open" else TARGET_RATIO
        report(label, rate(runner, args.seconds), single, target)
    batch = rate(vector_runner(BatchedNavigationEnv(args.batch, "hard"), 3), args.seconds)
    print(
        f"{f'batch of {args.batch}, no pedestrians':<52} {batch:>10,.0f} steps/s   (the reference)"
    )
    for model, engine in (("orca", "compiled"), ("orca", "pyrvo"), ("social_force", "compiled")):
        config = {**crowd_config(model), "pedestrian_engine": engine}
        env = BatchedNavigationEnv(args.batch, "hard", config=config)
        report(
            f"batch of {args.batch}, {PEDESTRIANS} {model}/{engine}",
            rate(vector_runner(env, 3), args.seconds),
            batch,
        )
    training_envs_rate(args.seconds)
    crowd_step_costs(args.seconds)
    reset_costs(args.seconds)


if __name__ == "__main__":
    main()
