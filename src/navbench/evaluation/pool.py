"""Worker processes that the runs of one command share.

Starting a pool is not free: a worker started clean (``forkserver``) imports navbench, Numba's
cached kernels and PyTorch and loads the learned model before its first scenario, about four
seconds on two cores. A benchmark of several runs and the replays of its report's failure
gallery therefore use one :class:`WorkerPool`, started when the first of them needs it and
closed when the command ends. Which process runs a task never changes what it returns (tasks
carry everything they need), so sharing workers leaves every row as it was.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import TypeVar

from navbench.errors import WorkerCrashedError
from navbench.validation import check_count

T = TypeVar("T")
R = TypeVar("R")


class WorkerPool:
    """Up to ``workers`` processes, started on first use and kept until :meth:`close`.

    Workers are forked from this process, inheriting its compiled kernels, unless it has
    loaded PyTorch (for a learned method): a parent that has may hold its thread pool's locks,
    which a forked child inherits and can deadlock on, so they are then started from a clean
    interpreter (``forkserver``). Each kind is started at most once.
    """

    def __init__(self, workers: int) -> None:
        check_count("workers", workers)
        self.workers = workers
        #: What its workers have compiled before a run (:mod:`navbench.evaluation.warming`),
        #: which the Numba cache on disk now holds for any worker started later.
        self.compiled: set[tuple[str, object]] = set()
        self._executors: dict[str, ProcessPoolExecutor] = {}

    def map_unordered(self, function: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """``function`` of each item, as they finish; in this process when ``workers`` is 1.

        Raises:
            WorkerCrashedError: when a worker dies (killed, or crashed in native code).
        """
        if self.workers == 1 or len(items) < 2:
            yield from map(function, items)
            return
        executor = self._executor("forkserver" if "torch" in sys.modules else "fork")
        futures: list[Future[R]] = []
        finished = False
        try:
            futures = [executor.submit(function, item) for item in items]
            for future in as_completed(futures):
                yield future.result()
            finished = True
        except BrokenProcessPool:
            self._drop(executor)
            raise WorkerCrashedError(
                "a worker process died (killed, or crashed in native code); every scenario "
                "finished before it is kept: run the same command with --resume"
            ) from None
        finally:
            if not finished:
                # On any way out but the normal one (a crash, Ctrl-C, a closed generator),
                # drop what is still queued rather than wait for the workers to run it.
                for future in futures:
                    future.cancel()

    def _executor(self, context: str) -> ProcessPoolExecutor:
        if context not in self._executors:
            self._executors[context] = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context(context)
            )
        return self._executors[context]

    def _drop(self, executor: ProcessPoolExecutor) -> None:
        self._executors = {k: e for k, e in self._executors.items() if e is not executor}
        executor.shutdown(wait=False, cancel_futures=True)

    def close(self, wait: bool = True) -> None:
        """Stop the workers; ``wait=False`` drops queued work instead of finishing it."""
        for executor in self._executors.values():
            executor.shutdown(wait=wait, cancel_futures=not wait)
        self._executors = {}

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close(wait=kind is None)


@contextlib.contextmanager
def shared_or_own(pool: WorkerPool | None, workers: int) -> Iterator[WorkerPool]:
    """``pool`` when one is given (its owner closes it), else a pool of ``workers`` of one's
    own, closed on the way out."""
    if pool is not None:
        yield pool
        return
    with WorkerPool(workers) as own:
        yield own
