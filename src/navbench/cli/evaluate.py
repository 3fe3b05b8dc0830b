"""``navbench evaluate``: methods over one suite into a results folder."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    OldMethodOption,
    add_cap_option,
    add_generation_options,
    add_model_options,
    add_training_seeds_option,
    algorithm_help,
    env_parent,
    environment,
    method_settings_of,
    option_parent,
    profile_of,
    progress_bar,
    results_parent,
    trust_model,
)
from navbench.errors import InputError
from navbench.io import check_output_file, check_output_folder


def add_commands(commands: Any) -> None:
    evaluate = commands.add_parser(
        "evaluate",
        # The results folder apart from the main job's results/.
        parents=[results_parent(Path("results/evaluate")), env_parent(), option_parent()],
        help="run methods over a suite into episodes.csv and baselines.csv",
        description="Run each algorithm on the same scenarios through one episode loop. "
        "Episode rows go to OUT/episodes.csv, one summary row per algorithm to "
        "OUT/baselines.csv (or --csv); --env's assignments are the rows' variation.",
    )
    evaluate.add_argument("--algo", required=True, help=algorithm_help())
    evaluate.add_argument(
        "--label",
        help="the names the rows carry, one per --algo entry (comma-separated; default: the "
        "algorithms' own): a method is its label and its configuration, and rows of another "
        "configuration under the same label are refused",
    )
    add_generation_options(evaluate, count=100, count_flag="--episodes")
    evaluate.add_argument("--scenarios", type=Path, help="a suite file instead of generated maps")
    evaluate.add_argument("--csv", type=Path, help="send the summary rows here instead")
    evaluate.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes; the rows are identical for any number (default: 1)",
    )
    add_planner_options(evaluate)
    add_model_options(evaluate, "learned methods: the model file, .pt (default: the shipped model)")
    evaluate.add_argument(
        "--resume", action="store_true", help="continue an interrupted run of the same command"
    )
    evaluate.add_argument(
        "--optimal-steps",
        action="store_true",
        help="search each scenario's fewest steps (the lattice optimum) into the rows' "
        "optimal_steps and steps_ratio (always done when --algo has lattice)",
    )
    evaluate.add_argument(
        "--planner-seeds",
        type=int,
        default=1,
        metavar="K",
        help="run each sampling planner with K seeds per scenario; the summary gives the "
        "spread across them (default: 1)",
    )
    add_training_seeds_option(evaluate, default="shipped")
    add_cap_option(evaluate)
    evaluate.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress bar (shown only on a terminal)",
    )
    evaluate.set_defaults(run=run_evaluate)


def add_planner_options(parser: argparse.ArgumentParser) -> None:
    """The planners' settings that a map's defaults may choose (default: fit the map)."""
    parser.add_argument(
        "--budget",
        type=int,
        help="iteration budget of the sampling planners (default: each one's, scaled by the "
        "map's area over the thesis arena's)",
    )
    parser.add_argument(
        "--resolution",
        type=float,
        help="the grid planners' cell in px (default: fit the map: 12 on generated maps, "
        "else the smaller of the map's cell and a third of the robot's radius)",
    )
    # The methods' own flags of navbench 0.2, now spellings of --option.
    parser.add_argument("--inflation", action=OldMethodOption, field="astar.inflation")
    parser.add_argument(
        "--corner-cutting", action=OldMethodOption, field="astar.corner_cutting", nargs=0
    )
    parser.add_argument("--simplify", action=OldMethodOption, field="*.simplify", nargs=0)
    for name in ("samples", "horizon", "temperature"):
        parser.add_argument(f"--mppi-{name}", action=OldMethodOption, field=f"mppi.{name}")


def run_evaluate(args: argparse.Namespace) -> int:
    from navbench.evaluation.orchestration import check_results_folder, run_into
    from navbench.evaluation.runner import Evaluation
    from navbench.registry import MethodOptions, parse_algorithms
    from navbench.report.summary import summary_rows_table
    from navbench.scenarios import generate_suite, load_suite
    from navbench.scenarios.seeds import family_note

    check_output_folder(args.out, "--out")
    if args.csv is not None:
        check_output_file(args.csv, "--csv")
    algorithms = parse_algorithms(args.algo)
    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.budget is not None and args.budget < 1:
        raise InputError(f"--budget must be a positive number of iterations, got {args.budget}")
    options = MethodOptions(
        resolution=args.resolution,
        model=str(args.model) if args.model is not None else None,
        trust_model=trust_model(args),
    )
    options = method_settings_of(args.option, algorithms, options)
    episodes_path = args.out / "episodes.csv"
    summary_path = args.csv or args.out / "baselines.csv"
    check_results_folder(args.out, summary_path)
    if args.scenarios is not None:
        suite = load_suite(args.scenarios)
    else:
        if args.count < 1:
            raise InputError(f"--episodes must be at least 1, got {args.count}")
        suite = generate_suite(profile_of(args), args.count, args.seed)
    note = family_note(s.seed for s in suite.scenarios)
    if note is not None:
        print(f"navbench: {note}", file=sys.stderr)
    condition = environment(args.env)
    options = dataclasses.replace(options, map_knowledge=condition.map_knowledge)
    run = Evaluation(
        algorithms,
        suite,
        seed=args.seed,
        budget=args.budget,
        options=options,
        config=condition.config,
        variation=condition.name,
        labels=tuple(args.label.split(",")) if args.label is not None else None,
        optimal_steps=args.optimal_steps,
        planner_seeds=args.planner_seeds,
        cap_multiplier=args.cap_multiplier,
        cap_per_optimum=args.cap_per_optimum,
        training_seeds=args.training_seeds,
        personal_space_m=condition.personal_space_m,
    )
    rows, summaries = run_into(
        run,
        args.out,
        summary_path,
        args.workers,
        args.resume,
        progress=progress_bar(not args.no_progress),
    )
    print(summary_rows_table(summaries))
    print(
        f"wrote {len(rows)} episode rows to {episodes_path} and {len(summaries)} summary "
        f"rows to {summary_path}"
    )
    return 0
