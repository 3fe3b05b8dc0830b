"""The compiled step: dynamics, sensing and reward for N robots at once.

This is the environment's one hot path. :class:`RobotBatch` keeps the state of N robots as
arrays, and :func:`step_batch` advances all of them in one numba call. The single environment is
a batch of one, so single and batched environments share every line of physics and give
bit-identical results.

Forward motion is swept: the disc travels along its heading until it would touch a rectangle or a
wall (an exact time of impact, see :func:`navbench.geometry.disc_travel`). If the contact comes
before the full step, the robot stops at the contact point and the episode ends in a collision;
it never overlaps an obstacle and never tunnels through one, whatever the step length. The
thesis instead clamped forward motion when clearance was short, which hides collisions.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.env.config import REWARD_TERMS, EnvConfig
from navbench.env.culling import exact_clearance, refresh_near
from navbench.env.geodesic import distance_field, field_direction, field_distance
from navbench.env.noise import noise_streams
from navbench.env.parameters import (
    NOISE_CHUNK,
    P_CELL,
    P_DROPOUT,
    P_FORWARD,
    P_GEODESIC,
    P_HEADING,
    P_MAX_STEPS,
    P_NOISY,
    P_RANGE,
    P_RAY_NOISE,
    P_STEP_NOISE,
    P_TURN,
    P_TURN_NOISE,
    W_ALIGNMENT,
    W_CLEARANCE_MARGIN,
    W_COLLISION,
    W_DIRECTIONAL,
    W_DIRECTIONAL_THRESHOLD,
    W_GEODESIC_HEADING,
    W_GOAL,
    W_OSCILLATION,
    W_PROGRESS,
    W_SAFETY,
    W_SAFETY_THRESHOLD,
    W_TIME_FORWARD,
    W_TIME_TURN,
)
from navbench.geometry import disc_travel, ray_distance
from navbench.scenarios import Scenario

#: Outcome codes of :attr:`RobotBatch.outcome`.
RUNNING, GOAL, COLLISION, TIMEOUT = 0, 1, 2, 3
OUTCOME_NAMES = {GOAL: "goal", COLLISION: "collision", TIMEOUT: "timeout"}

#: A robot that makes contact is left this far short of it, so floating point never puts the
#: disc a hair inside an obstacle.
CONTACT_GAP = 1e-6

N_TERMS = len(REWARD_TERMS)
TWO_PI = 2.0 * math.pi


@numba.njit(cache=True)
def _observe(i, pose, goal, geom, boxes, n_boxes, params, obs, noise, row):
    """Write robot ``i``'s observation row (its rays noisy when the configuration says so,
    from row ``row`` of its noise); returns its distance to the goal."""
    ray_range = params[P_RANGE]
    x = pose[i, 0]
    y = pose[i, 1]
    heading = pose[i, 2]
    width = geom[i, 0]
    height = geom[i, 1]
    gx = goal[i, 0] - x
    gy = goal[i, 1] - y
    dist = math.sqrt(gx * gx + gy * gy)
    obs[i, 0] = 2.0 * x / width - 1.0
    obs[i, 1] = 2.0 * y / height - 1.0
    obs[i, 2] = math.cos(heading)
    obs[i, 3] = math.sin(heading)
    obs[i, 4] = min(dist / math.sqrt(width * width + height * height), 1.0)
    if dist > 0.0:
        obs[i, 5] = gx / dist
        obs[i, 6] = gy / dist
    else:
        obs[i, 5] = 0.0
        obs[i, 6] = 0.0
    n_rays = obs.shape[1] - 7
    spacing = TWO_PI / n_rays
    for k in range(n_rays):
        angle = heading + k * spacing
        d = ray_distance(
            x, y, math.cos(angle), math.sin(angle), boxes[i], n_boxes[i], width, height, ray_range
        )
        if params[P_NOISY] != 0.0:
            if noise[i, row, n_rays + k] < params[P_DROPOUT]:
                d = ray_range
            else:
                d = min(max(d + params[P_RAY_NOISE] * noise[i, row, k], 0.0), ray_range)
        obs[i, 7 + k] = min(d / ray_range, 1.0)
    return dist


@numba.njit(cache=True)
def _potential(i, dist, pose, fields, params, previous):
    """The distance to the goal that the progress term measures: ``dist`` (straight), or the
    geodesic distance when it is on; ``previous`` where the field has no value (so a robot
    squeezed between grid cells gets no progress, rather than an infinite one)."""
    if params[P_GEODESIC] == 0.0:
        return dist
    value = field_distance(fields[i], params[P_CELL], pose[i, 0], pose[i, 1])
    return value if value < np.inf else previous


@numba.njit(cache=True)
def _aim(i, pose, fields, params, previous):
    """Cosine of the angle between robot ``i``'s heading and the way its shortest path to the
    goal leaves (only when the geodesic heading term is on: five field lookups a step are not
    free; ``previous`` where that way is undefined)."""
    if params[P_HEADING] == 0.0:
        return 0.0
    dx, dy = field_direction(fields[i], params[P_CELL], pose[i, 0], pose[i, 1])
    if dx == 0.0 and dy == 0.0:
        return previous
    return math.cos(pose[i, 2]) * dx + math.sin(pose[i, 2]) * dy


@numba.njit(cache=True)
def observe_row(
    i,
    pose,
    goal,
    geom,
    all_boxes,
    n_all,
    boxes,
    n_boxes,
    anchor,
    params,
    obs,
    fields,
    potential,
    clearances,
    noise,
):
    """Compute robot ``i``'s near set, observation, goal potential and clearance (after a
    reset)."""
    refresh_near(i, pose, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, True)
    dist = _observe(i, pose, goal, geom, boxes, n_boxes, params, obs, noise, 0)
    potential[i, 0] = _potential(i, dist, pose, fields, params, dist)
    potential[i, 1] = _aim(i, pose, fields, params, 0.0)
    clearances[i] = exact_clearance(
        i, pose[i, 0], pose[i, 1], geom, params, all_boxes, n_all, boxes, n_boxes, anchor
    )


@numba.njit(cache=True)
def _side_freedom(obs, i, first, last):
    total = 0.0
    for k in range(first, last + 1):
        total += obs[i, 7 + k]
    return total


@numba.njit(cache=True)
def step_batch(
    actions,
    pose,
    steps,
    prev_action,
    potential,
    all_boxes,
    n_all,
    boxes,
    n_boxes,
    anchor,
    goal,
    geom,
    params,
    weights,
    fields,
    obs,
    reward,
    terms,
    terminated,
    truncated,
    outcome,
    clearances,
    travelled,
    noise,
):
    """Advance every robot by its action; write observations, rewards and terms in place.
    Step ``s`` of an episode reads row ``s % NOISE_CHUNK`` of the robot's noise."""
    n_rays = obs.shape[1] - 7
    side = max(1, n_rays // 4)
    for i in range(actions.shape[0]):
        action = actions[i]
        x = pose[i, 0]
        y = pose[i, 1]
        heading = pose[i, 2]
        radius = geom[i, 2]
        # The directional heuristic judges the action against what the robot saw before it.
        front = obs[i, 7]
        left = _side_freedom(obs, i, 1, side)
        right = _side_freedom(obs, i, n_rays - side, n_rays - 1)

        refresh_near(i, pose, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, False)
        row = (steps[i] + 1) % NOISE_CHUNK
        collided = False
        moved = 0.0
        if action == 0:
            dx = math.cos(heading)
            dy = math.sin(heading)
            free = disc_travel(x, y, dx, dy, radius, boxes[i], n_boxes[i], geom[i, 0], geom[i, 1])
            moved = params[P_FORWARD]
            if params[P_NOISY] != 0.0:
                moved = max(moved + params[P_STEP_NOISE] * noise[i, row, 2 * n_rays], 0.0)
            if free <= moved:
                collided = True
                moved = max(free - CONTACT_GAP, 0.0)
            x += moved * dx
            y += moved * dy
        else:
            turn = params[P_TURN]
            if params[P_NOISY] != 0.0:
                turn += params[P_TURN_NOISE] * noise[i, row, 2 * n_rays + 1]
            heading += turn if action == 1 else -turn
            if heading >= math.pi:
                heading -= TWO_PI
            elif heading < -math.pi:
                heading += TWO_PI
        pose[i, 0] = x
        pose[i, 1] = y
        pose[i, 2] = heading
        steps[i] += 1
        travelled[i] = moved

        dist = _observe(i, pose, goal, geom, boxes, n_boxes, params, obs, noise, row)
        reached = dist <= geom[i, 3]

        now = _potential(i, dist, pose, fields, params, potential[i, 0])
        t_progress = weights[W_PROGRESS] * (potential[i, 0] - now)
        aim = _aim(i, pose, fields, params, potential[i, 1])
        t_time = -(weights[W_TIME_FORWARD] if action == 0 else weights[W_TIME_TURN])
        cos_error = 1.0
        if dist > 0.0:
            cos_error = obs[i, 2] * obs[i, 5] + obs[i, 3] * obs[i, 6]
        t_alignment = weights[W_ALIGNMENT] * cos_error
        t_alignment += weights[W_GEODESIC_HEADING] * (aim - potential[i, 1])
        nearest = 1.0
        for k in range(n_rays):
            nearest = min(nearest, obs[i, 7 + k])
        threshold = weights[W_SAFETY_THRESHOLD]
        t_safety = 0.0
        if nearest < threshold:
            t_safety = -weights[W_SAFETY] * (threshold - nearest) / threshold
        # The exact clearance sees a corner between two rays, which the rays may not.
        room = exact_clearance(i, x, y, geom, params, all_boxes, n_all, boxes, n_boxes, anchor)
        margin = weights[W_CLEARANCE_MARGIN]
        if room < margin:
            t_safety -= weights[W_SAFETY] * (margin - max(room, 0.0)) / margin
        t_directional = 0.0
        if front < weights[W_DIRECTIONAL_THRESHOLD]:
            if action == 0:
                t_directional = -weights[W_DIRECTIONAL]
            elif left != right:
                toward_freer = (action == 1) == (left > right)
                t_directional = weights[W_DIRECTIONAL] if toward_freer else -weights[W_DIRECTIONAL]
        t_oscillation = 0.0
        previous = prev_action[i]
        if (action == 1 and previous == 2) or (action == 2 and previous == 1):
            t_oscillation = -weights[W_OSCILLATION]
        t_terminal = 0.0
        if reached:
            t_terminal = weights[W_GOAL]
        elif collided:
            t_terminal = -weights[W_COLLISION]

        terms[i, 0] = t_progress
        terms[i, 1] = t_time
        terms[i, 2] = t_alignment
        terms[i, 3] = t_safety
        terms[i, 4] = t_directional
        terms[i, 5] = t_oscillation
        terms[i, 6] = t_terminal
        reward[i] = (
            t_progress
            + t_time
            + t_alignment
            + t_safety
            + t_directional
            + t_oscillation
            + t_terminal
        )

        terminated[i] = reached or collided
        truncated[i] = (not terminated[i]) and steps[i] >= params[P_MAX_STEPS]
        if reached:
            outcome[i] = GOAL
        elif collided:
            outcome[i] = COLLISION
        elif truncated[i]:
            outcome[i] = TIMEOUT
        else:
            outcome[i] = RUNNING
        prev_action[i] = action
        potential[i, 0] = now
        potential[i, 1] = aim
        clearances[i] = room


class RobotBatch:
    """The state of N robots, each in its own scenario, as arrays the compiled step updates.

    Attributes (N robots, K the largest obstacle count loaded so far, R rays):
        pose: ``(N, 3)`` centre x, y and heading.
        obs: ``(N, 7 + R)`` float32 observations.
        reward, terms: ``(N,)`` and ``(N, 7)`` reward of the last step and its terms.
        terminated, truncated, outcome: end-of-episode flags and outcome codes.
        clearances: ``(N,)`` free distance from the robot's surface to the nearest obstacle.
        travelled: ``(N,)`` distance driven in the last step.
    """

    def __init__(self, num_robots: int, config: EnvConfig) -> None:
        n = num_robots
        self.config = config
        self.params = np.array(
            [
                config.forward_step,
                config.turn_angle,
                config.ray_range,
                config.max_steps,
                float(config.reward.geodesic),
                config.reward.geodesic_cell,
                float(config.reward.geodesic and config.reward.geodesic_heading != 0.0),
                float(config.noisy),
                config.ray_noise,
                config.ray_dropout,
                config.motion_noise_step,
                config.motion_noise_turn,
            ],
            dtype=np.float64,
        )
        self.weights = config.reward.as_array()
        self.pose = np.zeros((n, 3))
        self.steps = np.zeros(n, dtype=np.int64)
        self.prev_action = np.full(n, -1, dtype=np.int64)
        # Per robot: the goal distance progress is measured in, and the cosine _aim gives.
        self.potential = np.zeros((n, 2))
        # Every rectangle of each robot's map, and the near set the kernel tests (the same
        # rectangles on small maps; see refresh_near).
        self.all_boxes = np.zeros((n, 8, 4))
        self.n_all = np.zeros(n, dtype=np.int64)
        self.boxes = np.zeros((n, 8, 4))
        self.n_boxes = np.zeros(n, dtype=np.int64)
        self.anchor = np.zeros((n, 2))
        self.goal = np.zeros((n, 2))
        self.geom = np.ones((n, 4))
        self.obs = np.zeros((n, config.observation_size), dtype=np.float32)
        self.reward = np.zeros(n)
        self.terms = np.zeros((n, N_TERMS))
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.truncated = np.zeros(n, dtype=np.bool_)
        self.outcome = np.zeros(n, dtype=np.int8)
        self.clearances = np.zeros(n)
        self.travelled = np.zeros(n)
        # One geodesic distance field per robot when progress is geodesic (see _load_field).
        self.fields = np.zeros((n, 1, 1))
        # Per robot: the next steps' noise (ray normals, dropout uniforms, step and turn
        # normals), drawn from its scenario's streams; one empty row when nothing is noisy.
        width = 2 * config.n_rays + 2
        self.noise = np.zeros((n, NOISE_CHUNK if config.noisy else 1, width))
        self._streams: list[tuple[np.random.Generator, ...] | None] = [None] * n

    def _load_field(self, row: int, scenario: Scenario) -> None:
        field = distance_field(
            scenario.boxes,
            scenario.arena,
            scenario.goal,
            scenario.robot_radius,
            scenario.goal_radius,
            self.config.reward.geodesic_cell,
        )
        rows = max(field.shape[0], self.fields.shape[1])
        cols = max(field.shape[1], self.fields.shape[2])
        if (rows, cols) != self.fields.shape[1:]:
            # A larger arena than any loaded so far: grow, keeping the other rows' fields. A
            # smaller one sits in the corner, padded with inf, which lookups skip.
            grown = np.full((self.fields.shape[0], rows, cols), np.inf)
            grown[:, : self.fields.shape[1], : self.fields.shape[2]] = self.fields
            self.fields = grown
        self.fields[row] = np.inf
        self.fields[row, : field.shape[0], : field.shape[1]] = field

    def load(self, row: int, scenario: Scenario) -> None:
        """Place robot ``row`` at the start of ``scenario`` and compute its first observation."""
        boxes = scenario.boxes
        if boxes.shape[0] > self.all_boxes.shape[1]:
            self.all_boxes = _grown(self.all_boxes, boxes.shape[0])
            self.boxes = _grown(self.boxes, boxes.shape[0])
        self.all_boxes[row, : boxes.shape[0]] = boxes
        self.n_all[row] = boxes.shape[0]
        self.boxes[row, : boxes.shape[0]] = boxes
        self.n_boxes[row] = boxes.shape[0]
        heading = math.remainder(scenario.start_heading, 2 * math.pi)
        if heading >= math.pi:
            heading -= 2 * math.pi
        self.pose[row] = (scenario.start[0], scenario.start[1], heading)
        self.goal[row] = scenario.goal
        self.geom[row] = (
            scenario.arena_width,
            scenario.arena_height,
            scenario.robot_radius,
            scenario.goal_radius,
        )
        self.steps[row] = 0
        self.prev_action[row] = -1
        self.terminated[row] = False
        self.truncated[row] = False
        self.outcome[row] = RUNNING
        self.terms[row] = 0.0
        self.reward[row] = 0.0
        self.travelled[row] = 0.0
        if self.config.reward.geodesic:
            self._load_field(row, scenario)
        if self.config.noisy:
            self._streams[row] = noise_streams(scenario, 4)
            self._draw_noise(row)
        observe_row(
            row,
            self.pose,
            self.goal,
            self.geom,
            self.all_boxes,
            self.n_all,
            self.boxes,
            self.n_boxes,
            self.anchor,
            self.params,
            self.obs,
            self.fields,
            self.potential,
            self.clearances,
            self.noise,
        )

    def _draw_noise(self, row: int) -> None:
        """The next ``NOISE_CHUNK`` steps of robot ``row``'s noise, each source from its own
        stream, so a method meets the same draws whatever it does."""
        rays, dropout, step, turn = self._streams[row]
        n = self.config.n_rays
        chunk = self.noise[row]
        chunk[:, :n] = rays.standard_normal((NOISE_CHUNK, n))
        chunk[:, n : 2 * n] = dropout.random((NOISE_CHUNK, n))
        chunk[:, 2 * n] = step.standard_normal(NOISE_CHUNK)
        chunk[:, 2 * n + 1] = turn.standard_normal(NOISE_CHUNK)

    def step(self, actions: np.ndarray) -> None:
        """Advance every robot by one action (``0`` forward, ``1`` left, ``2`` right)."""
        if self.config.noisy:
            for row in np.flatnonzero((self.steps + 1) % NOISE_CHUNK == 0):
                self._draw_noise(int(row))
        step_batch(
            actions,
            self.pose,
            self.steps,
            self.prev_action,
            self.potential,
            self.all_boxes,
            self.n_all,
            self.boxes,
            self.n_boxes,
            self.anchor,
            self.goal,
            self.geom,
            self.params,
            self.weights,
            self.fields,
            self.obs,
            self.reward,
            self.terms,
            self.terminated,
            self.truncated,
            self.outcome,
            self.clearances,
            self.travelled,
            self.noise,
        )


def _grown(boxes: np.ndarray, count: int) -> np.ndarray:
    """``boxes`` (N, K, 4) with room for ``count`` rectangles per robot, rows kept."""
    grown = np.zeros((boxes.shape[0], count, 4))
    grown[:, : boxes.shape[1]] = boxes
    return grown
