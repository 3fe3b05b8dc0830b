"""The benchmark: a grid of evaluations from a file (or the embedded defaults), one results folder.

With no file, ``navbench benchmark`` runs the main job, the shipped file
:data:`MAIN_JOB_FILE` (``main.toml`` beside this module): the thesis comparison, then the
conditions where a planner's assumptions break (random tasks with the map known and unknown,
noisy sensing and motion, moving obstacles, pedestrians, both robots), each for the learned
policy and the classical methods that fit it. A file may start from it (``extends = "main"``:
:func:`merged`). A benchmark file (TOML or YAML) describes larger grids, algorithms x
profiles x seeds x suite files x environment variations, and optionally sweeps and
conditions::

    algorithms = ["ppo", "astar", "optimal", "rrtstar", "rrtconnect"]
    difficulties = ["medium", "hard"]
    seeds = [123, 1000]
    episodes = 100
    suites = ["my_suite.json"]          # run as well as the generated ones
    [[variations]]                      # each one an EnvConfig override; [] = the defaults
    name = "long-range"
    env = { ray_range = 360.0 }
    [[sweeps]]                          # one field over levels, each level a variation
    field = "obstacle_speed"
    levels = [1.0, 2.0, 4.0]
    env = { moving_obstacles = 4 }      # what the sweep's levels are set on
    [[conditions]]                      # a condition of its own: profile, env and methods
    name = "moving"
    difficulty = "hard-random"
    env = { moving_obstacles = 4 }
    algorithms = ["ppo", "dwa"]
    # suites = ["street.json"]          # or suite files (real maps) instead of the profile
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

from navbench.env.config import EnvConfig
from navbench.env.records import condition_settings
from navbench.errors import InputError
from navbench.evaluation.labels import check_labels
from navbench.evaluation.runner import MAX_PLANNER_SEEDS, TRAINING_SEEDS, Evaluation
from navbench.hashing import content_hash, plain
from navbench.io import read_mapping
from navbench.overrides import set_dotted
from navbench.provenance import machine
from navbench.registry import MethodOptions, knowledge_conflict, parse_algorithms
from navbench.scenarios import Suite, generate_suite, load_suite
from navbench.scenarios.generator import MAX_SCENARIOS
from navbench.schema import PROTOCOL_VERSION
from navbench.validation import check_count, from_mapping

DEFAULT_ALGORITHMS = ("ppo", "astar", "optimal", "rrtstar", "rrtconnect")


@dataclass(frozen=True)
class Variation:
    """One environment variation of the grid."""

    name: str = "default"
    env: dict[str, Any] = field(default_factory=dict)
    """Fields of EnvConfig to override."""


@dataclass(frozen=True)
class MethodEntry:
    """A method of a benchmark file given as a table: its name, and optionally a label and a
    model of its own (``{name = "ppo", label = "ppo-random", model = "ppo_random.pt"}``)."""

    name: str
    label: str | None = None
    """The name its rows carry (default: ``name``)."""
    model: str | None = None
    """Learned methods: a model file of its own (relative to the benchmark file)."""


Method = str | MethodEntry


def _entry(method: Method) -> MethodEntry:
    return method if isinstance(method, MethodEntry) else MethodEntry(method)


def _runs_under(method: Method, config: EnvConfig, options: MethodOptions) -> bool:
    """Whether ``method`` runs under ``config``: none of its refusals applies."""
    return knowledge_conflict(_entry(method).name, config, options) is None


def check_methods(methods: tuple[Method, ...], where: str) -> None:
    """Refuse no methods, unknown ones, and two that would carry the same label."""
    if not methods:
        raise InputError(f"{where} must name at least one method")
    entries = [_entry(m) for m in methods]
    parse_algorithms(",".join(dict.fromkeys(e.name for e in entries)))
    labels = [e.label or e.name for e in entries]
    check_labels(tuple(e.name for e in entries), tuple(labels))


@dataclass(frozen=True)
class Sweep:
    """One environment field over levels: every variation is run at every level."""

    field: str
    """A field of EnvConfig, dotted for nested ones (``reward.goal``)."""
    levels: tuple[int | float | str, ...]
    """The values, in the order the robustness curve draws them (numbers, or the words of a
    field such as ``map_knowledge``)."""
    env: dict[str, Any] = field(default_factory=dict)
    """Fields of EnvConfig every level is set on (``moving_obstacles`` for a speed sweep)."""
    difficulties: tuple[str, ...] = ()
    """The profiles this sweep runs on (default: the file's ``difficulties``): CrowdNav's
    circle crossing in open space, and pedestrians among rectangles, in one file."""
    name: str = ""
    """Names the sweep's variations (``circle/pedestrians=5``), so that two sweeps of one
    field can stand in one file; the robustness curve draws each as its own line."""

    def __post_init__(self) -> None:
        if not self.levels:
            raise InputError(f"sweep.levels of {self.field!r} must hold at least one level")

    def label(self, level: int | float | str) -> str:
        """The variation name of one level: ``field=level``."""
        shown = f"{level:g}" if isinstance(level, int | float) else str(level)
        return f"{self.name}/{self.field}={shown}" if self.name else f"{self.field}={shown}"


@dataclass(frozen=True)
class Condition:
    """A condition of its own: a profile, an environment and the methods that fit it."""

    name: str
    """The rows' ``variation``."""
    algorithms: tuple[Method, ...]
    difficulty: str = "hard-random"
    env: dict[str, Any] = field(default_factory=dict)
    """Fields of EnvConfig to override."""
    episodes: int | None = None
    """Scenarios (default: the spec's ``episodes``)."""
    seed: int | None = None
    """First seed of the suite (default: the spec's first seed)."""
    suites: tuple[str, ...] = ()
    """Suite files to run instead of the generated profile (relative to the benchmark file):
    real maps under one condition."""

    def __post_init__(self) -> None:
        check_methods(self.algorithms, f"conditions[{self.name}].algorithms")
        if self.episodes is not None and not 1 <= self.episodes <= MAX_SCENARIOS:
            raise InputError(
                f"conditions[{self.name}].episodes must be from 1 to {MAX_SCENARIOS:,}, "
                f"got {self.episodes}"
            )


@dataclass(frozen=True)
class BenchmarkSpec:
    """A benchmark grid. Every field has the thesis comparison as its default."""

    algorithms: tuple[Method, ...] = DEFAULT_ALGORITHMS
    """Method names, or tables with a label and a model of their own (:class:`MethodEntry`)."""
    difficulties: tuple[str, ...] = ("hard",)
    seeds: tuple[int, ...] = (123,)
    """First seed of each generated suite."""
    episodes: int = 100
    """Scenarios per generated suite."""
    suites: tuple[str, ...] = ()
    """Suite files to run as well (relative to the benchmark file)."""
    variations: tuple[Variation, ...] = (Variation(),)
    budget: int | None = None
    """Iteration budget of the sampling planners (None: their defaults)."""
    model: str | None = None
    """Model file of the learned methods (None: the shipped model)."""
    workers: int = 2
    sweeps: tuple[Sweep, ...] = ()
    """Environment fields swept over levels (see :class:`Sweep`), each on its own (not crossed
    with the others). A file's single ``[sweep]`` table is the first of them."""
    conditions: tuple[Condition, ...] = ()
    """Conditions run after the grid, each with its own profile, environment and methods."""
    optimal_steps: bool = False
    """Search every scenario's fewest steps for the rows' ``optimal_steps`` (always done in
    the evaluations that run ``lattice``)."""
    planner_seeds: int = 1
    """Seeds of each sampling planner per scenario."""
    cap_multiplier: float = 2.0
    """How far past the step cap an unfinished episode drives on, for ``extended_success``."""
    cap_per_optimum: float | None = None
    """The step cap as a multiple of each scenario's optimum (default: 4 on maps converted from
    grids, ``max_steps`` on generated ones: :attr:`Evaluation.cap_per_optimum`)."""
    training_seeds: str = "shipped"
    """Learned methods without a model of the file's: ``shipped`` (the one model navbench
    ships) or ``all`` (every training seed of its recipe, one row each: a recipe judged over
    its seeds)."""

    def __post_init__(self) -> None:
        check_methods(self.algorithms, "algorithms")
        if self.training_seeds not in TRAINING_SEEDS:
            raise InputError(
                f"training_seeds must be one of {', '.join(TRAINING_SEEDS)}, got "
                f"{self.training_seeds!r}"
            )
        if not 1 <= self.episodes <= MAX_SCENARIOS:
            raise InputError(
                f"episodes must be from 1 to {MAX_SCENARIOS:,} (scenarios per generated suite), "
                f"got {self.episodes}"
            )
        if not self.seeds:
            raise InputError("seeds must hold at least one seed (the first of each suite)")
        for seed in self.seeds:
            check_count("seeds[]", seed, minimum=0)
        if self.budget is not None and self.budget < 1:
            raise InputError(f"budget must be a positive number of iterations, got {self.budget}")
        if not 1 <= self.planner_seeds <= MAX_PLANNER_SEEDS:
            raise InputError(
                f"planner_seeds must be from 1 to {MAX_PLANNER_SEEDS}, got {self.planner_seeds}"
            )
        if self.workers < 1:
            raise InputError(f"workers must be at least 1, got {self.workers}")
        if not self.variations:
            raise InputError("variations must hold at least one entry ([] means none at all)")
        names = [v.name for v in swept_variations(self)] + [c.name for c in self.conditions]
        if len(set(names)) != len(names):
            raise InputError(f"variation and condition names must be unique, got {names}")


def load_spec(path: Path | None) -> tuple[BenchmarkSpec, Path]:
    """The spec in ``path`` (TOML or YAML), or the defaults; and the folder suites are
    relative to."""
    if path is None:
        return main_job(), Path.cwd()
    data = _extended(read_mapping(path, "benchmark file"), path)
    if "sweep" in data:
        # A single [sweep] table is the first of the [[sweeps]].
        sweeps = data.get("sweeps", [])
        if not isinstance(sweeps, list):
            raise InputError(f"{path.name}: sweeps must be a list of tables, got {sweeps!r}")
        data = {**data, "sweeps": [data["sweep"], *sweeps]}
        del data["sweep"]
    return from_mapping(BenchmarkSpec, data, path.name), path.parent


def _extended(data: dict[str, Any], path: Path) -> dict[str, Any]:
    """``data`` over the shipped file it ``extends``, if it names one (see :func:`merged`)."""
    name = data.get("extends")
    if name is None:
        return data
    if name not in SHIPPED_FILES:
        known = ", ".join(repr(n) for n in SHIPPED_FILES)
        raise InputError(
            f"{path.name}: extends names a shipped benchmark file ({known}), got {name!r}"
        )
    own = {key: value for key, value in data.items() if key != "extends"}
    return merged(read_mapping(SHIPPED_FILES[name], "benchmark file"), own, path.name)


def merged(base: dict[str, Any], own: dict[str, Any], where: str) -> dict[str, Any]:
    """A benchmark file's settings over those of the file it extends.

    Its keys replace the base's, but ``conditions``: a condition of a base's name changes the
    keys it gives (``drop = true`` leaves it out), and one of a new name is added after them.
    ``episodes`` in the file is the count of everything it inherits: the base's conditions
    then take it rather than their own (the same conditions, more scenarios).
    """
    out = {**base, **{key: value for key, value in own.items() if key != "conditions"}}
    conditions = [dict(c) for c in base.get("conditions", [])]
    if "episodes" in own:
        for condition in conditions:
            condition.pop("episodes", None)
    entries = own.get("conditions", [])
    if not isinstance(entries, list) or not all(isinstance(c, dict) for c in entries):
        raise InputError(f"{where}: conditions must be a list of tables")
    names = [c.get("name") for c in conditions]
    dropped = set()
    for entry in entries:
        name = entry.get("name")
        if entry.get("drop") is True:
            if name not in names:
                raise InputError(f"{where}: conditions[{name}] drops no condition of its base")
            dropped.add(name)
        elif name in names:
            conditions[names.index(name)].update(entry)
        else:
            conditions.append(entry)
    out["conditions"] = [c for c in conditions if c.get("name") not in dropped]
    return out


def with_first_seed(spec: BenchmarkSpec, seed: int) -> BenchmarkSpec:
    """``spec`` with every generated suite drawn from ``seed`` on: the grid's one seed, and each
    condition's (a condition's own seed is replaced too, so that the whole file moves to the
    new range at once)."""
    check_count("--seed", seed, minimum=0)
    conditions = tuple(dataclasses.replace(c, seed=None) for c in spec.conditions)
    return dataclasses.replace(spec, seeds=(seed,), conditions=conditions)


def method_names(spec: BenchmarkSpec) -> tuple[str, ...]:
    """Every method ``spec`` runs, once each, in the order it names them."""
    named = [*spec.algorithms, *(m for c in spec.conditions for m in c.algorithms)]
    return tuple(dict.fromkeys(_entry(m).name for m in named))


def evaluations(
    spec: BenchmarkSpec, base: Path, trust_model: bool = False, settings: tuple[Any, ...] = ()
) -> list[tuple[str, Evaluation]]:
    """The grid as ``(label, Evaluation)`` pairs, in a fixed order. ``trust_model`` is the
    user's, never the file's: a shared benchmark file cannot make navbench unpickle a model.
    ``settings`` are the methods' own, from ``--option``."""
    base_options = MethodOptions(model=spec.model, trust_model=trust_model, settings=settings)
    out = []
    for variation, difficulties in _with_difficulties(spec):
        where = f"variations[{variation.name}].env"
        options, config, space = _condition(variation.env, where, base_options)
        # A sweep over map knowledge leaves out, at its sensed level, the methods that need the
        # whole map; every other level keeps them.
        methods = [m for m in spec.algorithms if _runs_under(m, config, options)]
        if not methods:
            continue
        suites = [
            generate_suite(d, spec.episodes, s, config.arena)
            for d in difficulties
            for s in spec.seeds
        ]
        suites += [load_suite(base / p) for p in spec.suites]
        for suite in suites:
            setting = (options, config, variation.name, space)
            runs = _runs(methods, suite, spec.seeds[0], spec, base, setting)
            out += [(f"{suite.name} / {variation.name}", run) for run in runs]
    for condition in spec.conditions:
        where = f"conditions[{condition.name}].env"
        options, config, space = _condition(condition.env, where, base_options)
        seed = condition.seed if condition.seed is not None else spec.seeds[0]
        episodes = condition.episodes or spec.episodes
        suites = [load_suite(base / p) for p in condition.suites] or [
            generate_suite(condition.difficulty, episodes, seed, config.arena)
        ]
        for suite in suites:
            setting = (options, config, condition.name, space)
            runs = _runs(condition.algorithms, suite, seed, spec, base, setting)
            out += [(f"{suite.name} / {condition.name}", run) for run in runs]
    return out


def _condition(
    settings: Mapping[str, Any], where: str, options: MethodOptions
) -> tuple[MethodOptions, EnvConfig, float]:
    """What a condition's ``env`` table sets: the methods' options with the map knowledge it
    gives them, the environment, and the social metrics' personal space (metres)."""
    config, extras = condition_settings(settings, where)
    options = dataclasses.replace(options, map_knowledge=extras["map_knowledge"])
    return options, config, extras["personal_space"]


def _runs(
    methods: Sequence[Method],
    suite: Suite,
    seed: int,
    spec: BenchmarkSpec,
    base: Path,
    setting: tuple[MethodOptions, EnvConfig, str, float],
) -> list[Evaluation]:
    """One evaluation of the methods that share the file's model, and one for each method
    with a model of its own; ``setting`` is the options, environment, variation name and
    personal space."""
    options, config, variation, space = setting
    # An evaluation runs each algorithm once, with one model: the same algorithm again (under
    # another label) or another model goes to an evaluation of its own.
    groups: list[tuple[str | None, list[MethodEntry]]] = []
    for entry in (_entry(m) for m in methods):
        fits = [
            group
            for model, group in groups
            if model == entry.model and all(e.name != entry.name for e in group)
        ]
        if fits:
            fits[0].append(entry)
        else:
            groups.append((entry.model, [entry]))
    runs = []
    for model, group in groups:
        own = options if model is None else dataclasses.replace(options, model=str(base / model))
        runs.append(
            Evaluation(
                tuple(e.name for e in group),
                suite,
                seed=seed,
                budget=spec.budget,
                options=own,
                config=config,
                variation=variation,
                labels=tuple(e.label or e.name for e in group),
                optimal_steps=spec.optimal_steps,
                planner_seeds=spec.planner_seeds,
                cap_multiplier=spec.cap_multiplier,
                cap_per_optimum=spec.cap_per_optimum,
                training_seeds=spec.training_seeds,
                personal_space_m=space,
            )
        )
    return runs


def swept_variations(spec: BenchmarkSpec) -> list[Variation]:
    """The variations, each at every level of each sweep when there are sweeps (the sweeps
    one at a time, not crossed)."""
    if not spec.sweeps:
        return list(spec.variations)
    out = []
    for sweep in spec.sweeps:
        for variation in spec.variations:
            for level in sweep.levels:
                env = plain({**variation.env, **sweep.env})  # a copy, nested dicts too
                set_dotted(env, sweep.field.split("."), level, f"sweep of {sweep.field}")
                label = sweep.label(level)
                if variation.name != "default":
                    label = f"{variation.name}/{label}"
                out.append(Variation(label, env))
    return out


def _with_difficulties(spec: BenchmarkSpec) -> list[tuple[Variation, tuple[str, ...]]]:
    """Each variation of :func:`swept_variations` with the profiles it runs on."""
    variations = swept_variations(spec)
    if not spec.sweeps:
        return [(v, spec.difficulties) for v in variations]
    profiles = [
        sweep.difficulties or spec.difficulties
        for sweep in spec.sweeps
        for _ in spec.variations
        for _ in sweep.levels
    ]
    return list(zip(variations, profiles, strict=True))


def manifest(spec: BenchmarkSpec, runs: list[tuple[str, Evaluation]]) -> dict[str, Any]:
    """Provenance of a results folder: versions, commit, configuration, host, CPU, threads."""
    return {
        **machine(),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "protocol_version": PROTOCOL_VERSION,
        "spec": plain(dataclasses.asdict(spec)),
        "runs": {label: run.resolved() for label, run in runs},
        "spec_hash": content_hash(dataclasses.asdict(spec), 16),
    }


#: The main job's file, shipped with the package: what ``navbench benchmark`` runs with no file
#: (the thesis comparison, then the conditions where a planner's assumptions break).
MAIN_JOB_FILE = Path(str(resources.files("navbench.evaluation") / "main.toml"))
#: The shipped benchmark files a file may extend (``extends = "main"``), by name.
SHIPPED_FILES = {"main": MAIN_JOB_FILE}


@functools.cache
def main_job() -> BenchmarkSpec:
    """The main job, read from :data:`MAIN_JOB_FILE`."""
    return load_spec(MAIN_JOB_FILE)[0]
