"""``social_force_robot``: the robot driven by the social force model.

The social force model (Helbing and Molnar 1995) through the ``pysocialforce`` package, with
the pedestrians' own settings (:mod:`navbench.env.world.crowd`): the pedestrians at the positions
and velocities it is told each step repel it, and its goal lies along the way down the
navigation function (:mod:`navbench.controllers.crowd_robot`); in the model it walks at a
pedestrian's preferred speed (the forces are made for people), and it drives the direction the
model gives it at its own speed. It is given the static map and the pedestrians' exact
positions and velocities.

The static map is the navigation function's, not the model's: pysocialforce sums the push of
every point of an edge within its reach, and in the thesis's corridors a reach that keeps the
robot off the walls also holds it back in every passage. Measured on 20 development tasks of
``hard-random`` among 5 pedestrians (seed 900100): with the pedestrians' reach of 0.5 m it
reached no goal, at 0.05 m 5, with none and the map as a shield 16 (``orca_robot``: 15). The
shield: it never steps forward into a rectangle; where the people push it toward one, it
turns toward its preferred way instead.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from navbench.controllers.crowd_robot import CrowdRobot
from navbench.controllers.pure_pursuit import Brakes, observed_velocity
from navbench.env.layout import FORWARD
from navbench.env.parameters import parameter_vector
from navbench.env.world.crowd import social_force_simulation
from navbench.geometry import SAFETY, disc_travel

#: Its goal lies this many metres ahead along the preferred way (past pysocialforce's own
#: 0.5 m stop rule).
GOAL_AHEAD = 1.2
#: The unicycle's shield keeps this many px short of the static map beyond a period and the
#: braking (as mppi's does).
BRAKING_MARGIN = 0.5


class SocialForceRobot(CrowdRobot):
    """The robot driven by the velocity the social forces give it."""

    name = "social_force_robot"
    model = "social_force"
    shield = "the map (its model has no obstacles)"

    def start_model(self, robot: tuple[float, float]) -> None:
        config = self.config
        assert config is not None
        scale = config.metres_per_px
        rows = 1 + len(self.people)
        state = np.zeros((rows, 6))
        state[0, 0:2] = np.asarray(robot) * scale
        # pysocialforce takes each row's first speed as its preferred one. The robot's is a
        # pedestrian's: the model's forces are accelerations made for people, and at its own
        # 0.22 m/s the robot would feel its goal at half their pull and be pushed back by
        # everyone; it then drives the model's direction at its own speed.
        preferred = np.asarray(self.preferred(*robot))
        walking = max(config.pedestrian_speed, config.step_reach * scale / config.dt)
        state[0, 2:4] = preferred / (float(np.hypot(*preferred)) or 1.0) * walking
        state[0, 4:6] = state[0, 0:2] + 2 * state[0, 2:4]
        state[1:, 0:2] = self.people * scale
        state[1:, 2:4] = self.people_velocity * scale / config.dt
        radius = self.scenario.robot_radius * scale
        self.sim = social_force_simulation(
            state, self.scenario, scale, config.dt, radius, obstacles=False
        )

    def begin(self, scenario: Any, config: Any) -> None:
        super().begin(scenario, config)
        scale, params = config.metres_per_px, parameter_vector(config)
        self.brakes = Brakes(config, scenario, config.a_max / scale, BRAKING_MARGIN, params)

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> Any:
        self.observation = observation  # the unicycle's shield reads its velocity
        return super().act(pose, observation)

    def action(
        self, heading: float, velocity: tuple[float, float], preferred: tuple[float, float]
    ) -> Any:
        """The model's action, unless it would drive into the static map: then the turn toward
        the preferred way (the unicycle: stopping as it turns)."""
        chosen = super().action(heading, velocity, preferred)
        config = self.config
        assert config is not None
        if not self._into_map(heading, chosen):
            return chosen
        toward = math.remainder(math.atan2(preferred[1], preferred[0]) - heading, 2 * math.pi)
        return config.kind.turn_action(config, 1.0 if toward > 0 else -1.0)

    def _into_map(self, heading: float, chosen: Any) -> bool:
        """Whether the step ``chosen`` from the robot's pose would touch a rectangle or a wall:
        a forward step's straight line, or the unicycle's command by :class:`Brakes`."""
        config = self.config
        assert config is not None and self.previous is not None
        x, y = self.previous
        s = self.scenario
        if config.kind.continuous:
            # The unicycle controllers' own check: the arc the base grants from its present
            # velocity, one period and the braking after it, a margin short of everything.
            velocity = observed_velocity(self.observation, config)
            return not self.brakes.clear((x, y, heading), velocity, np.asarray(chosen), s.boxes)
        if chosen != FORWARD:
            return False
        c, n = math.cos(heading), math.sin(heading)
        room = disc_travel(
            x, y, c, n, s.robot_radius, s.boxes, len(s.boxes), s.arena_width, s.arena_height
        )
        return room <= config.forward_step + SAFETY

    def model_velocity(self, robot, own, preferred):
        config = self.config
        assert config is not None
        scale, dt = config.metres_per_px, config.dt
        state = self.sim.peds.state
        position = np.asarray(robot) * scale
        # Its position is the robot's; its velocity stays the model's own (the primitives'
        # robot stands while it turns, which would reset the model's walk every turn).
        state[0, 0:2] = position
        direction = np.asarray(preferred)
        norm = float(np.hypot(*direction)) or 1.0
        state[0, 4:6] = position + direction / norm * GOAL_AHEAD
        state[1:, 0:2] = self.people * scale
        state[1:, 2:4] = self.people_velocity * scale / dt
        # The pedestrians head on as they go (their goals a step's worth of metres ahead).
        state[1:, 4:6] = state[1:, 0:2] + state[1:, 2:4] * 2 * dt + 1e-9
        self.sim.step_once()
        vx, vy = self.sim.peds.state[0, 2:4]
        return (float(vx) * dt / scale, float(vy) * dt / scale)
