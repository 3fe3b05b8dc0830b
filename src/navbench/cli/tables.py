"""Tables on the command line: narrow enough for the terminal they are printed on, or Markdown.

The summary and the where-each-wins tables hold 10 to 16 columns, several of them long (what a
method is given). On a terminal, ``--format auto`` (the default) prints the columns a reader
scans, drawn by rich to the terminal's width, and says where the full tables are; into a file
or a pipe, and with ``--format markdown``, it prints every column as Markdown, for pasting.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from typing import Any

FORMATS = ("auto", "table", "markdown")


def add_format_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default="auto",
        help="how tables are printed: auto (a table fitting the terminal on a terminal, else "
        "Markdown), table, or markdown (every column, for pasting)",
    )


def show(
    title: str,
    header: Sequence[str],
    rows: Sequence[Sequence[str]],
    shown: Sequence[tuple[str, str]],
    form: str = "auto",
    lead: str | None = None,
) -> None:
    """Print the table: in Markdown with every column (after the line ``lead``, if any), or
    drawn by rich under ``title`` with the columns ``shown`` (each a name of ``header`` and
    the short name a terminal shows) when ``form`` says so, or is ``auto`` on a terminal."""
    if form == "markdown" or (form == "auto" and not sys.stdout.isatty()):
        from navbench.report.summary import markdown

        if lead is not None:
            print(lead)
        print(markdown(header, rows))
        return
    from rich import box
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, header_style="bold")
    keep = [header.index(name) for name, _ in shown]
    for k, (_, label) in zip(keep, shown):
        cells = [_terse(header[k], row[k]) for row in rows]
        numeric = k > 0 and all(_numeric(cell) for cell in cells)
        # A number or a name is never broken: an interval wraps after its point, a verdict
        # between its words.
        whole = max((len(word) for cell in cells for word in cell.split(" ")), default=1)
        if not numeric and label != "method":
            whole = min(whole, 10)  # a long word of a failure or a verdict folds
        table.add_column(
            label,
            justify="right" if numeric else "left",
            min_width=max(whole, min(len(label), 8)),
            no_wrap=label == "method",
            overflow="fold",
        )
    for row in rows:
        table.add_row(*(_terse(header[k], row[k]) for k in keep))
    Console().print(table)


def _terse(column: str, cell: str) -> str:
    """A cell as a terminal shows it: the point alone, its interval left to the files, except
    for success."""
    if column.startswith("success") or " [" not in cell:
        return cell
    return cell.split(" [", 1)[0]


def _numeric(cell: str) -> bool:
    head = cell.split(" ", 1)[0].lstrip("<+-")
    return head.replace(".", "", 1).isdigit() or cell in ("n/a", "—")


#: The summary's columns a terminal shows, and their short names: intervals for success alone
#: (the rest: what each method is given, the suite, planned length, planning time, the
#: planner seeds' spread, and the other intervals).
SUMMARY_SHOWN = (
    ("method", "method"),
    ("variation", "condition"),
    ("episodes", "n"),
    ("success (95 % CI)", "success"),
    ("success at 2x the cap", "2x cap"),
    ("path (solved)", "path"),
    ("lengths in", "unit"),
    ("optimality ratio", "length ratio"),
    ("steps ratio", "steps ratio"),
    ("time ratio", "time ratio"),
    ("SPL", "SPL"),
    ("failures", "failures"),
)
#: The where-each-wins table's columns a terminal shows, and their short names (the tests'
#: counts and p-values are in the files).
WINS_SHOWN = (
    ("condition", "condition"),
    ("method", "method"),
    ("success (95 % CI)", "success"),
    ("SPL (95 % CI)", "SPL"),
    ("in the best set", "best set"),
    ("smallest detectable success difference", "detectable"),
    ("verdict", "against the leader (paired, Holm)"),
)


def show_summary(rows: Sequence[Mapping[str, Any]], form: str = "auto") -> None:
    """The summary of episode ``rows`` (:mod:`navbench.report.summary`)."""
    from navbench.report.summary import COLUMNS, summary_rows

    show("Summary", COLUMNS, summary_rows(rows), SUMMARY_SHOWN, form)


def show_wins(rows: Sequence[Mapping[str, Any]], form: str = "auto", margins: Any = None) -> None:
    """Where each method wins (:mod:`navbench.report.wins`): the compact table of each
    condition's best set, every method's standing, and the sentences."""
    from navbench.report.pairs import pairwise
    from navbench.report.wins import (
        HEADER,
        LEADING_HEADER,
        decision_statement,
        leading_rows,
        sentences,
        where_each_wins,
        wins_rows,
    )

    pairs = pairwise(rows, margins)
    standings = where_each_wins(rows, margins, pairs)
    title = "Who wins where (one Holm family; see report.html)"
    shown = tuple((name, name) for name in LEADING_HEADER)
    show(title, LEADING_HEADER, leading_rows(standings), shown, form, lead=f"\n{title}:")
    show("Every method", HEADER, wins_rows(standings), WINS_SHOWN, form, lead="\nEvery method:")
    print()
    print(decision_statement(pairs))
    for text in sentences(standings).values():
        print(f"- {text}")
