"""What a method is told of the robot's pose: the true one, or one with ``pose_noise``.

A localiser is never exact: with ``EnvConfig.pose_noise`` > 0 every method is told the pose
with that many px of Gaussian noise per axis (the heading exact), drawn once per step from the
scenario's own stream (:func:`navbench.env.sensing.noise.noise_streams`), so every method on a
scenario meets the same draws: a planner's tracker and an online method are told the noisy
pose, and a policy's observation holds it (its position, goal distance and bearing as seen
from there; the rays stay what the sensor measured from the true pose, and the unicycle's
velocity what odometry measured). The single environment, the batched one and the episode
loop all draw through :class:`PoseSensor`, so training and evaluation see one thing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from navbench.env.sensing.noise import POSE_NOISE, noise_streams
from navbench.env.sensing.observation import pose_features, unicycle_features
from navbench.scenarios import Scenario

Pose = tuple[float, float, float]


class PoseSensor:
    """The pose a method is told on one scenario, one draw per step."""

    def __init__(self, scenario: Scenario, sigma: float) -> None:
        self.sigma = sigma
        self._stream = noise_streams(scenario, 1, tag=POSE_NOISE)[0] if sigma > 0 else None

    def __call__(self, pose: Pose) -> Pose:
        """The next step's reading of the true ``pose``."""
        if self._stream is None:
            return pose
        dx, dy = self._stream.normal(0.0, self.sigma, 2)
        return (pose[0] + float(dx), pose[1] + float(dy), pose[2])


def observed(
    obs: np.ndarray,
    pose: Pose,
    scenario: Scenario,
    robot_frame: bool,
    velocity: tuple[float, float],
    params: Any,
) -> np.ndarray:
    """``obs`` with its pose and goal entries as seen from the (noisy) ``pose``, in place, in
    the layout of the robot's kind (``robot_frame``: the unicycle's)."""
    if robot_frame:
        unicycle_features(obs, *pose, *velocity, *scenario.goal, *scenario.arena, params)
    else:
        pose_features(obs, pose[0], pose[1], pose[2], *scenario.goal, *scenario.arena)
    return obs


def pose_declaration(config: Any) -> str:
    """What a method is told of the pose under ``config``, as its knowledge says it."""
    return f"noisy ({config.pose_noise:g} px)" if config.pose_noise > 0 else "exact"
