"""The journal of a run: one synced line per finished scenario, from which a run resumes.

A run's journal is ``OUT/.journal-<run_id>.jsonl``: a header line naming the run, then one JSON
object per finished scenario (its index, the exact optimum and its lower bound, the fewest
steps when the run asks for them, and each method's result, a sampling planner's once per
planner seed). A line torn by a kill is the last one and is ignored; anything else that is not
such a journal is refused with the line that is wrong, before any work.

While a run is going it holds ``OUT/.journal-<run_id>.lock`` (an operating-system lock, freed
when the process ends however it ends), so a second run of the same command can tell a live run
from an interrupted one.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.evaluation.episode import EpisodeResult

#: Fields of an EpisodeResult kept in the journal (what the rows are made of).
JOURNAL_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(EpisodeResult)
    if f.name not in ("trail", "final_pose", "plan_path")
)

Finished = dict[int, tuple[float | None, float | None, int | None, list[EpisodeResult]]]


class JournalWriter:
    """Appends one JSON line per finished scenario and syncs it to disk before going on."""

    def __init__(self, path: Path | None, run_id: str) -> None:
        self.path = path
        self.run_id = run_id
        self._handle: Any = None

    def __enter__(self) -> JournalWriter:
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fresh = not self.path.exists() or self.path.stat().st_size == 0
            self._handle = self.path.open("a", encoding="utf-8")
            if fresh:
                self._write({"run_id": self.run_id})
        return self

    def append(
        self,
        index: int,
        optimal: float | None,
        lower: float | None,
        steps: int | None,
        results: Sequence[EpisodeResult],
    ) -> None:
        if self._handle is None:
            return
        self._write(
            {
                "index": index,
                "optimal": optimal,
                "lower": lower,
                "steps": steps,
                "results": [{k: getattr(r, k) for k in JOURNAL_FIELDS} for r in results],
            }
        )

    def _write(self, record: dict[str, Any]) -> None:
        self._handle.write(json.dumps(record) + "\n")
        self._handle.flush()
        os.fsync(self._handle.fileno())

    def __exit__(self, *exc: object) -> None:
        if self._handle is not None:
            self._handle.close()


def read_journal(path: Path | None, run_id: str, scenarios: int, methods: int) -> Finished:
    """The finished scenarios recorded in the journal of run ``run_id`` (of ``scenarios``
    scenarios and ``methods`` methods). A torn last line is ignored.

    Raises:
        InputError: naming the line, when the file is not such a journal.
    """
    if path is None or not path.exists():
        return {}
    fresh_start = "delete it to start the run afresh"
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path} is not a readable journal ({exc}); {fresh_start}") from None
    if not lines:
        return {}  # killed between creating the journal and writing its header
    records = []
    for number, line in enumerate(lines):
        try:
            records.append(json.loads(line))
        except (json.JSONDecodeError, RecursionError):
            if number == len(lines) - 1 and number > 0:
                break  # killed mid-write: that scenario simply runs again
            raise InputError(f"{path}: line {number + 1} is corrupt; {fresh_start}") from None
    header = records[0] if records else None
    if not isinstance(header, dict) or set(header) != {"run_id"}:
        raise InputError(f"{path}: line 1 is not a journal's header; {fresh_start}")
    if header["run_id"] != run_id:
        raise InputError(f"{path} belongs to another run; delete it or use another --out")
    finished: Finished = {}
    for number, record in enumerate(records[1:], start=2):
        index, entry = _entry(record, scenarios, methods)
        if entry is None:
            raise InputError(f"{path}: line {number} is not a finished scenario; {fresh_start}")
        finished[index] = entry
    return finished


def _entry(record: Any, scenarios: int, methods: int) -> tuple[int, Any]:
    """``(index, (optimal, lower, steps, results))`` of a journal record, or ``(-1, None)``."""
    if not isinstance(record, dict) or set(record) != {
        "index",
        "optimal",
        "lower",
        "steps",
        "results",
    }:
        return -1, None
    index, results = record["index"], record["results"]
    if not (isinstance(index, int) and 0 <= index < scenarios):
        return -1, None
    if not (isinstance(results, list) and len(results) == methods):
        return -1, None
    numbers = (record["optimal"], record["lower"])
    if not all(v is None or isinstance(v, int | float) for v in numbers):
        return -1, None
    if not (record["steps"] is None or isinstance(record["steps"], int)):
        return -1, None
    try:
        parsed = [EpisodeResult(**r) for r in results if set(r) == set(JOURNAL_FIELDS)]
    except TypeError:
        return -1, None
    if len(parsed) != methods:
        return -1, None
    return index, (record["optimal"], record["lower"], record["steps"], parsed)
