"""``social_force_robot``: the robot driven by the social force model.

The social force model (Helbing and Molnar 1995) through the ``pysocialforce`` package, with
the pedestrians' own settings (:mod:`navbench.env.crowd`): the rectangles' edges repel it, the
pedestrians at the positions and velocities it is told each step repel it, and its goal lies
along the way down the navigation function (:mod:`navbench.planners.crowd_robot`); in the
model it walks at a pedestrian's preferred speed (the forces are made for people), and it
drives the direction the model gives it at its own speed. It is given
the static map and the pedestrians' exact positions and velocities.
"""

from __future__ import annotations

import numpy as np

from navbench.env.crowd import social_force_simulation
from navbench.planners.crowd_robot import CrowdRobot

#: Its goal lies this many metres ahead along the preferred way (past pysocialforce's own
#: 0.5 m stop rule).
GOAL_AHEAD = 1.2


class SocialForceRobot(CrowdRobot):
    """The robot driven by the velocity the social forces give it."""

    name = "social_force_robot"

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
        self.sim = social_force_simulation(
            state, self.scenario, scale, config.dt, self.scenario.robot_radius * scale
        )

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
