"""A navbench plug-in policy: the compass of ``navbench_compass``, read from the observation
alone, as a learned policy is called (``predict``, Stable-Baselines3's signature)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from navbench_compass import CompassSettings, toward

from navbench.env.config import EnvConfig
from navbench.env.layout import OBS_COS, OBS_GOAL_X, OBS_GOAL_Y, OBS_SIN
from navbench.methods import LearnedMethod


class CompassPolicy(LearnedMethod):
    """Turns toward the goal's bearing in its observation and drives at it."""

    name = "compass_policy"
    settings_type = CompassSettings

    def __init__(self, settings: CompassSettings | None = None) -> None:
        super().__init__(settings)
        # The observation holds no turn angle: the policy assumes the default robot's.
        self.turn_angle = EnvConfig().turn_angle

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        return {"map": "none", "pose": "in its observation", "trained with": "nothing (a rule)"}

    def refuses(self, config: EnvConfig) -> str | None:
        if config.kind.continuous or config.turn_angle != self.turn_angle:
            return f"is a rule for the default primitives (a turn of {self.turn_angle:.4f} rad)"
        return None

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[int, None]:
        obs = np.asarray(observation, dtype=np.float64)
        heading = math.atan2(obs[OBS_SIN], obs[OBS_COS])
        wanted = math.atan2(obs[OBS_GOAL_Y], obs[OBS_GOAL_X])
        error = (wanted - heading + math.pi) % (2 * math.pi) - math.pi
        return toward(error, self.turn_angle, self.settings.tolerance), None
