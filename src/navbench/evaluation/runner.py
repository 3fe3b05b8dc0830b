"""Running methods over a suite, serially or on a local process pool, into episode rows.

Work is cut by scenario: one task solves a scenario exactly once, then runs every requested
method on it. Tasks carry everything they need (scenario, seeds, options), so a row does not
depend on which worker made it or in which order; rows come back in (algorithm, scenario)
order whatever the number of workers.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from navbench import __version__
from navbench.config import check_count
from navbench.env.config import EnvConfig
from navbench.evaluation.episode import EpisodeResult, run_episode
from navbench.evaluation.methods import MethodOptions, make_method
from navbench.planners.optimal import shortest_path
from navbench.scenario import Scenario, Suite


@dataclass(frozen=True)
class Evaluation:
    """Everything that defines an evaluation run."""

    algorithms: tuple[str, ...]
    suite: Suite
    seed: int = 123
    """Seed of scenarios that carry none of their own (planner seeds come from the scenario)."""
    budget: int | None = None
    """Iteration budget of sampling planners (``None``: each planner's default)."""
    options: MethodOptions = field(default_factory=MethodOptions)
    config: EnvConfig = field(default_factory=EnvConfig)

    @property
    def difficulty(self) -> str:
        return str(self.suite.extras.get("difficulty", "custom"))

    def episode_seed(self, index: int) -> int:
        scenario = self.suite[index]
        return scenario.seed if scenario.seed is not None else self.seed + index

    def config_hash(self, algorithm: str) -> str:
        """Hash of what shapes one algorithm's rows: its settings, budget and the environment."""
        method = make_method(algorithm, self.options)
        blob = {
            "algorithm": algorithm,
            "options": method.options(),
            "budget": self.budget,
            "env": dataclasses.asdict(self.config),
        }
        return _hash(blob)[:16]

    def run_id(self) -> str:
        """Identifies the run: the same command and seed give the same id."""
        blob = {
            "algorithms": [self.config_hash(a) for a in self.algorithms],
            "suite": suite_hash(self.suite),
            "seed": self.seed,
        }
        return _hash(blob)[:12]

    def resolved(self) -> dict[str, Any]:
        """The resolved configuration, written next to the results."""
        return {
            "run_id": self.run_id(),
            "algorithms": {a: make_method(a, self.options).options() for a in self.algorithms},
            "config_hashes": {a: self.config_hash(a) for a in self.algorithms},
            "suite": self.suite.name,
            "suite_hash": suite_hash(self.suite),
            "scenarios": len(self.suite),
            "difficulty": self.difficulty,
            "seed": self.seed,
            "budget": self.budget,
            "env": dataclasses.asdict(self.config),
            "navbench_version": __version__,
        }


def suite_hash(suite: Suite) -> str:
    return _hash([s.content_hash for s in suite.scenarios])[:16]


def _hash(blob: Any) -> str:
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()


@dataclass(frozen=True)
class _Task:
    index: int
    scenario: Scenario
    seed: int
    algorithms: tuple[str, ...]
    options: MethodOptions
    budget: int | None
    config: EnvConfig


def _run_task(task: _Task) -> tuple[int, float | None, float | None, list[EpisodeResult]]:
    """Solve one scenario exactly, then run every method on it."""
    optimum = shortest_path(task.scenario)
    results = []
    for algorithm in task.algorithms:
        if not optimum.feasible:
            results.append(
                EpisodeResult(
                    "infeasible", message="no collision-free path into the goal disc exists"
                )
            )
            continue
        try:
            method = make_method(algorithm, task.options)
        except Exception as exc:  # a method that cannot be built is an error row
            results.append(EpisodeResult("error", message=f"{type(exc).__name__}: {exc}"))
            continue
        results.append(run_episode(method, task.scenario, task.seed, task.config, task.budget))
    if not optimum.feasible:
        return task.index, None, None, results
    return task.index, optimum.length, optimum.lower_bound, results


def evaluate(
    run: Evaluation, workers: int = 1, on_scenario: Callable[[int], None] | None = None
) -> list[dict[str, Any]]:
    """Episode rows of every (algorithm, scenario), in that order.

    Args:
        run: What to evaluate.
        workers: Processes to use; 1 runs in this process. Rows are identical either way.
        on_scenario: Called with the number of scenarios finished so far (for progress bars).
    """
    check_count("workers", workers)
    tasks = [
        _Task(i, s, run.episode_seed(i), run.algorithms, run.options, run.budget, run.config)
        for i, s in enumerate(run.suite.scenarios)
    ]
    finished: dict[int, tuple[float | None, float | None, list[EpisodeResult]]] = {}
    for done, (index, optimal, lower, results) in enumerate(_execute(tasks, workers), start=1):
        finished[index] = (optimal, lower, results)
        if on_scenario is not None:
            on_scenario(done)
    run_id = run.run_id()
    hashes = {a: run.config_hash(a) for a in run.algorithms}
    rows = []
    for k, algorithm in enumerate(run.algorithms):
        for task in tasks:
            optimal, lower, results = finished[task.index]
            rows.append(
                _row(run, run_id, hashes[algorithm], algorithm, task, optimal, lower, results[k])
            )
    return rows


def _execute(tasks: Sequence[_Task], workers: int) -> Iterator[tuple[Any, ...]]:
    if workers == 1 or len(tasks) < 2:
        yield from map(_run_task, tasks)
        return
    # fork: workers inherit the compiled kernels instead of compiling them again.
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        yield from pool.map(_run_task, tasks, chunksize=1)


def _row(
    run: Evaluation,
    run_id: str,
    config_hash: str,
    algorithm: str,
    task: _Task,
    optimal: float | None,
    lower: float | None,
    result: EpisodeResult,
) -> dict[str, Any]:
    def ratio(length: float | None) -> float | None:
        if length is None or optimal is None or optimal <= 0 or not math.isfinite(length):
            return None
        return length / optimal

    return {
        "run_id": run_id,
        "suite": run.suite.name,
        "scenario_id": task.scenario.id,
        "scenario_hash": task.scenario.content_hash,
        "seed": task.seed,
        "algorithm": algorithm,
        "difficulty": run.difficulty,
        "success": result.success,
        "outcome": result.outcome,
        "path_length": result.path_length,
        "planned_length": result.planned_length,
        "optimal_length": optimal,
        "optimality_ratio": ratio(result.path_length) if result.success else None,
        "steps": result.steps,
        "reward": result.reward,
        "nodes_expanded": result.nodes_expanded,
        "planning_time_s": result.planning_time_s,
        "decision_time_s": result.decision_time_s,
        "min_clearance": result.min_clearance,
        "total_turning": result.total_turning,
        "config_hash": config_hash,
        "navbench_version": __version__,
        "collision_checks": result.collision_checks,
        "planned_ratio": ratio(result.planned_length),
        "optimal_lower_bound": lower,
        "message": result.message,
    }
