"""Pedestrians who react: the crowd model that moves them.

Where they start, where they walk and the way they take is :mod:`navbench.env.world.walking`. Each
step the model chooses every pedestrian's velocity from its preferred one (along its way at
``pedestrian_speed``), avoiding the others and, when ``pedestrians_see_robot``, the robot (its
position and its last step's velocity):

- ``orca``: optimal reciprocal collision avoidance (van den Berg, Guy, Lin and Manocha 2011),
  stepped by navbench's compiled kernel (:mod:`navbench.env.world.orca`, RVO2's algorithm to
  the bit) or by the ``pyrvo`` package (``pedestrian_engine = "pyrvo"``), which move them
  alike; the rectangles are its obstacles; the robot is one more agent whose position and
  velocity are set each step to the robot's own, as CrowdNav does.
- ``social_force``: the social force model (Helbing and Molnar 1995), stepped by the
  ``pysocialforce`` package or, with ``pedestrian_engine = "compiled"``, by navbench's kernel
  of its forces (:mod:`navbench.env.world.social_force`, which agrees with it to rounding); the
  rectangles' edges are its obstacles; the robot is one more pedestrian, set the same way.

Neither model is given the arena's walls (ORCA's long wall edges would triple its step's time,
and the social force's 3 m reach would push on everyone everywhere): the step fences the
pedestrians in, cutting a step short at a wall.

The step itself (:mod:`navbench.env.world.people`) then cuts a pedestrian short at the static map
and stops everything at the robot's first contact. The same scenario, configuration and robot
trajectory give the same motions; with ``pedestrians_see_robot = false`` the motions do not
depend on the robot at all, so every method meets the same ones.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from navbench.compiled import kernel
from navbench.env.config import EnvConfig
from navbench.env.settings import engine_run
from navbench.env.world.orca_crowd import CompiledORCA
from navbench.env.world.orca_obstacles import (
    ORCA_MAX_NEIGHBOURS,
    ORCA_NEIGHBOUR_DIST,
    ORCA_TIME_HORIZON,
    ORCA_TIME_HORIZON_OBST,
    obstacle_polygons,
)
from navbench.env.world.social_force import obstacle_points, social_force_step
from navbench.env.world.walking import Ways
from navbench.scenarios import Scenario

#: The social force model's obstacle force reaches this far (m) beyond a pedestrian's surface:
#: 2.5 times its decay length (0.2 m), where a single wall point's push has fallen to 8 %.
OBSTACLE_REACH = 0.5
#: pysocialforce stops a pedestrian within 0.5 m of its goal (its own rule), so an end counts
#: as reached within this many metres (px: over the scale).
SOCIAL_FORCE_ARRIVAL = 0.6


class Crowd:
    """One scenario's pedestrians (positions in px) and the model that moves them.

    Args:
        scenario: the map they walk; its stream draws their starts and goals.
        config: the environment's configuration (count, model, layout, speed, radius, scale,
            period, whether they see the robot).
        see_robot: overrides ``config.pedestrians_see_robot`` (the social metrics' run
            without the robot sets it false).

    Raises:
        InputError: when the map's free space cannot hold the count.
    """

    def __init__(self, scenario: Scenario, config: EnvConfig, see_robot: bool | None = None):
        self.scenario = scenario
        self.config = config
        self.see_robot = config.pedestrians_see_robot if see_robot is None else see_robot
        self.radius = config.pedestrian_radius_px
        #: px a pedestrian walks in a step at its preferred speed.
        self.stride = config.pedestrian_speed * config.dt / config.metres_per_px
        #: Their starts, goals and ways (:mod:`navbench.env.world.walking`).
        self.ways = Ways(scenario, config)
        self.positions = self.ways.ends[:, 0].copy()
        #: How many they are.
        self.count = len(self.positions)
        self.robot_previous = np.asarray(scenario.start, dtype=np.float64)
        #: The model's displacements for the step under way.
        self.planned = np.zeros_like(self.positions)
        #: Steps taken so far.
        self.steps = 0
        social = config.pedestrian_model == "social_force"
        #: How near (px) an end counts as reached.
        self.arrival = SOCIAL_FORCE_ARRIVAL / config.metres_per_px if social else self.radius
        self.model = crowd_engine(config)(self)

    def __setstate__(self, state: dict[str, Any]) -> None:
        # The engine was unpickled first, with this crowd half made (they refer to each other):
        # what does not pickle in it (a simulator, a bound step) is made again now.
        self.__dict__.update(state)
        restore = getattr(self.model, "restore", None)
        if restore is not None:
            restore()

    def preferred(self) -> np.ndarray:
        """Each pedestrian's preferred velocity (px per step): along its way at its stride."""
        return self.ways.preferred(self.positions, self.stride, self.arrival, self.steps)

    def displacements(self, robot: np.ndarray) -> np.ndarray:
        """Where the model moves each pedestrian over the coming step (px), the robot being
        at ``robot`` (px) after a step from where it was before; the engine may write the
        next step's into the same array."""
        # A copy: the robot's pose is a row the step writes in place, so a view kept as the
        # previous position would always equal the current one (a robot told standing still).
        robot = np.array(robot, dtype=np.float64)
        self.steps += 1
        robot_velocity = robot - self.robot_previous
        self.robot_previous = robot
        displace = getattr(self.model, "displace", None)
        if displace is not None:  # an engine that finds the preferred velocities itself
            self.planned = displace(robot, robot_velocity)
        else:
            self.planned = self.model.step(self.preferred(), robot, robot_velocity)
        return self.planned

    def moved_to(self, positions: np.ndarray) -> None:
        """Where the step left them (cut short at a wall or at the robot's contact)."""
        positions = np.array(positions, dtype=np.float64)  # (count, 2), its own
        # The model is told only when the step did not move them as it had them move.
        exact = as_planned(positions, self.positions, self.planned)
        self.positions = positions
        if not exact:
            self.model.sync()


