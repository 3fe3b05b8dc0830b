"""What a worker does so that no compile lands in a row's timing columns, and so that two
workers do not compile the same kernels side by side.

A Numba kernel compiles at its first call: seconds, from an empty cache (docs/speed.md). Each
process runs a method once, untimed, before its first timed episode (:func:`warm_up`). Every
task of a run solves its scenario exactly and steps the same environment, so before a run's
first task the pool's workers each compile one of those groups of kernels
(:func:`warm_apart`), and the first tasks, which start on different processes at once, each
start at another method (:func:`entry_order`): what one compiles the other finds in the cache.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from navbench.env.config import NOISE_FIELDS, EnvConfig
from navbench.errors import WorkerCrashedError
from navbench.evaluation.episode import run_episode
from navbench.evaluation.pool import WorkerPool
from navbench.methods import LearnedMethod
from navbench.planners.lattice import fewest_steps
from navbench.planners.optimal import shortest_path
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


class _Wanderer(LearnedMethod):
    """Random actions from a fixed seed, whatever it sees: an episode of it runs what every
    method's episode runs (the environment's kernels, for its configuration) and nothing of
    any method's own."""

    def __init__(self, config: EnvConfig) -> None:
        self.kind = config.kind
        self.rng = np.random.default_rng(0)

    def options(self) -> dict[str, Any]:
        return {}

    def predict(self, observation: Any, state: Any = None, **_: Any) -> tuple[Any, Any]:
        return self.kind.random_action(self.rng), None


def compile_groups(task: Any) -> list[str]:
    """The groups of kernels every task of a run compiles at its first call, whichever its
    methods: the scenario's exact solution (and its fewest steps, when the rows ask for them)
    and the environment's episode. ``task`` is the runner's."""
    solvers = "shortest path, fewest steps" if task.steps_optimum else "shortest path"
    return ["environment", solvers]


def warm_group(item: tuple[str, Any]) -> None:
    """Compile the group ``item[0]`` names (:func:`compile_groups`) on the runner's task
    ``item[1]``, untimed; the caches it filled are emptied, so that no task finds its results.
    """
    group, task = item
    try:
        if group == "environment":
            config = task.config
            run_episode(_Wanderer(config), task.scenario, task.seed, config, None)
            return
        shortest_path(task.scenario)
        if "fewest steps" in group:
            fewest_steps(task.scenario, task.config)
    except WorkerCrashedError:
        raise
    except Exception:  # the tasks meet (and record) the same failure
        pass
    finally:
        fewest_steps.cache_clear()


def warm_apart(pool: WorkerPool, tasks: Sequence[Any]) -> None:
    """Before ``tasks`` (a run's) start, each of ``pool``'s workers compiles another of the
    groups of kernels every task needs at its first call, and all wait for the last: two
    workers that both began with a task would each compile all of them, side by side. The
    groups the pool has compiled already (for the same environment) are not compiled again;
    with fewer than two groups left, or fewer than two workers, there is nothing to share."""
    if pool.workers < 2 or len(tasks) < 2:
        return
    task = tasks[0]
    groups = [g for g in compile_groups(task) if (g, task.config) not in pool.compiled][
        : pool.workers
    ]
    if len(groups) < 2:
        return
    pool.compiled.update((g, task.config) for g in groups)
    for _ in pool.map_unordered(warm_group, [(g, task) for g in groups]):
        pass
