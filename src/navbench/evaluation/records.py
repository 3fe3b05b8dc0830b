"""Results files: long-format episode rows and thesis-style summary rows (docs/results.md).

Every value that does not apply is written as an empty field, never as 0. Files are replaced
atomically (a temporary file, then a rename), and an existing file whose header differs from
navbench's is refused before anything is written.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from filelock import FileLock

from navbench.errors import InputError
from navbench.io import escape_cell, write_atomic
from navbench.schema import SCENARIO_COLUMNS


def format_value(value: Any) -> str:
    """CSV text of a value: empty for ``None`` or NaN, full precision for floats."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    if isinstance(value, str):
        return escape_cell(value)
    return str(value)


def read_rows(path: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    """The rows of an existing results file, refusing one whose header is not ``columns``, or
    that is not a readable CSV of such rows (a folder, binary content, a row of another
    length). A refused file is left untouched."""
    if not path.exists():
        return []
    untouched = "it was left untouched. Write to another --out folder or move the file away"
    if not path.is_file():
        raise InputError(f"{path} exists but is not a file; {untouched}")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            return _checked_rows(path, csv.reader(handle), columns, untouched)
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{path} is not a CSV results file ({exc}); {untouched}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None


def _checked_rows(
    path: Path, reader: Any, columns: Sequence[str], untouched: str
) -> list[dict[str, str]]:
    header = next(reader, None)
    if header is None:
        return []
    if tuple(header) != tuple(columns):
        missing = [c for c in columns if c not in header]
        extra = [c for c in header if c not in columns]
        detail = "; ".join(
            part
            for part in (
                f"missing {', '.join(missing)}" if missing else "",
                f"unexpected {', '.join(extra)}" if extra else "",
                "columns in another order" if not missing and not extra else "",
            )
            if part
        )
        raise InputError(f"{path} exists with a different header ({detail}); {untouched}")
    rows = []
    for number, row in enumerate(reader, start=2):
        if len(row) != len(columns):
            raise InputError(
                f"{path} line {number} has {len(row)} fields, the header {len(columns)}; "
                f"{untouched}"
            )
        rows.append(dict(zip(header, row)))
    return rows


#: Completes a replacement row from the row it replaces (both as the file's text).
Inherit = Callable[[dict[str, str], dict[str, str]], dict[str, str]]


def merge_rows(
    path: Path,
    columns: Sequence[str],
    new_rows: Iterable[Mapping[str, Any]],
    key: Sequence[str],
    inherit: Inherit | None = None,
    keep: Callable[[dict[str, str]], bool] | None = None,
) -> int:
    """Add ``new_rows`` to the file at ``path`` (replacing rows with the same ``key``),
    atomically. Returns the number of rows in the file afterwards.

    ``inherit(new, old)`` completes a replacement from the row it replaces (a replacement never
    silently makes a row poorer); ``keep(row)`` says which of the other existing rows stay.
    The read, merge and write hold a lock on the file (``.<name>.lock`` beside it), so that two
    commands writing one results folder at once both keep their rows."""
    with FileLock(path.parent / f".{path.name}.lock"):
        return _merge_rows(path, columns, new_rows, key, inherit, keep)


def _merge_rows(
    path: Path,
    columns: Sequence[str],
    new_rows: Iterable[Mapping[str, Any]],
    key: Sequence[str],
    inherit: Inherit | None,
    keep: Callable[[dict[str, str]], bool] | None,
) -> int:
    existing = read_rows(path, columns)
    formatted = [{c: format_value(row.get(c)) for c in columns} for row in new_rows]
    if inherit is not None:
        old = {tuple(r[k] for k in key): r for r in existing}
        formatted = [
            inherit(r, old[k]) if (k := tuple(r[c] for c in key)) in old else r for r in formatted
        ]
    replaced = {tuple(r[k] for k in key) for r in formatted}
    kept = [r for r in existing if tuple(r[k] for k in key) not in replaced]
    if keep is not None:
        kept = [r for r in kept if keep(r)]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(kept + formatted)
    write_atomic(path, buffer.getvalue())
    return len(kept) + len(formatted)


def keep_scenario_columns(new: dict[str, str], old: dict[str, str]) -> dict[str, str]:
    """A replacement episode row keeps the scenario's columns (:data:`SCENARIO_COLUMNS`) that
    it leaves empty and the old row had, with the steps ratio they give."""
    out = dict(new)
    for column in SCENARIO_COLUMNS:
        if out[column] == "" and old[column] != "":
            out[column] = old[column]
    if out["optimal_steps"] and out["success"] == "true" and out["steps_ratio"] == "":
        out["steps_ratio"] = repr(int(out["steps"]) / int(out["optimal_steps"]))
    return out
