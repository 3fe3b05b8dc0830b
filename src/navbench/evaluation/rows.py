"""An episode row from what one method did on one scenario: the result, the scenario's optima,
what the run declares of the method, and the measures derived from them (BARN's score, the
time ratio, the unicycle's lengths in metres)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from navbench import __version__
from navbench.converters.barn import barn_family
from navbench.evaluation.caps import step_cap
from navbench.evaluation.episode import EpisodeResult
from navbench.evaluation.measures import barn_score, in_metres, time_ratio
from navbench.planners.lattice import exact_motion, steps_lower_bound
from navbench.scenarios.seeds import seed_family
from navbench.schema import SOCIAL_COLUMNS, EpisodeRow


@dataclass(frozen=True)
class Declared:
    """What an entry's rows say of it beside its results."""

    config_hash: str
    knowledge: str
    settings: str
    """The settings the map chose (the grid, the budget, the step)."""
    training_seed: int | None


def episode_row(
    run: Any,
    run_id: str,
    declared: Declared,
    algorithm: str,
    episode: tuple[Any, int],
    optimum: tuple[float | None, float | None, int | None],
    result: EpisodeResult,
) -> dict[str, Any]:
    """The row of ``result``: the run (an :class:`~navbench.evaluation.runner.Evaluation`),
    its id, the entry's declaration, the algorithm, the task and planner seed it ran, and the
    scenario's shortest length, its lower bound and the fewest steps found."""
    optimal, lower, fewest = optimum  # shortest length, its lower bound, fewest steps
    task, seed = episode

    def ratio(length: float | None) -> float | None:
        if length is None or optimal is None or optimal <= 0 or not math.isfinite(length):
            return None
        return length / optimal

    config = run.config
    row = EpisodeRow(
        run_id=run_id,
        suite=run.suite.name,
        scenario_id=task.scenario.id,
        scenario_hash=task.scenario.content_hash,
        seed=seed,
        algorithm=run.label(algorithm),
        difficulty=run.difficulty,
        success=result.success,
        outcome=result.outcome,
        path_length=result.path_length,
        planned_length=result.planned_length,
        optimal_length=optimal,
        optimality_ratio=ratio(result.path_length) if result.success else None,
        steps=result.steps,
        reward=result.reward,
        nodes_expanded=result.nodes_expanded,
        planning_time_s=result.planning_time_s,
        decision_time_s=result.decision_time_s,
        min_clearance=result.min_clearance,
        total_turning=result.total_turning,
        config_hash=declared.config_hash,
        navbench_version=__version__,
        collision_checks=result.collision_checks,
        planned_ratio=ratio(result.planned_length),
        optimal_lower_bound=lower,
        message=result.message,
        variation=run.variation,
        replans=result.replans,
        knowledge=declared.knowledge,
        method=algorithm,
        optimal_steps=fewest,
        steps_ratio=result.steps / fewest if result.success and fewest else None,
        optimal_steps_lower_bound=(
            steps_lower_bound(task.scenario, run.config, lower)
            if optimal is not None and exact_motion(run.config)
            else None
        ),
        seed_family=barn_family(task.scenario) or seed_family(task.seed),
        final_distance=result.final_distance,
        extended_success=result.extended_success,
        extended_steps=result.extended_steps,
        mean_clearance=result.mean_clearance,
        angle_over_length=result.angle_over_length,
        max_turn=result.max_turn,
        barn_score=barn_score(result, task.scenario, config),
        min_mover_distance=result.min_mover_distance,
        near_miss_steps=result.near_miss_steps,
        time_s=result.steps * config.dt if result.steps is not None else None,
        time_ratio=time_ratio(result, optimal, config),
        length_unit=config.kind.length_unit,
        action=config.action,
        settings=declared.settings,
        training_seed=declared.training_seed,
        step_cap=step_cap(config, run.cap_multiple, optimal),
        **{name: getattr(result, name) for name in SOCIAL_COLUMNS},
    ).to_dict()
    return in_metres(row, config.metres_per_px) if config.kind.length_unit == "m" else row
