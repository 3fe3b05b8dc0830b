"""The Ray backend of the runner: a run's scenarios as Ray tasks, on a cluster or on a local
Ray started for the run (``navbench benchmark --backend ray``)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from navbench.errors import InputError


def on_ray(
    run_task: Callable[[Any], Any], tasks: Sequence[Any], address: str | None
) -> Iterator[Any]:
    """The results of ``run_task`` on each of ``tasks``, run as Ray tasks (on the cluster at
    ``address``, or a local one started for the run), as they finish."""
    try:
        import ray
    except ImportError:
        raise InputError("--backend ray needs Ray: pip install 'navbench[ray]'") from None
    if not tasks:
        return
    if not ray.is_initialized():
        try:
            ray.init(
                address=address,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
            )
        except ConnectionError as exc:
            raise InputError(f"cannot reach the Ray cluster at {address}: {exc}") from None
    remote = ray.remote(run_task)
    pending = [remote.remote(task) for task in tasks]
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        yield ray.get(done[0])
