"""``mppi``: Model Predictive Path Integral control (Williams et al. 2017) of the unicycle.

The controller is the ``pytorch-mppi`` package's :class:`pytorch_mppi.MPPI`; this module gives
it the robot's model and a cost. Each control period it samples ``samples`` sequences of
``horizon`` velocity commands around its nominal one, rolls each out through the model, and
weights them by ``exp(-cost / temperature)``.

- **The model** is the environment's own unicycle: the command ``(a, b)`` in ``[-1, 1]^2``
  scaled to ``(v, omega)`` and granted within the acceleration limits
  (:func:`navbench.env.robot.unicycle.command_velocity`, in torch), then an exact arc over ``dt``.
- **The cost** of a state: the *plan*'s cost-to-go, the navigation function of the known map
  (the geodesic distance to the goal; the straight distance on a sensed map), in periods of
  travel at full speed; a *collision* cost where the disc overlaps an obstacle and a
  *proximity* cost within ``proximity`` of one, by the static map's distance field (or, on a
  sensed map, the distance field of every point its rays have hit), and by the points its rays
  hit now that the static map does not explain, each cluster of them predicted at constant
  velocity (estimated from their centroids step to step): the moving obstacles.
- **A collision check** of the command it returns, as Regulated Pure Pursuit has
  (:mod:`navbench.controllers.pure_pursuit`): the granted arc must leave room to brake, else the
  best sampled first command that does is taken, else the robot brakes and turns.

Randomness: the samples come from torch's generator, seeded by the scenario at ``begin``, so
the same scenario gives the same rows in any worker. ``nodes_expanded`` counts the rolled-out
samples, ``replans`` the decisions, ``planning_time_s`` their time (``decision_time_s`` in the
rows is the time per step).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from navbench.compiled import kernel
from navbench.controllers.pure_pursuit import Brakes, observed_velocity
from navbench.controllers.ray_tracks import MoverTracks, local_knowledge, unexplained
from navbench.env.config import EnvConfig
from navbench.env.layout import ray_distances
from navbench.env.parameters import parameter_vector
from navbench.env.sensing.noise import scenario_key
from navbench.env.sensing.observation import ray_angles
from navbench.env.world.geodesic import distance_field, field_distance
from navbench.errors import InputError
from navbench.geometry import clearance
from navbench.methods import OnlineMethod
from navbench.scenarios import Scenario
from navbench.validation import check_count, check_positive

#: Grid side (px) of the cost's navigation function and distance fields.
COST_CELL = 4.0
#: Stream tag of the samples' seed (see :func:`navbench.env.sensing.noise.scenario_key`).
MPPI_SEED = 9


@dataclass(frozen=True)
class MppiSettings:
    """MPPI's settings: the sampler's, then the cost's weights."""

    samples: int = 256
    """Command sequences sampled each period (K)."""
    horizon: int = 12
    """Periods each sequence looks ahead (T)."""
    temperature: float = 1.0
    """The path integral's temperature (lambda): lower follows the best sample more closely."""
    noise_speed: float = 0.5
    """Standard deviation of the sampled speed command (of its [-1, 1] range)."""
    noise_turn: float = 0.6
    """Standard deviation of the sampled turn command."""
    collision_cost: float = 1000.0
    """Cost of a state whose disc overlaps an obstacle."""
    proximity: float = 0.05
    """Clearance (m) under which a state pays in proportion."""
    proximity_cost: float = 2.0
    """The proximity cost at contact."""

    def __post_init__(self) -> None:
        for name in ("samples", "horizon"):
            check_count(f"mppi.{name}", getattr(self, name))
        for name in ("temperature", "noise_speed", "noise_turn", "proximity"):
            check_positive(f"mppi.{name}", getattr(self, name))


