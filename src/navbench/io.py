"""Reading and writing results: atomic writes of text and figures, and the episodes reader.

Every file navbench writes goes through :func:`atomic_file` (:func:`write_atomic` for text and
bytes, :func:`save_figure` for figures; the PNG frames, the GIFs and the weights files use it
directly): a reader sees the old file or the new one, never half of one, and an interrupted
write leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.overrides import get_dotted
from navbench.schema import BOOLEAN_COLUMNS, EPISODE_COLUMNS, NUMERIC_COLUMNS, REQUIRED_COLUMNS

#: The columns read as text whatever their cells look like (an id of digits, a column empty on
#: most rows), so that pandas neither guesses numbers nor warns of mixed types.
TEXT_COLUMNS = tuple(
    c for c in EPISODE_COLUMNS if c not in NUMERIC_COLUMNS and c not in BOOLEAN_COLUMNS
)


@contextlib.contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """A temporary file beside ``path``, to write in the block, that replaces ``path`` at once
    when the block ends and is removed if it fails: a reader sees the old file or the new,
    never half. Its name ends as ``path``'s does, for the writers that choose a format by it
    (matplotlib, pygame, Pillow)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    # mkstemp makes the file private; results are ordinary files, readable as the umask allows.
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: Path, text: str | bytes) -> Path:
    """Write ``text`` (or bytes) to ``path`` so that a reader sees the old file or the new,
    never half (flushed to the disk before the rename)."""
    with atomic_file(path) as tmp:
        binary = isinstance(text, bytes)
        with open(tmp, "wb" if binary else "w", encoding=None if binary else "utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
    return path


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _probe_writable(folder: Path, what: str) -> None:
    """Refuse a folder nothing can be created in: read-only, immutable, or on a read-only mount
    (a test file is made and removed, since permission bits do not bind root)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".navbench-probe-", dir=folder)
    except OSError as exc:
        raise InputError(f"{what}: cannot write in {folder}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(path: Path, what: str, suffixes: tuple[str, ...] = ()) -> None:
    """Refuse, before any work, an output file that cannot be written: a folder, a path under
    a file, a folder that cannot be written in, or (with ``suffixes``) another file type.

    Args:
        path: The file to be written.
        what: The option or input that named it, for the message (``-o``, ``--csv``).
        suffixes: The accepted endings, lower case with the dot; empty accepts any.
    """
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise InputError(
            f"{what} {path}: the file type {path.suffix or '(none)'!r} is not one of "
            f"{', '.join(suffixes)}"
        )
    if path.is_dir():
        raise InputError(f"{what} {path} is a folder; give a file name")
    existing = _nearest_existing(path.parent)
    if not existing.is_dir():
        raise InputError(f"{what} {path} lies under {existing}, which is a file, not a folder")
    _probe_writable(existing, f"{what} {path}")


def check_output_folder(path: Path, what: str) -> None:
    """Refuse, before any work, an output folder that is a file, lies under a file, or cannot
    be written in."""
    path = Path(path)
    existing = _nearest_existing(path)
    if not existing.is_dir():
        where = (
            "is a file"
            if existing == Path(os.path.abspath(path))
            else f"lies under {existing}, a file"
        )
        raise InputError(f"{what} {path} {where}, not a folder")
    _probe_writable(existing, f"{what} {path}")


def figure_suffixes() -> tuple[str, ...]:
    """The file endings matplotlib can write a figure as."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(f".{ext}" for ext in FigureCanvasBase.get_supported_filetypes())


def safe_file_name(text: str) -> str:
    """``text`` (a difficulty, a variation, a label) as one file name: every character but
    letters, digits, ``.``, ``_`` and ``-`` becomes ``-``, and it cannot start with a dot, so
    it never names a folder above or a hidden file."""
    name = "".join(c if c.isascii() and (c.isalnum() or c in "._-") else "-" for c in text)
    return name.lstrip(".") or "unnamed"


def inside(folder: Path, name: str) -> Path:
    """``folder / name``, refused if it would resolve outside ``folder``."""
    path = Path(folder) / name
    if not path.resolve().is_relative_to(Path(folder).resolve()):
        raise InputError(f"{name!r} would be written outside {folder}")
    return path


#: A spreadsheet runs a cell that starts with one of these as a formula.
_FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def escape_cell(text: str) -> str:
    """A text cell as written to CSV: one a spreadsheet would run as a formula gets a leading
    ``'`` (OWASP's advice), which :func:`unescape_cell` removes again."""
    return "'" + text if text.startswith(_FORMULA_STARTS) else text


def unescape_cell(text: str) -> str:
    if text.startswith("'") and text[1:].startswith(_FORMULA_STARTS):
        return text[1:]
    return text


#: Resolution of the figures navbench writes to files.
FIGURE_DPI = 120


def save_figure(fig: Any, path: Path) -> None:
    """Write a matplotlib figure atomically; the format follows the file name."""
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=FIGURE_DPI)


