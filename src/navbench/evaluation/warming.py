"""What a worker does so that no compile lands in a row's timing columns, and so that two
workers do not compile the same kernels side by side.

A Numba kernel compiles at its first call: seconds, from an empty cache (docs/speed.md). Each
process runs a method once, untimed, before its first timed episode (:func:`warm_up`), and
the first tasks of a run, which start on different processes at once, each start at another
method (:func:`entry_order`), so that what one compiles the other finds in the cache.
"""

from __future__ import annotations

from typing import Any

from navbench.env.config import NOISE_FIELDS
from navbench.errors import WorkerCrashedError
from navbench.evaluation.episode import run_episode
from navbench.planners.lattice import fewest_steps
from navbench.registry import MethodOptions, make_method


def entry_order(task_index: int, entries: int, stagger: int) -> list[int]:
    """The order task ``task_index`` runs its ``entries`` in: from the ``(task_index mod
    stagger)``-th share of them on, round to the start.

    The first tasks of a run start on different processes at once, and a method's first
    episode compiles its kernels (seconds, from an empty cache). Started each at another
    method, the processes compile different kernels at once, each then finding the other's
    in the cache, instead of compiling the same ones side by side. The results go where
    the entries' order puts them, so the rows are the same whatever the order.
    """
    first = (task_index % stagger) * entries // stagger
    return [(first + k) % entries for k in range(entries)]


#: The methods this process has run once already, with what of the environment chooses which
#: compiled code runs (a kernel compiles at its first call, whatever the values).
WARMED: set[tuple[Any, ...]] = set()


def warm_up(algorithm: str, method: Any, options: MethodOptions, task: Any, seed: int) -> None:
    """Run ``algorithm`` once, untimed, the first time this process meets it under this
    environment: Numba compiles a kernel at its first call (seconds, for D* Lite and the
    lattice), and that compile must not land in the first row's timing columns. The per-
    scenario caches the run filled are emptied, so that the timed run searches afresh.
    ``task`` is the runner's: its scenario, environment and budget."""
    config = task.config
    noisy = any(getattr(config, name) > 0 for name in NOISE_FIELDS)
    key = (algorithm, options, config.moving_obstacles > 0, noisy)
    if key in WARMED:
        return
    WARMED.add(key)
    try:
        run_episode(make_method(algorithm, options), task.scenario, seed, task.config, task.budget)
    except WorkerCrashedError:
        raise
    except Exception:  # the timed run meets (and records) the same failure
        pass
    fewest_steps.cache_clear()