class Mppi(OnlineMethod):
    """MPPI as an online method: ``begin`` a scenario, then ``act`` every step."""

    settings_type = MppiSettings

    def __init__(self, name: str = "mppi", settings: MppiSettings | None = None) -> None:
        self.name = name
        self.settings = settings or MppiSettings()

    def options(self) -> dict[str, Any]:
        s = self.settings
        return {
            "map": "the static map's navigation function and distance field (full) or its "
            "rays' hits (sensed)",
            "controller": "pytorch-mppi",
            "samples": s.samples,
            "horizon": s.horizon,
            "temperature": s.temperature,
        }

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        given = local_knowledge(
            config, self.map_knowledge, "navigation function and distance field", "sensed"
        )
        return {**given, "movers": "predicted at constant velocity from the rays"}

    def refuses(self, config: EnvConfig) -> str | None:
        if config.kind.continuous:
            return None
        return "commands the unicycle's velocities; run it with --env action=unicycle"

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        import torch
        from pytorch_mppi import MPPI

        if not config.kind.continuous:
            raise InputError(
                "mppi drives the unicycle's velocity commands; run it with --env action=unicycle"
            )
        torch.set_num_threads(1)
        torch.manual_seed(scenario_key(scenario, MPPI_SEED) % (2**63))
        self.torch = torch
        self.scenario, self.config = scenario, config
        self.params = parameter_vector(config)
        # A half-pixel margin beyond one period and the braking, as the pursuit keeps.
        self.brakes = Brakes(
            config, scenario, config.a_max / config.metres_per_px, 0.5, self.params
        )
        self.knows_map = self.map_knowledge in ("auto", "full")
        self.offsets = ray_angles(config.n_rays, config.lidar_fov)
        self.cost_map = CostMap(scenario, config, self.knows_map, torch)
        self.movers = MoverTracks(config.dt)
        s = self.settings
        self.controller = MPPI(
            self._dynamics,
            self._cost,
            nx=5,
            noise_sigma=torch.diag(
                torch.tensor([s.noise_speed**2, s.noise_turn**2], dtype=torch.float64)
            ),
            num_samples=s.samples,
            horizon=s.horizon,
            lambda_=s.temperature,
            u_min=torch.tensor([-1.0, -1.0], dtype=torch.float64),
            u_max=torch.tensor([1.0, 1.0], dtype=torch.float64),
            step_dependent_dynamics=True,
        )
        self.decisions = 0
        self.planning_time_s = 0.0

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> np.ndarray:
        started = time.perf_counter()
        cfg = self.config
        velocity = observed_velocity(observation, cfg)
        ranges = ray_distances(observation, cfg.n_rays, cfg.ray_range, cfg.kind.features)
        hit = ranges < cfg.ray_range - 1e-6
        angles = pose[2] + self.offsets[hit]
        points = np.column_stack(
            [pose[0] + ranges[hit] * np.cos(angles), pose[1] + ranges[hit] * np.sin(angles)]
        )
        loose = self.cost_map.sense(points)
        self.movers.update(loose)
        state = self.torch.tensor([*pose, *velocity], dtype=self.torch.float64)
        command = self.controller.command(state).numpy()
        action = self._checked(pose, velocity, command, points)
        self.planning_time_s += time.perf_counter() - started
        self.decisions += 1
        return action

    def statistics(self) -> dict[str, Any]:
        return {
            "nodes_expanded": self.decisions * self.settings.samples,
            "replans": self.decisions,
            "planning_time_s": self.planning_time_s,
        }

    # -- the model and the cost, in torch ------------------------------------------------

    def _dynamics(self, state: Any, u: Any, t: int) -> Any:
        torch, cfg = self.torch, self.config
        x, y, heading, v, omega = state.unbind(-1)
        a, b = u.clamp(-1.0, 1.0).unbind(-1)
        v_min, v_max = cfg.v_min / cfg.metres_per_px, cfg.v_max / cfg.metres_per_px
        reach_v = cfg.a_max / cfg.metres_per_px * cfg.dt
        reach_w = cfg.alpha_max * cfg.dt
        v_cmd = v_min + 0.5 * (a + 1.0) * (v_max - v_min)
        v_new = torch.minimum(torch.maximum(v_cmd, v - reach_v), v + reach_v)
        w_cmd = b * cfg.omega_max
        w_new = torch.minimum(torch.maximum(w_cmd, omega - reach_w), omega + reach_w)
        turn = w_new * cfg.dt
        new_heading = heading + turn
        # The exact arc: chord of length 2 R sin(turn / 2) along the mean heading.
        half = 0.5 * turn
        sinc = torch.where(half.abs() > 1e-9, torch.sin(half) / half, torch.ones_like(half))
        chord = v_new * cfg.dt * sinc
        mid = heading + half
        return torch.stack(
            [x + chord * torch.cos(mid), y + chord * torch.sin(mid), new_heading, v_new, w_new],
            dim=-1,
        )

    def _cost(self, state: Any, u: Any, t: int) -> Any:
        s, cfg = self.settings, self.config
        x, y = state[:, 0], state[:, 1]
        step = cfg.v_max / cfg.metres_per_px * cfg.dt
        to_go = self.cost_map.to_goal(x, y) / step
        room = self.cost_map.room(x, y)
        predicted = self.movers.predicted(t + 1)
        if predicted.shape[0]:
            pts = self.torch.as_tensor(predicted)
            gap = self.torch.cdist(state[:, :2], pts).min(dim=1).values
            room = self.torch.minimum(room, gap)
        room = room - self.scenario.robot_radius
        near = s.proximity / cfg.metres_per_px
        proximity = s.proximity_cost * (1.0 - room / near).clamp(0.0, 1.0)
        collision = s.collision_cost * (room < 0.0).to(state.dtype)
        return to_go + proximity + collision

    # -- the collision check ---------------------------------------------------------------

    def _checked(
        self,
        pose: tuple[float, float, float],
        velocity: tuple[float, float],
        command: np.ndarray,
        points: np.ndarray,
    ) -> np.ndarray:
        """``command``, if its granted arc leaves room to brake; else the best-weighted
        sampled first command that does; else a brake and a turn."""
        obstacles = np.vstack([self.cost_map.boxes, np.hstack([points, points])])
        if self._free(pose, velocity, command, obstacles):
            return command
        controller = self.controller
        order = self.torch.argsort(controller.omega, descending=True)[:32]
        firsts = (controller.U[0] + controller.noise[order, 0]).clamp(-1.0, 1.0).numpy()
        for candidate in firsts:
            if self._free(pose, velocity, candidate, obstacles):
                return candidate
        gx, gy = self.scenario.goal
        side = math.remainder(math.atan2(gy - pose[1], gx - pose[0]) - pose[2], 2 * math.pi)
        return self.config.kind.turn_action(self.config, 1.0 if side > 0 else -1.0)

    def _free(self, pose, velocity, command, obstacles) -> bool:
        return self.brakes.clear(pose, velocity, command, obstacles)