def load_episodes(path: str, difficulty: str | None = None) -> list[dict[str, Any]]:
    """Episode rows of a results file as typed dicts, optionally of one difficulty.

    Raises:
        InputError: when the file is missing, lacks required columns (named), or the selection
            is empty.
    """
    import pandas as pd

    try:
        frame = pd.read_csv(path, dtype=dict.fromkeys(TEXT_COLUMNS, str))
    except FileNotFoundError:
        raise InputError(f"{path}: no such episodes file") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not a CSV episodes file: {exc}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the episodes file: {exc.strerror or exc}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing columns {', '.join(missing)}")
    _check_cells(frame, path)
    available = sorted(frame["difficulty"].astype(str).unique())
    if difficulty is not None:
        frame = frame[frame["difficulty"].astype(str) == difficulty]
    if frame.empty:
        where = f" for difficulty {difficulty!r}" if difficulty else ""
        known = f"; it holds {', '.join(available)}" if available else ""
        raise InputError(f"{path}: no episode rows{where}{known}")
    frame = frame.astype(object).where(frame.notna(), None)
    rows = frame.to_dict("records")
    for r in rows:
        for column in BOOLEAN_COLUMNS:
            # success is never empty (checked above); extended_success may be.
            if column == "success" or r.get(column) is not None:
                r[column] = str(r[column]).lower() in ("true", "1", "1.0")
        for key, value in r.items():
            if isinstance(value, str):
                r[key] = unescape_cell(value)
    return rows


#: The banner :func:`mark_stale` puts at the top of a report older than its rows.
STALE_BANNER = '<div id="stale" style="background:#fde2e1;border:2px solid #c0392b;padding:.6rem">'


def mark_stale(report: Path, episodes: Path) -> bool:
    """Put a banner at the top of ``report`` (if there is one) saying that the rows of
    ``episodes`` changed after it was written and that ``navbench report`` rebuilds it; returns
    whether it did. A report marked already keeps its one banner."""
    try:
        page = report.read_text(encoding="utf-8")
    except OSError:
        return False
    if STALE_BANNER in page or "<body>" not in page:
        return STALE_BANNER in page
    banner = (
        f"{STALE_BANNER}<strong>This report is stale:</strong> the rows of {episodes.name} "
        "changed after it was written. Rebuild it with <code>navbench report --rows "
        f"{episodes}</code>.</div>"
    )
    write_atomic(report, page.replace("<body>", "<body>" + banner, 1))
    return True


def _check_cells(frame: Any, path: str) -> None:
    """Refuse text in a numeric column, and a success that is neither true nor false, naming
    the file's line and the column."""
    import pandas as pd

    flags = frame["success"].astype(str).str.lower()
    bad = ~flags.isin(("true", "false", "1", "0", "1.0", "0.0"))
    if bad.any():
        index = int(bad.to_numpy().nonzero()[0][0])
        value = frame["success"].iloc[index]
        raise InputError(f"{path} line {index + 2}, column success: {value!r} is not true or false")

    for column in NUMERIC_COLUMNS:
        if column not in frame.columns or frame[column].dtype.kind in "biuf":
            continue
        values = frame[column]
        numbers = pd.to_numeric(values, errors="coerce")
        bad = values.notna() & numbers.isna()
        if bad.any():
            index = int(bad.to_numpy().nonzero()[0][0])
            raise InputError(
                f"{path} line {index + 2}, column {column}: {values.iloc[index]!r} is not a number"
            )


def read_json_object(path: Path) -> dict[str, Any] | None:
    """The JSON object in ``path``, or ``None`` for a file that is missing, unreadable, not
    JSON or not an object: the one reader of the records navbench keeps beside its files (run
    files, manifests, model and tuning cards, a training run's ``config.json``)."""
    import json

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):  # UnicodeDecodeError is a ValueError
        return None
    return data if isinstance(data, dict) else None


def run_files(folder: Path) -> dict[Path, dict[str, Any] | None]:
    """Every ``run-*.json`` of a results folder, in name order, with what it holds: the one
    reader of run files (``None`` for a file that cannot be read or holds no JSON object)."""
    return {path: read_json_object(path) for path in sorted(Path(folder).glob("run-*.json"))}


def run_configurations(folder: Path) -> dict[str, dict[str, Any]]:
    """The resolved configuration of every run in a results folder, by run id (unreadable run
    files are left out)."""
    return {
        data["run_id"]: data
        for data in run_files(folder).values()
        if data is not None and isinstance(data.get("run_id"), str)
    }


def env_level(run: dict[str, Any], field: str) -> Any:
    """The value of the (dotted) environment ``field`` in a run's configuration, or ``None``."""
    return get_dotted(run.get("env", {}), field)


#: The mapping files navbench reads, by suffix: a file of another suffix is read as TOML.
MAPPING_FORMATS = {".toml": "TOML", ".yaml": "YAML", ".yml": "YAML", ".json": "JSON"}


def read_mapping(
    path: Path, what: str = "a settings file", form: str | None = None, shape: str = ""
) -> dict[str, Any]:
    """The mapping in the TOML, YAML or JSON file ``path`` (by its suffix, or ``form``): the
    one reader of the files a user writes (benchmark files, recipes, option files, ROS map
    files), with one set of errors. ``what`` names the file in them, and ``shape`` says what
    a file that holds no mapping should have held.

    Raises:
        InputError: for a file that cannot be read, is not UTF-8 text, does not parse, or
            holds something other than a mapping, naming the path and the reason.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: {what} is UTF-8 text: {exc}") from None
    kind = form or MAPPING_FORMATS.get(path.suffix.lower(), "TOML")
    try:
        data = _parse_mapping(text, kind)
    except Exception as exc:  # each parser has its own errors: the file is not valid
        detail = str(exc)[:200]
        raise InputError(f"{path}: not a valid {what} (not valid {kind}: {detail})") from None
    if not isinstance(data, dict):
        shape = shape or f"{what} holds a mapping of keys to values"
        raise InputError(f"{path}: {shape}, got {kind} {type(data).__name__}")
    return data


def _parse_mapping(text: str, kind: str) -> Any:
    if kind == "YAML":
        import yaml

        return yaml.safe_load(text)
    if kind == "JSON":
        import json

        return json.loads(text)
    import tomllib

    return tomllib.loads(text)
