"""A results folder's rows as Parquet: the schema's types kept, the run's manifest attached.

``episodes.csv`` stays the file a run is read from; ``episodes.parquet`` beside it is the
same rows in a columnar file that DuckDB, polars or pandas open without parsing text:
success as a bool column, counts as integers, lengths and times as doubles, and the columns
that repeat a few values (method, suite, outcome, knowledge, ...) as dictionary columns. The
folder's ``manifest.json`` (the software, commit and machine behind the rows) rides along as
the file's metadata, so one Parquet file carried away from its folder still says where it
came from.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.io import atomic_file, load_episodes
from navbench.schema import EPISODE_COLUMNS, EpisodeRow

#: The file a results folder's rows are written to beside ``episodes.csv``.
PARQUET_NAME = "episodes.parquet"

#: The metadata keys of a navbench Parquet file.
MANIFEST_KEY = b"navbench.manifest"
SCHEMA_KEY = b"navbench.schema"

#: Text columns that hold a few distinct values over many rows: dictionary-encoded.
CATEGORY_COLUMNS = (
    "run_id",
    "suite",
    "algorithm",
    "difficulty",
    "outcome",
    "config_hash",
    "navbench_version",
    "variation",
    "knowledge",
    "method",
    "seed_family",
    "length_unit",
    "action",
    "settings",
)


def arrow_schema() -> Any:
    """The Arrow schema of an episode row, from :class:`navbench.schema.EpisodeRow`'s types."""
    import pyarrow as pa

    fields = []
    for field in dataclasses.fields(EpisodeRow):
        base = str(field.type).split(" |")[0]
        if base == "bool":
            kind = pa.bool_()
        elif base == "int":
            kind = pa.int64()
        elif base == "float":
            kind = pa.float64()
        elif field.name in CATEGORY_COLUMNS:
            kind = pa.dictionary(pa.int32(), pa.string())
        else:
            kind = pa.string()
        fields.append(pa.field(field.name, kind, nullable=field.name != "success"))
    return pa.schema(fields)


def rows_table(rows: list[dict[str, Any]], manifest: dict[str, Any] | None) -> Any:
    """The rows as an Arrow table of :func:`arrow_schema` (a column a row lacks, as in rows
    of an older schema, is null), with the manifest and the schema's column list as
    metadata."""
    import pyarrow as pa

    schema = arrow_schema()
    columns = {}
    for field in schema:
        values = [_cell(row.get(field.name), field.type) for row in rows]
        if pa.types.is_dictionary(field.type):
            columns[field.name] = pa.array(values, pa.string()).dictionary_encode()
        else:
            columns[field.name] = pa.array(values, field.type)
    metadata = {SCHEMA_KEY: json.dumps(list(EPISODE_COLUMNS)).encode()}
    if manifest is not None:
        metadata[MANIFEST_KEY] = json.dumps(manifest, sort_keys=True).encode()
    return pa.table(columns, schema=schema.with_metadata(metadata))


def _cell(value: Any, kind: Any) -> Any:
    """A value of the episodes reader as the column's Python type (``None`` stays null)."""
    import pyarrow as pa

    if value is None:
        return None
    if pa.types.is_integer(kind):
        return int(value)
    if pa.types.is_floating(kind):
        return float(value)
    if pa.types.is_boolean(kind):
        return bool(value)
    return str(value)


def read_manifest(folder: Path) -> dict[str, Any] | None:
    """The folder's ``manifest.json``, or ``None`` where it has none.

    Raises:
        InputError: when the manifest is there but is not a JSON object.
    """
    path = folder / "manifest.json"
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"{path}: not a readable manifest: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: a manifest is a JSON object, not {type(data).__name__}")
    return data


def episodes_file(folder: Path) -> Path:
    """A results folder's episodes file: ``episodes.csv``, or ``episodes.csv.gz`` as the
    shipped results keep it.

    Raises:
        InputError: when the folder has neither.
    """
    for name in ("episodes.csv", "episodes.csv.gz"):
        if (folder / name).is_file():
            return folder / name
    raise InputError(f"{folder}: not a results folder (no episodes.csv)")


def folder_rows(folder: Path) -> list[dict[str, Any]]:
    """A results folder's rows: from its Parquet file where it has one (checked against the
    schema), else from its episodes file."""
    parquet = folder / PARQUET_NAME
    if parquet.is_file():
        return read_parquet(parquet)[0]
    return load_episodes(str(episodes_file(folder)))


def write_parquet(folder: Path) -> Path:
    """Write ``folder/episodes.parquet`` from the folder's episodes file (and its manifest),
    atomically; returns its path."""
    import pyarrow.parquet as pq

    rows = load_episodes(str(episodes_file(folder)))
    table = rows_table(rows, read_manifest(folder))
    path = folder / PARQUET_NAME
    with atomic_file(path) as tmp:
        pq.write_table(table, tmp)
    return path


def read_parquet(path: Path) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """The rows and the manifest of a navbench Parquet file.

    Raises:
        InputError: when the file is not Parquet, or is Parquet of another schema (its
            missing or mistyped columns named).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise InputError(f"{path}: not a Parquet file: {exc}") from None
    check_schema(table.schema, path)
    metadata = table.schema.metadata or {}
    manifest = json.loads(metadata[MANIFEST_KEY]) if MANIFEST_KEY in metadata else None
    return table.to_pylist(), manifest


def check_schema(schema: Any, path: Path) -> None:
    """Refuse a Parquet schema that is not navbench's: a column missing, or of another type."""
    import pyarrow as pa

    expected = arrow_schema()
    missing = [f.name for f in expected if f.name not in schema.names]
    if missing:
        raise InputError(
            f"{path}: not a navbench episodes file: it lacks the columns {', '.join(missing)}"
        )
    for field in expected:
        theirs = schema.field(field.name).type
        same = theirs == field.type or (
            pa.types.is_dictionary(field.type)
            and (pa.types.is_string(theirs) or pa.types.is_dictionary(theirs))
        )
        if not same:
            raise InputError(
                f"{path}: column {field.name} is {theirs}, navbench's schema has {field.type}"
            )
