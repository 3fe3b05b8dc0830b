"""``navbench benchmark``: the main job, a grid of evaluations into one results folder."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    add_cap_option,
    add_margin_options,
    add_training_seeds_option,
    method_settings_of,
    option_parent,
    progress_bar,
    results_parent,
    trust_model,
)
from navbench.cli.tables import add_format_option
from navbench.errors import InputError
from navbench.io import check_output_folder


def add_commands(commands: Any) -> None:
    benchmark = commands.add_parser(
        "benchmark",
        parents=[results_parent(Path("results")), option_parent()],
        help="run the benchmark (the thesis comparison by default) into results/",
        description="With no file: the main job (src/navbench/evaluation/main.toml), the "
        "thesis comparison on 100 hard maps from seed 123, then the conditions where a "
        "planner's assumptions break, on both robots. A benchmark file (TOML or YAML, see "
        'examples/grid.toml; extends = "main" starts from the main job) describes another '
        "grid. Writes episodes.csv, baselines.csv, figures, the report and a manifest, and "
        "prints the summary.",
    )
    benchmark.add_argument("file", type=Path, nargs="?", help="a benchmark file (TOML or YAML)")
    benchmark.add_argument("--workers", type=int, help="local processes (default: the file's, 2)")
    benchmark.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="local processes, or Ray tasks (default: local)",
    )
    benchmark.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    benchmark.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted benchmark into the same --out",
    )
    benchmark.add_argument(
        "--trust-model",
        action="store_true",
        help="let the file's model be a Stable-Baselines3 .zip, which is unpickled and so can "
        "run any code (a benchmark file cannot grant this itself)",
    )
    benchmark.add_argument(
        "--planner-seeds",
        type=int,
        help="seeds of each sampling planner per scenario, to measure their spread (default: "
        "the file's, 1)",
    )
    benchmark.add_argument(
        "--seed",
        type=int,
        help="the first seed of every generated suite, in place of the file's seeds (a second, "
        "independent range of the same conditions: docs/results/replication)",
    )
    add_training_seeds_option(benchmark, default=None)
    add_cap_option(benchmark, default=None)
    add_margin_options(benchmark)
    benchmark.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress bar (shown only on a terminal)",
    )
    add_format_option(benchmark)
    benchmark.set_defaults(run=run_benchmark_command)


def run_benchmark_command(args: argparse.Namespace) -> int:
    from navbench.cli.tables import show_summary, show_wins
    from navbench.evaluation.benchmark import load_spec, method_names, with_first_seed
    from navbench.evaluation.orchestration import run_benchmark
    from navbench.evaluation.pool import WorkerPool
    from navbench.registry import MethodOptions
    from navbench.report.figures import write_report
    from navbench.report.pairs import Margins
    from navbench.scenarios.seeds import family_note

    check_output_folder(args.out, "--out")
    margins = Margins(args.success_margin, args.spl_margin)
    spec, base = load_spec(args.file)
    if args.planner_seeds is not None:
        spec = dataclasses.replace(spec, planner_seeds=args.planner_seeds)
    if args.cap_multiplier is not None:
        spec = dataclasses.replace(spec, cap_multiplier=args.cap_multiplier)
    if args.training_seeds is not None:
        spec = dataclasses.replace(spec, training_seeds=args.training_seeds)
    if args.cap_per_optimum is not None:
        spec = dataclasses.replace(spec, cap_per_optimum=args.cap_per_optimum)
    if args.seed is not None:
        spec = with_first_seed(spec, args.seed)
    trusted = trust_model(args)
    chosen = method_settings_of(args.option, method_names(spec), MethodOptions(model=spec.model))
    workers = args.workers if args.workers is not None else spec.workers
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    # One pool of workers for every run and the report's replays: starting one costs seconds.
    with WorkerPool(workers) as pool:
        rows = run_benchmark(
            spec,
            base,
            args.out,
            workers,
            resume=args.resume,
            progress=progress_bar(not args.no_progress),
            backend=args.backend,
            address=args.address,
            on_skip=lambda label: print(f"{label}: already complete"),
            trust_model=trusted,
            pool=pool,
            settings=chosen.settings,
        )
        note = family_note(int(r["seed"]) for r in rows)
        if note is not None:
            print(f"navbench: {note}", file=sys.stderr)
        write_report(
            rows,
            args.out / "episodes.csv",
            args.out / "report.html",
            dataclasses.replace(chosen, trust_model=trusted),
            figures_folder=args.out / "figures",
            title="navbench benchmark",
            pool=pool,
            margins=margins,
        )
    show_summary(rows, args.format)
    show_wins(rows, args.format, margins)
    print(
        f"wrote {len(rows)} episode rows, the figures, report.html and manifest.json to {args.out}"
        " (every column of both tables is in report.html and baselines.csv)"
    )
    return 0
