"""What a training run trains and evaluates on: the curriculum's stages, each stage's training
profile (with the randomisation bands) and its fixed held-out evaluation suite."""

from __future__ import annotations

import dataclasses

from navbench.scenarios import Profile, Suite, generate_suite, get_profile
from navbench.training.config import TrainConfig

#: Seeds of the held-out evaluation suites: disjoint from test suites (small seeds, like 123)
#: and from training maps (seeds of at least a million).
EVAL_SEED = 900_000


def stages(config: TrainConfig) -> list[str]:
    """Difficulties trained in order: the curriculum's warmup -> medium -> target, or just the
    target."""
    if not config.curriculum:
        return [config.difficulty]
    order = ["warmup", "medium", "hard"]
    if config.difficulty in order:
        return order[: order.index(config.difficulty) + 1]
    return [*order, config.difficulty]


def stage_profile(config: TrainConfig, difficulty: str) -> Profile:
    """The training profile of one stage, with the domain randomisation bands if asked."""
    profile = get_profile(difficulty)
    if config.randomise:
        profile = dataclasses.replace(
            profile,
            start_band=config.start_band,
            goal_band=config.goal_band,
            heading_band=config.heading_band,
        )
    return profile


def eval_suite(config: TrainConfig, difficulty: str) -> Suite:
    """The fixed held-out suite of one stage (the fixed start and goal, no randomisation)."""
    return generate_suite(difficulty, config.eval_episodes, EVAL_SEED)
