"""The benchmark: a grid of evaluations from a file (or the embedded defaults), one results folder.

With no file, ``navbench benchmark`` runs the thesis comparison: the hard profile, 100 scenarios
from seed 123, the shipped PPO model against A*, the exact optimum, RRT* and RRT-Connect. A
benchmark file (TOML or YAML) describes larger grids, algorithms x profiles x seeds x suite files
x environment variations::

    algorithms = ["ppo", "astar", "optimal", "rrtstar", "rrtconnect"]
    difficulties = ["medium", "hard"]
    seeds = [123, 1000]
    episodes = 100
    suites = ["my_suite.json"]          # run as well as the generated ones
    [[variations]]                      # each one an EnvConfig override; [] = the defaults
    name = "long-range"
    env = { ray_range = 360.0 }
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import json
import os
import platform
import subprocess
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from navbench import __version__
from navbench.config import InputError, check_count, from_mapping
from navbench.env.config import EnvConfig
from navbench.evaluation.runner import Evaluation
from navbench.registry import MethodOptions, parse_algorithms
from navbench.scenarios import generate_suite, load_suite
from navbench.scenarios.generator import MAX_SCENARIOS

DEFAULT_ALGORITHMS = ("ppo", "astar", "optimal", "rrtstar", "rrtconnect")


@dataclass(frozen=True)
class Variation:
    """One environment variation of the grid."""

    name: str = "default"
    env: dict[str, Any] = field(default_factory=dict)
    """Fields of EnvConfig to override."""


@dataclass(frozen=True)
class Sweep:
    """One environment field over levels: every variation is run at every level."""

    field: str
    """A field of EnvConfig, dotted for nested ones (``reward.goal``)."""
    levels: tuple[float, ...]
    """The values, in the order the robustness curve draws them."""

    def __post_init__(self) -> None:
        if not self.levels:
            raise InputError(f"sweep.levels of {self.field!r} must hold at least one level")


@dataclass(frozen=True)
class BenchmarkSpec:
    """A benchmark grid. Every field has the thesis comparison as its default."""

    algorithms: tuple[str, ...] = DEFAULT_ALGORITHMS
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
    sweep: Sweep | None = None
    """Optionally, one environment field swept over levels (see :class:`Sweep`)."""

    def __post_init__(self) -> None:
        parse_algorithms(",".join(self.algorithms))
        if not self.algorithms:
            raise InputError("algorithms must name at least one method")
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
        if self.workers < 1:
            raise InputError(f"workers must be at least 1, got {self.workers}")
        if not self.variations:
            raise InputError("variations must hold at least one entry ([] means none at all)")
        names = [v.name for v in self.variations]
        if len(set(names)) != len(names):
            raise InputError(f"variation names must be unique, got {names}")


def load_spec(path: Path | None) -> tuple[BenchmarkSpec, Path]:
    """The spec in ``path`` (TOML or YAML), or the defaults; and the folder suites are
    relative to."""
    if path is None:
        return BenchmarkSpec(), Path.cwd()
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read the benchmark file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: a benchmark file is UTF-8 text: {exc}") from None
    try:
        if path.suffix in (".yaml", ".yml"):
            import yaml

            data = yaml.safe_load(text)
        else:
            import tomllib

            data = tomllib.loads(text)
    except Exception as exc:  # either parser's error: the file is not valid
        raise InputError(f"{path}: not a valid benchmark file: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: a benchmark file holds a mapping of settings")
    return from_mapping(BenchmarkSpec, data, path.name), path.parent


def evaluations(
    spec: BenchmarkSpec, base: Path, trust_model: bool = False
) -> list[tuple[str, Evaluation]]:
    """The grid as ``(label, Evaluation)`` pairs, in a fixed order. ``trust_model`` is the
    user's, never the file's: a shared benchmark file cannot make navbench unpickle a model."""
    options = MethodOptions(model=spec.model, trust_model=trust_model)
    out = []
    for variation in swept_variations(spec):
        config = from_mapping(EnvConfig, variation.env, f"variations[{variation.name}].env")
        suites = [
            generate_suite(d, spec.episodes, s, config.arena)
            for d in spec.difficulties
            for s in spec.seeds
        ]
        suites += [load_suite(base / p) for p in spec.suites]
        for suite in suites:
            run = Evaluation(
                spec.algorithms,
                suite,
                seed=spec.seeds[0],
                budget=spec.budget,
                options=options,
                config=config,
                variation=variation.name,
            )
            out.append((f"{suite.name} / {variation.name}", run))
    return out


def swept_variations(spec: BenchmarkSpec) -> list[Variation]:
    """The variations, each at every level of the sweep when there is one."""
    if spec.sweep is None:
        return list(spec.variations)
    *sections, name = spec.sweep.field.split(".")
    out = []
    for variation in spec.variations:
        for level in spec.sweep.levels:
            env = json.loads(json.dumps(variation.env))
            target = env
            for section in sections:
                target = target.setdefault(section, {})
            target[name] = level
            label = f"{spec.sweep.field}={level:g}"
            if variation.name != "default":
                label = f"{variation.name}/{label}"
            out.append(Variation(label, env))
    return out


def manifest(spec: BenchmarkSpec, runs: list[tuple[str, Evaluation]]) -> dict[str, Any]:
    """Provenance of a results folder: versions, commit, configuration, host, CPU, threads."""
    packages = {}
    for name in (
        "navbench",
        "numpy",
        "numba",
        "gymnasium",
        "stable-baselines3",
        "torch",
        "shapely",
        "ompl",
        "scipy",
        "pandas",
        "matplotlib",
        "pygame",
        "ray",
    ):
        try:
            packages[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            packages[name] = None
    return {
        "navbench_version": __version__,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": _git_commit(),
        "packages": packages,
        "python": platform.python_version(),
        "host": platform.node(),
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "threads": {
            k: os.environ.get(k)
            for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
        },
        "spec": _plain(dataclasses.asdict(spec)),
        "runs": {label: run.resolved() for label, run in runs},
        "spec_hash": hashlib.sha256(
            json.dumps(_plain(dataclasses.asdict(spec)), sort_keys=True).encode()
        ).hexdigest()[:16],
    }


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _git_commit() -> str | None:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"
