"""A scripted reactive controller that steers by the observation alone.

It is the simplest baseline that needs no map: a *gap follower*. Of the ray directions along
which the robot's disc can drive ``lookahead`` px with no ray hit in its path, it heads for the
one best aligned with the goal,
drives forward when it faces that direction and turns toward it otherwise. It has no memory, so
it can be trapped where the goal lies behind a wall; it is here to exercise the environment
end to end, not as a serious method. Its one piece of state, per robot, is the way it is
turning: while it turns it prefers to keep turning that way, which stops it dithering between
two equally good gaps on either side of an obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from navbench.env.config import EnvConfig
from navbench.env.layout import (
    OBS_COS,
    OBS_GOAL_DISTANCE,
    OBS_GOAL_X,
    OBS_GOAL_Y,
    OBS_SIN,
    ray_distances,
)


class GapFollower:
    """Choose actions from observations; answers ``predict`` like a Stable-Baselines3 policy.

    Args:
        config: The environment configuration the observations come from (for the ray range,
            the turn angle and the robot radius).
        lookahead: A direction counts as clear when its rays read at least this many px (or
            the distance to the goal, if that is shorter).
        persistence: Score bonus for a direction on the side the robot is already turning to.
    """

    def __init__(
        self, config: EnvConfig | None = None, lookahead: float = 40.0, persistence: float = 1.0
    ) -> None:
        self.config = config or EnvConfig()
        self.lookahead = lookahead
        self.persistence = persistence
        self._turning = np.zeros(0, dtype=np.int64)
        n = self.config.n_rays
        self._angles = np.arange(n) * (2 * math.pi / n)
        self._angles = (self._angles + math.pi) % (2 * math.pi) - math.pi

    def predict(
        self,
        observation: np.ndarray,
        state: object = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """Actions for one observation ``(31,)`` or a batch ``(N, 31)``."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        if self._turning.shape[0] != batch.shape[0]:
            self._turning = np.zeros(batch.shape[0], dtype=np.int64)
        if episode_start is not None:
            self._turning[np.asarray(episode_start, dtype=bool).reshape(-1)] = 0
        actions = np.array([self._act(i, row) for i, row in enumerate(batch)], dtype=np.int64)
        return (actions[0] if single else actions), None

    def _corridors_clear(self, rays: np.ndarray, length: float, margin: float = 4.0) -> np.ndarray:
        """For each ray direction, whether the disc can drive ``length`` px along it without
        any ray hit entering its swept corridor (widened by ``margin``)."""
        radius = self.config.robot_radius
        # relative[j, k]: angle of hit k seen from direction j.
        relative = self._angles[None, :] - self._angles[:, None]
        along = rays[None, :] * np.cos(relative)
        across = np.abs(rays[None, :] * np.sin(relative))
        blocked = (along > 0) & (along < length + radius + margin) & (across < radius + margin)
        return ~blocked.any(axis=1)

    def reset(self) -> None:
        """Forget the turning direction (call at the start of an episode)."""
        self._turning[:] = 0

    def _act(self, index: int, obs: np.ndarray) -> int:
        cfg = self.config
        heading = (obs[OBS_COS], obs[OBS_SIN])
        to_goal = (obs[OBS_GOAL_X], obs[OBS_GOAL_Y])
        goal_angle = math.atan2(
            heading[0] * to_goal[1] - heading[1] * to_goal[0],
            heading[0] * to_goal[0] + heading[1] * to_goal[1],
        )
        rays = ray_distances(obs, cfg.n_rays, cfg.ray_range)
        goal_px = obs[OBS_GOAL_DISTANCE] * math.hypot(cfg.arena_width, cfg.arena_height)
        clear = self._corridors_clear(rays, min(self.lookahead, goal_px))
        score = np.cos(self._angles - goal_angle)
        turning = self._turning[index]
        if turning:
            ahead = np.abs(self._angles) <= cfg.turn_angle / 2
            score = score + self.persistence * ((np.sign(self._angles) == turning) | ahead)
        score[~clear] = -np.inf
        if not clear.any():
            # Boxed in: turn toward the farthest reading.
            best = float(self._angles[int(np.argmax(rays))])
        else:
            best = float(self._angles[int(np.argmax(score))])
        step_is_free = self._corridors_clear(rays, cfg.forward_step)[0]
        if abs(best) <= cfg.turn_angle / 2 and step_is_free:
            self._turning[index] = 0
            return 0
        self._turning[index] = 1 if best > 0 else -1
        return 1 if best > 0 else 2
