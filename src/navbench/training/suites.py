"""What a training run trains and evaluates on: the curriculum's stages, each stage's training
profile (with the randomisation bands) and its fixed held-out evaluation suite."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from navbench.env.config import EnvConfig
from navbench.env.navigation import new_scenario
from navbench.errors import InputError
from navbench.scenarios import (
    Profile,
    Scenario,
    Suite,
    generate_suite,
    get_profile,
    load_suite,
    with_task,
)
from navbench.scenarios.seeds import DEVELOPMENT_SEED_MIN
from navbench.training.config import Domain, TrainConfig

#: Seeds of the held-out evaluation suites: the first of the development family
#: (:mod:`navbench.scenarios.seeds`), disjoint from test suites and training maps.
EVAL_SEED = DEVELOPMENT_SEED_MIN
#: Tells the stream of a run's map pools from the other streams of its seed.
POOL_STREAM = 0x9E3779B9


def stages(config: TrainConfig) -> list[str]:
    """Difficulties trained in order: the curriculum's warmup -> medium -> target, or just the
    target."""
    if not config.curriculum:
        return [config.difficulty]
    order = ["warmup", "medium", "hard"]
    if config.difficulty in order:
        return order[: order.index(config.difficulty) + 1]
    return [*order, config.difficulty]


def stage_profile(
    config: TrainConfig, difficulty: str, domain: Domain | None = None
) -> Profile | None:
    """The training profile of one stage (in one domain: its task), with the randomisation
    bands if asked; ``None`` for a domain of a suite's worlds, which no profile makes."""
    if domain is not None and domain.suite:
        return None
    profile = _task(get_profile(_difficulty(difficulty, domain)), config, domain)
    if config.randomise:
        profile = dataclasses.replace(
            profile,
            start_band=config.start_band,
            goal_band=config.goal_band,
            heading_band=config.heading_band,
        )
    return profile


def map_pool(
    config: TrainConfig, difficulty: str, k: int, domain: Domain | None, env: EnvConfig
) -> tuple[Scenario, ...] | None:
    """The ``map_pool`` training maps of domain ``k`` on the stage ``difficulty``, made ahead of
    time (``None`` when the pool is off). Each map is drawn as a reset draws one
    (:func:`navbench.env.navigation.new_scenario`), from a stream of the run's seed, the domain
    and the stage, so a pool is a sample of the maps training would have met. A domain of a
    suite (BARN's training worlds) has the suite's scenarios as its pool, whatever
    ``map_pool`` says."""
    if domain is not None and domain.suite:
        return suite_maps(domain)
    if config.map_pool == 0:
        return None
    profile = stage_profile(config, difficulty, domain)
    rng = np.random.default_rng([config.seed, k, stages(config).index(difficulty), POOL_STREAM])
    return tuple(new_scenario(profile, env, rng) for _ in range(config.map_pool))


def eval_suite(config: TrainConfig, difficulty: str, domain: Domain | None = None) -> Suite:
    """The fixed held-out suite of one stage (of one domain: its task; no bands), from the
    development seeds; a domain's ``eval_suite`` file, if it names one (its first
    ``eval_episodes`` scenarios)."""
    if domain is not None and domain.eval_suite:
        where = f"domains[{domain.name}].eval_suite"
        held_out = suite_file(domain.eval_suite, where)
        return Suite(held_out.name, held_out.scenarios[: config.eval_episodes], held_out.extras)
    profile = get_profile(_difficulty(difficulty, domain))
    return generate_suite(_task(profile, config, domain), config.eval_episodes, EVAL_SEED)


def _difficulty(stage: str, domain: Domain | None) -> str:
    """The profile of a domain's maps: its own, else the stage's."""
    return domain.difficulty if domain is not None and domain.difficulty else stage


def _task(profile: Profile, config: TrainConfig, domain: Domain | None) -> Profile:
    """The profile with the domain's task (without domains, the profile's own)."""
    if domain is None or not config.domains:
        return profile
    return with_task(profile, domain.task)


def suite_maps(domain: Domain) -> tuple[Scenario, ...] | None:
    """The training worlds of a domain of a suite (``None`` for a domain of generated maps)."""
    if not domain.suite:
        return None
    return suite_file(domain.suite, f"domains[{domain.name}].suite").scenarios


def suite_file(path: str, where: str) -> Suite:
    """The suite in the file ``path`` (relative to the working directory), read once.

    Raises:
        InputError: naming ``where`` and the path, for a missing or unreadable file.
    """
    if not Path(path).is_file():
        raise InputError(
            f"{where}: {path} is not a file (suite paths are relative to the working "
            f"directory, {Path.cwd()})"
        )
    try:
        return _read_suite(Path(path).resolve())
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


@functools.lru_cache(maxsize=8)
def _read_suite(path: Path) -> Suite:
    # Keyed by the resolved file: a relative path names another file from another folder.
    return load_suite(path)
