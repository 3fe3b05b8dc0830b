"""The navigation environment ``navbench/Navigation-v0``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from navbench.env.config import REWARD_TERMS, EnvConfig, resolve_config
from navbench.env.layout import PED_DX, PED_DY, PED_X, PED_Y, observation_low, ray_distances
from navbench.env.robot.dynamics import RobotBatch
from navbench.env.robot.outcome import COLLISION, GOAL, OUTCOME_NAMES
from navbench.env.sensing.pose import PoseSensor, observed
from navbench.env.world.crowd import Crowd
from navbench.errors import InputError
from navbench.scenarios import Profile, Scenario, generate_scenario, get_profile, with_task

# Maps drawn on reset have seeds of the training family, so that no training map is ever one
# of a test suite.
from navbench.scenarios.seeds import TRAIN_SEED_MIN


def observation_space(config: EnvConfig) -> spaces.Box:
    """The observation box for ``config``: the pose and goal features, the rays, then the
    pedestrians' slots (:mod:`navbench.env.layout`)."""
    low = observation_low(config.n_rays, config.kind.features, config.observed_pedestrians)
    high = np.ones(config.observation_size, dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32)


def action_space(config: EnvConfig) -> spaces.Space:
    """The robot kind's: ``Discrete(3)`` for the primitives, ``Box(-1, 1, (2,))`` for the
    unicycle."""
    return config.kind.action_space()


def new_scenario(profile: Profile, config: EnvConfig, rng: np.random.Generator) -> Scenario:
    """A fresh map whose own seed is drawn from ``rng``, so that every map can be regenerated
    from the seed recorded on it."""
    return generate_scenario(profile, int(rng.integers(TRAIN_SEED_MIN, 2**31 - 1)), config.arena)