@kernel
def as_planned(positions, before, planned):
    """Whether every pedestrian is at ``before`` plus ``planned``, to the bit: the step's own
    arithmetic (``np.array_equal`` of the sum, without its four array operations)."""
    for k in range(positions.shape[0]):
        for c in range(2):
            if positions[k, c] != before[k, c] + planned[k, c]:
                return False
    return True


def crowd_engine(config: EnvConfig) -> type:
    """The class that steps ``config``'s crowd model with its engine."""
    engine = engine_run(config.pedestrian_model, config.pedestrian_engine)
    if config.pedestrian_model == "social_force":
        return CompiledSocialForce if engine == "compiled" else SocialForce
    return ORCA if engine == "pyrvo" else CompiledORCA


class ORCA:
    """The crowd as ``pyrvo`` agents, in metres and seconds.

    A simulator does not pickle; what of it lasts from step to step (each agent's position and
    velocity: its neighbours and half-planes are found afresh every step) does, and a copy
    unpickled is built again from it, to step on as the original would."""

    def __init__(self, crowd: Crowd) -> None:
        self.crowd = crowd
        self._build()

    def __getstate__(self) -> dict[str, Any]:
        sim = self.sim
        agents = range(sim.get_num_agents())
        moving = [(sim.get_agent_position(k).to_tuple(), sim.get_agent_velocity(k).to_tuple())
                  for k in agents]  # fmt: skip
        return {"crowd": self.crowd, "agents": moving}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.crowd, self._agents = state["crowd"], state["agents"]

    def restore(self) -> None:
        """Build the simulator again, after unpickling (the crowd's state back)."""
        self._build()
        for k, (position, velocity) in enumerate(self._agents):
            self.sim.set_agent_position(k, position)
            self.sim.set_agent_velocity(k, velocity)
        del self._agents

    def _build(self) -> None:
        crowd = self.crowd
        config = crowd.config
        self.scale = config.metres_per_px
        self.dt = config.dt
        sim = orca_simulator(crowd.scenario, self.scale, self.dt)
        sim.set_agent_defaults(
            ORCA_NEIGHBOUR_DIST,
            ORCA_MAX_NEIGHBOURS,
            ORCA_TIME_HORIZON,
            ORCA_TIME_HORIZON_OBST,
            config.pedestrian_radius,
            config.pedestrian_speed,
        )
        for x, y in crowd.positions:
            sim.add_agent((x * self.scale, y * self.scale))
        self.robot_agent = None
        if crowd.see_robot:
            robot_speed = max(config.speed_px * self.scale, 1e-6)
            x, y = crowd.scenario.start
            self.robot_agent = sim.add_agent(
                (x * self.scale, y * self.scale),
                ORCA_NEIGHBOUR_DIST,
                ORCA_MAX_NEIGHBOURS,
                ORCA_TIME_HORIZON,
                ORCA_TIME_HORIZON_OBST,
                crowd.scenario.robot_radius * self.scale,
                robot_speed,
            )
        self.sim = sim

    def step(self, preferred: np.ndarray, robot: np.ndarray, robot_velocity: np.ndarray):
        sim, scale, per_second = self.sim, self.scale, self.scale / self.dt
        for k, velocity in enumerate((preferred * per_second).tolist()):
            sim.set_agent_pref_velocity(k, velocity)
        if self.robot_agent is not None:
            velocity = (robot_velocity[0] * per_second, robot_velocity[1] * per_second)
            sim.set_agent_position(self.robot_agent, (robot[0] * scale, robot[1] * scale))
            sim.set_agent_velocity(self.robot_agent, velocity)
            sim.set_agent_pref_velocity(self.robot_agent, velocity)
        sim.do_step()
        moved = [sim.get_agent_position(k).to_tuple() for k in range(len(preferred))]
        return np.array(moved).reshape(-1, 2) / scale - self.crowd.positions

    def sync(self) -> None:
        """ORCA's agents where the step left them."""
        sim, scale = self.sim, self.scale
        crowd = self.crowd
        for k, position in enumerate((crowd.positions * scale).tolist()):
            sim.set_agent_position(k, position)


