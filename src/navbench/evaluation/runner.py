"""Running methods over a suite, serially or on a local process pool, into episode rows.

Work is cut by scenario: one task solves a scenario exactly once, then runs every requested
method on it. Tasks carry everything they need (scenario, seeds, options), so a row does not
depend on which worker made it or in which order; rows come back in (algorithm, scenario)
order whatever the number of workers.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from navbench import __version__, interrupt
from navbench.env.config import EnvConfig
from navbench.env.records import condition_identity, condition_record
from navbench.env.robot.dynamics import check_moving_obstacles_fit
from navbench.env.world.walking import check_pedestrians_fit
from navbench.errors import InputError
from navbench.evaluation.caps import REAL_MAP_CAP_PER_OPTIMUM, step_cap
from navbench.evaluation.episode import EpisodeResult, run_episode
from navbench.evaluation.journal import JournalWriter, read_journal
from navbench.evaluation.labels import check_labels
from navbench.evaluation.pool import WorkerPool, shared_or_own
from navbench.evaluation.ray_backend import on_ray
from navbench.evaluation.rows import Declared, episode_row
from navbench.evaluation.social import PERSONAL_SPACE_M
from navbench.evaluation.warming import entry_order, warm_apart, warm_up
from navbench.hashing import content_hash
from navbench.knowledge import knowledge_of, model_card
from navbench.model_cards import recipe_models, training_seed
from navbench.planners.lattice import exact_motion, fewest_steps
from navbench.planners.optimal import shortest_path
from navbench.registry import (
    MethodOptions,
    fit_to_suite,
    get_method,
    is_learned,
    is_stochastic,
    make_method,
    refusal_of,
    settings_of,
)
from navbench.scenarios import Scenario, Suite
from navbench.validation import check_count, check_positive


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
    variation: str = "default"
    """Name of the environment variation (a benchmark grid's axis)."""
    labels: tuple[str, ...] | None = None
    """The name each algorithm's rows carry in their ``algorithm`` column (default: the
    algorithm's own): a method's identity is its label and its configuration hash."""
    optimal_steps: bool = False
    """Search each scenario's fewest steps (the ``lattice`` optimum) for the rows'
    ``optimal_steps`` column; always done when ``lattice`` is one of the algorithms."""
    planner_seeds: int = 1
    """Seeds of each sampling planner per scenario (:func:`planner_seed`); other methods run
    once."""
    cap_multiplier: float = 2.0
    """An episode still running at the step cap is a timeout; it then drives on to the cap
    times this, for the rows' ``extended_success`` (slow, or lost?). 1: stop at the cap."""
    cap_per_optimum: float | None = None
    """The step cap as a multiple of the scenario's exact optimum, in steps at the robot's top
    speed (never below ``config.max_steps``). ``None``: the default, which is
    :data:`REAL_MAP_CAP_PER_OPTIMUM` on a map converted from a grid (MovingAI, ROS: the suite
    carries its ``cell_px``), whose paths run to thousands of px, and ``config.max_steps``
    alone on a generated map (so its rows, ids and hashes stay as they were). The rows'
    ``step_cap`` says what applied."""
    training_seeds: str = "shipped"
    """Learned methods without a model file of the user's: ``shipped`` runs the one model
    navbench ships, ``all`` every training seed of its recipe
    (:func:`navbench.model_cards.recipe_models`), one row per seed and scenario: a recipe is
    judged over its seeds."""
    personal_space_m: float = PERSONAL_SPACE_M
    """The social metrics' personal-space radius round each pedestrian, in metres."""

    def __post_init__(self) -> None:
        check_labels(self.algorithms, self.labels)
        if self.options.action != self.config.action:
            # The robot picks a learned method's shipped model.
            options = dataclasses.replace(self.options, action=self.config.action)
            object.__setattr__(self, "options", options)
        # The grid planners' cell and the sampling planners' budgets, where left to the map.
        object.__setattr__(self, "options", fit_to_suite(self.options, self.suite))
        multiplier = self.cap_multiplier
        if isinstance(multiplier, bool) or not isinstance(multiplier, int | float):
            raise InputError(f"cap_multiplier must be a number of at least 1, got {multiplier!r}")
        if not math.isfinite(multiplier) or multiplier < 1 or multiplier > MAX_CAP_MULTIPLIER:
            raise InputError(
                f"cap_multiplier must be from 1 to {MAX_CAP_MULTIPLIER}, got {multiplier!r}"
            )
        per = self.cap_per_optimum
        if per is not None and (
            isinstance(per, bool)
            or not isinstance(per, int | float)
            or not math.isfinite(per)
            or per <= 0
        ):
            raise InputError(f"cap_per_optimum must be a number above 0, got {per!r}")
        if self.training_seeds not in TRAINING_SEEDS:
            raise InputError(
                f"training_seeds must be one of {', '.join(TRAINING_SEEDS)}, got "
                f"{self.training_seeds!r}"
            )
        check_positive("personal_space", self.personal_space_m)
        check_count("planner_seeds", self.planner_seeds)
        if self.planner_seeds > MAX_PLANNER_SEEDS:
            raise InputError(
                f"planner_seeds must be at most {MAX_PLANNER_SEEDS}, got {self.planner_seeds}"
            )
        # A method that can tell a setting will fail on this arena says so before any work.
        width, height = self.suite[0].arena
        check_moving_obstacles_fit(self.suite, self.config)
        check_pedestrians_fit(self.suite, self.config)
        for algorithm in self.algorithms:
            for options in self.variants(algorithm):
                method = make_method(algorithm, options)
                # Its own refusals, asked of the method built here (a learned one's too).
                conflict = refusal_of(algorithm, method, self.config)
                if conflict is not None:
                    raise InputError(conflict)
                check = getattr(method, "check_arena", None)
                if check is not None:
                    check(width, height)
                # A learned policy refuses an action mode or spaces it was not trained for.
                fits = getattr(method, "check_environment", None)
                if fits is not None:
                    fits(self.config)

    def variants(self, algorithm: str) -> tuple[MethodOptions, ...]:
        """The options ``algorithm`` runs with: one, or for a learned recipe run over its
        training seeds one per seed's model."""
        if self.training_seeds != "all" or not is_learned(algorithm) or self.options.model:
            return (self.options,)
        try:
            models = recipe_models(algorithm, self.config.action)
        except FileNotFoundError as exc:
            raise InputError(str(exc)) from None
        return tuple(dataclasses.replace(self.options, model=str(path)) for _, path in models)

    def entries(self) -> tuple[tuple[str, MethodOptions, int], ...]:
        """What one scenario runs, in row order: ``(algorithm, options, repeats)`` for every
        algorithm and each of its :meth:`variants`."""
        return tuple(
            (algorithm, options, self.repeats(algorithm))
            for algorithm in self.algorithms
            for options in self.variants(algorithm)
        )

    @property
    def cap_multiple(self) -> float | None:
        """The step cap's multiple of the optimum that applies (``None``: ``max_steps``)."""
        if self.cap_per_optimum is not None:
            return float(self.cap_per_optimum)
        source = self.suite.extras.get("source") if isinstance(self.suite.extras, dict) else None
        grid_born = isinstance(source, dict) and isinstance(source.get("cell_px"), int | float)
        return REAL_MAP_CAP_PER_OPTIMUM if grid_born else None

    def repeats(self, algorithm: str) -> int:
        """How many seeds ``algorithm`` runs per scenario."""
        return self.planner_seeds if is_stochastic(algorithm) else 1

    @property
    def steps_optimum(self) -> bool:
        """Whether the rows get ``optimal_steps``: asked for (or ``lattice`` runs), and the
        motion exact, so that the fewest steps of the static map bound every method's."""
        return (self.optimal_steps or "lattice" in self.algorithms) and exact_motion(self.config)

    @property
    def difficulty(self) -> str:
        return str(self.suite.extras.get("difficulty", "custom"))

    def label(self, algorithm: str) -> str:
        """The name ``algorithm``'s rows carry."""
        if self.labels is None:
            return algorithm
        return self.labels[self.algorithms.index(algorithm)]

    def episode_seed(self, index: int) -> int:
        scenario = self.suite[index]
        return scenario.seed if scenario.seed is not None else self.seed + index

    def config_hash(self, algorithm: str, options: MethodOptions | None = None) -> str:
        """Hash of what shapes one algorithm's rows: its settings (``options``, default the
        run's), budget and the environment."""
        method = make_method(algorithm, options or self.options)
        blob = {
            "algorithm": algorithm,
            "options": method.options(),
            # Of navbench's methods only the sampling planners (with a default budget) read
            # the budget; a plug-in's may, for all navbench knows.
            "budget": self.budget if _reads_budget(algorithm, method) else None,
            "env": condition_identity(self.config, self.extras),
        }
        return content_hash(blob, 16)

    def run_id(self) -> str:
        """Identifies the run: the same command and seed give the same id."""
        blob = {
            "algorithms": [self.config_hash(a, o) for a, o, _ in self.entries()],
            # Labels only when they rename, so that a label equal to the name is no new run.
            **({"labels": list(self.labels)} if self.labels not in (None, self.algorithms) else {}),
            "suite": suite_hash(self.suite),
            # Rows are keyed by the suite's name too: the same maps under another name are
            # another run, whose rows and summary stand beside the first's.
            "suite_name": self.suite.name,
            "seed": self.seed,
            # The content hash leaves seeds out; the planners' seeds shape the rows too.
            "seeds": [self.episode_seed(i) for i in range(len(self.suite))],
            # Only when asked: results folders written without them keep their ids.
            **({"optimal_steps": True} if self.steps_optimum else {}),
            "cap_multiplier": self.cap_multiplier,
            **({"planner_seeds": self.planner_seeds} if self.planner_seeds > 1 else {}),
            # Only where it applies: a generated map's run keeps its id.
            **({"cap_per_optimum": self.cap_multiple} if self.cap_multiple is not None else {}),
        }
        return content_hash(blob, 12)

    def resolved(self) -> dict[str, Any]:
        """The resolved configuration, written next to the results."""
        return {
            "run_id": self.run_id(),
            "algorithms": {a: make_method(a, self.options).options() for a in self.algorithms},
            "labels": {a: self.label(a) for a in self.algorithms},
            "config_hashes": {a: self.config_hash(a) for a in self.algorithms},
            "suite": self.suite.name,
            "suite_hash": suite_hash(self.suite),
            "scenarios": len(self.suite),
            "difficulty": self.difficulty,
            "seed": self.seed,
            "budget": self.budget,
            "planner_seeds": self.planner_seeds,
            "cap_multiplier": self.cap_multiplier,
            "cap_per_optimum": self.cap_multiple,
            **({"training_seeds": self._recipes()} if self.training_seeds == "all" else {}),
            "variation": self.variation,
            "env": condition_record(self.config, self.extras),
            "knowledge": {a: knowledge_of(a, self.config, self.options) for a in self.algorithms},
            "navbench_version": __version__,
        }

    @property
    def extras(self) -> dict[str, Any]:
        """What the run sets beside the environment, by the names records give them."""
        return {
            "map_knowledge": self.options.map_knowledge,
            "personal_space": self.personal_space_m,
        }

    def _recipes(self) -> dict[str, list[dict[str, Any]]]:
        """Each learned recipe's seeds as ``resolved`` records them: seed, model, hash."""
        out = {}
        for algorithm in self.algorithms:
            if not is_learned(algorithm):
                continue
            out[algorithm] = [
                {
                    "training_seed": training_seed_of(algorithm, options),
                    **make_method(algorithm, options).options(),
                    "config_hash": self.config_hash(algorithm, options),
                }
                for options in self.variants(algorithm)
            ]
        return out


#: What :attr:`Evaluation.training_seeds` takes.
TRAINING_SEEDS = ("shipped", "all")
#: The most seeds a sampling planner runs per scenario.
MAX_PLANNER_SEEDS = 100
#: The longest extension of the step cap.
MAX_CAP_MULTIPLIER = 10


def training_seed_of(algorithm: str, options: MethodOptions) -> int | None:
    """The training seed of a learned method's model, from its card (``None`` for any other
    method, or a model without a card that names one)."""
    if not is_learned(algorithm):
        return None
    return training_seed(model_card(algorithm, options.model, options.action))


def planner_seed(seed: int, repeat: int) -> int:
    """The seed of a sampling planner's ``repeat``-th run on a scenario of episode seed
    ``seed``: the first is the episode seed itself, so one run is what it always was."""
    return (seed + 7919 * repeat) % (2**31 - 1)


def _reads_budget(algorithm: str, method: Any) -> bool:
    return get_method(algorithm).source != "navbench" or hasattr(method, "default_budget")


def suite_hash(suite: Suite) -> str:
    return content_hash([s.content_hash for s in suite.scenarios], 16)


@dataclass(frozen=True)
class _Task:
    index: int
    scenario: Scenario
    seed: int
    entries: tuple[tuple[str, MethodOptions, int], ...]
    """``(algorithm, options, planner seeds)`` in row order (:meth:`Evaluation.entries`)."""
    budget: int | None
    config: EnvConfig
    steps_optimum: bool
    cap_multiplier: float = 1.0
    cap_multiple: float | None = None
    """The step cap's multiple of the optimum (``None``: ``config.max_steps``)."""
    personal_space_m: float = PERSONAL_SPACE_M
    stagger: int = 1
    """The processes the run's tasks are spread over (1 on Ray, which places tasks itself):
    each of the first of them starts at another method
    (:func:`~navbench.evaluation.warming.entry_order`)."""


def _run_task(
    task: _Task,
) -> tuple[int, float | None, float | None, int | None, list[EpisodeResult]]:
    """Solve one scenario exactly (its shortest path, and its fewest steps if asked), then run
    every method on it."""
    optimum = shortest_path(task.scenario)
    capped = dataclasses.replace(task, config=capped_config(task, optimum.length))
    starts = list(itertools.accumulate((count for *_, count in task.entries), initial=0))
    results: list[Any] = [None] * starts[-1]
    for e in entry_order(task.index, len(task.entries), task.stagger):
        algorithm, options, count = task.entries[e]
        for repeat in range(count):
            result = _run_one(capped, algorithm, options, repeat, optimum.feasible)
            results[starts[e] + repeat] = result
    if not optimum.feasible:
        return task.index, None, None, None, results
    steps = None
    if task.steps_optimum:
        fewest = fewest_steps(task.scenario, task.config)
        steps = fewest.actions.shape[0] if fewest.found else None
    return task.index, optimum.length, optimum.lower_bound, steps, results


def capped_config(task: _Task, optimal: float | None) -> EnvConfig:
    """The task's environment with the scenario's step cap."""
    cap = step_cap(task.config, task.cap_multiple, optimal)
    return (
        task.config
        if cap == task.config.max_steps
        else dataclasses.replace(task.config, max_steps=cap)
    )


def _run_one(
    task: _Task, algorithm: str, options: MethodOptions, repeat: int, feasible: bool
) -> EpisodeResult:
    if not feasible:
        return EpisodeResult(
            "infeasible", message="no collision-free path into the goal disc exists"
        )
    try:
        method = make_method(algorithm, options)
    except Exception as exc:  # a method that cannot be built is an error row
        return EpisodeResult("error", message=f"{type(exc).__name__}: {exc}")
    seed = planner_seed(task.seed, repeat)
    warm_up(algorithm, method, options, task, seed)
    return run_episode(
        method,
        task.scenario,
        seed,
        task.config,
        task.budget,
        cap_multiplier=task.cap_multiplier,
        personal_space_m=task.personal_space_m,
    )


def evaluate(
    run: Evaluation,
    workers: int = 1,
    on_scenario: Callable[[int], None] | None = None,
    journal: Path | None = None,
    backend: str = "local",
    address: str | None = None,
    pool: WorkerPool | None = None,
) -> list[dict[str, Any]]:
    """Episode rows of every (algorithm, scenario), in that order.

    Args:
        run: What to evaluate.
        workers: Processes to use; 1 runs in this process. Rows are identical either way.
        on_scenario: Called with the number of scenarios finished so far (for progress bars).
        journal: A file that receives each scenario's results the moment they are finished
            (one fsync'd line each). If it exists, the scenarios it holds are not run again:
            an interrupted run resumes, and ends with exactly the rows of an uninterrupted one.
        backend: ``local`` (a process pool of ``workers``) or ``ray`` (tasks on a Ray cluster:
            the one at ``address``, or a local one started for the run).
        pool: Worker processes to run on instead of a pool started for this run (the local
            backend; ``workers`` is then the pool's).
    """
    check_count("workers", workers)
    if backend not in ("local", "ray"):
        raise InputError(f"backend must be 'local' or 'ray', got {backend!r}")
    entries = run.entries()
    tasks = [
        _Task(
            i,
            s,
            run.episode_seed(i),
            entries,
            run.budget,
            run.config,
            run.steps_optimum,
            run.cap_multiplier,
            run.cap_multiple,
            run.personal_space_m,
            stagger=1 if backend == "ray" else (pool.workers if pool is not None else workers),
        )
        for i, s in enumerate(run.suite.scenarios)
    ]
    run_id = run.run_id()
    finished = read_journal(journal, run_id, len(tasks), sum(count for *_, count in entries))
    pending = [t for t in tasks if t.index not in finished]
    if on_scenario is not None and finished:
        on_scenario(len(finished))
    with JournalWriter(journal, run_id) as writer:
        results_stream = (
            on_ray(_run_task, pending, address)
            if backend == "ray"
            else _execute(pending, workers, pool)
        )
        for index, optimal, lower, steps, results in results_stream:
            finished[index] = (optimal, lower, steps, results)
            writer.append(index, optimal, lower, steps, results)
            interrupt.check()
            if on_scenario is not None:
                on_scenario(len(finished))
    rows = []
    first = 0  # where an entry's results start in a task's list
    for algorithm, options, count in entries:
        declared = Declared(
            run.config_hash(algorithm, options),
            knowledge_of(algorithm, run.config, options),
            settings_of(make_method(algorithm, options), run.budget),
            training_seed_of(algorithm, options),
        )
        for task in tasks:
            optimal, lower, steps, results = finished[task.index]
            optimum = (optimal, lower, steps)
            for repeat in range(count):
                seed = planner_seed(task.seed, repeat)
                result = results[first + repeat]
                rows.append(
                    episode_row(run, run_id, declared, algorithm, (task, seed), optimum, result)
                )
        first += count
    return rows


def _execute(
    tasks: Sequence[_Task], workers: int, pool: WorkerPool | None
) -> Iterator[tuple[Any, ...]]:
    """Results of ``tasks`` as they finish (any order: rows are assembled by index), on
    ``pool`` or on a pool of ``workers`` started for them."""
    with shared_or_own(pool, workers) as running:
        warm_apart(running, tasks)
        yield from running.map_unordered(_run_task, tasks)
