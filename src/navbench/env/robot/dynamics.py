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
obstacles (:mod:`navbench.env.world.movers`) advance in the same step, and the robot's contact with
them is swept in relative motion: the step stops at the first contact with either kind.

What the robot senses is :mod:`navbench.env.sensing.observation`; noise is drawn by step and source
from the scenario's key (:mod:`navbench.env.sensing.noise`). The unicycle robot's step
(``EnvConfig.action = "unicycle"``) is :func:`navbench.env.robot.unicycle.step_unicycle_batch`, on
the same structures: :class:`RobotBatch` binds one or the other.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from navbench.compiled import bound, kernel
from navbench.env.config import REWARD_TERMS, EnvConfig
from navbench.env.layout import (
    FORWARD,
    GOAL_RADIUS,
    LEFT,
    OBS_COS,
    OBS_GOAL_X,
    OBS_GOAL_Y,
    OBS_RAYS,
    OBS_SIN,
    PED_DX,
    PED_DY,
    PED_RADIUS,
    PED_X,
    PED_Y,
    PERSON_FIELDS,
    POTENTIAL_AIM,
    POTENTIAL_DISTANCE,
    RIGHT,
    Movers,
    Noise,
    RobotState,
    Sensing,
    StepResult,
    World,
)
from navbench.env.parameters import (
    T_ALIGNMENT,
    T_DIRECTIONAL,
    T_OSCILLATION,
    T_PROGRESS,
    T_SAFETY,
    T_TERMINAL,
    T_TIME,
    W_DIRECTIONAL,
    W_DIRECTIONAL_THRESHOLD,
    W_OSCILLATION,
    W_TIME_FORWARD,
    W_TIME_TURN,
    parameter_vector,
)
from navbench.env.robot.kinds import bind_step
from navbench.env.robot.motion import drive
from navbench.env.robot.outcome import RUNNING, end_step
from navbench.env.robot.pool import load_rows, pack, start_heading
from navbench.env.robot.reward import shared_terms, terminal_term
from navbench.env.robot.unicycle import step_unicycle_batch
from navbench.env.sensing.noise import ENV_NOISE, MOVERS, scenario_key
from navbench.env.sensing.observation import observe, observe_row, ray_table
from navbench.env.world import movers as moving
from navbench.env.world.crowd import Crowd
from navbench.env.world.culling import refresh_near
from navbench.env.world.geodesic import distance_field
from navbench.errors import InputError
from navbench.scenarios import Scenario

N_TERMS = len(REWARD_TERMS)


@kernel
def _side_freedom(obs, i, first, last):
    total = 0.0
    for k in range(first, last + 1):
        total += obs[i, OBS_RAYS + k]
    return total


