"""The worker pool that a benchmark's runs and its report's replays share."""

import os

import pytest

from navbench.errors import InputError, WorkerCrashedError
from navbench.evaluation.pool import WorkerPool


def pid_and_square(value):
    return os.getpid(), value * value


def parent_pid(_value):
    return os.getppid()


def die_on_three(value):
    if value == 3:
        os._exit(1)
    return value


def test_the_pool_keeps_its_workers_from_one_batch_of_tasks_to_the_next():
    with WorkerPool(2) as pool:
        first = list(pool.map_unordered(pid_and_square, range(8)))
        second = list(pool.map_unordered(pid_and_square, range(8, 16)))
    assert sorted(v for _, v in first + second) == [v * v for v in range(16)]
    workers = {pid for pid, _ in first + second}
    # Two batches on pools of their own would have needed up to four processes.
    assert len(workers) <= 2
    assert os.getpid() not in workers


def test_once_pytorch_is_loaded_the_workers_are_started_clean_not_forked():
    import torch  # noqa: F401  (a learned method loads it in the parent)

    with WorkerPool(2) as pool:
        parents = set(pool.map_unordered(parent_pid, range(4)))
    assert os.getpid() not in parents  # their parent is the fork server


def test_one_worker_runs_the_tasks_in_this_process():
    with WorkerPool(1) as pool:
        results = list(pool.map_unordered(pid_and_square, range(3)))
    assert results == [(os.getpid(), 0), (os.getpid(), 1), (os.getpid(), 4)]


def test_a_dead_worker_is_reported_and_the_next_batch_gets_new_workers():
    with WorkerPool(2) as pool:
        with pytest.raises(WorkerCrashedError, match="--resume"):
            list(pool.map_unordered(die_on_three, range(6)))
        assert sorted(pool.map_unordered(die_on_three, [0, 1, 2, 4])) == [0, 1, 2, 4]


def test_a_pool_needs_at_least_one_worker():
    with pytest.raises(InputError, match="workers must be a positive integer"):
        WorkerPool(0)
