"""What the crowd-navigation baselines share: the robot as one more member of a crowd model.

CrowdNav's classical baselines put the robot into the pedestrians' own model and drive it with
the velocity the model gives it. :class:`CrowdRobot` does that for any model
(``orca_robot``: :mod:`navbench.controllers.orca_robot`; ``social_force_robot``:
:mod:`navbench.controllers.social_force_robot`). Each step it is told the pedestrians' positions
and velocities (:meth:`see_people`, which the episode loop calls for the methods that declare
it), prefers the way down the geodesic distance to the goal for its own disc (the static map
as a navigation function, as ``dwa`` has it) at its top speed, lets the model choose its
velocity, and turns that velocity into its action:

- the primitives: forward when the velocity points within half a turn of the heading and is
  at least a quarter of a forward step, else the turn toward it (toward the preferred way when
  the model says stand);
- the unicycle: the speed along the heading (none if the velocity points behind) and the turn
  rate that points it at the velocity within a period, through the same command mapping as
  the trackers.

The models are holonomic, as CrowdNav's are; the robot is not, and that mismatch is part of
what the baseline measures.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from navbench.controllers.pure_pursuit import velocity_action
from navbench.env.config import EnvConfig
from navbench.env.layout import FORWARD, LEFT, RIGHT
from navbench.env.sensing.pose import pose_declaration
from navbench.env.world.geodesic import field_direction, goal_field
from navbench.methods import OnlineMethod
from navbench.scenarios import Scenario

#: The navigation function's grid, px.
FIELD_CELL = 8.0
#: Below this fraction of a forward step the model's velocity means "stand": turn instead.
STAND_FRACTION = 0.25


def shared_model(model: str, config: EnvConfig) -> str:
    """What a crowd baseline shares with the pedestrians: CrowdNav makes the robot invisible
    to them because a robot that runs the crowd's own model among agents that reciprocate it
    is playing the crowd's game."""
    if config.pedestrian_model != model:
        return f"its own ({model}); the pedestrians walk by {config.pedestrian_model}"
    shared = f"the pedestrians' own ({model}, their parameters)"
    if config.pedestrians_see_robot:
        return f"{shared}, and they answer it in kind (they see the robot)"
    return f"{shared}; they do not see the robot"


class CrowdRobot(OnlineMethod):
    """The robot driven by a crowd model's velocity; subclasses make the model."""

    name = "crowd_robot"
    model = "orca"
    """The crowd model it runs, as ``EnvConfig.pedestrian_model`` names it."""
    shield = "none (the crowd model's own avoidance)"
    """What stops it driving into an obstacle."""

    def __init__(self) -> None:
        self.config: EnvConfig | None = None
        self.people = np.zeros((0, 2))
        self.people_velocity = np.zeros((0, 2))
        self.person_radius = 0.0
        self.previous: tuple[float, float] | None = None

    def options(self) -> dict[str, Any]:
        return {"field_cell": FIELD_CELL}

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        return {
            "map": "full, and as a navigation function",
            "pose": pose_declaration(config),
            "shield": self.shield,
            "pedestrians": "every pedestrian's exact position and velocity, through walls",
            "crowd model": shared_model(self.model, config),
        }

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        self.scenario, self.config = scenario, config
        self.field = goal_field(scenario, FIELD_CELL)
        self.previous = None
        self.model_ready = False

    def see_people(self, positions: np.ndarray, velocities: np.ndarray, radius: float) -> None:
        """The pedestrians now: centres (px), last step's motion (px per step), radius (px)."""
        self.people = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        self.people_velocity = np.asarray(velocities, dtype=np.float64).reshape(-1, 2)
        self.person_radius = radius

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> Any:
        x, y, heading = pose
        config = self.config
        assert config is not None
        own = (0.0, 0.0) if self.previous is None else (x - self.previous[0], y - self.previous[1])
        self.previous = (x, y)
        if not self.model_ready:
            self.start_model((x, y))
            self.model_ready = True
        preferred = self.preferred(x, y)
        vx, vy = self.model_velocity((x, y), own, preferred)
        return self.action(heading, (vx, vy), preferred)

    def preferred(self, x: float, y: float) -> tuple[float, float]:
        """Down the navigation function at the robot's top speed, px per step (straight at
        the goal where the field has no value)."""
        assert self.config is not None
        stride = self.config.step_reach
        ux, uy = field_direction(self.field, FIELD_CELL, x, y)
        if ux == 0.0 and uy == 0.0:
            gx, gy = self.scenario.goal
            norm = math.hypot(gx - x, gy - y) or 1.0
            ux, uy = (gx - x) / norm, (gy - y) / norm
        return (ux * stride, uy * stride)

    def action(
        self, heading: float, velocity: tuple[float, float], preferred: tuple[float, float]
    ) -> Any:
        """The action that follows ``velocity`` (px per step) best from ``heading``."""
        config = self.config
        assert config is not None
        speed = math.hypot(*velocity)
        if config.kind.continuous:
            if speed == 0.0:
                return velocity_action(config, 0.0, 0.0)
            error = _wrapped(math.atan2(velocity[1], velocity[0]) - heading)
            v = max(math.cos(error), 0.0) * min(speed, config.step_reach) / config.dt
            omega = max(-config.omega_max, min(config.omega_max, error / config.dt))
            return velocity_action(config, v, omega)
        stand = speed < STAND_FRACTION * config.forward_step
        aim = preferred if stand else velocity
        error = _wrapped(math.atan2(aim[1], aim[0]) - heading)
        if not stand and abs(error) <= config.turn_angle / 2:
            return FORWARD
        return LEFT if error > 0 else RIGHT

    # The model's part.

    def start_model(self, robot: tuple[float, float]) -> None:
        raise NotImplementedError

    def model_velocity(
        self,
        robot: tuple[float, float],
        own: tuple[float, float],
        preferred: tuple[float, float],
    ) -> tuple[float, float]:
        """The velocity (px per step) the model gives the robot."""
        raise NotImplementedError


def _wrapped(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
