"""The crowd's compiled ORCA engine: one compiled call a step finds every pedestrian's preferred
velocity along its way (:func:`navbench.env.world.walking.descend`), tells the robot's state,
chooses every new velocity (:mod:`navbench.env.world.orca`) and moves them.

In metres and seconds, in single precision as pyrvo's: what the engine is told and what it
reports pass through float32 as pyrvo's floats do, so the two engines move a crowd alike (a
test). Python is left what happens rarely: a pedestrian at its end turning round, and a step
cut short at a wall or the robot (:meth:`CompiledORCA.sync`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from navbench.compiled import bound, kernel
from navbench.env.world.orca import advance, orca_velocities
from navbench.env.world.orca_obstacles import (
    ORCA_MAX_NEIGHBOURS,
    ORCA_NEIGHBOUR_DIST,
    ORCA_TIME_HORIZON,
    ORCA_TIME_HORIZON_OBST,
    obstacle_polygons,
    rvo2_vertices,
)
from navbench.env.world.walking import descend


class CompiledORCA:
    """The crowd as the compiled ORCA's agents, the robot last when they see it."""

    def __init__(self, crowd: Any) -> None:  # a navbench.env.world.crowd.Crowd
        self.crowd = crowd
        config = crowd.config
        self.scale = config.metres_per_px
        # In double precision until stored, as pyrvo is told its floats.
        self.per_second = self.scale / config.dt
        self.see_robot = crowd.see_robot
        n = crowd.count
        agents = n + int(self.see_robot)
        vertices = rvo2_vertices(obstacle_polygons(crowd.scenario, self.scale))
        self.position = np.zeros((agents, 2), np.float32)
        self.position[:n] = crowd.positions * self.scale
        radius = [config.pedestrian_radius] * n
        speed = [config.pedestrian_speed] * n
        if self.see_robot:
            self.position[n] = np.asarray(crowd.scenario.start) * self.scale
            radius.append(crowd.scenario.robot_radius * self.scale)
            speed.append(max(config.speed_px * self.scale, 1e-6))
        room = len(vertices.point) + agents
        ways = crowd.ways
        self.preferred_px = np.zeros((n, 2))
        self.arrived = np.zeros(n, dtype=np.bool_)
        self.moved = np.zeros((n, 2))
        self.velocity = np.zeros((agents, 2), np.float32)
        #: Everything the step takes but the pedestrians' and the robot's positions.
        self.fixed: tuple[Any, ...] = (
            ways.fields,
            ways.heading,
            ways.ends,
            float(ways.cell),
            float(crowd.stride),
            float(crowd.arrival),
            bool(ways.open),
            self.preferred_px,
            self.arrived,
            float(self.per_second),
            float(self.scale),
            self.see_robot,
            self.position,
            self.velocity,
            np.zeros((agents, 2), np.float32),  # preferred
            np.array(radius, np.float32),
            np.array(speed, np.float32),
            np.arange(agents) < n,  # the pedestrians choose; the robot's motion is its own
            *vertices,
            np.float32(ORCA_NEIGHBOUR_DIST),
            ORCA_MAX_NEIGHBOURS,
            np.float32(ORCA_TIME_HORIZON),
            np.float32(ORCA_TIME_HORIZON_OBST),
            np.float32(config.dt),
            np.zeros((agents, 2), np.float32),  # new velocities
            np.zeros((room, 4), np.float32),
            np.zeros((room, 4), np.float32),
            np.zeros(room, np.int64),
            np.zeros(room, np.float32),
            np.zeros(2 * len(vertices.tree) + 2, np.int64),
            np.zeros(2, np.float32),
            self.moved,
        )
        self._bind()

    def _bind(self) -> None:
        robot = np.zeros(2)
        self._step = bound(crowd_step, self.crowd.positions, robot, robot, *self.fixed)

    def __getstate__(self) -> dict[str, Any]:
        # The bound step is compiled code, which does not pickle: the crowd unpickled binds it
        # again (restore), once its own state is back.
        return {k: v for k, v in self.__dict__.items() if k != "_step"}

    def restore(self) -> None:
        """Bind the step again, after unpickling."""
        self._bind()

    def displace(self, robot: np.ndarray, robot_velocity: np.ndarray) -> np.ndarray:
        """Where ORCA moves each pedestrian over the coming step (px), the robot at ``robot``
        after a step of ``robot_velocity`` (px)."""
        # The bound call skips the type checks: the crowd passes its own float64 vectors.
        if self._step(self.crowd.positions, robot, robot_velocity, *self.fixed):
            self.crowd.ways.turn_round(self.arrived, self.crowd.steps)
        return self.moved  # overwritten by the next step only: the crowd is done with it then

    def sync(self) -> None:
        """The agents where the step left them."""
        self.position[: self.crowd.count] = self.crowd.positions * self.scale


@kernel
def crowd_step(positions, robot, robot_velocity, fields, heading, ends, cell, stride, arrival,
               open_space, preferred_px, arrived, per_second, scale, see_robot, position,
               velocity, preferred, radius, speed, chooses, point, following, before,
               direction, convex, tree, neighbour_dist, max_neighbours, time_horizon,
               time_horizon_obst, dt, new_velocity, lines, projected, order, dist, stack,
               result, moved):  # fmt: skip
    """One step of the crowd: the preferred steps along the ways (px, into ``preferred_px``;
    ``arrived`` marks those at an end), the robot told (px), ORCA's new velocities, the moves;
    each pedestrian's displacement (px) into ``moved``. Returns whether any is at an end."""
    descend(fields, heading, ends, cell, positions, stride, arrival, open_space, preferred_px,
            arrived)  # fmt: skip
    n = positions.shape[0]
    for k in range(n):
        preferred[k, 0] = preferred_px[k, 0] * per_second
        preferred[k, 1] = preferred_px[k, 1] * per_second
    agents = n
    if see_robot:
        position[n, 0], position[n, 1] = robot[0] * scale, robot[1] * scale
        vx, vy = robot_velocity[0] * per_second, robot_velocity[1] * per_second
        velocity[n, 0], velocity[n, 1] = vx, vy
        preferred[n, 0], preferred[n, 1] = vx, vy
        agents = n + 1
    orca_velocities(position, velocity, preferred, radius, speed, chooses, agents, point,
                    following, before, direction, convex, tree, neighbour_dist, max_neighbours,
                    time_horizon, time_horizon_obst, dt, new_velocity, lines, projected, order,
                    dist, stack, result)  # fmt: skip
    advance(position, velocity, new_velocity, chooses, agents, dt)
    at_end = False
    for k in range(n):
        moved[k, 0] = np.float64(position[k, 0]) / scale - positions[k, 0]
        moved[k, 1] = np.float64(position[k, 1]) / scale - positions[k, 1]
        at_end = at_end or arrived[k]
    return at_end
