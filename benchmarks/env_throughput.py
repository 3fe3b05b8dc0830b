"""Environment throughput: steps per second of one env and of a batch, against CartPole-v1.

Both navbench and CartPole are stepped here, in the same process, with uniformly random
actions from a fixed seed, resetting whenever an episode ends (for navbench every reset
generates and proves a fresh hard map, which is part of the cost). The single env is built with
``gymnasium.make`` (its standard wrappers included) for both; the batch is navbench's compiled
``BatchedNavigationEnv`` against CartPole's own numpy-vectorised ``CartPoleVectorEnv``.

Targets on the 2-core reference machine: one env at least 20,000 steps/s (the thesis
environment ran at about 3,100) and a batch of 64 at least 200,000 env-steps/s; with 4 moving
obstacles and every noise on, one env at least 50,000 and a batch of 64 at least 200,000; a
batch of 64 whose resets draw from a pool of maps made and proven ahead of time (as training
can) at least 1,000,000; one env on a 256 x 256 street map (hundreds of rectangles, stepped
through its near sets) at least 20,000 steps/s. No MovingAI street map ships with navbench, so
the street map is generated here: a grid of streets 4-6 cells wide with ragged building
fronts, 8 px per cell, converted by the same code as ``navbench scenarios from-movingai``.

Usage: ``python benchmarks/env_throughput.py [--seconds 3] [--batch 64]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import navbench
from navbench.converters.movingai import blocked_rectangles
from navbench.env.batched import BatchedNavigationEnv
from navbench.env.navigation import TRAIN_SEED_MIN
from navbench.geometry import boxes_from_rects, disc_clearance
from navbench.scenarios import Scenario, generate_suite

SINGLE_TARGET = 20_000
BATCH_TARGET = 200_000
STREET_TARGET = 20_000
GEODESIC = {"reward": {"progress_distance": "geodesic"}}
#: Every noise of sensing and motion on (the levels of the learned policy's noise target).
NOISY = {"ray_noise": 2.0, "ray_dropout": 0.05, "motion_noise_step": 0.5, "motion_noise_turn": 0.02}
#: The same with 4 moving obstacles at 2 px per step.
MOVING = {**NOISY, "moving_obstacles": 4, "obstacle_speed": 2.0}
MOVING_SINGLE_TARGET = 50_000
MOVING_BATCH_TARGET = 200_000
#: A batch whose resets draw from maps made ahead of time (as training does with a pool).
POOL_TARGET = 1_000_000
#: The unicycle's steps/s against the primitives', one env and a batch alike.
UNICYCLE_RATIO = 0.5


def rate(run: Callable[[int], int], seconds: float) -> float:
    """Env-steps per second of ``run(chunk)`` (which returns the env-steps it took)."""
    run(200)  # warm up: compile the kernels, fill caches
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        steps += run(2_000)
    return steps / (time.perf_counter() - start)


def interleaved_ratio(
    run: Callable[[int], int], reference: Callable[[int], int], seconds: float, rounds: int = 5
) -> tuple[float, float, float]:
    """The median, least and largest of ``rounds`` ratios of ``run``'s rate to
    ``reference``'s, each round measuring both in turn: on a machine whose speed drifts by
    the minute (a shared VM), one pair measured minutes apart can be off by a quarter."""
    ratios = sorted(
        rate(run, seconds / rounds) / rate(reference, seconds / rounds) for _ in range(rounds)
    )
    return statistics.median(ratios), ratios[0], ratios[-1]


def random_actions(rng: np.random.Generator, n_actions: int, shape: tuple[int, ...]) -> np.ndarray:
    """Uniformly random actions: of ``n_actions`` discrete ones, or (``n_actions = 0``) the
    unicycle's velocity commands in ``[-1, 1]^2``."""
    if n_actions == 0:
        return rng.uniform(-1.0, 1.0, (*shape, 2))
    return rng.integers(0, n_actions, shape)


def single_env_runner(env_id: str, n_actions: int, **kwargs: object) -> Callable[[int], int]:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)

    def run(chunk: int) -> int:
        for action in random_actions(rng, n_actions, (chunk,)):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return chunk

    return run