class NavigationEnv(gym.Env):
    """A disc robot drives among rectangles to a goal, sensing with range rays.

    ## Description

    The robot is a disc (radius 12 px) in a 768 x 576 px arena with rectangular obstacles,
    generated from a difficulty profile (``warmup``: 4, ``medium``: 6, ``hard``: 8 rectangles)
    or given as a :class:`~navbench.scenarios.Scenario`. It starts near the left wall and must
    reach the goal disc (radius 18 px) near the right wall. Coordinates are pixels, x right,
    y down; heading 0 points along +x and angles are radians. This is the environment of the
    thesis reference implementation, with its flaws fixed (see docs/design.md).

    ## Action Space

    ``Discrete(3)``:

    | action | motion |
    |---|---|
    | 0 | forward ``forward_step`` (6 px) along the heading |
    | 1 | turn left: heading + ``turn_angle`` (pi/14) |
    | 2 | turn right: heading - ``turn_angle`` |

    A forward move is swept: the disc travels along the segment and stops at the first contact
    with a rectangle or wall. Contact before the full step is a **collision**: the robot is left
    at the contact point (never overlapping) and the episode terminates. Turns never collide.

    With ``config.action = "unicycle"`` the action is ``Box(-1, 1, (2,))`` instead: a velocity
    command scaled to ``v`` in ``[v_min, v_max]`` and ``omega`` in ``[-omega_max, omega_max]``
    (clipped to the box; NaN is refused), granted within ``a_max`` and ``alpha_max`` over the
    control period ``dt`` and held for it, so the robot drives a circular arc, swept exactly
    (:mod:`navbench.env.robot.unicycle`). Its defaults are a TurtleBot3 Burger's, in metres at
    ``metres_per_px`` (:mod:`navbench.env.robot.robots`).

    ## Observation Space

    ``Box(31,)`` of float32 (with the default 24 rays):

    | index | observation | range |
    |---|---|---|
    | 0 | x, scaled to [-1, 1] by the arena width | [-1, 1] |
    | 1 | y, scaled to [-1, 1] by the arena height | [-1, 1] |
    | 2 | cos(heading) | [-1, 1] |
    | 3 | sin(heading) | [-1, 1] |
    | 4 | distance to the goal point / arena diagonal, clipped | [0, 1] |
    | 5 | x of the unit vector to the goal | [-1, 1] |
    | 6 | y of the unit vector to the goal | [-1, 1] |
    | 7 + i | ray i, at heading + i * 2pi/24: distance to the nearest rectangle or wall | [0, 1] |

    Rays start at the robot's centre; a reading is the distance / 240 px, clipped to 1. With
    ``lidar_fov`` under a full turn, the rays spread from ``-fov / 2`` to ``+fov / 2``.

    The unicycle's observation has no absolute position: the goal's distance over the arena's
    diagonal, the cosine and sine of its bearing in the robot's frame, ``v`` and ``omega`` over
    their limits, then the rays (``Box(29,)`` with 24 rays). Its reward has the same terms,
    but for ``directional`` (always 0), ``time`` (``-time_forward`` a step) and
    ``oscillation`` (``-oscillation`` times the change of ``omega`` over its whole range).

    ## Rewards

    The sum of seven terms, each reported every step in ``info["reward_terms"]`` and each
    weighted by :class:`~navbench.env.config.RewardWeights`:

    - ``progress``: 0.25 per px of distance gained toward the goal (negative when moving away).
      The distance is the straight line's (the thesis's), or with ``progress_distance =
      "geodesic"`` the shortest collision-free path's (:mod:`navbench.env.world.geodesic`), which
      pays nothing for driving into a dead end. Only the reward changes; the observation is
      the same either way;
    - ``time``: -0.01 for a forward step, -0.005 for a turn;
    - ``alignment``: 0.02 x cos(angle between heading and the direction to the goal); with
      geodesic progress, ``geodesic_heading`` adds a potential-based reward for turning toward
      the way the shortest path leaves (off by default);
    - ``safety``: up to -0.05, ramping in as the nearest ray falls under 0.1 of the range; with
      ``clearance_margin`` (px, off by default) a second ramp from the exact clearance, which
      sees the corner a ray passes by;
    - ``directional``: while the front ray is under 0.25 of the range, -0.02 for driving forward,
      +0.02 for turning toward the side whose rays read farther (-0.02 toward the other);
    - ``oscillation``: -0.02 for a turn that undoes the previous turn;
    - ``terminal``: +1 on reaching the goal, -1 on a collision.

    ## Starting State

    The start pose and goal come from the scenario. Generated scenarios start at (22, 288)
    heading 0 with the goal at (740, 288), unless the profile randomises them in bands.

    ## Episode End

    Terminated when the robot's centre is within ``goal_radius`` of the goal (success; checked at
    the end of each step) or on a collision. Truncated after ``max_steps`` (400) steps.
    ``info["outcome"]`` is ``"goal"``, ``"collision"``, ``"timeout"`` or ``None`` while running;
    ``info["is_success"]`` is true on reaching the goal.

    ## Arguments

    ``gymnasium.make("navbench/Navigation-v0", difficulty="hard", config=None, profile=None,
    render_mode=None, task=None)``

    - ``difficulty``: ``"warmup"``, ``"medium"`` or ``"hard"``, the profile of generated maps;
    - ``profile``: a custom :class:`~navbench.scenarios.Profile`, or a mapping of its fields
      (overrides ``difficulty``);
    - ``config``: an :class:`~navbench.env.config.EnvConfig` (dynamics, sensing, reward, limits),
      or a mapping of its fields; unknown keys are errors;
    - ``render_mode``: ``"human"`` (a pygame window) or ``"rgb_array"``;
    - ``task``: ``"random"`` draws the start, goal and heading of every map over the whole
      arena (start and goal at least 40 % of the diagonal apart, still proven solvable);
      ``"fixed"`` or ``None`` keeps the profile's (the thesis's fixed start and goal).

    The registered spec carries ``max_episode_steps=400``, so ``gymnasium.make`` adds its
    ``TimeLimit`` at the default ``max_steps``; with another ``max_steps``, pass the same number
    as ``max_episode_steps`` to ``gymnasium.make``. ``gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")`` returns the compiled
    :class:`~navbench.env.batched.BatchedNavigationEnv`, whose step limit is the spec's.
    :func:`navbench.agents.policies.wrap_for_model` adds a model's frame stack, so that SB3's
    ``evaluate_policy`` can drive a shipped model on the environment.

    ``reset(seed=s)`` draws a new map from the seeded generator; ``reset(options={"scenario":
    scenario})`` plays the given scenario. ``info["scenario"]`` is the scenario being played.

    ## Noise

    Off by default. ``config`` fields: ``ray_noise`` (px, Gaussian, added to each ray reading,
    clipped to [0, range]), ``ray_dropout`` (probability that a ray reads its maximum range),
    ``motion_noise_step`` (px, Gaussian, on the length of a forward step, never below 0) and
    ``motion_noise_turn`` (rad, Gaussian, on a turn); ``pose_noise`` (px per axis, Gaussian, on
    the position the observation is made from: its position, goal distance and bearing entries;
    :attr:`sensed_pose` is that pose, which the episode loop tells planners' trackers and online
    methods, so that a policy trained here and every method evaluated meet the same draws).
    Each source draws from its
    own stream seeded by the scenario (its seed, else its content hash), one draw per step
    whatever the action, so every method on the same scenario meets the same draws. The reward
    sees the noisy rays as the policy does; collisions and the clearance are exact.

    ## Moving obstacles

    Off by default. ``config.moving_obstacles`` squares of side ``obstacle_size`` (24 px) glide
    at ``obstacle_speed`` px per step (2) and bounce off the walls and the rectangles (they
    pass through one another); where each starts and which way it heads is drawn from the
    scenario, and they never react to the robot, so every method meets the same motions. They
    start clear enough of everything that the map with them frozen is solvable whenever the
    static map is (:mod:`navbench.env.world.movers`). The rays see them; contact with one is a
    collision, tested exactly in relative motion (a square that runs into a turning robot hits
    it). ``env.moving_obstacles`` gives their boxes now. The exact optimum of a scenario, the
    denominator of the optimality ratio and of SPL, is still the static map's: with moving
    obstacles it is a lower bound on the best possible path, not the best path itself.

    ## Pedestrians

    Off by default. ``config.pedestrians`` discs of ``pedestrian_radius`` (0.2 m) walk at
    ``pedestrian_speed`` (0.25 m/s) between a start and a goal drawn from the scenario
    (``pedestrian_layout``: ``free`` among the rectangles, CrowdNav's ``circle`` and ``square``
    crossings), moved each step by a crowd model (``pedestrian_model``: ``orca``, compiled, or
    through ``pyrvo`` with ``pedestrian_engine``; ``social_force`` through ``pysocialforce``)
    that avoids the rectangles, the
    others and, with ``pedestrians_see_robot``, the robot (:mod:`navbench.env.world.crowd`,
    :mod:`navbench.env.world.walking`). The step cuts a person short at the static map and tests
    contact with the robot exactly in relative motion (:mod:`navbench.env.world.people`): none ever
    overlaps the robot or a rectangle, and contact is a collision, with
    ``info["collided_with"] == "pedestrian"`` (``"obstacle"`` for anything else). The rays see
    them. ``env.pedestrians`` and ``env.pedestrian_velocities`` give their centres and last
    motions. With ``pedestrians_see_robot=False`` every method meets the same motions; with it,
    the same robot trajectory meets the same motions. ``observed_pedestrians = K`` appends K
    slots of five floats to the observation, after the rays: the nearest pedestrians within
    the rays' range, in the robot's frame (``navbench.env.layout.PERSON_SLOT_FEATURES``);
    with ``pedestrians_occluded`` only those whose centre no rectangle hides.

    ## Version History

    - v0: initial version; the noise fields, the moving obstacles (both off by default), the
      random task, the lidar's field of view, the unicycle robot and the pedestrians were added
      later without changing the default dynamics, sensing or reward.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    def __init__(
        self,
        difficulty: str = "hard",
        config: EnvConfig | Mapping[str, Any] | None = None,
        profile: Profile | Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        task: str | None = None,
    ) -> None:
        self.config = resolve_config(config)
        self.profile = get_profile(profile if profile is not None else difficulty)
        if task is not None:
            self.profile = with_task(self.profile, task)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(
                f"render_mode must be one of {', '.join(self.metadata['render_modes'])}, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.action_space = action_space(self.config)
        self.observation_space = observation_space(self.config)
        self.scenario: Scenario | None = None
        self.trail: list[tuple[float, float]] = []
        #: A planner's waypoints, drawn dashed by ``render()`` when set.
        self.plan: Sequence[tuple[float, float]] | None = None
        self._robots = RobotBatch(1, self.config)
        self._renderer: Any = None
        self._pose_sensor: PoseSensor | None = None
        #: The pose the last observation was made from: the true one, or with ``pose_noise``.
        self.sensed_pose: tuple[float, float, float] | None = None

    # -- Gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        scenario = (options or {}).get("scenario")
        if scenario is None:
            scenario = new_scenario(self.profile, self.config, self.np_random)
        elif not isinstance(scenario, Scenario):
            raise InputError(
                f"options['scenario'] must be a Scenario, got {type(scenario).__name__}"
            )
        self.scenario = scenario
        self._robots.load(0, scenario)
        self._pose_sensor = PoseSensor(scenario, self.config.pose_noise)
        self.trail = [scenario.start]
        if self.render_mode == "human":
            self.render()
        return self._observation(), {"scenario": scenario}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.scenario is None:
            raise RuntimeError("call reset() before step()")
        robots = self._robots
        robots.actions[0] = self.config.kind.command(action)
        robots.step()
        pose = robots.state.pose[0]
        self.trail.append((float(pose[0]), float(pose[1])))
        info = self._info()
        if self.render_mode == "human":
            self.render()
        return (
            self._observation(),
            float(robots.result.reward[0]),
            bool(robots.result.terminated[0]),
            bool(robots.result.truncated[0]),
            info,
        )

    def _observation(self) -> np.ndarray:
        """The observation of the step just taken, from the pose the robot is told
        (:mod:`navbench.env.sensing.pose`): one draw per step, the same draws the episode loop's
        trackers are told (:attr:`sensed_pose`)."""
        obs = self._robots.sensing.obs[0].copy()
        assert self._pose_sensor is not None and self.scenario is not None
        self.sensed_pose = self._pose_sensor(self.pose)
        if self.config.pose_noise == 0:
            return obs
        return observed(
            obs,
            self.sensed_pose,
            self.scenario,
            self.config.kind.robot_frame,
            self.velocity,
            self.parameters,
        )

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        if self.scenario is None:
            raise RuntimeError("call reset() before render()")
        from navbench.env.rendering import Renderer

        size = Renderer.size_of(self.scenario)
        if self._renderer is None or self._renderer.size != size:
            self.close()
            self._renderer = Renderer(size, self.render_mode, self.metadata["render_fps"])
        return self._renderer.draw(
            self.scenario,
            self.pose,
            self.rays,
            self.trail,
            self.config.ray_range,
            self.plan,
            self.moving_obstacles,
            self.pedestrians,
            self.pedestrian_radius,
        )

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- state for planners, trackers and renderers --------------------------------------

    @property
    def pose(self) -> tuple[float, float, float]:
        """The robot's centre and heading."""
        x, y, heading = self._robots.state.pose[0]
        return (float(x), float(y), float(heading))

    @property
    def moving_obstacles(self) -> np.ndarray:
        """Boxes ``(x0, y0, x1, y1)`` of the moving obstacles where they are now, ``(M, 4)``."""
        movers = self._robots.movers
        return movers.boxes[0, : movers.count[0]].copy()

    @property
    def obstacle_velocities(self) -> np.ndarray:
        """Velocities (px per step) of the moving obstacles, ``(M, 2)``."""
        movers = self._robots.movers
        return movers.velocity[0, : movers.count[0]].copy()

    @property
    def pedestrians(self) -> np.ndarray:
        """Centres of the pedestrians where they are now, ``(P, 2)`` px."""
        movers = self._robots.movers
        return movers.people[0, : movers.n_people[0], PED_X : PED_Y + 1].copy()

    @property
    def pedestrian_velocities(self) -> np.ndarray:
        """What each pedestrian moved in the last step, ``(P, 2)`` px (0 before the first)."""
        movers = self._robots.movers
        return movers.people[0, : movers.n_people[0], PED_DX : PED_DY + 1].copy()

    @property
    def crowd(self) -> Crowd | None:
        """The crowd model moving the pedestrians (:mod:`navbench.env.world.crowd`), if any."""
        return self._robots.crowds.get(0)

    @property
    def pedestrian_radius(self) -> float:
        """A pedestrian's radius, px."""
        return self.config.pedestrian_radius_px

    @property
    def rays(self) -> np.ndarray:
        """Current ray distances in px."""
        cfg = self.config
        obs = self._robots.sensing.obs[0]
        return ray_distances(obs, cfg.n_rays, cfg.ray_range, cfg.kind.features)

    @property
    def parameters(self) -> np.ndarray:
        """The compiled step's parameter vector (:mod:`navbench.env.parameters`)."""
        return self._robots.params

    @property
    def velocity(self) -> tuple[float, float]:
        """The unicycle's linear (px/s) and angular (rad/s) velocity now (zeros for the
        primitives)."""
        v, omega = self._robots.state.velocity[0]
        return (float(v), float(omega))

    def _info(self) -> dict[str, Any]:
        state, result = self._robots.state, self._robots.result
        code = int(result.outcome[0])
        hit_person = code == COLLISION and bool(self._robots.movers.hit_person[0])
        return {
            "collided_with": ("pedestrian" if hit_person else "obstacle")
            if code == COLLISION
            else None,
            "reward_terms": dict(zip(REWARD_TERMS, result.terms[0].tolist())),
            "outcome": OUTCOME_NAMES.get(code),
            "is_success": code == GOAL,
            "clearance": float(state.clearance[0]),
            "distance": float(state.travelled[0]),
        }
