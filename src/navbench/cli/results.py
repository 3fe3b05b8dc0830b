"""``navbench export``, ``navbench store`` and ``navbench compare``: results beyond one folder."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from navbench.cli.common import add_margin_options
from navbench.cli.tables import add_format_option, show
from navbench.io import check_output_file


def add_commands(commands: Any) -> None:
    export = commands.add_parser(
        "export",
        help="write results in another tool's format",
        description="Write results folders in a format another tool opens.",
    )
    formats = export.add_subparsers(title="formats", metavar="FORMAT")
    arena = formats.add_parser(
        "plannerarena",
        help="OMPL's benchmark database, for Planner Arena",
        description="Write results folders as OMPL's benchmark database (experiments, "
        "plannerConfigs, enums, runs, progress): one experiment per folder, suite and "
        "condition, one planner configuration per method and configuration, one run per "
        "episode. Open it with: DATABASE=bench.db plannerarena (pip install navbench[arena]).",
    )
    arena.add_argument("results", type=Path, nargs="+", help="results folders (with manifests)")
    arena.add_argument("-o", "--output", type=Path, required=True, help="the database file")
    arena.set_defaults(run=run_export_plannerarena)

    store = commands.add_parser(
        "store",
        help="gather results folders into one store",
        description="A store of many results folders (of many commits and machines): a "
        "DuckDB file (*.duckdb) or a folder of Parquet files.",
    )
    actions = store.add_subparsers(title="actions", metavar="ACTION")
    add = actions.add_parser(
        "add",
        help="add results folders to a store",
        description="Add the rows of results folders to a store, each with its commit, host "
        "and folder. A row already held is not added again; a row that conflicts with a held "
        "row of the same identity refuses the whole addition.",
    )
    add.add_argument("results", type=Path, nargs="+", help="results folders (with manifests)")
    add.add_argument("--store", type=Path, required=True, help="the store: FILE.duckdb or a folder")
    add.set_defaults(run=run_store_add)
    listing = actions.add_parser(
        "list",
        help="list the versions a store holds",
        description="The versions and commits a store holds, with their rows.",
    )
    listing.add_argument("--store", type=Path, required=True, help="the store")
    listing.set_defaults(run=run_store_list)

    compare = commands.add_parser(
        "compare",
        help="compare two versions held in a store",
        description="Each method of each condition both versions ran, on the scenarios both "
        "ran, judged by the report's decision rule: improved, regressed, equivalent or no "
        "significant change. A version is a release (0.2.0 or v0.2.0), a commit, or a git "
        "reference of this checkout (HEAD).",
    )
    compare.add_argument("--store", type=Path, required=True, help="the store")
    compare.add_argument("--baseline", required=True, help="the version compared against")
    compare.add_argument("--candidate", required=True, help="the version judged")
    compare.add_argument("-o", "--output", type=Path, help="also write the table as Markdown")
    add_margin_options(compare)
    add_format_option(compare)
    compare.set_defaults(run=run_compare)


def run_export_plannerarena(args: argparse.Namespace) -> int:
    from navbench.store.plannerarena import export

    check_output_file(args.output, "the database", (".db", ".sqlite", ".sqlite3"))
    counts = export(args.results, args.output)
    print(
        f"wrote {counts['runs']} runs of {counts['planners']} planner configurations in "
        f"{counts['experiments']} experiments to {args.output}; open it with "
        f"DATABASE={args.output} plannerarena"
    )
    return 0


def run_store_add(args: argparse.Namespace) -> int:
    from navbench.store.database import add

    added = add(args.results, args.store)
    print(f"{args.store}: added {added.added} rows ({added.present} held already)")
    return 0


def run_store_list(args: argparse.Namespace) -> int:
    from navbench.store.database import rows, versions

    for version, commit, count in versions(rows(args.store)):
        print(f"{version}\t{commit[:12] or '-'}\t{count} rows")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    from navbench.errors import InputError
    from navbench.report.pairs import Margins
    from navbench.report.summary import markdown
    from navbench.store.compare import change_rows, regression
    from navbench.store.database import rows, select_version

    stored = rows(args.store)
    baseline = select_version(stored, args.baseline, args.store)
    candidate = select_version(stored, args.candidate, args.store)
    changes = regression(baseline, candidate, margins=Margins(args.success_margin, args.spl_margin))
    if not changes:
        raise InputError(
            f"{args.store}: versions {args.baseline} and {args.candidate} share no scenario "
            "of any method and condition"
        )
    table = change_rows(changes)
    title = f"{args.candidate} against {args.baseline}"
    short = ("condition", "method", "n", "success, base", "success, cand", "SPL, base")
    shown = list(zip(table[0], (*short, "SPL, cand", "verdict")))
    show(title, table[0], table[1:], shown, args.format)
    if args.output is not None:
        from navbench.io import write_atomic

        write_atomic(args.output, f"# {title}\n\n" + markdown(table[0], table[1:]) + "\n")
    return 0
