"""``orca_robot``: the robot as one more ORCA agent, CrowdNav's classical baseline.

Optimal reciprocal collision avoidance (van den Berg, Guy, Lin and Manocha 2011) through the
``pyrvo`` package, with the settings the pedestrians' own ORCA uses
(:mod:`navbench.env.world.crowd`):
the rectangles are its obstacles, the pedestrians its neighbours at the positions and
velocities it is told each step (it assumes they keep them), the robot a step's length wider
than it is (its safety space), and its own preferred velocity the way down the navigation
function at its top speed (:mod:`navbench.controllers.crowd_robot`). It is given the static map
and the pedestrians' exact positions and velocities.
"""

from __future__ import annotations

from navbench.controllers.crowd_robot import CrowdRobot
from navbench.env.world.crowd import (
    ORCA_MAX_NEIGHBOURS,
    ORCA_NEIGHBOUR_DIST,
    ORCA_TIME_HORIZON,
    ORCA_TIME_HORIZON_OBST,
    orca_simulator,
)

#: ORCA sees the robot this many of its steps wider than it is (CrowdNav's safety space): the
#: robot cannot take ORCA's holonomic velocity exactly, and the margin absorbs the difference.
SAFETY_STEPS = 1.0


class OrcaRobot(CrowdRobot):
    """The robot driven by the velocity ORCA gives it among the pedestrians."""

    name = "orca_robot"
    model = "orca"

    def start_model(self, robot: tuple[float, float]) -> None:
        config = self.config
        assert config is not None
        scale = config.metres_per_px
        sim = orca_simulator(self.scenario, scale, config.dt)
        settings = (ORCA_NEIGHBOUR_DIST, ORCA_MAX_NEIGHBOURS, ORCA_TIME_HORIZON)
        top_speed = config.step_reach * scale / config.dt
        sim.add_agent(
            (robot[0] * scale, robot[1] * scale),
            *settings,
            ORCA_TIME_HORIZON_OBST,
            (self.scenario.robot_radius + config.step_reach * SAFETY_STEPS) * scale,
            top_speed,
        )
        for x, y in self.people.tolist():
            sim.add_agent(
                (x * scale, y * scale),
                *settings,
                ORCA_TIME_HORIZON_OBST,
                self.person_radius * scale,
                # They may be as fast as they are seen to be.
                max(config.pedestrian_speed * 1.5, 1e-6),
            )
        self.sim = sim

    def model_velocity(self, robot, own, preferred):
        config = self.config
        assert config is not None
        scale, per_second = config.metres_per_px, config.metres_per_px / config.dt
        sim = self.sim
        sim.set_agent_position(0, (robot[0] * scale, robot[1] * scale))
        sim.set_agent_velocity(0, (own[0] * per_second, own[1] * per_second))
        sim.set_agent_pref_velocity(0, (preferred[0] * per_second, preferred[1] * per_second))
        velocities = (self.people_velocity * per_second).tolist()
        for k, ((x, y), velocity) in enumerate(zip(self.people.tolist(), velocities), start=1):
            sim.set_agent_position(k, (x * scale, y * scale))
            sim.set_agent_velocity(k, velocity)
            sim.set_agent_pref_velocity(k, velocity)
        sim.do_step()
        vx, vy = sim.get_agent_velocity(0).to_tuple()
        return (vx / per_second, vy / per_second)
