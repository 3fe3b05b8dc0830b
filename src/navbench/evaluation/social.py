"""The social metrics of an episode among pedestrians (``docs/metrics.md`` gives the formulas).

Measured step by step by the episode loop, for every method alike:

- ``min_pedestrian_distance``: the least distance from the robot's surface to a pedestrian's
  over the poses the steps ended in (px; metres on the unicycle's rows);
- ``personal_space_steps``: the steps that ended with that distance under the personal-space
  radius (``EnvConfig.personal_space``, 0.5 m by default);
- ``pedestrian_collisions``: 1 when the episode ended in contact with a pedestrian, else 0;
- ``time_to_goal``: seconds to the goal on success (steps times the control period);
- ``pedestrian_delay_s``: where the pedestrians see the robot, how much later they reach their
  first goals than in the same scenario with ``pedestrians_see_robot = false`` (run beside
  the episode: the same starts, goals and model, stepped in lockstep without the robot). The
  mean over the pedestrians that reach it within the episode without the robot; one that has
  not reached it with the robot when the episode ends counts the steps so far (a lower
  bound).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from navbench.env.crowd import Crowd
from navbench.env.people import clipped


@dataclasses.dataclass
class SocialTrack:
    """What the episode loop measures of the pedestrians, step by step."""

    robot_radius: float
    person_radius: float
    personal_space_px: float
    crowd: Crowd
    alone: Crowd | None
    gaps: list[float] = dataclasses.field(default_factory=list)

    @classmethod
    def of(cls, env: Any) -> SocialTrack | None:
        """The track for ``env``'s episode (just reset); ``None`` without pedestrians."""
        config = env.config
        crowd = env.crowd
        if crowd is None:
            return None
        alone = Crowd(env.scenario, config, see_robot=False) if crowd.see_robot else None
        return cls(
            env.scenario.robot_radius,
            config.pedestrian_radius_px,
            config.personal_space / config.metres_per_px,
            crowd,
            alone,
        )

    def add(self, env: Any) -> None:
        """One step: the robot's distance to the pedestrians, and the run without it."""
        x, y, _ = env.pose
        people = env.pedestrians
        if len(people):
            nearest = float(np.hypot(people[:, 0] - x, people[:, 1] - y).min())
            self.gaps.append(nearest - self.robot_radius - self.person_radius)
        if self.alone is not None:
            step_without_robot(self.alone, env.scenario)

    def metrics(self, steps: int, outcome: str, collided_with: str | None, dt: float) -> dict:
        """The episode's social metrics after ``steps`` steps ending in ``outcome``."""
        return {
            "min_pedestrian_distance": min(self.gaps) if self.gaps else None,
            "personal_space_steps": sum(g < self.personal_space_px for g in self.gaps),
            "pedestrian_collisions": int(outcome == "collision" and collided_with == "pedestrian"),
            "time_to_goal": steps * dt if outcome == "goal" else None,
            "pedestrian_delay_s": self._delay(steps, dt),
        }

    def _delay(self, steps: int, dt: float) -> float | None:
        if self.alone is None:
            return None
        delays = []
        for walked, alone in zip(self.crowd.ways.arrived, self.alone.ways.arrived, strict=True):
            if alone is None:
                continue
            arrived = walked if walked is not None else steps
            delays.append((arrived - alone) * dt)
        return float(np.mean(delays)) if delays else None


def step_without_robot(crowd: Crowd, scenario: Any) -> None:
    """Advance a crowd that does not see the robot by one step, cut short at the static map as
    the compiled step cuts the environment's (:func:`navbench.env.people.clip_people`)."""
    moves = crowd.displacements(np.asarray(scenario.start, dtype=np.float64))
    boxes = scenario.boxes
    width, height = scenario.arena
    positions = crowd.positions.copy()
    for k, (dx, dy) in enumerate(moves.tolist()):
        x, y = positions[k]
        scale = clipped(x, y, dx, dy, crowd.radius, boxes, len(boxes), width, height)
        positions[k] = (x + dx * scale, y + dy * scale)
    crowd.moved_to(positions)
