"""The results schema: one definition of an episode row, and the summary row's columns.

An episode row is one (method, scenario) run; :class:`EpisodeRow` lists its columns in file
order: the design's columns first, navbench's own after them (``docs/results.md`` describes
each).
The runner builds rows with it, the records module writes them, and the reader, the
statistics and the report take their column names from it, so the schema is spelled out once.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

#: The protocol version: bumped whenever the rows of the same command would change (the
#: dynamics, a metric's definition, a default), so that rows of two versions are never pooled
#: or compared as if alike. Every row and every manifest carries it; a results folder refuses
#: rows of another version (:func:`navbench.evaluation.orchestration.check_results_folder`).
#: ``CHANGELOG.md`` says what each version changed.
#:
#: - 1: the rows written before 2026-12-24, which carry no ``protocol_version`` column.
#: - 2: BARN's score on BARN's worlds only, the closest approach to a pedestrian within each
#:   step, the pedestrians' delay on every episode, the personal space's share of time and
#:   entries per second, the rows' training seed, a step cap that scales with the task on maps
#:   converted from grids (``step_cap``).
#: - 3: pedestrians who see the robot are told its last step as its velocity (they had been
#:   told a robot standing still), so every row among them moves.
PROTOCOL_VERSION = 3


@dataclass(frozen=True)
class EpisodeRow:
    """One row of ``episodes.csv``. ``None`` is written as an empty field, never as 0."""

    run_id: str
    suite: str
    scenario_id: str
    scenario_hash: str
    seed: int
    algorithm: str
    difficulty: str
    success: bool
    outcome: str
    path_length: float | None
    planned_length: float | None
    optimal_length: float | None
    optimality_ratio: float | None
    steps: int | None
    reward: float | None
    nodes_expanded: int | None
    planning_time_s: float | None
    decision_time_s: float | None
    min_clearance: float | None
    total_turning: float | None
    config_hash: str
    navbench_version: str
    # navbench's own columns follow the design's.
    collision_checks: int | None
    planned_ratio: float | None
    optimal_lower_bound: float | None
    message: str | None
    variation: str
    replans: int | None
    knowledge: str
    method: str
    optimal_steps: int | None
    steps_ratio: float | None
    optimal_steps_lower_bound: int | None
    seed_family: str
    final_distance: float | None
    extended_success: bool | None
    extended_steps: int | None
    mean_clearance: float | None
    angle_over_length: float | None
    max_turn: float | None
    barn_score: float | None
    min_mover_distance: float | None
    near_miss_steps: int | None
    time_s: float | None
    time_ratio: float | None
    length_unit: str
    action: str
    settings: str = ""
    pedestrian_collisions: int | None = None
    min_pedestrian_distance: float | None = None
    personal_space_steps: int | None = None
    time_to_goal: float | None = None
    pedestrian_delay_s: float | None = None
    training_seed: int | None = None
    personal_space_share: float | None = None
    personal_space_entries_per_s: float | None = None
    protocol_version: int = PROTOCOL_VERSION
    step_cap: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """The row as a mapping of column to value, in column order."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


#: Every value of ``outcome`` (docs/results.md says what each means); ``goal`` alone is success.
OUTCOMES = (
    "goal",
    "collision",
    "timeout",
    "tracking_timeout",
    "no_path",
    "budget",
    "infeasible",
    "error",
)

EPISODE_COLUMNS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(EpisodeRow))

#: Columns that hold numbers (or nothing): a reader refuses any other text in them.
NUMERIC_COLUMNS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(EpisodeRow) if str(f.type).split(" |")[0] in ("int", "float")
)

#: Columns of true or false (``extended_success`` may be empty: nothing was driven).
BOOLEAN_COLUMNS = ("success", "extended_success")

#: Columns that describe the scenario rather than the method's run: a replacement row that
#: leaves one empty keeps the value the row it replaces had (another command's ``evaluate``
#: without ``--optimal-steps`` does not erase what a benchmark's lattice found).
SCENARIO_COLUMNS = ("optimal_steps",)

#: The social metrics, on rows among pedestrians (:mod:`navbench.evaluation.social`).
SOCIAL_COLUMNS = (
    "pedestrian_collisions",
    "min_pedestrian_distance",
    "personal_space_steps",
    "time_to_goal",
    "pedestrian_delay_s",
    "personal_space_share",
    "personal_space_entries_per_s",
)

#: Columns of lengths: px on the primitives, metres on the unicycle (``length_unit`` says).
LENGTH_COLUMNS = (
    "path_length",
    "planned_length",
    "optimal_length",
    "min_clearance",
    "optimal_lower_bound",
    "final_distance",
    "mean_clearance",
    "min_mover_distance",
    "min_pedestrian_distance",
)

#: Columns that hold wall-clock measurements: the only ones two identical runs may differ in.
TIMING_COLUMNS = ("planning_time_s", "decision_time_s")

#: Columns every analysis needs in an episodes file.
REQUIRED_COLUMNS = (
    "algorithm",
    "difficulty",
    "scenario_id",
    "success",
    "outcome",
    "path_length",
    "optimal_length",
    "optimality_ratio",
    "steps",
    "planning_time_s",
)

BASELINE_COLUMNS: tuple[str, ...] = (
    # The thesis schema, in its order.
    "algorithm",
    "difficulty",
    "episodes",
    "success_rate",
    "mean_path_length",
    "median_path_length",
    "mean_steps",
    "mean_reward",
    "mean_nodes_expanded",
    # Then navbench's.
    "suite",
    "run_id",
    "successes",
    "collisions",
    "timeouts",
    "tracking_timeouts",
    "no_path",
    "budget",
    "infeasible",
    "errors",
    "mean_planned_length",
    "mean_optimality_ratio",
    "mean_steps_ratio",
    "spl",
    "mean_planning_time_s",
    "mean_decision_time_s",
    "config_hash",
    "navbench_version",
    "planner_seeds",
    "seed_sd_success",
    "seed_sd_path_length",
    "length_unit",
    "mean_time_s",
    "mean_time_ratio",
    "settings",
)

#: Rows of one method identity (its label, in the ``algorithm`` column, and its configuration
#: hash) on one scenario and seed replace each other, whichever run wrote them: re-running a
#: command, or another command that runs the same method on the same scenarios, never
#: duplicates a row, and a summary counts each (identity, scenario, seed) once.
#: The suite is part of the key: a second suite that holds the same map keeps its own rows.
EPISODE_KEY = ("suite", "algorithm", "config_hash", "scenario_hash", "seed")
BASELINE_KEY = ("run_id", "algorithm")


def scenario_key(row: Any) -> tuple[str, str, str]:
    """The scenario a row ran, the unit intervals resample and seeds are matched on: its
    suite, id and content hash. The hash alone does not tell scenarios apart where only their
    seed differs: every map of the open profile is one empty arena with the same start and
    goal, and its scenarios differ in the pedestrians, noise and movers their seeds draw. A
    sampling planner's repeats on one scenario (their ``seed`` columns differ) share it."""
    return (
        str(row.get("suite") or ""),
        str(row.get("scenario_id") or ""),
        str(row["scenario_hash"]),
    )


def short_knowledge(knowledge: str) -> str:
    """The map part of a row's ``knowledge`` declaration, for a figure's tick label or legend."""
    for part in str(knowledge).split("; "):
        if part.startswith("map: "):
            return f"map {part[5:]}"
    return str(knowledge)
