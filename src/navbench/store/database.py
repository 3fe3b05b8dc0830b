"""A store of many results folders, of many commits and machines, that DuckDB queries.

A store is a DuckDB database file (``runs.duckdb``) or a folder of Parquet files (any other
path). Either holds one table of episode rows, each with where it came from: the commit and
host of its folder's manifest, the folder, and when it was added.

A row's identity is the version and commit that produced it, its protocol version, and the
results schema's episode key (suite, method label, configuration hash, scenario hash, seed):
what a results folder itself keys rows on, for one version of the code. Adding a folder twice
adds nothing. Two rows of one identity whose values differ (timing columns aside: they are
wall-clock) are a conflict, and the whole addition is refused before anything is written.

In DuckDB the table is ``episodes``; in a folder, ``read_parquet('FOLDER/rows-*.parquet',
union_by_name = true)`` reads it (each addition writes one new file).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from filelock import FileLock

from navbench.errors import InputError
from navbench.io import atomic_file, write_atomic
from navbench.provenance import resolve_commit
from navbench.schema import EPISODE_COLUMNS, EPISODE_KEY, TIMING_COLUMNS
from navbench.store.columnar import folder_rows, read_manifest, rows_table

#: The columns a stored row adds to the schema's: where it came from, and its fingerprints.
PROVENANCE_COLUMNS = ("git_commit", "host", "source", "added", "row_identity", "content_hash")

#: What a row's identity is made of.
IDENTITY = ("navbench_version", "git_commit", "protocol_version", *EPISODE_KEY)

#: Columns two rows of one identity may differ in: wall-clock times, and the run (another
#: command may run the same method on the same scenario).
UNCOMPARED = (*TIMING_COLUMNS, "run_id")

#: A folder store's mark, and the version of the store's layout.
FOLDER_MARK = "navbench-store.json"
STORE_FORMAT = 1


@dataclass(frozen=True)
class Added:
    """What one addition did: rows new to the store, and rows it held already."""

    added: int
    present: int


def is_database(path: Path) -> bool:
    """A DuckDB file store (by its suffix), rather than a folder of Parquet files."""
    return Path(path).suffix in (".duckdb", ".db")


def add(folders: Sequence[Path], store: Path) -> Added:
    """Add the rows of ``folders`` to ``store`` (created if absent).

    Raises:
        InputError: when a folder has no manifest or no rows, the store is not a store, or
            two rows of one identity differ (named); the store is then left as it was.
    """
    incoming = _incoming([Path(f) for f in folders])
    _check_conflicts(incoming, incoming, "the folders given")
    Path(store).parent.mkdir(parents=True, exist_ok=True)
    # One addition at a time: a folder store numbers its files by what it holds.
    lock = FileLock(Path(store).parent / f".{Path(store).name}.lock")
    with lock:
        return _add_locked(incoming, Path(store))


def _add_locked(incoming: list[dict[str, Any]], store: Path) -> Added:
    connection = _open(store, create=True)
    try:
        existing = _stored(connection, store)
        if existing is not None:
            _check_conflicts(incoming, existing, str(store))
            known = {r["row_identity"] for r in existing}
        else:
            known = set()
        new, seen = [], set()
        for row in incoming:
            if row["row_identity"] not in known and row["row_identity"] not in seen:
                seen.add(row["row_identity"])
                new.append(row)
        if new:
            _append(connection, store, new, existing is None)
    finally:
        connection.close()
    return Added(len(new), len(incoming) - len(new))


def rows(store: Path) -> list[dict[str, Any]]:
    """Every row the store holds.

    Raises:
        InputError: when ``store`` is missing or not a store.
    """
    if not Path(store).exists():
        raise InputError(f"{store}: no such store")
    connection = _open(store, create=False)
    try:
        return _stored(connection, store) or []
    finally:
        connection.close()


def versions(stored: Sequence[dict[str, Any]]) -> list[tuple[str, str, int]]:
    """The (version, commit, rows) the store holds, in the order first added."""
    counts: dict[tuple[str, str], int] = {}
    for row in stored:
        key = (str(row["navbench_version"]), str(row.get("git_commit") or ""))
        counts[key] = counts.get(key, 0) + 1
    return [(v, c, n) for (v, c), n in counts.items()]


def select_version(
    stored: Sequence[dict[str, Any]], name: str, store: Path
) -> list[dict[str, Any]]:
    """The rows of the version ``name``: a version as the rows say it (``0.2.0``, ``v0.2.0``),
    a commit (7 hex digits or more), or a git reference this checkout resolves (``HEAD``, a
    tag, a branch).

    Raises:
        InputError: when the store holds no rows of it, or rows of several commits under one
            version (name the commit then).
    """
    held = versions(stored)
    commit = resolve_commit(name)
    matches = {
        (v, c)
        for v, c, _ in held
        if name in (v, f"v{v}")
        or (len(name) >= 7 and c.startswith(name.lower()))
        or (commit is not None and c == commit)
    }
    if not matches:
        listed = "; ".join(f"{v} ({c[:9] or 'no commit'}, {n} rows)" for v, c, n in held)
        raise InputError(f"{store} holds no rows of version {name!r}; it holds {listed or 'none'}")
    if len(matches) > 1:
        listed = ", ".join(sorted(c[:9] for _, c in matches))
        raise InputError(
            f"{store}: version {name!r} holds rows of several commits ({listed}); name one"
        )
    version, commit = matches.pop()
    return [
        r
        for r in stored
        if str(r["navbench_version"]) == version and str(r.get("git_commit") or "") == commit
    ]


def _incoming(folders: Sequence[Path]) -> list[dict[str, Any]]:
    """The folders' rows as the store keeps them (typed as the schema says, with their
    provenance and fingerprints)."""
    added = datetime.now(UTC).isoformat(timespec="seconds")
    out = []
    for folder in folders:
        manifest = read_manifest(folder)
        if manifest is None:
            raise InputError(
                f"{folder}: no manifest.json; a store keeps each row with the software, commit "
                "and machine that made it, which a results folder's manifest records"
            )
        typed = rows_table(folder_rows(folder), manifest).to_pylist()
        for row in typed:
            if row.get("protocol_version") is None:
                row["protocol_version"] = 1  # rows written before the column existed
            row["git_commit"] = str(manifest.get("git_commit") or "")
            row["host"] = str(manifest.get("host") or "")
            row["source"] = str(folder.resolve())
            row["added"] = added
            row["row_identity"] = _fingerprint([row.get(c) for c in IDENTITY])
            row["content_hash"] = _fingerprint(
                [row.get(c) for c in EPISODE_COLUMNS if c not in UNCOMPARED]
            )
            out.append(row)
    return out


def _fingerprint(values: Sequence[Any]) -> str:
    return hashlib.sha256(json.dumps(values, default=str).encode()).hexdigest()[:32]


def _check_conflicts(
    incoming: Sequence[dict[str, Any]], against: Sequence[dict[str, Any]], where: str
) -> None:
    held = {}
    for row in against:
        held.setdefault(row["row_identity"], row)
    for row in incoming:
        other = held.get(row["row_identity"])
        if other is not None and other["content_hash"] != row["content_hash"]:
            differing = [
                c for c in EPISODE_COLUMNS if c not in UNCOMPARED and row.get(c) != other.get(c)
            ]
            raise InputError(
                f"{row['source']}: a row conflicts with one in {where} of the same identity "
                f"({row['algorithm']} on {row['suite']} scenario {row['scenario_id']} seed "
                f"{row['seed']}, version {row['navbench_version']}, commit "
                f"{row['git_commit'][:9] or 'none'}): they differ in {', '.join(differing)}"
            )


def _open(store: Path, create: bool) -> Any:
    """A DuckDB connection: to the store's file, or in memory over a folder's Parquet files.

    Raises:
        InputError: when the path exists but is not a store of its kind.
    """
    import duckdb

    store = Path(store)
    if is_database(store):
        if not create and not store.exists():
            raise InputError(f"{store}: no such store")
        try:
            connection = duckdb.connect(str(store))
        except duckdb.Error as exc:
            raise InputError(f"{store}: not a store (not a DuckDB database: {exc})") from None
        tables = {t for (t,) in connection.execute("SHOW TABLES").fetchall()}
        if tables and "navbench_store" not in tables:
            connection.close()
            raise InputError(f"{store}: a DuckDB database, but not a navbench store")
        return connection
    if store.exists() and not store.is_dir():
        raise InputError(f"{store}: not a store (a store is a .duckdb file or a folder)")
    if store.is_dir() and any(store.iterdir()) and not (store / FOLDER_MARK).exists():
        raise InputError(f"{store}: a folder, but not a navbench store (it has no {FOLDER_MARK})")
    return duckdb.connect()


def _stored(connection: Any, store: Path) -> list[dict[str, Any]] | None:
    """The store's rows, or ``None`` where it holds none yet."""
    store = Path(store)
    if is_database(store):
        tables = {t for (t,) in connection.execute("SHOW TABLES").fetchall()}
        if "episodes" not in tables:
            return None
        return connection.sql("SELECT * FROM episodes").to_arrow_table().to_pylist()
    files = sorted(store.glob("rows-*.parquet")) if store.is_dir() else []
    if not files:
        return None
    try:
        table = connection.read_parquet(
            [str(f) for f in files], union_by_name=True
        ).to_arrow_table()
    except Exception as exc:  # DuckDB's errors have no common base outside duckdb.Error
        raise InputError(f"{store}: a file of the store is not Parquet: {exc}") from None
    missing = [c for c in (*IDENTITY, "content_hash") if c not in table.column_names]
    if missing:
        raise InputError(
            f"{store}: a Parquet file of another schema is in the store (no {', '.join(missing)})"
        )
    return table.to_pylist()


