"""Evaluations into a results folder: journalled, resumable, merged into the results files.

:func:`run_into` runs one :class:`~navbench.evaluation.runner.Evaluation` into a folder, and
:func:`run_benchmark` every evaluation of a benchmark grid into one. Both check the folder's
existing results files before any work, so that a file of another schema is refused up front
and left untouched.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout

from navbench.errors import InputError
from navbench.evaluation.benchmark import BenchmarkSpec, evaluations, manifest
from navbench.evaluation.pool import WorkerPool, shared_or_own
from navbench.evaluation.records import keep_scenario_columns, merge_rows, read_rows
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.io import load_episodes, mark_stale, write_atomic
from navbench.schema import (
    BASELINE_COLUMNS,
    BASELINE_KEY,
    EPISODE_COLUMNS,
    EPISODE_KEY,
    PROTOCOL_VERSION,
)
from navbench.stats import baseline_row
from navbench.store.columnar import write_parquet

#: Makes the progress display of one run: a context manager yielding a function that takes the
#: number of scenarios finished so far.
Progress = Callable[[Evaluation], AbstractContextManager[Callable[[int], None]]]


def no_progress(_run: Evaluation) -> AbstractContextManager[Callable[[int], None]]:
    return contextlib.nullcontext(lambda _done: None)


def check_results_folder(out: Path, summary_path: Path | None = None) -> None:
    """Refuse, before any work, results files in ``out`` whose header is not navbench's, or
    whose rows are of another protocol version than the rows this navbench writes (the same
    command would not give them: the two cannot stand in one folder)."""
    episodes = out / "episodes.csv"
    versions = {row["protocol_version"] for row in read_rows(episodes, EPISODE_COLUMNS)}
    other = sorted(versions - {str(PROTOCOL_VERSION)})
    if other:
        raise InputError(
            f"{episodes} holds rows of protocol version {', '.join(other)}, and this navbench "
            f"writes protocol version {PROTOCOL_VERSION} (CHANGELOG.md says what changed): rows "
            "of two versions are not comparable. Write to another --out; the file was left "
            "untouched"
        )
    read_rows(summary_path or out / "baselines.csv", BASELINE_COLUMNS)


def journal_path(out: Path, run: Evaluation) -> Path:
    return out / f".journal-{run.run_id()}.jsonl"


def run_into(
    run: Evaluation,
    out: Path,
    summary_path: Path,
    workers: int,
    resume: bool,
    progress: Progress = no_progress,
    backend: str = "local",
    address: str | None = None,
    pool: WorkerPool | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Evaluate ``run`` into the results folder ``out``, journalled so that it can resume.

    Each finished scenario goes to ``out/.journal-<run_id>.jsonl`` at once; the episode and
    summary files are written (atomically) only when every scenario is done, then the journal
    is removed. An interrupted run leaves its journal, and ``resume`` continues from it.
    Returns the run's episode rows and its summary rows (one per algorithm). ``pool`` runs
    the scenarios on workers that other runs share (see :func:`evaluate`).
    """
    journal = journal_path(out, run)
    check_run_state(out, run, resume)
    out.mkdir(parents=True, exist_ok=True)
    live = FileLock(live_lock_path(out, run))
    try:
        live.acquire(timeout=0)
    except Timeout:
        raise InputError(_in_progress(out, run)) from None
    try:
        with progress(run) as advance:
            rows = evaluate(
                run,
                workers=workers,
                on_scenario=advance,
                journal=journal,
                backend=backend,
                address=address,
                pool=pool,
            )
        labels = [run.label(a) for a in run.algorithms]
        summaries = [baseline_row([r for r in rows if r["algorithm"] == label]) for label in labels]
        episodes = out / "episodes.csv"
        merge_rows(episodes, EPISODE_COLUMNS, rows, EPISODE_KEY, inherit=keep_scenario_columns)
        # The columnar copy, under the rows' lock: it is always of the rows last merged.
        with FileLock(out / ".episodes.csv.lock"):
            write_parquet(out)
        rebuild_baselines(episodes, summary_path, own=summary_path == out / "baselines.csv")
        mark_stale(out / "report.html", episodes)
        resolved = json.dumps(run.resolved(), indent=2) + "\n"
        write_atomic(out / f"run-{run.run_id()}.json", resolved)
        journal.unlink()
    finally:
        live.release()
    return rows, summaries