class SocialForce:
    """The crowd as ``pysocialforce`` pedestrians, in metres and seconds."""

    def __init__(self, crowd: Crowd) -> None:
        self.crowd = crowd
        self.scale = crowd.config.metres_per_px
        self.dt = crowd.config.dt
        state = social_force_state(crowd, self.scale, self.dt)
        self.sim = social_force_simulation(
            state, crowd.scenario, self.scale, self.dt, crowd.config.pedestrian_radius
        )

    def step(self, preferred: np.ndarray, robot: np.ndarray, robot_velocity: np.ndarray):
        state = self.sim.peds.state
        social_force_goals(self.crowd, state, preferred, robot, robot_velocity, self.scale)
        self.sim.step_once()
        return self.sim.peds.state[: self.crowd.count, 0:2] / self.scale - self.crowd.positions

    def sync(self) -> None:
        self.sim.peds.state[: self.crowd.count, 0:2] = self.crowd.positions * self.scale


class CompiledSocialForce:
    """The crowd as the compiled social force model's agents
    (:mod:`navbench.env.world.social_force`), in metres and seconds: pysocialforce's forces
    and settings, agreeing with it to rounding at every step."""

    def __init__(self, crowd: Crowd) -> None:
        self.crowd = crowd
        config = crowd.config
        self.scale, self.dt = config.metres_per_px, config.dt
        self.state = social_force_state(crowd, self.scale, self.dt)
        # pysocialforce caps each at 1.3 times its first speed (the robot's row: 0, unmoved).
        self.max_speed = 1.3 * np.hypot(self.state[:, 2], self.state[:, 3])
        self.moves = np.arange(len(self.state)) < crowd.count
        self.points = obstacle_points(obstacle_edges(crowd.scenario, self.scale))
        self.radius = config.pedestrian_radius
        self.force = np.zeros((len(self.state), 2))

    def step(self, preferred: np.ndarray, robot: np.ndarray, robot_velocity: np.ndarray):
        social_force_goals(self.crowd, self.state, preferred, robot, robot_velocity, self.scale)
        social_force_step(
            self.state,
            len(self.state),
            self.max_speed,
            self.moves,
            self.points,
            self.radius,
            OBSTACLE_REACH + self.radius,
            self.dt,
            self.force,
        )
        return self.state[: self.crowd.count, 0:2] / self.scale - self.crowd.positions

    def sync(self) -> None:
        self.state[: self.crowd.count, 0:2] = self.crowd.positions * self.scale


def social_force_state(crowd: Crowd, scale: float, dt: float) -> np.ndarray:
    """The social force model's first state, ``(agents, 6)``: each pedestrian at its start,
    moving at its preferred velocity toward it (pysocialforce takes a first speed as the
    preferred one), and the robot, if they see it, last."""
    rows = crowd.count + (1 if crowd.see_robot else 0)
    state = np.zeros((rows, 6))
    state[: crowd.count, 0:2] = crowd.positions * scale
    preferred = crowd.preferred()
    state[: crowd.count, 2:4] = preferred * scale / dt
    state[: crowd.count, 4:6] = (crowd.positions + preferred) * scale
    if crowd.see_robot:
        state[-1, 0:2] = np.asarray(crowd.scenario.start) * scale
        state[-1, 4:6] = state[-1, 0:2]
    return state


def social_force_goals(
    crowd: Crowd,
    state: np.ndarray,
    preferred: np.ndarray,
    robot: np.ndarray,
    robot_velocity: np.ndarray,
    scale: float,
) -> None:
    """Set each pedestrian's goal in ``state`` to a point along its preferred velocity, well
    past the next waypoint, and the robot's row (if they see it) to the robot: its position,
    velocity and, as its goal, its position."""
    n, positions = crowd.count, crowd.positions
    lengths = np.hypot(preferred[:, 0], preferred[:, 1])
    safe = np.where(lengths > 0, lengths, 1.0)[:, None]
    ahead = positions + preferred / safe * crowd.arrival * 2
    state[:n, 4:6] = np.where(lengths[:, None] > 0, ahead, positions) * scale
    if crowd.see_robot:
        state[n, 0:2] = robot * scale
        state[n, 2:4] = robot_velocity * scale / crowd.config.dt
        state[n, 4:6] = state[n, 0:2]