def _append(connection: Any, store: Path, new: list[dict[str, Any]], first: bool) -> None:
    """Write ``new`` rows into the store at once: one transaction, or one new file."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(new, schema=_store_schema())
    if is_database(store):
        connection.register("incoming", table)
        connection.execute("BEGIN TRANSACTION")
        if first:
            connection.execute("CREATE TABLE navbench_store (key VARCHAR, value VARCHAR)")
            connection.execute("INSERT INTO navbench_store VALUES ('format', ?)", [STORE_FORMAT])
            connection.execute("CREATE TABLE episodes AS SELECT * FROM incoming")
        else:
            _add_missing_columns(connection, table)
            connection.execute("INSERT INTO episodes BY NAME SELECT * FROM incoming")
        connection.execute("COMMIT")
        return
    store = Path(store)
    store.mkdir(parents=True, exist_ok=True)
    if not (store / FOLDER_MARK).exists():
        write_atomic(store / FOLDER_MARK, json.dumps({"format": STORE_FORMAT}) + "\n")
    number = len(list(store.glob("rows-*.parquet")))
    with atomic_file(store / f"rows-{number:06d}.parquet") as tmp:
        pq.write_table(table, tmp)


#: DuckDB's names of the store's Arrow types.
DUCKDB_TYPES = {"bool": "BOOLEAN", "int64": "BIGINT", "double": "DOUBLE", "string": "VARCHAR"}


def _add_missing_columns(connection: Any, table: Any) -> None:
    """Columns of a newer schema, added to an older store's table (its old rows null there)."""
    have = {name for (name, *_) in connection.execute("DESCRIBE episodes").fetchall()}
    for field in table.schema:
        if field.name not in have:
            kind = DUCKDB_TYPES[str(field.type)]
            connection.execute(f'ALTER TABLE episodes ADD COLUMN "{field.name}" {kind}')


def _store_schema() -> Any:
    """The store's row schema: the episode schema with text for dictionary columns (DuckDB
    keeps its own encoding), then the provenance columns."""
    import pyarrow as pa

    from navbench.store.columnar import arrow_schema

    fields = [
        pa.field(f.name, pa.string()) if pa.types.is_dictionary(f.type) else f
        for f in arrow_schema()
    ]
    fields += [pa.field(name, pa.string()) for name in PROVENANCE_COLUMNS]
    return pa.schema(fields)
