"""The compiled step: dynamics, sensing and reward for N robots at once.

This is the environment's one hot path. :class:`RobotBatch` keeps the state of N robots as
arrays, and :func:`step_batch` advances all of them in one numba call. The single environment is
a batch of one, so single and batched environments share every line of physics and give
bit-identical results.

Forward motion is swept: the disc travels along its heading until it would touch a rectangle or a
wall (an exact time of impact, see :func:`navbench.geometry.disc_travel`). If the contact comes
before the full step, the robot stops at the contact point and the episode ends in a collision;
it never overlaps an obstacle and never tunnels through one, whatever the step length. The
thesis instead clamped forward motion when clearance was short, which hides collisions. Moving
obstacles (:mod:`navbench.env.movers`) advance in the same step, and the robot's contact with
them is swept in relative motion: the step stops at the first contact with either kind.

What the robot senses is :mod:`navbench.env.observation`; noise is drawn by step and source
from the scenario's key (:mod:`navbench.env.noise`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from navbench.compiled import kernel
from navbench.config import InputError
from navbench.env import movers as moving
from navbench.env.config import REWARD_TERMS, EnvConfig
from navbench.env.culling import refresh_near
from navbench.env.geodesic import distance_field
from navbench.env.motion import drive
from navbench.env.noise import (
    ENV_NOISE,
    MOVERS,
    scenario_key,
)
from navbench.env.observation import aim, clearance_of, observe, observe_row, potential, ray_table
from navbench.env.parameters import (
    P_MAX_STEPS,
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
from navbench.scenarios import Scenario

#: Outcome codes of :attr:`RobotBatch.outcome`.
RUNNING, GOAL, COLLISION, TIMEOUT = 0, 1, 2, 3
OUTCOME_NAMES = {GOAL: "goal", COLLISION: "collision", TIMEOUT: "timeout"}

N_TERMS = len(REWARD_TERMS)


@kernel
def _side_freedom(obs, i, first, last):
    total = 0.0
    for k in range(first, last + 1):
        total += obs[i, 7 + k]
    return total


@kernel
def step_batch(
    actions,
    pose,
    steps,
    prev_action,
    potentials,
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
    keys,
    movers,
    n_movers,
    velocity,
    seg,
    ends,
    rays,
):
    """Advance every robot (and its moving obstacles) by its action; write observations,
    rewards and terms in place. Step ``s`` of an episode draws noise ``s`` of the robot's key."""
    n_rays = obs.shape[1] - 7
    side = max(1, n_rays // 4)
    world = (all_boxes, n_all, movers, n_movers, velocity)
    for i in range(actions.shape[0]):
        action = actions[i]
        # The directional heuristic judges the action against what the robot saw before it.
        front = obs[i, 7]
        left = _side_freedom(obs, i, 1, side)
        right = _side_freedom(obs, i, n_rays - side, n_rays - 1)

        refresh_near(i, pose, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, False)
        counter = steps[i] + 1
        collided, moved = drive(
            i, action, pose, geom, params, boxes, n_boxes, keys, counter, world, seg, ends
        )
        x = pose[i, 0]
        y = pose[i, 1]
        steps[i] += 1
        travelled[i] = moved

        dist = observe(
            i, pose, goal, geom, boxes, n_boxes, movers, n_movers, params, obs, keys, counter, rays
        )
        reached = dist <= geom[i, 3]

        now = potential(i, dist, pose, fields, params, potentials[i, 0])
        t_progress = weights[W_PROGRESS] * (potentials[i, 0] - now)
        heading_aim = aim(i, pose, fields, params, potentials[i, 1])
        t_time = -(weights[W_TIME_FORWARD] if action == 0 else weights[W_TIME_TURN])
        cos_error = 1.0
        if dist > 0.0:
            cos_error = obs[i, 2] * obs[i, 5] + obs[i, 3] * obs[i, 6]
        t_alignment = weights[W_ALIGNMENT] * cos_error
        t_alignment += weights[W_GEODESIC_HEADING] * (heading_aim - potentials[i, 1])
        nearest = 1.0
        for k in range(n_rays):
            nearest = min(nearest, obs[i, 7 + k])
        threshold = weights[W_SAFETY_THRESHOLD]
        t_safety = 0.0
        if nearest < threshold:
            t_safety = -weights[W_SAFETY] * (threshold - nearest) / threshold
        # The exact clearance sees a corner between two rays, which the rays may not.
        room = clearance_of(
            i, x, y, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, movers, n_movers
        )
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
        potentials[i, 0] = now
        potentials[i, 1] = heading_aim
        clearances[i] = room


class RobotBatch:
    """The state of N robots, each in its own scenario, as arrays the compiled step updates.

    Attributes (N robots, K the largest obstacle count loaded so far, M moving obstacles, R
    rays):
        pose: ``(N, 3)`` centre x, y and heading.
        obs: ``(N, 7 + R)`` float32 observations.
        reward, terms: ``(N,)`` and ``(N, 7)`` reward of the last step and its terms.
        terminated, truncated, outcome: end-of-episode flags and outcome codes.
        clearances: ``(N,)`` free distance from the robot's surface to the nearest obstacle.
        travelled: ``(N,)`` distance driven in the last step.
        movers, velocity: ``(N, M, 4)`` boxes and ``(N, M, 2)`` velocities (px per step) of
            the moving obstacles.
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
                0.5 * config.obstacle_size,
            ],
            dtype=np.float64,
        )
        self.weights = config.reward.as_array()
        self.pose = np.zeros((n, 3))
        self.steps = np.zeros(n, dtype=np.int64)
        self.prev_action = np.full(n, -1, dtype=np.int64)
        # Per robot: the goal distance progress is measured in, and the cosine `aim` gives.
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
        # Per robot: the key its noise is drawn from (see navbench.env.noise).
        self.keys = np.zeros(n, dtype=np.uint64)
        m = config.moving_obstacles
        self.movers = np.zeros((n, max(m, 1), 4))
        self.velocity = np.zeros((n, max(m, 1), 2))
        self.n_movers = np.zeros(n, dtype=np.int64)
        # Scratch of the step: each moving obstacle's segments, and their count and final
        # velocity.
        self._segments = np.zeros((max(m, 1), moving.MAX_BOUNCES + 1, 5))
        self._ends = np.zeros((max(m, 1), 3))
        # The rays' scratch and fixed directions (see navbench.env.observation.observe).
        self._rays = ray_table(config.n_rays)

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
        self._load_boxes(row, scenario)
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
            # Keyed by the scenario's seed, else its content hash (a hash of every rectangle,
            # too dear to take on a large map where nothing is drawn).
            self.keys[row] = scenario_key(scenario, ENV_NOISE)
        self._place_movers(row, scenario)
        observe_row(
            row,
            self.state(),
            self.params,
            self.obs,
            self.fields,
            self.potential,
            self.clearances,
            self.keys,
            self._rays,
        )

    def _load_boxes(self, row: int, scenario: Scenario) -> None:
        """Robot ``row``'s rectangles (its near set starts as all of them)."""
        boxes = scenario.boxes
        if boxes.shape[0] > self.all_boxes.shape[1]:
            self.all_boxes = _grown(self.all_boxes, boxes.shape[0])
            self.boxes = _grown(self.boxes, boxes.shape[0])
        self.all_boxes[row, : boxes.shape[0]] = boxes
        self.n_all[row] = boxes.shape[0]
        self.boxes[row, : boxes.shape[0]] = boxes
        self.n_boxes[row] = boxes.shape[0]

    def state(self) -> tuple[np.ndarray, ...]:
        """The arrays that place the robots and their obstacles, as the compiled code takes them."""
        return (
            self.pose,
            self.goal,
            self.geom,
            self.all_boxes,
            self.n_all,
            self.boxes,
            self.n_boxes,
            self.anchor,
            self.movers,
            self.n_movers,
        )

    def _place_movers(self, row: int, scenario: Scenario) -> None:
        """Robot ``row``'s moving obstacles where ``scenario``'s key puts them."""
        count = self.config.moving_obstacles
        self.n_movers[row] = 0
        if count == 0:
            return
        cfg = self.config
        placed = moving.place(
            np.uint64(scenario_key(scenario, MOVERS)),
            count,
            cfg.obstacle_size,
            cfg.obstacle_speed,
            self.all_boxes[row],
            self.n_all[row],
            scenario.arena_width,
            scenario.arena_height,
            scenario.robot_radius,
            np.asarray(scenario.start, dtype=np.float64),
            np.asarray(scenario.goal, dtype=np.float64),
            scenario.goal_radius,
            self.movers[row],
            self.velocity[row],
        )
        if placed < count:
            raise InputError(
                f"moving_obstacles={count}: only {placed} of obstacle_size="
                f"{cfg.obstacle_size:g} fit in scenario {scenario.id!r} with the room a "
                f"{scenario.robot_radius:g} px robot needs around each; use fewer or smaller"
            )
        self.n_movers[row] = count

    def step(self, actions: np.ndarray) -> None:
        """Advance every robot by one action (``0`` forward, ``1`` left, ``2`` right)."""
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
            self.keys,
            self.movers,
            self.n_movers,
            self.velocity,
            self._segments,
            self._ends,
            self._rays,
        )


def check_moving_obstacles_fit(scenarios: Sequence[Scenario], config: EnvConfig) -> None:
    """Refuse, before any episode, a suite on some map of which ``config``'s moving obstacles
    do not fit (placing them is a few microseconds a map).

    Raises:
        InputError: naming the scenario and the count.
    """
    if config.moving_obstacles == 0:
        return
    robots = RobotBatch(1, config)
    for scenario in scenarios:
        robots._load_boxes(0, scenario)
        robots._place_movers(0, scenario)


def _grown(boxes: np.ndarray, count: int) -> np.ndarray:
    """``boxes`` (N, K, 4) with room for ``count`` rectangles per robot, rows kept."""
    grown = np.zeros((boxes.shape[0], count, 4))
    grown[:, : boxes.shape[1]] = boxes
    return grown