def rebuild_baselines(episodes: Path, summary_path: Path, own: bool) -> None:
    """Summarise every (run, method) of ``episodes`` anew into ``summary_path``: a run whose
    rows another run replaced is summarised over the rows it still has. In the folder's own
    ``baselines.csv`` (``own``), a run with no rows left is removed; a summary file elsewhere
    may hold other folders' runs, which are kept."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in load_episodes(str(episodes)):
        groups.setdefault((str(row["run_id"]), str(row["algorithm"])), []).append(row)
    summaries = [baseline_row(group) for group in groups.values()]
    present = set(groups)
    merge_rows(
        summary_path,
        BASELINE_COLUMNS,
        summaries,
        BASELINE_KEY,
        keep=(lambda r: (r["run_id"], r["algorithm"]) in present) if own else None,
    )


def live_lock_path(out: Path, run: Evaluation) -> Path:
    """The lock a run holds while it is going (freed by the system when its process ends)."""
    return out / f".journal-{run.run_id()}.lock"


def _in_progress(out: Path, run: Evaluation) -> str:
    return (
        f"another run of this command is in progress in {out} (it holds "
        f"{live_lock_path(out, run).name}); wait for it to finish, or use another --out"
    )


def check_run_state(out: Path, run: Evaluation, resume: bool) -> None:
    """Refuse, before any work, to start ``run`` beside a live run of it, to start it afresh
    over its interrupted journal, or to resume it when there is nothing to resume."""
    lock_path = live_lock_path(out, run)
    if lock_path.exists():
        probe = FileLock(lock_path)
        try:
            probe.acquire(timeout=0)
        except Timeout:
            raise InputError(_in_progress(out, run)) from None
        probe.release()
    journal = journal_path(out, run)
    if journal.exists() and not resume:
        raise InputError(
            f"{out} holds an interrupted run of this command ({journal.name}); "
            "pass --resume to continue it, or delete the journal to start again"
        )
    if resume and not journal.exists():
        raise InputError(f"{out}: no interrupted run of this command to resume")
    check_identities(out / "episodes.csv", run)


def check_identities(episodes: Path, run: Evaluation) -> None:
    """Refuse, before any work, a run whose label already names another configuration of the
    same profile and variation in ``episodes``: the two would pool in every summary. A
    recipe's training seeds are one label with a configuration per seed, which pool by
    design (a recipe is judged over its seeds)."""
    if not episodes.exists():
        return
    ours: dict[str, set[str]] = {}
    for algorithm, options, _ in run.entries():
        ours.setdefault(run.label(algorithm), set()).add(run.config_hash(algorithm, options))
    for row in read_rows(episodes, EPISODE_COLUMNS):
        label = row["algorithm"]
        same_condition = (row["difficulty"], row["variation"]) == (run.difficulty, run.variation)
        if label in ours and same_condition and row["config_hash"] not in ours[label]:
            theirs = ", ".join(sorted(ours[label]))
            raise InputError(
                f"{episodes} already holds {label!r} on {run.difficulty} / {run.variation} with "
                f"another configuration (config_hash {row['config_hash']}, this run's is "
                f"{theirs}); give this run its own --label, or write to another --out"
            )


def run_benchmark(
    spec: BenchmarkSpec,
    base: Path,
    out: Path,
    workers: int,
    resume: bool = False,
    progress: Progress = no_progress,
    backend: str = "local",
    address: str | None = None,
    on_skip: Callable[[str], None] | None = None,
    trust_model: bool = False,
    pool: WorkerPool | None = None,
    settings: tuple[Any, ...] = (),
) -> list[dict[str, Any]]:
    """Run every evaluation of ``spec`` (suite files relative to ``base``) into ``out`` and
    write its manifest; returns the episode rows of this benchmark's runs (other runs' rows in
    the folder are kept in the files but not returned). With ``resume``, runs already complete
    are skipped (``on_skip`` is told their labels) and interrupted ones continue. The runs
    share ``pool``'s workers, or one pool of ``workers`` started for them all. ``settings``
    are the methods' own (``--option``: :attr:`navbench.registry.MethodOptions.settings`)."""
    check_results_folder(out)
    runs = evaluations(spec, base, trust_model, settings)
    pending = []
    for label, run in runs:
        done = (out / f"run-{run.run_id()}.json").exists()
        interrupted = journal_path(out, run).exists()
        if resume and done and not interrupted:
            if on_skip is not None:
                on_skip(label)
            continue
        # Every run is checked before the manifest is written: a refused benchmark leaves
        # the folder as it found it.
        check_run_state(out, run, resume and interrupted)
        pending.append((run, resume and interrupted))
    write_atomic(out / "manifest.json", json.dumps(manifest(spec, runs), indent=2) + "\n")
    with shared_or_own(pool, workers) as running:
        for run, continued in pending:
            run_into(
                run,
                out,
                out / "baselines.csv",
                workers,
                resume=continued,
                progress=progress,
                backend=backend,
                address=address,
                pool=running,
            )
    return rows_of_runs(out / "episodes.csv", [run for _, run in runs])


def rows_of_runs(episodes: Path, runs: Sequence[Evaluation]) -> list[dict[str, Any]]:
    """The rows of ``episodes`` that belong to ``runs``."""
    run_ids = {run.run_id() for run in runs}
    return [r for r in load_episodes(str(episodes)) if r["run_id"] in run_ids]