class CostMap:
    """The cost's fields on a :data:`COST_CELL` grid: the navigation function, and the
    distance to the nearest obstacle (the static map's, or every ray hit so far)."""

    def __init__(self, scenario: Scenario, config: EnvConfig, knows_map: bool, torch: Any) -> None:
        self.torch = torch
        self.scenario = scenario
        width, height = scenario.arena
        self.cols, self.rows = math.ceil(width / COST_CELL), math.ceil(height / COST_CELL)
        xs = (np.arange(self.cols) + 0.5) * COST_CELL
        ys = (np.arange(self.rows) + 0.5) * COST_CELL
        self.boxes = scenario.boxes if knows_map else np.zeros((0, 4))
        if knows_map:
            field = distance_field(scenario.boxes, scenario.arena, scenario.goal,
                                   scenario.robot_radius, scenario.goal_radius, 8.0)  # fmt: skip
            nav = np.empty((self.rows, self.cols))
            _field_grid(field, 8.0, xs, ys, nav)
            finite = nav[np.isfinite(nav)]
            nav[~np.isfinite(nav)] = (finite.max() if finite.size else 0.0) + 1000.0
        else:
            gx, gy = scenario.goal
            nav = np.hypot(xs[None, :] - gx, ys[:, None] - gy)
        self.nav = torch.as_tensor(nav)
        # Distance from each cell centre to the nearest rectangle or wall, less the half cell
        # diagonal, so the lookup never overstates the room.
        static = np.empty((self.rows, self.cols))
        _clearance_grid(np.ascontiguousarray(self.boxes), width, height, xs, ys, static)
        self._static = static - COST_CELL / math.sqrt(2)
        self.hits = np.zeros((self.rows, self.cols), dtype=bool)
        self.sensed_map = not knows_map
        self.space = torch.as_tensor(self._static)

    def sense(self, points: np.ndarray) -> np.ndarray:
        """Take in the points the rays hit now; returns those the static map does not explain
        (all of them on a sensed map: there, they also join the distance field)."""
        if not len(points):
            return points
        if self.sensed_map:
            self._remember(points)
            return points
        return points[unexplained(points, self.boxes, self.scenario.arena)]

    def _remember(self, points: np.ndarray) -> None:
        from scipy.ndimage import distance_transform_edt

        cols = np.clip((points[:, 0] // COST_CELL).astype(int), 0, self.cols - 1)
        rows = np.clip((points[:, 1] // COST_CELL).astype(int), 0, self.rows - 1)
        if self.hits[rows, cols].all():
            return
        self.hits[rows, cols] = True
        seen = distance_transform_edt(~self.hits) * COST_CELL - COST_CELL
        self.space = self.torch.as_tensor(np.minimum(self._static, seen))

    def _cell(self, x: Any, y: Any) -> tuple[Any, Any]:
        c = (x / COST_CELL).long().clamp(0, self.cols - 1)
        r = (y / COST_CELL).long().clamp(0, self.rows - 1)
        return r, c

    def to_goal(self, x: Any, y: Any) -> Any:
        r, c = self._cell(x, y)
        return self.nav[r, c]

    def room(self, x: Any, y: Any) -> Any:
        r, c = self._cell(x, y)
        return self.space[r, c]


@kernel
def _field_grid(field, cell, xs, ys, out):
    """The navigation function at every ``(xs[c], ys[r])``, into ``out``."""
    for r in range(ys.shape[0]):
        for c in range(xs.shape[0]):
            out[r, c] = field_distance(field, cell, xs[c], ys[r])


@kernel
def _clearance_grid(boxes, width, height, xs, ys, out):
    """The distance from every ``(xs[c], ys[r])`` to the nearest box or wall, into ``out``."""
    for r in range(ys.shape[0]):
        for c in range(xs.shape[0]):
            out[r, c] = clearance(xs[c], ys[r], 0.0, boxes, boxes.shape[0], width, height)
