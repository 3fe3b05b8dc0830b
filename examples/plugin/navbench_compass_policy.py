"""A navbench plug-in policy: the compass of ``navbench_compass``, read from the observation
alone, as a learned policy is called (``predict``, Stable-Baselines3's signature)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from navbench_compass import toward

from navbench.env.config import EnvConfig
from navbench.env.layout import OBS_COS, OBS_GOAL_X, OBS_GOAL_Y, OBS_SIN
from navbench.registry import MethodOptions


class CompassPolicy:
    """Turns toward the goal's bearing in its observation and drives at it."""

    name = "compass_policy"
    knowledge = "map: none; the goal's bearing in its observation"

    def __init__(self, options: MethodOptions) -> None:
        self.turn_angle = EnvConfig().turn_angle

    def options(self) -> dict[str, Any]:
        return {"policy": "compass"}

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
        return toward(error, self.turn_angle), None
