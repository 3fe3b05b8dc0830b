"""``dwa``: the dynamic window approach (Fox, Burgard and Thrun, 1997) over the three primitives
(on the unicycle, the window in velocity space: :mod:`navbench.controllers.dwa_velocity`).

A local method: every step it looks at what its rays see *now*, treats it as static, and picks
the command whose short trajectory scores best. With the robot's primitives (a 6 px step, a
pi/14 turn in place) the window is every heading reachable by ``k`` whole turns, each followed
by up to :data:`LOOKAHEAD` forward steps, cut short where the swept disc would touch a ray's hit
point or (with the map) a rectangle. A trajectory scores the progress it makes toward the goal
per step it takes (turns count), plus a small reward for clearance, the paper's heading,
clearance and velocity terms folded into one rate; the first action of the best is taken.

What it knows:

- ``map_knowledge = "full"`` (its ``auto``): the static map, through a navigation function
  (the geodesic distance to the goal on an 8 px grid, :mod:`navbench.env.world.geodesic`), which is
  the goal term, as in the global dynamic window of Brock and Khatib (1999); the rectangles
  also shield its trajectories. Moving obstacles it knows only from its rays. Among
  pedestrians it predicts them at constant velocity from its rays (the hits the map does not
  explain, tracked between steps, :mod:`navbench.controllers.ray_tracks`): a trajectory must not
  cross the path a moving hit sweeps over the lookahead.
- ``map_knowledge = "sensed"``: only its rays; the goal term is the straight-line distance,
  so it can be trapped in a dead end, as the classical local method is.

``nodes_expanded`` counts the trajectories scored over the episode, ``replans`` the decisions.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from navbench.controllers.dwa_velocity import VelocityWindow
from navbench.controllers.pure_pursuit import observed_velocity, velocity_action
from navbench.controllers.ray_tracks import MoverTracks, local_knowledge, unexplained
from navbench.env.config import EnvConfig
from navbench.env.layout import ray_distances
from navbench.env.sensing.observation import ray_angles
from navbench.env.world.geodesic import field_distance, goal_field
from navbench.geometry import disc_clearance, disc_travel
from navbench.methods import OnlineMethod
from navbench.scenarios import Scenario

#: Forward steps of a trajectory after its turns.
LOOKAHEAD = 4
#: Clearance (px) beyond which more room earns nothing.
CLEARANCE_CAP = 24.0
#: Weight of the clearance term against progress per step (px per step), chosen on development
#: maps (its tuning card: 0.4 solved 0.80 of them, 0.05 0.73).
CLEARANCE_WEIGHT = 0.4
#: Room (px) a trajectory keeps from a ray's hit point beyond the robot's radius.
MARGIN = 1.0
#: Grid side (px) of the navigation function.
FIELD_CELL = 8.0


class DynamicWindow(OnlineMethod):
    """The dynamic window approach: ``begin`` a scenario, then ``act`` every step."""

    def __init__(
        self,
        name: str = "dwa",
        lookahead: int = LOOKAHEAD,
        clearance_weight: float = CLEARANCE_WEIGHT,
    ) -> None:
        self.name = name
        self.lookahead = int(lookahead)
        self.clearance_weight = float(clearance_weight)

    def options(self) -> dict[str, Any]:
        return {
            "map": "the static map's navigation function (full) or none (sensed)",
            "lookahead": self.lookahead,
            "clearance_weight": self.clearance_weight,
        }

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        return local_knowledge(config, self.map_knowledge, "navigation function", "none")

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        self.scenario = scenario
        self.config = config
        self.knows_map = self.map_knowledge in ("auto", "full")
        self.field = goal_field(scenario, FIELD_CELL) if self.knows_map else None
        self.static = scenario.boxes if self.knows_map else np.zeros((0, 4))
        self.turns = np.arange(-math.ceil(math.pi / config.turn_angle), 0)
        self.turns = np.concatenate([[0], *zip(-self.turns[::-1], self.turns[::-1])])
        self.scored = 0
        self.decisions = 0
        self.offsets = ray_angles(config.n_rays, config.lidar_fov)
        #: On the unicycle, the dynamic window in velocity space (the paper's own), its arcs
        #: kept the primitives' margin off everything.
        self.window = (
            VelocityWindow(config, scenario.robot_radius + MARGIN, scenario.arena, self._to_goal)
            if config.kind.continuous
            else None
        )
        #: On the unicycle without the map, among static obstacles: every point its rays have
        #: hit (one a 2 px cell), since its arcs, longer than a primitive's step, can pass a
        #: corner that the rays of the moment miss between them.
        static = config.moving_obstacles == 0
        self.remembers = config.kind.continuous and not self.knows_map and static
        self.seen: dict[tuple[int, int], tuple[float, float]] = {}
        #: Among pedestrians: the hits that move, each with its velocity (constant over the
        #: lookahead).
        self.tracks = MoverTracks(config.dt) if config.pedestrians > 0 else None
        self.planning_time_s = 0.0

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> Any:
        started = time.perf_counter()
        obstacles = self._obstacles(pose, observation)
        if self.window is not None:
            v, omega = self.window.choose(
                pose, observed_velocity(observation, self.config), obstacles
            )
            action: Any = velocity_action(self.config, v, omega)
        else:
            action = self._choose(pose, obstacles)
        self.planning_time_s += time.perf_counter() - started
        self.decisions += 1
        return action

    def _obstacles(self, pose: tuple[float, float, float], observation: np.ndarray) -> np.ndarray:
        """The rectangles it knows and the points its rays hit now, as boxes."""
        cfg = self.config
        ranges = ray_distances(observation, cfg.n_rays, cfg.ray_range, cfg.kind.features)
        hit = ranges < cfg.ray_range - 1e-6
        angles = pose[2] + self.offsets[hit]
        points = np.column_stack(
            [pose[0] + ranges[hit] * np.cos(angles), pose[1] + ranges[hit] * np.sin(angles)]
        )
        if self.remembers:
            for px, py in points:
                self.seen.setdefault((int(px // 2), int(py // 2)), (px, py))
            # Only what an arc of the window can reach: its longest, the radius and a margin.
            known = np.array(list(self.seen.values())).reshape(-1, 2)
            reach = self.window.reach + 2 * self.scenario.robot_radius
            near = np.hypot(known[:, 0] - pose[0], known[:, 1] - pose[1]) <= reach
            points = known[near]
        if self.tracks is not None:
            return np.ascontiguousarray(np.vstack([self.static, self._predicted(points)]))
        return np.ascontiguousarray(np.vstack([self.static, np.hstack([points, points])]))

    def _predicted(self, points: np.ndarray) -> np.ndarray:
        """The hits as boxes, each that moves grown to the path it sweeps at its velocity over
        the lookahead: what a trajectory of the window must not cross (the constant-velocity
        prediction of the dynamic window among people)."""
        if self.knows_map and len(points):
            loose = unexplained(points, self.static, self.scenario.arena)
        else:
            loose = np.ones(len(points), dtype=bool)
        assert self.tracks is not None
        self.tracks.update(points[loose])
        moving = self.tracks.points + self.lookahead * self.tracks.velocities
        sweeps = np.hstack(
            [np.minimum(self.tracks.points, moving), np.maximum(self.tracks.points, moving)]
        )
        still = points[~loose]
        return np.vstack([np.hstack([still, still]), sweeps])

    def _choose(self, pose: tuple[float, float, float], obstacles: np.ndarray) -> int:
        x, y, heading = pose
        cfg = self.config
        radius = self.scenario.robot_radius + MARGIN
        width, height = self.scenario.arena
        here = self._to_goal(x, y)
        best, best_turn = -math.inf, 1
        for k in self.turns:
            h = heading + k * cfg.turn_angle
            dx, dy = math.cos(h), math.sin(h)
            room = disc_travel(x, y, dx, dy, radius, obstacles, len(obstacles), width, height)
            travel = min(self.lookahead * cfg.forward_step, max(room, 0.0))
            self.scored += 1
            if travel < cfg.forward_step:
                continue  # not even one step: no trajectory this way
            ex, ey = x + travel * dx, y + travel * dy
            steps = abs(int(k)) + math.ceil(travel / cfg.forward_step)
            clear = disc_clearance((ex, ey), self.scenario.robot_radius, obstacles, (width, height))
            score = (here - self._to_goal(ex, ey)) / steps
            score += self.clearance_weight * min(clear, CLEARANCE_CAP)
            if score > best + 1e-9:
                best, best_turn = score, int(k)
        if best == -math.inf:
            return 1  # nowhere to go: turn in place and look again
        if best_turn == 0:
            return 0
        return 1 if best_turn > 0 else 2

    def _to_goal(self, x: float, y: float) -> float:
        gx, gy = self.scenario.goal
        straight = math.hypot(gx - x, gy - y)
        if self.field is None:
            return straight
        value = field_distance(self.field, FIELD_CELL, x, y)
        return value if math.isfinite(value) else straight + 1e6

    def statistics(self) -> dict[str, Any]:
        scored = self.scored + (self.window.scored if self.window is not None else 0)
        return {
            "nodes_expanded": scored,
            "replans": self.decisions,
            "planning_time_s": self.planning_time_s,
        }
