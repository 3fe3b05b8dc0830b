"""Commands that drive the robot for a person to see: ``demo``, ``watch`` and ``play``."""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    add_generation_options,
    add_model_options,
    add_seed_option,
    algorithm_help,
    draw,
    env_parent,
    environment,
    profile_of,
    robot_options,
    save_png,
)
from navbench.io import check_output_folder


def add_commands(commands: Any) -> None:
    demo = commands.add_parser(
        "demo",
        help="generate a suite, drive the scripted controller through it, draw one episode",
        description="Generate a scenario suite, drive the scripted gap-following controller "
        "through every scenario, print the outcomes and write a picture of one episode.",
    )
    add_generation_options(demo, count=20)
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("results/demo"),
        help="folder for suite.json and episode.png (default: results/demo)",
    )
    demo.set_defaults(run=run_demo)

    watch = commands.add_parser(
        "watch",
        parents=[env_parent()],
        help="watch a method drive, live in a window",
        description="Run a method on generated maps in a pygame window, episode after episode.",
    )
    watch.add_argument("--algo", required=True, help=f"the method to watch, {algorithm_help(1)}")
    watch.add_argument("--difficulty", default="hard", help="the profile (default: hard)")
    add_seed_option(watch, "the first map's seed")
    watch.add_argument(
        "--episodes", type=int, default=1, metavar="COUNT", help="maps to drive (default: 1)"
    )
    add_model_options(watch, "model file of a learned method")
    watch.set_defaults(run=run_watch)

    play = commands.add_parser(
        "play",
        help="drive the robot yourself with the arrow keys",
        description="Drive the thesis's robot on a generated map: up steps forward, left and "
        "right turn; the episode ends as it does for every method.",
    )
    play.add_argument("--difficulty", default="hard", help="the profile (default: hard)")
    add_seed_option(play, "the map's seed")
    play.set_defaults(run=run_play)


def run_demo(args: argparse.Namespace) -> int:
    from navbench.agents.scripted import GapFollower
    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode
    from navbench.scenarios import generate_suite, save_suite

    check_output_folder(args.out, "--out")
    suite = generate_suite(profile_of(args), args.count, args.seed)
    suite_path = save_suite(suite, args.out / "suite.json")
    config = EnvConfig()
    controller = GapFollower(config)
    outcomes: Counter[str] = Counter()
    shown = None
    print(f"{'scenario':<14} {'outcome':<10} {'steps':>5} {'reward':>8} {'driven px':>9}")
    for scenario in suite.scenarios:
        result = run_episode(controller, scenario, scenario.seed or 0, config)
        outcomes[result.outcome] += 1
        print(
            f"{scenario.id:<14} {result.outcome:<10} {result.steps:>5} "
            f"{result.reward:>8.2f} {result.path_length:>9.1f}"
        )
        if shown is None or (result.success and not shown[1].success):
            shown = (scenario, result)
    print(
        f"scripted gap follower on {suite.name}: {outcomes['goal']}/{len(suite)} reached the "
        f"goal ({', '.join(f'{k} {v}' for k, v in sorted(outcomes.items()))})"
    )
    assert shown is not None
    scenario, result = shown
    picture = args.out / "episode.png"
    save_png(draw(scenario, pose=result.final_pose, trail=result.trail), picture)
    print(f"wrote {suite_path} and a picture of {scenario.id} to {picture}")
    return 0


def run_watch(args: argparse.Namespace) -> int:
    from navbench.evaluation.episode import run_episode
    from navbench.registry import make_method, parse_algorithms
    from navbench.scenarios import generate_suite

    (algorithm,) = parse_algorithms(args.algo)[:1]
    condition = environment(args.env)
    config = condition.config
    method = make_method(algorithm, robot_options(args, condition))
    for scenario in generate_suite(profile_of(args), args.episodes, args.seed):
        result = run_episode(method, scenario, scenario.seed or 0, config, render_mode="human")
        print(f"{algorithm} on {scenario.id}: {result.outcome} after {result.steps} steps")
    return 0


def run_play(args: argparse.Namespace) -> int:
    from navbench.env.play import play

    outcome = play(profile_of(args), args.seed)
    print(f"you finished with: {outcome}")
    return 0
