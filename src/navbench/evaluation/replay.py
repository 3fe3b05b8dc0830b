"""Re-running episodes to draw them: the scenarios behind result rows, and methods on them."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.episode import EpisodeResult, run_episode
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import Scenario, generate_scenario


def scenario_of_row(row: Mapping[str, Any], suite: Sequence[Scenario] | None = None) -> Scenario:
    """The scenario a result row was made on: from ``suite`` by id, or regenerated from the
    row's difficulty and seed; either way its content hash must match the row's."""
    scenario = None
    if suite is not None:
        scenario = next((s for s in suite if s.id == row["scenario_id"]), None)
    elif row.get("seed") is not None:
        scenario = generate_scenario(str(row["difficulty"]), int(row["seed"]))
    if scenario is None:
        raise InputError(f"scenario {row['scenario_id']} is not in the suite; pass --scenarios")
    if row.get("scenario_hash") and scenario.content_hash != row["scenario_hash"]:
        raise InputError(
            f"scenario {row['scenario_id']} does not match the row's hash "
            f"{row['scenario_hash']}; pass the suite file it was run on"
        )
    return scenario


def replay(
    scenario: Scenario,
    algorithms: Sequence[str],
    options: MethodOptions | None = None,
    config: EnvConfig | None = None,
    seed: int | None = None,
) -> dict[str, EpisodeResult]:
    """Run each of ``algorithms`` on ``scenario`` (deterministically) for drawing."""
    config = config or EnvConfig()
    # The robot picks a learned method's model, as the run's evaluation did.
    options = dataclasses.replace(options or MethodOptions(), action=config.action)
    seed = scenario.seed if seed is None and scenario.seed is not None else (seed or 0)
    return {a: run_episode(make_method(a, options), scenario, seed, config) for a in algorithms}


def replay_numbered(
    item: tuple[int, Scenario, tuple[str, ...], MethodOptions, EnvConfig],
) -> tuple[int, dict[str, EpisodeResult]]:
    """:func:`replay` of one numbered item, for a worker pool that returns them in any order."""
    number, scenario, algorithms, options, config = item
    return number, replay(scenario, algorithms, options, config)
