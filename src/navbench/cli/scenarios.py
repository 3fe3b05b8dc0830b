"""``navbench scenarios`` (generate, show, from-movingai) and ``navbench movingai``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    add_generation_options,
    draw,
    print_help,
    profile_of,
    save_png,
    scenario_at,
)
from navbench.io import check_output_file


def add_commands(commands: Any) -> None:
    scenarios = commands.add_parser("scenarios", help="generate, convert and inspect suites")
    scenario_commands = scenarios.add_subparsers(title="commands", metavar="COMMAND")
    generate = scenario_commands.add_parser(
        "generate",
        help="write a suite of generated scenarios",
        description="Generate COUNT scenarios with seeds SEED, SEED+1, ... into a suite file.",
    )
    add_generation_options(generate, count=100)
    generate.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    generate.set_defaults(run=run_generate)

    show = scenario_commands.add_parser("show", help="describe one scenario of a suite and draw it")
    show.add_argument("suite", type=Path, help="suite file (navbench.scenarios/1)")
    show.add_argument("--index", type=int, default=0, help="scenario index (default: 0)")
    show.add_argument("-o", "--output", type=Path, help="PNG file to draw the map into")
    show.set_defaults(run=run_show)

    convert = scenario_commands.add_parser(
        "from-movingai",
        help="turn a MovingAI grid map (and its .scen problems) into a suite",
        description="Blocked cells become few maximal rectangles of CELL px per cell. Starts "
        "and goals come from the .scen file when given (else they are drawn from --seed); "
        "only pairs the disc robot can solve are kept, each with its exact optimum.",
    )
    convert.add_argument("map", type=Path, help="a MovingAI .map file")
    convert.add_argument("scen", type=Path, nargs="?", help="its .scen file of problems")
    convert.add_argument("--cell", type=float, default=32.0, help="px per grid cell (default: 32)")
    convert.add_argument("--count", type=int, default=100, help="scenarios to keep (default: 100)")
    convert.add_argument("--seed", type=int, default=0, help="draws pairs without a .scen file")
    convert.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    convert.set_defaults(run=run_from_movingai)
    scenarios.set_defaults(run=lambda _args: print_help(scenarios))

    movingai = commands.add_parser(
        "movingai",
        help="check grid A* against a MovingAI benchmark file",
        description="Solve every problem of a MovingAI .scen file with corner cutting "
        "forbidden; exit 0 only if every length matches the published optimum within 1e-4.",
    )
    movingai.add_argument("scen", type=Path, help="a MovingAI .scen file")
    movingai.add_argument("--map", type=Path, help="its .map file (default: named in the file)")
    movingai.set_defaults(run=run_movingai_check)


def run_generate(args: argparse.Namespace) -> int:
    from navbench.scenarios import generate_suite, save_suite

    check_output_file(args.output, "-o")
    suite = generate_suite(profile_of(args), args.count, args.seed)
    save_suite(suite, args.output)
    counts = sorted({len(s.obstacles) for s in suite.scenarios})
    print(
        f"wrote {len(suite)} scenarios ({suite.name}, {'/'.join(map(str, counts))} "
        f"obstacles each, all proven solvable) to {args.output}"
    )
    return 0


def run_show(args: argparse.Namespace) -> int:
    from navbench.scenarios import load_suite

    if args.output is not None:
        check_output_file(args.output, "-o", (".png",))
    suite = load_suite(args.suite)
    scenario = scenario_at(suite, args.index, args.suite)
    print(f"scenario {args.index}: {scenario.id}  hash {scenario.content_hash}")
    print(
        f"  arena {scenario.arena_width:g} x {scenario.arena_height:g} px, robot radius "
        f"{scenario.robot_radius:g}, goal radius {scenario.goal_radius:g}"
    )
    print(
        f"  start ({scenario.start[0]:g}, {scenario.start[1]:g}) heading "
        f"{scenario.start_heading:.3f} rad, goal ({scenario.goal[0]:g}, {scenario.goal[1]:g})"
    )
    print(f"  {len(scenario.obstacles)} obstacles [x, y, width, height]:")
    for rect in scenario.obstacles:
        print("    " + ", ".join(f"{v:g}" for v in rect))
    if args.output is not None:
        save_png(draw(scenario), args.output)
        print(f"drew the map to {args.output}")
    return 0


def run_from_movingai(args: argparse.Namespace) -> int:
    from navbench.planners.movingai import suite_from_movingai
    from navbench.scenarios import save_suite

    check_output_file(args.output, "-o")
    suite, tried = suite_from_movingai(
        args.map, args.scen, cell=args.cell, count=args.count, seed=args.seed
    )
    save_suite(suite, args.output)
    first = suite.scenarios[0]
    print(
        f"wrote {len(suite)} solvable scenarios of {tried} tried ({suite.name}: "
        f"{len(first.obstacles)} rectangles in a {first.arena_width:g} x "
        f"{first.arena_height:g} px arena) to {args.output}"
    )
    return 0


def run_movingai_check(args: argparse.Namespace) -> int:
    from navbench.planners.movingai import check_scen

    result = check_scen(args.scen, args.map)
    print(f"{args.scen.name}: {result.summary()}")
    return 0 if result.passed else 1