@kernel
def step_batch(actions, state, world, movers, sensing, noise, result, params, weights):
    """Advance every robot (and its moving obstacles) by its action; write observations,
    rewards and terms in place. Step ``s`` of an episode draws noise ``s`` of the robot's key.

    Each structure comes as a plain tuple of its fields (see :mod:`navbench.env.layout`):
    ``state`` a :class:`RobotState`, ``world`` a :class:`World`, ``movers`` a
    :class:`Movers`, ``sensing`` a :class:`Sensing`, ``noise`` a :class:`Noise` and
    ``result`` a :class:`StepResult`; ``params`` is the vector of
    :mod:`navbench.env.parameters` and ``weights`` the reward's."""
    state = RobotState(*state)
    world = World(*world)
    movers = Movers(*movers)
    sensing = Sensing(*sensing)
    noise = Noise(*noise)
    result = StepResult(*result)
    obs = sensing.obs
    n_rays = sensing.rays.shape[1]
    side = max(1, n_rays // 4)
    for i in range(actions.shape[0]):
        action = actions[i]
        # The directional heuristic judges the action against what the robot saw before it.
        front = obs[i, OBS_RAYS]
        left = _side_freedom(obs, i, 1, side)
        right = _side_freedom(obs, i, n_rays - side, n_rays - 1)

        refresh_near(i, state.pose, world, params, False)
        counter = state.steps[i] + 1
        collided, moved = drive(i, action, state, world, movers, noise, params, counter)
        state.steps[i] += 1
        state.travelled[i] = moved

        dist = observe(i, state, world, movers, sensing, noise, params, counter)
        reached = dist <= world.geom[i, GOAL_RADIUS]

        cos_error = 1.0
        if dist > 0.0:
            cos_error = obs[i, OBS_COS] * obs[i, OBS_GOAL_X] + obs[i, OBS_SIN] * obs[i, OBS_GOAL_Y]
        nearest = 1.0
        for k in range(n_rays):
            nearest = min(nearest, obs[i, OBS_RAYS + k])
        t_progress, t_alignment, t_safety, now, heading_aim, room = shared_terms(
            i, state, world, movers, nearest, cos_error, dist, params, weights
        )
        t_time = -(weights[W_TIME_FORWARD] if action == FORWARD else weights[W_TIME_TURN])
        t_directional = 0.0
        if front < weights[W_DIRECTIONAL_THRESHOLD]:
            if action == FORWARD:
                t_directional = -weights[W_DIRECTIONAL]
            elif left != right:
                toward_freer = (action == LEFT) == (left > right)
                t_directional = weights[W_DIRECTIONAL] if toward_freer else -weights[W_DIRECTIONAL]
        t_oscillation = 0.0
        previous = state.prev_action[i]
        if (action == LEFT and previous == RIGHT) or (action == RIGHT and previous == LEFT):
            t_oscillation = -weights[W_OSCILLATION]
        t_terminal = terminal_term(reached, collided, weights)

        terms = result.terms
        terms[i, T_PROGRESS] = t_progress
        terms[i, T_TIME] = t_time
        terms[i, T_ALIGNMENT] = t_alignment
        terms[i, T_SAFETY] = t_safety
        terms[i, T_DIRECTIONAL] = t_directional
        terms[i, T_OSCILLATION] = t_oscillation
        terms[i, T_TERMINAL] = t_terminal
        result.reward[i] = (
            t_progress
            + t_time
            + t_alignment
            + t_safety
            + t_directional
            + t_oscillation
            + t_terminal
        )

        end_step(i, result, state.steps, params, reached, collided)
        state.prev_action[i] = action
        state.potential[i, POTENTIAL_DISTANCE] = now
        state.potential[i, POTENTIAL_AIM] = heading_aim
        state.clearance[i] = room


# Each built-in kind's step (navbench.env.robot.kinds): the primitives' above, the unicycle's in its
# own module. A batch runs the step its configuration's kind is bound to.
bind_step("primitives", step_batch)
bind_step("unicycle", step_unicycle_batch)


class RobotBatch:
    """The state of N robots, each in its own scenario, as the arrays the compiled step updates.

    The arrays are grouped as :mod:`navbench.env.layout` names them, each group built here:

    Attributes:
        state: a :class:`RobotState` (pose, steps, last action, potentials, clearance,
            distance driven).
        world: a :class:`World` (each robot's rectangles, near set, goal, arena, field).
        movers: a :class:`Movers` (the moving obstacles).
        sensing: a :class:`Sensing` (the observations, float32, and the rays' table).
        noise: a :class:`Noise` (each robot's key).
        result: a :class:`StepResult` (the last step's reward, terms, flags and outcome).
        params: the parameter vector (:func:`navbench.env.parameters.parameter_vector`).
        weights: the reward weights (:meth:`RewardWeights.as_array`).
    """

    def __init__(self, num_robots: int, config: EnvConfig, stepping: bool = True) -> None:
        n = num_robots
        # A batch that only places (a check before any work) never steps: its step is not
        # compiled, which in a fresh process is seconds of a run's serial start.
        self._stepping = stepping
        m = max(config.moving_obstacles, 1)
        self.config = config
        # What every reset asks of the configuration, read once (a grouped field's read goes
        # through its group: a share of a reset from a pool of maps).
        self._geodesic, self._noisy = config.reward.geodesic, config.noisy
        self._movers_count, self._people_count = config.moving_obstacles, config.pedestrians
        self.params = parameter_vector(config)
        self.weights = config.reward.as_array()
        self.state = RobotState(
            pose=np.zeros((n, 3)),
            steps=np.zeros(n, dtype=np.int64),
            prev_action=np.full(n, -1, dtype=np.int64),
            potential=np.zeros((n, 2)),
            clearance=np.zeros(n),
            travelled=np.zeros(n),
            velocity=np.zeros((n, 2)),
        )
        # Room for 8 rectangles a robot to begin with; a larger map grows it (_load_boxes).
        self.world = World(
            all_boxes=np.zeros((n, 8, 4)),
            n_all=np.zeros(n, dtype=np.int64),
            boxes=np.zeros((n, 8, 4)),
            n_boxes=np.zeros(n, dtype=np.int64),
            anchor=np.zeros((n, 2)),
            goal=np.zeros((n, 2)),
            geom=np.ones((n, 4)),
            # One geodesic distance field per robot when progress is geodesic (_load_field).
            fields=np.zeros((n, 1, 1)),
        )
        self.movers = Movers(
            boxes=np.zeros((n, m, 4)),
            count=np.zeros(n, dtype=np.int64),
            velocity=np.zeros((n, m, 2)),
            segments=np.zeros((m, moving.MAX_BOUNCES + 1, 5)),
            ends=np.zeros((m, 3)),
            people=np.zeros((n, max(config.pedestrians, 1), len(PERSON_FIELDS))),
            n_people=np.zeros(n, dtype=np.int64),
            hit_person=np.zeros(n, dtype=np.bool_),
        )
        self.sensing = Sensing(
            obs=np.zeros((n, config.observation_size), dtype=np.float32),
            rays=ray_table(config.n_rays, config.lidar_fov),
        )
        self.noise = Noise(keys=np.zeros(n, dtype=np.uint64))
        #: Each row's crowd model, for the rows with pedestrians.
        self.crowds: dict[int, Crowd] = {}
        #: The actions the next :meth:`step` takes when it is given none (an environment writes
        #: its action here and so skips the step's check of a given array): one primitive a
        #: robot, or one velocity command ``(a, b)`` a robot for the unicycle.
        self.actions = config.kind.action_buffer(n)
        self.result = StepResult(
            reward=np.zeros(n),
            terms=np.zeros((n, N_TERMS)),
            terminated=np.zeros(n, dtype=np.bool_),
            truncated=np.zeros(n, dtype=np.bool_),
            outcome=np.zeros(n, dtype=np.int8),
        )
        #: The maps resets draw from (:meth:`use_pool`), and their table where packed.
        self._pool: tuple[Scenario, ...] = ()
        self._table: tuple[np.ndarray, ...] | None = None
        self._bind()

    def _bind(self) -> None:
        """The structures as the plain tuples the compiled code takes (see
        :mod:`navbench.env.layout`), and the step compiled for them; called again whenever an
        array is replaced."""
        structures = (self.state, self.world, self.movers, self.sensing, self.noise, self.result)
        self._arguments = (*map(tuple, structures), self.params, self.weights)
        kernel = self.config.kind.step
        if kernel is None:
            raise InputError(f"the robot kind {self.config.action!r} has no step kernel bound")
        if not self._stepping:
            return
        self._step = bound(kernel, self.actions, *self._arguments)
        if self._table is not None:
            rows = np.zeros(1, dtype=np.int64)
            self._load_rows = bound(
                load_rows, rows, rows, self._table, *self._arguments[:6], self.params
            )

    def __getstate__(self) -> dict[str, object]:
        # The bound kernels are compiled code, which does not pickle: they are bound again on
        # load.
        unbound = ("_arguments", "_step", "_load_rows")
        return {k: v for k, v in self.__dict__.items() if k not in unbound}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def _load_field(self, row: int, scenario: Scenario) -> None:
        field = distance_field(
            scenario.boxes,
            scenario.arena,
            scenario.goal,
            scenario.robot_radius,
            scenario.goal_radius,
            self.config.reward.geodesic_cell,
        )
        fields = self.world.fields
        rows = max(field.shape[0], fields.shape[1])
        cols = max(field.shape[1], fields.shape[2])
        if (rows, cols) != fields.shape[1:]:
            # A larger arena than any loaded so far: grow, keeping the other rows' fields. A
            # smaller one sits in the corner, padded with inf, which lookups skip.
            grown = np.full((fields.shape[0], rows, cols), np.inf)
            grown[:, : fields.shape[1], : fields.shape[2]] = fields
            fields = grown
            self.world = self.world._replace(fields=fields)
            self._bind()
        fields[row] = np.inf
        fields[row, : field.shape[0], : field.shape[1]] = field

    def load(self, row: int, scenario: Scenario) -> None:
        """Place robot ``row`` at the start of ``scenario`` and compute its first observation."""
        self._load_boxes(row, scenario)
        state, world, result = self.state, self.world, self.result
        state.pose[row] = (scenario.start[0], scenario.start[1], start_heading(scenario))
        world.goal[row] = scenario.goal
        world.geom[row] = (
            scenario.arena_width,
            scenario.arena_height,
            scenario.robot_radius,
            scenario.goal_radius,
        )
        state.steps[row] = 0
        state.prev_action[row] = -1
        state.travelled[row] = 0.0
        state.velocity[row] = 0.0
        result.terminated[row] = False
        result.truncated[row] = False
        result.outcome[row] = RUNNING
        result.terms[row] = 0.0
        result.reward[row] = 0.0
        if self._geodesic:
            self._load_field(row, scenario)
        if self._noisy:
            # Keyed by the scenario's seed, else its content hash (a hash of every rectangle,
            # too dear to take on a large map where nothing is drawn).
            self.noise.keys[row] = scenario_key(scenario, ENV_NOISE)
        self._place_movers(row, scenario)
        self._place_people(row, scenario)
        # The step's arguments as far as the noise keys: state, world, movers, sensing, noise.
        observe_row(row, *self._arguments[:5], self.params)

    def use_pool(self, scenarios: Sequence[Scenario]) -> None:
        """Take resets from ``scenarios`` (:meth:`load_from_pool`), packed once where the
        configuration lets a reset be a copy (:mod:`navbench.env.robot.pool`)."""
        self._pool, self._table = tuple(scenarios), None
        if self._geodesic or self._movers_count or self._people_count:
            return
        table = pack(self._pool, self._noisy)
        self._table = tuple(table)  # the plain tuple the kernel is bound for
        largest = table.boxes.shape[1]
        if largest > self.world.all_boxes.shape[1]:
            self.world = self.world._replace(
                all_boxes=_grown(self.world.all_boxes, largest),
                boxes=_grown(self.world.boxes, largest),
            )
        self._bind()

    def load_from_pool(self, rows: np.ndarray, picks: np.ndarray) -> None:
        """Place robot ``rows[j]`` at the start of the pool's scenario ``picks[j]`` (int64
        arrays), as :meth:`load` would, in one compiled call where the pool is packed."""
        if self._table is None:
            for row, pick in zip(rows.tolist(), picks.tolist(), strict=True):
                self.load(row, self._pool[pick])
            return
        self._load_rows(rows, picks, self._table, *self._arguments[:6], self.params)

    def _load_boxes(self, row: int, scenario: Scenario) -> None:
        """Robot ``row``'s rectangles (its near set starts as all of them)."""
        boxes = scenario.boxes
        if boxes.shape[0] > self.world.all_boxes.shape[1]:
            self.world = self.world._replace(
                all_boxes=_grown(self.world.all_boxes, boxes.shape[0]),
                boxes=_grown(self.world.boxes, boxes.shape[0]),
            )
            self._bind()
        world = self.world
        world.all_boxes[row, : boxes.shape[0]] = boxes
        world.n_all[row] = boxes.shape[0]
        world.boxes[row, : boxes.shape[0]] = boxes
        world.n_boxes[row] = boxes.shape[0]

    def _place_movers(self, row: int, scenario: Scenario) -> None:
        """Robot ``row``'s moving obstacles where ``scenario``'s key puts them."""
        count = self._movers_count
        self.movers.count[row] = 0
        if count == 0:
            return
        cfg = self.config
        placed = moving.place(
            np.uint64(scenario_key(scenario, MOVERS)),
            count,
            cfg.obstacle_size,
            cfg.obstacle_speed,
            self.world.all_boxes[row],
            self.world.n_all[row],
            scenario.arena_width,
            scenario.arena_height,
            scenario.robot_radius,
            np.asarray(scenario.start, dtype=np.float64),
            np.asarray(scenario.goal, dtype=np.float64),
            scenario.goal_radius,
            self.movers.boxes[row],
            self.movers.velocity[row],
        )
        if placed < count:
            raise InputError(
                f"moving_obstacles={count}: only {placed} of obstacle_size="
                f"{cfg.obstacle_size:g} fit in scenario {scenario.id!r} with the room a "
                f"{scenario.robot_radius:g} px robot needs around each; use fewer or smaller"
            )
        self.movers.count[row] = count

    def _place_people(self, row: int, scenario: Scenario) -> None:
        """Robot ``row``'s pedestrians where ``scenario``'s stream puts them, with the crowd
        that will move them (:mod:`navbench.env.world.crowd`)."""
        self.movers.n_people[row] = 0
        self.crowds.pop(row, None)
        if self._people_count == 0:
            return
        crowd = Crowd(scenario, self.config)
        self.crowds[row] = crowd
        people = self.movers.people[row]
        people[: crowd.count, PED_X : PED_Y + 1] = crowd.positions
        people[: crowd.count, PED_DX : PED_DY + 1] = 0.0
        people[: crowd.count, PED_RADIUS] = crowd.radius
        self.movers.n_people[row] = crowd.count

    def step(self, actions: np.ndarray | None = None) -> None:
        """Advance every robot by one action (``FORWARD``, ``LEFT`` or ``RIGHT``, or a
        unicycle's ``(a, b)``): those given, or those written into :attr:`actions`."""
        if actions is None:
            actions = self.actions
        elif not (
            isinstance(actions, np.ndarray)
            and actions.dtype == self.actions.dtype
            and actions.shape == self.actions.shape
            and actions.flags.c_contiguous
        ):
            # The bound step takes exactly the type it was compiled for.
            actions = np.ascontiguousarray(actions, dtype=self.actions.dtype).reshape(
                self.actions.shape
            )
        crowds, people, pose = self.crowds, self.movers.people, self.state.pose
        # The crowd models choose the pedestrians' step from where the robot is; the compiled
        # step moves everything; the models learn where the step left them.
        for row, crowd in crowds.items():
            people[row, : crowd.count, PED_DX : PED_DY + 1] = crowd.displacements(pose[row, :2])
        self._step(actions, *self._arguments)
        for row, crowd in crowds.items():
            crowd.moved_to(people[row, : crowd.count, PED_X : PED_Y + 1])


def check_moving_obstacles_fit(scenarios: Sequence[Scenario], config: EnvConfig) -> None:
    """Refuse, before any episode, a suite on some map of which ``config``'s moving obstacles
    do not fit (placing them is a few microseconds a map).

    Raises:
        InputError: naming the scenario and the count.
    """
    if config.moving_obstacles == 0:
        return
    robots = RobotBatch(1, config, stepping=False)
    for scenario in scenarios:
        robots._load_boxes(0, scenario)
        robots._place_movers(0, scenario)


def _grown(boxes: np.ndarray, count: int) -> np.ndarray:
    """``boxes`` (N, K, 4) with room for ``count`` rectangles per robot, rows kept."""
    grown = np.zeros((boxes.shape[0], count, 4))
    grown[:, : boxes.shape[1]] = boxes
    return grown