def orca_simulator(scenario: Scenario, scale: float, dt: float) -> Any:
    """A ``pyrvo`` simulator stepping ``dt`` s with ``scenario``'s rectangles as its obstacles
    (the walls not: see the module's note), in metres at ``scale`` m/px; no agents yet."""
    import pyrvo

    sim = pyrvo.RVOSimulator()
    sim.set_time_step(dt)
    for polygon in obstacle_polygons(scenario, scale):
        sim.add_obstacle(polygon)
    sim.process_obstacles()
    return sim


def social_force_simulation(
    state: np.ndarray,
    scenario: Scenario,
    scale: float,
    dt: float,
    radius: float,
    obstacles: bool = True,
) -> Any:
    """A ``pysocialforce`` simulation of the rows of ``state`` (``x, y, vx, vy, goal x, goal
    y`` in metres, m/s) stepping ``dt`` s, its obstacles ``scenario``'s rectangles' edges
    (none without ``obstacles``), its agents of ``radius`` m, with navbench's settings
    (:func:`social_force_config`)."""
    edges = obstacle_edges(scenario, scale) if obstacles else None
    sim = social_force_simulator()(state, obstacles=edges)
    sim.peds.step_width = dt
    sim.peds.agent_radius = radius
    sim.forces = sim.make_forces(social_force_config(sim.config))
    return sim


def obstacle_edges(scenario: Scenario, scale: float) -> list[tuple[float, float, float, float]]:
    """The rectangles' edges as pysocialforce's ``(x1, x2, y1, y2)``, in metres. Not the walls:
    its obstacle force reaches 3 m, so in a 7.68 x 5.76 m arena the walls would push on everyone
    everywhere and keep them off goals near a wall; the step fences them in instead."""
    edges = []
    for x0, y0, x1, y1 in scenario.boxes.tolist():
        x0, y0, x1, y1 = x0 * scale, y0 * scale, x1 * scale, y1 * scale
        edges += [(x0, x1, y0, y0), (x1, x1, y0, y1), (x0, x1, y1, y1), (x0, x0, y0, y1)]
    return edges


def social_force_config(config: Any) -> Any:
    """pysocialforce's defaults but two: no group forces (a crowd of strangers), and the
    obstacle force's reach cut from 3 m to :data:`OBSTACLE_REACH`. pysocialforce sums the
    repulsion of every point it samples along an edge (10 a metre) within the reach, where
    Helbing and Molnar's model takes the nearest wall point: at 3 m a rectangle a metre away
    pushes as hard as the goal pulls, and a TurtleBot-speed robot among the paper's rectangles
    is pushed back into the wall behind it."""
    config.config.setdefault("scene", {})["enable_group"] = False
    config.config.setdefault("obstacle_force", {})["threshold"] = OBSTACLE_REACH
    return config


def social_force_simulator() -> type:
    """``pysocialforce.Simulator``, imported without the side effects of its import: it sets
    the root logger to DEBUG with a handler of its own and opens ``file.log`` in the current
    directory. Both are undone here: its handlers drop everything, the file is never created,
    and the root logger's level and handlers are restored."""
    import sys

    if "pysocialforce" not in sys.modules:
        root = logging.getLogger()
        level, handlers = root.level, list(root.handlers)
        file_handler, stream_handler = logging.FileHandler, logging.StreamHandler
        # Its handlers, made while it imports (matplotlib among others logs at DEBUG then),
        # are handlers that drop everything.
        logging.FileHandler = logging.StreamHandler = _Silent  # type: ignore[misc, assignment]
        try:
            import pysocialforce  # noqa: F401
        finally:
            logging.FileHandler, logging.StreamHandler = file_handler, stream_handler  # type: ignore[misc]
            for handler in list(root.handlers):
                if handler not in handlers:
                    root.removeHandler(handler)
            root.setLevel(level)
    from pysocialforce import Simulator

    return Simulator


class _Silent(logging.NullHandler):
    """Stands in for ``logging.FileHandler`` and ``StreamHandler`` while pysocialforce is
    imported."""

    def __init__(self, *_args: Any, **_kwargs: Any) -> None:
        super().__init__()

    def setFormatter(self, fmt: Any) -> None:  # noqa: N802 (logging's name)
        pass