def street_scenario(size: int = 256, cell: float = 8.0, seed: int = 0) -> Scenario:
    """A street-like ``size`` x ``size`` grid map as a scenario: the robot starts in a street."""
    rng = np.random.default_rng(seed)
    passable = np.zeros((size, size), dtype=bool)
    for axis in (0, 1):
        at = int(rng.integers(0, 8))
        while at < size:
            width = int(rng.integers(4, 7))
            if axis == 0:
                passable[at : at + width, :] = True
            else:
                passable[:, at : at + width] = True
            at += width + int(rng.integers(12, 28))
    # Ragged building fronts: about a third of the cells along a street are set back.
    front = ~passable & (np.roll(passable, 1, 0) | np.roll(passable, -1, 0))
    passable |= front & (rng.random(passable.shape) < 0.35)
    obstacles = tuple(
        (c * cell, r * cell, w * cell, h * cell) for c, r, w, h in blocked_rectangles(passable)
    )
    boxes = boxes_from_rects(np.array(obstacles))
    arena = (size * cell, size * cell)
    centres = [((c + 0.5) * cell, (r + 0.5) * cell) for r, c in zip(*np.nonzero(passable))]
    # The robot's disc must fit where it starts and ends.
    roomy = [
        p for p in centres[:: len(centres) // 400] if disc_clearance(p, 12.0, boxes, arena) > 0
    ]
    return Scenario(
        "street-256", roomy[0], roomy[-1], obstacles, arena_width=arena[0], arena_height=arena[1]
    )


def scenario_runner(scenario: Scenario) -> Callable[[int], int]:
    """One ``gymnasium.make`` env that plays ``scenario`` on every reset."""
    env = gym.make(navbench.ENV_ID)
    options = {"scenario": scenario}
    env.reset(seed=0, options=options)
    rng = np.random.default_rng(0)

    def run(chunk: int) -> int:
        for action in rng.integers(0, 3, chunk).tolist():
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset(options=options)
        return chunk

    return run


def vector_runner(env: gym.vector.VectorEnv, n_actions: int) -> Callable[[int], int]:
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    n = env.num_envs

    def run(chunk: int) -> int:
        batches = max(1, chunk // n)
        for actions in random_actions(rng, n_actions, (batches, n)):
            env.step(actions)
        return batches * n

    return run


def report(label: str, value: float, reference: float, target: float) -> None:
    verdict = "meets" if value >= target else "MISSES"
    print(
        f"{label:<34} {value:>12,.0f} steps/s   {value / reference:5.2f}x CartPole   "
        f"({verdict} the {target:,} target)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    parser.add_argument("--batch", type=int, default=64, help="environments in the batch")
    args = parser.parse_args()

    cartpole = rate(single_env_runner("CartPole-v1", 2), args.seconds)
    single = rate(single_env_runner(navbench.ENV_ID, 3, difficulty="hard"), args.seconds)
    cartpole_vec_runner = vector_runner(
        gym.make_vec("CartPole-v1", args.batch, vectorization_mode="vector_entry_point"), 2
    )
    cartpole_vec = rate(
        cartpole_vec_runner,
        args.seconds,
    )
    batch = rate(vector_runner(BatchedNavigationEnv(args.batch, "hard"), 3), args.seconds)
    # The geodesic progress option adds a distance field per reset (not a target, a cost).
    geodesic = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=GEODESIC), 3), args.seconds
    )

    print(
        f"CartPole-v1, one env (gymnasium.make): {cartpole:,.0f} steps/s; "
        f"vectorised x{args.batch}: {cartpole_vec:,.0f} env-steps/s"
    )
    report("navbench hard, one env", single, cartpole, SINGLE_TARGET)
    report(f"navbench hard, batch of {args.batch}", batch, cartpole_vec, BATCH_TARGET)
    noisy_single = rate(
        single_env_runner(navbench.ENV_ID, 3, difficulty="hard", config=NOISY), args.seconds
    )
    noisy_batch = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=NOISY), 3), args.seconds
    )
    print(
        f"{'  all noise on, one env':<34} {noisy_single:>12,.0f} steps/s   "
        f"{noisy_single / single:5.2f}x without noise"
    )
    print(
        f"{f'  all noise on, batch of {args.batch}':<34} {noisy_batch:>12,.0f} steps/s   "
        f"{noisy_batch / batch:5.2f}x without noise"
    )
    moving_single = rate(
        single_env_runner(navbench.ENV_ID, 3, difficulty="hard", config=MOVING), args.seconds
    )
    moving_batch = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=MOVING), 3), args.seconds
    )
    report("  4 moving obstacles + noise, one env", moving_single, cartpole, MOVING_SINGLE_TARGET)
    print(f"{'    against the static, exact env':<34} {moving_single / single:5.2f}x")
    report(f"  the same, batch of {args.batch}", moving_batch, cartpole_vec, MOVING_BATCH_TARGET)
    print(f"{'    against the static, exact batch':<34} {moving_batch / batch:5.2f}x")
    # Half a batch's time above is making and proving fresh maps on reset; from a pool of maps
    # made ahead of time, the step itself is what is measured.
    pool = generate_suite("hard", 1000, TRAIN_SEED_MIN).scenarios
    pooled = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=MOVING, pool=pool), 3),
        args.seconds,
    )
    pool_runner = vector_runner(BatchedNavigationEnv(args.batch, "hard", pool=pool), 3)
    pooled_static = rate(pool_runner, args.seconds)
    report(f"  the same from a pool of {len(pool)} maps", pooled, cartpole_vec, MOVING_BATCH_TARGET)
    print(f"{'    against the static, exact pool':<34} {pooled / pooled_static:5.2f}x")
    report(
        f"navbench hard, batch of {args.batch}, resets from a pool of {len(pool)} maps",
        pooled_static,
        cartpole_vec,
        POOL_TARGET,
    )
    print(f"{'  against fresh maps on every reset':<34} {pooled_static / batch:5.2f}x")
    # Issue 40's target for this line is CartPole's vectorised rate itself, measured in turn.
    middle, low, high = interleaved_ratio(pool_runner, cartpole_vec_runner, 2 * args.seconds)
    verdict = "meets" if middle >= 1.0 else "MISSES"
    print(
        f"{'  the same against CartPole, in turn':<34} {middle:5.2f}x (median of 5 rounds, "
        f"{low:.2f} to {high:.2f}; {verdict} the 1.0x target)"
    )
    street_map = street_scenario()
    street = rate(scenario_runner(street_map), args.seconds)
    report(
        f"street 256x256 ({len(street_map.obstacles)} rectangles), one env",
        street,
        cartpole,
        STREET_TARGET,
    )
    print(f"{'  the same, against the hard maps':<34} {street / single:5.2f}x")
    unicycle_rates(args, single, batch, pooled_static, pool)
    print(
        f"{'  the same, geodesic progress':<34} {geodesic:>12,.0f} steps/s   "
        f"{geodesic / batch:5.2f}x the default reward"
    )


def unicycle_rates(
    args: argparse.Namespace, single: float, batch: float, pooled: float, pool: list[Scenario]
) -> None:
    """The unicycle robot (velocity commands, arcs swept exactly) against the primitives
    measured above, with uniformly random commands: at least 0.5x each."""
    config = {"action": "unicycle"}
    one = rate(
        single_env_runner(navbench.ENV_ID, 0, difficulty="hard", config=config), args.seconds
    )
    many = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=config), 0), args.seconds
    )
    from_pool = rate(
        vector_runner(BatchedNavigationEnv(args.batch, "hard", config=config, pool=pool), 0),
        args.seconds,
    )
    for label, value, reference in (
        ("unicycle, one env", one, single),
        (f"unicycle, batch of {args.batch}", many, batch),
        (f"unicycle, batch of {args.batch}, pool", from_pool, pooled),
    ):
        verdict = "meets" if value >= UNICYCLE_RATIO * reference else "MISSES"
        print(
            f"{label:<34} {value:>12,.0f} steps/s   {value / reference:5.2f}x the primitives "
            f"({verdict} the {UNICYCLE_RATIO}x target)"
        )


if __name__ == "__main__":
    main()
