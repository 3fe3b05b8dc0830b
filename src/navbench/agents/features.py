"""A features extractor that hands the network the goal's bearing in the robot's own frame.

The observation gives the heading (cos, sin) and the unit vector to the goal in the arena's
frame; turning toward the goal needs their rotation, a product an MLP only approximates. The
extractor appends the goal vector rotated into the robot's frame (ahead, left) and passes the
observation through unchanged, so the policy still sees exactly the environment's observation.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from navbench.env.layout import OBS_COS, OBS_GOAL_X, OBS_GOAL_Y, OBS_SIN


class GoalFrameFeatures(BaseFeaturesExtractor):
    """Observation (31) followed by the goal direction in the robot frame (2).

    With stacked observations (``frame_size`` the length of one), the direction is the newest
    observation's, which comes last."""

    def __init__(self, observation_space: gym.spaces.Box, frame_size: int | None = None) -> None:
        size = int(observation_space.shape[0])
        super().__init__(observation_space, features_dim=size + 2)
        self.newest = size - (frame_size or size)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        newest = observations[:, self.newest :]
        cos_h, sin_h = newest[:, OBS_COS], newest[:, OBS_SIN]
        gx, gy = newest[:, OBS_GOAL_X], newest[:, OBS_GOAL_Y]
        ahead = cos_h * gx + sin_h * gy
        left = cos_h * gy - sin_h * gx
        return torch.cat([observations, ahead[:, None], left[:, None]], dim=1)
