"""Reading and writing results: atomic writes of text and figures, and the episodes reader.

Every file navbench writes goes through :func:`write_atomic` or :func:`save_figure`: a reader
sees the old file or the new one, never half of one, and an interrupted write leaves nothing
behind.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

from navbench.config import InputError
from navbench.schema import REQUIRED_COLUMNS


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` so that a reader sees the old file or the new, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    # mkstemp makes the file private; results are ordinary files, readable as the umask allows.
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def save_figure(fig: Any, path: Path) -> None:
    """Write a matplotlib figure atomically; the format follows the file name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=120)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def load_episodes(path: str, difficulty: str | None = None) -> list[dict[str, Any]]:
    """Episode rows of a results file as typed dicts, optionally of one difficulty.

    Raises:
        InputError: when the file is missing, lacks required columns (named), or the selection
            is empty.
    """
    import pandas as pd

    try:
        frame = pd.read_csv(path, dtype={"scenario_id": str, "algorithm": str, "outcome": str})
    except FileNotFoundError:
        raise InputError(f"{path}: no such episodes file") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not a CSV episodes file: {exc}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing columns {', '.join(missing)}")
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
        r["success"] = str(r["success"]).lower() in ("true", "1")
    return rows
