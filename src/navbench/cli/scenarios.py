"""``navbench scenarios`` (generate, show, from-movingai, from-ros, from-barn, to-ros);
``movingai``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    Deprecated,
    add_generation_options,
    add_seed_option,
    draw,
    print_help,
    profile_of,
    save_png,
    say_deprecated,
    scenario_at,
)
from navbench.errors import InputError
from navbench.io import check_output_file


def add_commands(commands: Any) -> None:
    scenarios = commands.add_parser(
        "scenarios",
        help="generate, convert and inspect suites",
        description="Suites of scenarios: generated maps, real maps converted (MovingAI, ROS "
        "map_server, BARN), one scenario shown or written for Nav2, and grid A* checked "
        "against MovingAI's published optima.",
    )
    scenario_commands = scenarios.add_subparsers(title="commands", metavar="COMMAND")
    generate = scenario_commands.add_parser(
        "generate",
        help="write a suite of generated scenarios",
        description="Generate COUNT scenarios with seeds SEED, SEED+1, ... into a suite file.",
    )
    add_generation_options(generate, count=100)
    generate.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    generate.set_defaults(run=run_generate)

    show = scenario_commands.add_parser(
        "show",
        help="describe one scenario of a suite and draw it",
        description="Print one scenario's start, goal, rectangles and exact optimum, and draw "
        "its map with -o.",
    )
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
    add_seed_option(convert, "seed of the drawn pairs, without a .scen file")
    convert.add_argument(
        "--buckets",
        metavar="LOW-HIGH",
        help="take the .scen file's problems of buckets LOW to HIGH, in file order (default: "
        "across every bucket, so that --count N is not the N easiest)",
    )
    convert.add_argument(
        "--clearance",
        type=float,
        default=None,
        # The converter's DEFAULT_CLEARANCE, not imported: navbench.scenarios compiles on import.
        help="keep only problems a disc this many px wider a side could solve too (default: 1)",
    )
    convert.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    convert.set_defaults(run=run_from_movingai)
    _add_ros_commands(scenario_commands)
    scenarios.set_defaults(run=lambda _args: print_help(scenarios))
    check = scenario_commands.add_parser(
        "check-movingai",
        help="check grid A* against a MovingAI benchmark file",
        description=CHECK_MOVINGAI,
    )
    _add_check_arguments(check)
    # navbench 0.2's spelling, a command of its own beside the scenarios it reads.
    old = commands.add_parser(
        "movingai", description=f"{CHECK_MOVINGAI} Deprecated: navbench scenarios check-movingai."
    )
    _add_check_arguments(old)
    old.set_defaults(run=run_old_movingai_check)


CHECK_MOVINGAI = (
    "Solve every problem of a MovingAI .scen file with corner cutting forbidden; exit 0 only "
    "if every length matches the published optimum within 1e-4."
)


def _add_check_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scen", type=Path, help="a MovingAI .scen file")
    parser.add_argument("--map", type=Path, help="its .map file (default: named in the file)")
    parser.set_defaults(run=run_movingai_check)


def run_old_movingai_check(args: argparse.Namespace) -> int:
    say_deprecated("navbench movingai is deprecated", "navbench scenarios check-movingai")
    return run_movingai_check(args)


def _add_ros_commands(scenario_commands: Any) -> None:
    from_ros = scenario_commands.add_parser(
        "from-ros",
        help="turn a ROS map_server map (YAML + PGM/PNG) into a suite",
        description="Occupied cells (and unknown ones, unless --unknown-free) become few "
        "maximal rectangles at the map's own scale: a cell of RESOLUTION m is RESOLUTION / "
        "METRES_PER_PX px. Starts and goals (map frame, metres) come from --tasks, or are "
        "drawn with --seed; each is proven solvable and carries its exact optimum.",
    )
    from_ros.add_argument("map", type=Path, help="the map's YAML file")
    from_ros.add_argument(
        "--tasks", type=Path, help="a YAML or CSV file of start poses and goals in the map frame"
    )
    from_ros.add_argument("--count", type=int, default=100, help="tasks to draw (default: 100)")
    add_seed_option(from_ros, "seed of the drawn tasks")
    from_ros.add_argument(
        "--unknown-free", action="store_true", help="unknown cells are free (default: obstacles)"
    )
    from_ros.add_argument(
        "--metres-per-px",
        type=float,
        default=0.01,
        help="the environment's scale (default: 0.01, its default; the robot is 12 px)",
    )
    from_ros.add_argument(
        "--clearance",
        type=float,
        default=None,
        help="keep only problems a disc this many px wider a side could solve too (default: 1 "
        "for drawn tasks, 0 for --tasks)",
    )
    from_ros.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    from_ros.set_defaults(run=run_from_ros)

    from_barn = scenario_commands.add_parser(
        "from-barn",
        help="turn BARN challenge worlds (Gazebo SDF) into a suite, one scenario each",
        description="Each world's cylinders (radius 0.075 m on a 0.15 m lattice) become their "
        "lattice squares, merged into rectangles, in BARN's field at 1 px a cm; the start, "
        "goal, 1 m goal radius and heading are run.py's; the reference path (path_N.npy "
        "beside world_N.world, if present) gives each scenario's barn_reference_length_m, "
        "which BARN's score divides by 2 m/s.",
    )
    from_barn.add_argument("worlds", type=Path, nargs="+", help="world_N.world files")
    from_barn.add_argument(
        "--robot-radius",
        type=float,
        default=0.165,
        metavar="M",
        help="the robot's disc, m (default: 0.165, inscribed in the Jackal's footprint)",
    )
    from_barn.add_argument(
        "--split",
        choices=("training", "development", "test"),
        help="keep only the worlds of navbench's split of BARN's 250 published worlds (150 "
        "training, 50 development, 50 test: navbench.converters.barn.barn_split); the "
        "suite is then named barn-SPLIT",
    )
    from_barn.add_argument("--name", help="the suite's name (default: barn, or barn-SPLIT)")
    from_barn.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    from_barn.set_defaults(run=run_from_barn)
    _add_to_ros_command(scenario_commands)


def _add_to_ros_command(scenario_commands: Any) -> None:
    to_ros = scenario_commands.add_parser(
        "to-ros",
        help="write one scenario as a ROS map_server map with its start and goal",
        description="Writes DIR/<id>.pgm and DIR/<id>.yaml (map_saver's trinary conventions) "
        "and DIR/<id>.tasks.yaml (the start pose and goal in the map frame, the format "
        "from-ros --tasks reads). A suite from from-ros keeps its own map frame and cells.",
    )
    to_ros.add_argument("suite", type=Path, help="suite file (navbench.scenarios/1)")
    to_ros.add_argument("--index", type=int, default=0, help="scenario index (default: 0)")
    to_ros.add_argument(
        "--resolution", type=float, help="metres per cell (default: the suite's, or 1 px)"
    )
    to_ros.add_argument(
        "--metres-per-px", type=float, default=0.01, help="scale of a suite not from a ROS map"
    )
    to_ros.add_argument("--out", type=Path, help="folder to write into (required)")
    # -o is a file everywhere else: the folder's old spelling, for one release.
    to_ros.add_argument("-o", "--output", type=Path, dest="out", action=Deprecated, new="--out")
    to_ros.set_defaults(run=run_to_ros)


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
    from navbench.converters.movingai import suite_from_movingai

    check_output_file(args.output, "-o")
    suite, tried = suite_from_movingai(
        args.map,
        args.scen,
        cell=args.cell,
        count=args.count,
        seed=args.seed,
        clearance=args.clearance,
        buckets=bucket_range(args.buckets),
    )
    _save_converted(suite, tried, args.output)
    return 0


def bucket_range(text: str | None) -> tuple[int, int] | None:
    """``--buckets LOW-HIGH`` as two whole numbers, LOW at most HIGH."""
    if text is None:
        return None
    low, _, high = text.partition("-")
    if not (low.isdigit() and high.isdigit()) or int(low) > int(high):
        raise InputError(f"--buckets takes LOW-HIGH, two whole numbers, LOW <= HIGH; got {text!r}")
    return int(low), int(high)


def _save_converted(suite: Any, tried: int, output: Path, cell: str = "") -> None:
    """Write a converted map's suite and say what it holds."""
    from navbench.scenarios import save_suite

    save_suite(suite, output)
    first = suite.scenarios[0]
    dropped = suite.extras["source"].get("dropped_start_in_goal")
    note = f"; {dropped} dropped, their start in the goal disc" if dropped else ""
    print(
        f"wrote {len(suite)} solvable scenarios of {tried} tried ({suite.name}: "
        f"{len(first.obstacles)} rectangles in a {first.arena_width:g} x "
        f"{first.arena_height:g} px arena{cell}{note}) to {output}"
    )


