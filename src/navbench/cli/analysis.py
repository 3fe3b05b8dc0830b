"""``navbench summary``, ``navbench report`` and ``navbench seeds``: tables and pages from an
episodes file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    add_family_option,
    add_margin_options,
    add_model_options,
    add_rows_option,
    method_options,
)
from navbench.cli.tables import add_format_option, show_summary
from navbench.errors import InputError
from navbench.io import atomic_file, check_output_file


def add_commands(commands: Any) -> None:
    report = commands.add_parser(
        "report",
        help="write a self-contained HTML report",
        description="The decision rule and who wins where, every method's standing, the "
        "summary, every pair's tests, the figures, a gallery of failures, the rows and their "
        "provenance, in one HTML file with everything embedded.",
    )
    add_rows_option(report, "the rows to report")
    report.add_argument("--scenarios", type=Path, help="the suite file the rows were run on")
    add_model_options(report, "model file of a learned method")
    report.add_argument(
        "--max-failures", type=int, default=12, help="failures the gallery draws (default: 12)"
    )
    report.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes that re-run the failure gallery's episodes (default 1)",
    )
    report.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("results/report.html"),
        help="the HTML file (default: results/report.html)",
    )
    add_margin_options(report)
    add_family_option(report)
    report.set_defaults(run=run_report)

    summary = commands.add_parser(
        "summary",
        help="print the summary table",
        description="One row per method, suite and variation: success with its interval, the "
        "means over solved episodes, SPL, failures by outcome.",
    )
    add_rows_option(summary, "the rows to sum up")
    summary.add_argument("--difficulty", help="only rows of this difficulty")
    add_family_option(summary)
    add_format_option(summary)
    summary.set_defaults(run=run_summary)
    add_seed_commands(commands)


def run_report(args: argparse.Namespace) -> int:
    from navbench.evaluation.pool import WorkerPool
    from navbench.io import load_episodes
    from navbench.report.figures import write_report
    from navbench.report.pairs import Margins
    from navbench.scenarios import load_suite

    check_output_file(args.output, "-o")
    margins = Margins(args.success_margin, args.spl_margin)
    if args.max_failures < 0:
        raise InputError(f"--max-failures must be 0 or more, got {args.max_failures}")
    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    rows = of_family(load_episodes(str(args.rows)), args.seed_family, args.rows)
    suite = load_suite(args.scenarios).scenarios if args.scenarios else None
    with WorkerPool(args.workers) as pool:
        drawn = write_report(
            rows,
            args.rows,
            args.output,
            method_options(args),
            suite,
            args.max_failures,
            pool=pool,
            margins=margins,
        )
    print(f"wrote the report of {len(rows)} episodes ({drawn} failures drawn) to {args.output}")
    return 0


def run_summary(args: argparse.Namespace) -> int:
    from navbench.io import load_episodes

    rows = load_episodes(str(args.rows), args.difficulty)
    show_summary(of_family(rows, args.seed_family, args.rows), args.format)
    return 0


def of_family(
    rows: list[dict[str, Any]], family: str | None, episodes: Path
) -> list[dict[str, Any]]:
    """The rows of maps of seed ``family`` (all with ``None``); says on stderr when rows of
    development or training maps remain, which are no test results."""
    from navbench.scenarios.seeds import family_of_row, flagged_families

    if family is not None:
        rows = [r for r in rows if family_of_row(r) == family]
        if not rows:
            raise InputError(f"{episodes} holds no rows of {family} maps")
    flagged = flagged_families(rows)
    if flagged:
        print(
            f"navbench: of {len(rows)} rows, {' and '.join(flagged)}: not test results (see "
            "navbench.scenarios.seeds; --seed-family test keeps only those)",
            file=sys.stderr,
        )
    return rows


def add_seed_commands(commands: Any) -> None:
    seeds = commands.add_parser(
        "seeds",
        help="aggregate one recipe over its training seeds (rliable: IQM, bootstrap, profile)",
        description="Aggregate the rows of each method's training seeds, each seed's model "
        "evaluated under a label of its own on the same suite: the interquartile mean and the "
        "mean of success and SPL over seeds x scenarios with stratified bootstrap 95 % "
        "intervals, the spread across seeds, and a performance profile.",
    )
    add_rows_option(seeds, "the seeds' rows")
    seeds.add_argument(
        "--method",
        action="append",
        required=True,
        metavar="NAME=LABEL,LABEL,...",
        help="a recipe and the labels of its seeds' rows (repeatable)",
    )
    seeds.add_argument("--difficulty", help="only rows of this difficulty")
    seeds.add_argument("--variation", help="only rows of this variation")
    seeds.add_argument("-o", "--output", type=Path, help="the performance profile, a PNG file")
    seeds.set_defaults(run=run_seeds)


def run_seeds(args: argparse.Namespace) -> int:
    from navbench.io import load_episodes
    from navbench.report.seeds import aggregate_markdown, performance_profile_figure
    from navbench.stats.seeds import aggregate

    if args.output is not None:
        check_output_file(args.output, "-o")
    groups = {}
    for entry in args.method:
        name, _, labels = entry.partition("=")
        if not name or not labels:
            raise InputError(f"--method {entry!r} must read NAME=LABEL,LABEL,...")
        groups[name] = [label for label in labels.split(",") if label]
    rows = load_episodes(str(args.rows), args.difficulty)
    if args.variation is not None:
        rows = [r for r in rows if (r.get("variation") or "default") == args.variation]
    print(aggregate_markdown(aggregate(rows, groups)))
    if args.output is not None:
        fig = performance_profile_figure(rows, groups)
        with atomic_file(args.output) as tmp:  # as every file navbench writes
            fig.savefig(tmp, dpi=120)
        print(f"wrote the performance profile to {args.output}")
    return 0
