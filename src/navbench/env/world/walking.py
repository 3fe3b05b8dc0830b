"""Where pedestrians walk: their starts and goals, and the way each takes between them.

A scenario's pedestrians are drawn from its own stream
(:data:`navbench.env.sensing.noise.PEDESTRIANS`)
in one of three layouts (``EnvConfig.pedestrian_layout``):

- ``circle``: CrowdNav's circle crossing. Each starts on a circle round the arena's centre
  (radius: half the arena's smaller side, less a pedestrian's diameter) and walks to the
  opposite point, both jittered by up to a radius.
- ``square``: CrowdNav's square crossing. Each starts in the left or the right quarter of the
  arena and walks to a point drawn in the opposite quarter.
- ``free``: start and goal drawn from the map's free space, at least a third of the arena's
  diagonal apart.

A start is kept only where the pedestrian's disc is clear of every rectangle and wall by a px,
of every other pedestrian, and of the robot's start by the robot's radius, a pedestrian's
diameter and two of its strides; a goal only where its disc is clear of the static map by a
radius and, among rectangles, the goal can be reached from the start.

**The way.** In open space a pedestrian walks the straight line. Among rectangles it descends
the geodesic distance to its goal for its own disc (:mod:`navbench.env.world.geodesic`, on cells of
half its radius): the way a person takes round the furniture, while the crowd model does the
avoiding. At its goal it turns round and walks back to its start, and so on, so that the crowd
keeps moving however long the episode.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from navbench.compiled import kernel
from navbench.env.config import EnvConfig
from navbench.env.sensing.noise import PEDESTRIANS, noise_streams
from navbench.env.world import placement
from navbench.env.world.geodesic import (
    distance_field,
    field_direction,
    field_distance,
    free_cells,
)
from navbench.env.world.placement import (
    BLOCK_ATTEMPTS,
    DRAWS,
    EXHAUSTED,
    LAYOUTS,
    UNSURE,
    Doubles,
    next_pair,
)
from navbench.errors import InputError
from navbench.scenarios import Scenario

#: Attempts at placing one pedestrian before the map is declared too full for the count.
PLACE_ATTEMPTS = 500
#: Free space (px) a pedestrian's start keeps from the static map and from other pedestrians.
PLACE_GAP = 1.0


class Ways:
    """Each pedestrian's two ends (start and goal, px), which it walks to, and, among
    rectangles, the geodesic field to each end.

    Args:
        scenario: the map.
        config: the environment's configuration.

    Raises:
        InputError: when the map's free space cannot hold ``config.pedestrians``.
    """

    def __init__(self, scenario: Scenario, config: EnvConfig) -> None:
        self.scenario = scenario
        self.radius = config.pedestrian_radius_px
        self.cell = self.radius / 2
        #: The way keeps this far (px) from the rectangles, half a radius more than the disc:
        #: a way that grazes a corner leads ORCA's agents into it, where they stall.
        self.margin = 1.5 * self.radius
        self.open = not scenario.obstacles
        self._fields: dict[tuple[float, float], np.ndarray] = {}
        self._free: np.ndarray | None = None
        starts, goals = place(scenario, config, self._reachable)
        n = len(starts)
        #: ``(P, 2, 2)``: each one's start and goal.
        self.ends = np.array([starts, goals], dtype=np.float64).reshape(2, n, 2).transpose(1, 0, 2)
        #: Which end each walks to (1: its goal, 0: back to its start).
        self.heading = np.ones(n, dtype=np.int64)
        #: The step at which each first reached its goal (the social metrics' delay).
        self.arrived: list[int | None] = [None] * n
        to_goal = [] if self.open else [self._field(goal) for goal in goals]
        #: ``(P, 2, rows, cols)``: the geodesic distance to each end (``inf`` until needed;
        #: one cell in open space, where it is not).
        self.fields = np.full((n, 2, *(to_goal[0].shape if to_goal else (1, 1))), np.inf)
        for k, field in enumerate(to_goal):
            self.fields[k, 1] = field
        self._have = np.zeros((n, 2), dtype=np.bool_)
        self._have[:, 1] = True

    def targets(self) -> np.ndarray:
        """Where each walks to now, ``(P, 2)`` px."""
        return self.ends[np.arange(len(self.heading)), self.heading]

    def preferred(self, positions: np.ndarray, stride: float, arrival: float, step: int):
        """Each pedestrian's preferred displacement over the coming step (px): along its way at
        ``stride``, shorter where the end is nearer; one within ``arrival`` of its end turns
        round (and stands this step)."""
        out = np.zeros_like(positions)
        arrived = np.zeros(len(positions), dtype=np.bool_)
        descend(
            self.fields, self.heading, self.ends, self.cell, positions, stride, arrival,
            self.open, out, arrived,
        )  # fmt: skip
        self.turn_round(arrived, step)
        return out

    def turn_round(self, arrived: np.ndarray, step: int) -> None:
        """Those ``arrived`` at their end turn round to walk to the other (the first arrival
        at the goal is noted at ``step``), with its field once needed."""
        for k in np.flatnonzero(arrived):
            if self.heading[k] == 1 and self.arrived[k] is None:
                self.arrived[k] = step
            self.heading[k] = 1 - self.heading[k]
            if not self.open and not self._have[k, self.heading[k]]:
                end = self.heading[k]
                self.fields[k, end] = self._field(tuple(self.ends[k, end]))
                self._have[k, end] = True

    def _field(self, end: tuple[float, float]) -> np.ndarray:
        key = (float(end[0]), float(end[1]))
        if key not in self._fields:
            s = self.scenario
            if self._free is None:  # one grid of free cells serves every pedestrian's goals
                self._free = free_cells(s.boxes, s.arena, self.margin, self.cell)
            field = distance_field(
                s.boxes, s.arena, key, self.margin, self.cell, self.cell, self._free
            )
            self._fields[key] = field
        return self._fields[key]

    def _reachable(self, start: tuple[float, float], goal: tuple[float, float]) -> bool:
        if self.open:
            return True
        return math.isfinite(field_distance(self._field(goal), self.cell, *start))


@kernel
def descend(fields, heading, ends, cell, positions, stride, arrival, open_space, out, arrived):
    """Each pedestrian's step along its way, into ``out``; ``arrived`` marks those at their
    end (whose step is none). Straight toward the end in open space, or where the field has no
    value around."""
    for k in range(positions.shape[0]):
        out[k, 0] = out[k, 1] = 0.0
        arrived[k] = False
        x, y = positions[k, 0], positions[k, 1]
        tx, ty = ends[k, heading[k], 0], ends[k, heading[k], 1]
        straight = math.hypot(tx - x, ty - y)
        if straight <= arrival:
            arrived[k] = True
            continue
        dx, dy, left = (tx - x) / straight, (ty - y) / straight, straight
        if not open_space:
            field = fields[k, heading[k]]
            distance = field_distance(field, cell, x, y)
            ux, uy = field_direction(field, cell, x, y)
            if distance < np.inf and (ux != 0.0 or uy != 0.0):
                dx, dy, left = ux, uy, distance
        length = min(stride, left)
        out[k, 0] = dx * length
        out[k, 1] = dy * length


def place(scenario: Scenario, config: EnvConfig, reachable: Any = None) -> tuple[list, list]:
    """The pedestrians' starts and goals (px) for ``scenario``, from its own stream; a pair is
    kept only if ``reachable(start, goal)`` (when given). The attempts are drawn and tested in
    compiled code (:mod:`navbench.env.world.placement`), on the numbers Python would draw.

    Raises:
        InputError: when the free space cannot hold ``config.pedestrians`` of them.
    """
    (rng,) = noise_streams(scenario, 1, tag=PEDESTRIANS)
    radius = config.pedestrian_radius_px
    stride = config.pedestrian_speed * config.dt / config.metres_per_px
    keep_off = scenario.robot_radius + 2 * radius + 2 * stride
    apart = 2 * radius + PLACE_GAP
    layout = LAYOUTS[config.pedestrian_layout]
    doubles = Doubles(rng, DRAWS[layout])
    width, height = float(scenario.arena[0]), float(scenario.arena[1])
    far = math.hypot(width, height) / 3
    boxes = np.ascontiguousarray(scenario.boxes, dtype=np.float64).reshape(-1, 4)
    robot = np.asarray(scenario.start, dtype=np.float64)
    kept = np.zeros((config.pedestrians, 2))
    out = np.empty(4)
    starts: list[tuple[float, float]] = []
    goals: list[tuple[float, float]] = []
    attempt = 0  # the attempts drawn so far, every pedestrian's: the stream's position
    for n in range(config.pedestrians):
        last = attempt + PLACE_ATTEMPTS
        while attempt < last:
            stop = min(last, attempt + BLOCK_ATTEMPTS)
            attempt, status = next_pair(
                doubles.take(stop), attempt, stop, layout, width, height, radius, far,
                PLACE_GAP, boxes, boxes.shape[0], robot, keep_off, kept, n, apart,
                placement.UNSURE_BAND, out,
            )  # fmt: skip
            if status == EXHAUSTED:
                continue
            attempt += 1
            start, goal = (float(out[0]), float(out[1])), (float(out[2]), float(out[3]))
            if status == UNSURE and not (
                math.dist(start, scenario.start) >= keep_off
                and all(math.dist(start, s) >= apart for s in starts)
            ):
                continue
            if reachable is None or reachable(start, goal):
                starts.append(start)
                goals.append(goal)
                kept[n] = start
                break
        else:
            raise InputError(
                f"pedestrians={config.pedestrians}: only {len(starts)} of pedestrian_radius="
                f"{config.pedestrian_radius:g} m fit in scenario {scenario.id!r} "
                f"({config.pedestrian_layout} layout); use fewer or smaller"
            )
    return starts, goals


def check_pedestrians_fit(scenarios: Any, config: EnvConfig) -> None:
    """Refuse, before any episode, a suite on some map of which ``config``'s pedestrians do not
    fit.

    Raises:
        InputError: naming the scenario and the count.
    """
    if config.pedestrians == 0:
        return
    for scenario in scenarios:
        place(scenario, config)