def run_movingai_check(args: argparse.Namespace) -> int:
    from navbench.converters.movingai import check_scen

    result = check_scen(args.scen, args.map)
    print(f"{args.scen.name}: {result.summary()}")
    return 0 if result.passed else 1


def run_from_ros(args: argparse.Namespace) -> int:
    from navbench.converters.ros import suite_from_ros

    check_output_file(args.output, "-o")
    suite, tried = suite_from_ros(
        args.map,
        args.tasks,
        count=args.count,
        seed=args.seed,
        unknown_free=args.unknown_free,
        metres_per_px=args.metres_per_px,
        clearance=args.clearance,
    )
    _save_converted(suite, tried, args.output, f", {suite.extras['source']['cell_px']:g} px a cell")
    return 0


def run_from_barn(args: argparse.Namespace) -> int:
    from navbench.converters.barn import suite_from_barn, worlds_of_split
    from navbench.scenarios import save_suite

    check_output_file(args.output, "-o")
    worlds = list(args.worlds)
    if args.split is not None:
        worlds = worlds_of_split(worlds, args.split)
    name = args.name or ("barn" if args.split is None else f"barn-{args.split}")
    suite = suite_from_barn(worlds, args.robot_radius, name)
    save_suite(suite, args.output)
    print(f"wrote {len(suite)} BARN worlds to {args.output}")
    return 0


def run_to_ros(args: argparse.Namespace) -> int:
    from navbench.converters.ros import write_scenario_as_ros
    from navbench.io import check_output_folder
    from navbench.scenarios import load_suite
    from navbench.validation import check_positive

    if args.out is None:
        raise InputError("to-ros needs --out, the folder to write into")
    check_output_folder(args.out, "--out")
    check_positive("--metres-per-px", args.metres_per_px)
    if args.resolution is not None:
        check_positive("--resolution", args.resolution)
    suite = load_suite(args.suite)
    scenario_at(suite, args.index, args.suite)
    written = write_scenario_as_ros(
        suite, args.index, args.out, args.metres_per_px, args.resolution
    )
    print("wrote " + ", ".join(str(p) for p in written))
    return 0
