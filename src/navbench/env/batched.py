"""N navigation environments stepped in one compiled call.

:class:`BatchedNavigationEnv` is a Gymnasium :class:`~gymnasium.vector.VectorEnv`; the
Stable-Baselines3 adapter :class:`navbench.env.sb3.NavigationVecEnv` wraps it as an SB3
``VecEnv``. Both run the same kernel as the single :class:`~navbench.env.navigation.NavigationEnv`
(a batch of one), and sub-environment ``i`` keeps its own random generator, seeded exactly as a
single environment would be. So the batch with seeds ``s_0 .. s_{N-1}`` reproduces, step for step,
N single environments reset with those seeds and reset again (without a seed) whenever an
episode ends.

Episodes reset in the same step they end (Gymnasium's ``AutoresetMode.SAME_STEP``, SB3's
convention): the returned observation is the new episode's first, and the last observation of
the finished episode is in ``infos["final_obs"]``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from navbench.env.config import REWARD_TERMS, EnvConfig, resolve_config
from navbench.env.navigation import action_space, new_scenario, observation_space
from navbench.env.robot.dynamics import RobotBatch
from navbench.env.robot.outcome import GOAL, OUTCOME_NAMES
from navbench.env.sensing.pose import PoseSensor, observed
from navbench.errors import InputError
from navbench.scenarios import Profile, Scenario, get_profile, with_task
from navbench.validation import check_count


class BatchedNavigationEnv(VectorEnv):
    """``num_envs`` copies of ``navbench/Navigation-v0`` advanced together.

    Args:
        num_envs: Number of sub-environments.
        difficulty: Profile name of generated maps.
        config: Environment configuration shared by all sub-environments.
        profile: A custom profile (overrides ``difficulty``).
        max_episode_steps: The step limit, overriding ``config.max_steps`` (``gym.make_vec``
            passes the registered spec's).
        task: ``"random"`` for random start, goal and heading (see the single env's card).
        pool: Scenarios to draw from on every reset, each sub-environment choosing by its own
            generator, instead of generating and proving a fresh map each time (made ahead of
            time, they take map making out of the step: a reset is then a few microseconds).

    ``gym.make_vec("navbench/Navigation-v0", num_envs=N, vectorization_mode=
    "vector_entry_point")`` builds one. ``reset(seed=s)`` seeds sub-environment ``i`` with
    ``s + i`` (Gymnasium's convention); a list of seeds sets each one.
    ``reset(options={"scenarios": [...]})`` starts every sub-environment on the given scenario
    (one per sub-environment).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        difficulty: str = "hard",
        config: EnvConfig | Mapping[str, Any] | None = None,
        profile: Profile | Mapping[str, Any] | None = None,
        max_episode_steps: int | None = None,
        task: str | None = None,
        pool: Sequence[Scenario] | None = None,
    ) -> None:
        check_count("num_envs", num_envs)
        if pool is not None:
            pool = tuple(pool)
            if not pool or not all(isinstance(s, Scenario) for s in pool):
                raise InputError("pool must hold at least one Scenario, and only scenarios")
        self.pool = pool
        self.num_envs = num_envs
        self.config = resolve_config(config)
        if max_episode_steps is not None and max_episode_steps != self.config.max_steps:
            check_count("max_episode_steps", max_episode_steps)
            self.config = dataclasses.replace(self.config, max_steps=max_episode_steps)
        self.profile = get_profile(profile if profile is not None else difficulty)
        if task is not None:
            self.profile = with_task(self.profile, task)
        self.single_observation_space = observation_space(self.config)
        self.single_action_space = action_space(self.config)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.robots = RobotBatch(num_envs, self.config)
        if pool is not None:
            self.robots.use_pool(pool)
        # Read once: every step asks them (a grouped field's read goes through its group).
        self._pose_noise, self._kind = self.config.pose_noise, self.config.kind
        self.scenarios: list[Scenario | None] = [None] * num_envs
        self._pose_sensors: list[PoseSensor | None] = [None] * num_envs
        self._generators = [seeding.np_random()[0] for _ in range(num_envs)]
        self._started = False

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = self._seeds(seed)
        for i, s in enumerate(seeds):
            if s is not None:
                self._generators[i], _ = seeding.np_random(s)
        given = (options or {}).get("scenarios")
        if given is not None and len(given) != self.num_envs:
            raise InputError(
                f"options['scenarios'] must hold {self.num_envs} scenarios, got {len(given)}"
            )
        if given is None:
            self._reset_rows(np.arange(self.num_envs))
        else:
            for i in range(self.num_envs):
                self._load(i, given[i])
        self._started = True
        return self._told(self.robots.sensing.obs.copy(), range(self.num_envs)), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        self.robots.actions[:] = self._checked(np.asarray(actions))
        self.robots.step()
        result = self.robots.result
        obs = self._told(self.robots.sensing.obs.copy(), range(self.num_envs))
        terminated = result.terminated.copy()
        truncated = result.truncated.copy()
        rewards = result.reward.copy()
        terms = result.terms.copy()
        infos: dict[str, Any] = {
            "reward_terms": TermColumns(terms),
            "is_success": result.outcome == GOAL,
            "clearance": self.robots.state.clearance.copy(),
        }
        ended = terminated | truncated
        done = ended.nonzero()[0]
        if done.size:
            final_obs = np.empty(self.num_envs, dtype=object)  # None where not ended
            outcome = np.empty(self.num_envs, dtype=object)
            for i in done:
                final_obs[i] = obs[i].copy()
                outcome[i] = OUTCOME_NAMES[int(result.outcome[i])]
            infos["final_obs"] = final_obs
            infos["_final_obs"] = ended
            infos["outcome"] = outcome
            infos["_outcome"] = ended.copy()
            self._reset_rows(done)
            obs[done] = self.robots.sensing.obs[done]  # the new episodes' first observations
            self._told(obs, done)
        return obs, rewards, terminated, truncated, infos

    def _told(self, obs: np.ndarray, which: Any) -> np.ndarray:
        """``obs`` with the observations of ``which`` made, in place, from the pose each robot
        is told (:mod:`navbench.env.sensing.pose`: one draw per step from its scenario's stream,
        as the single environment and the episode loop draw)."""
        if self._pose_noise == 0:
            return obs
        poses, velocities = self.robots.state.pose, self.robots.state.velocity
        frame = self._kind.robot_frame
        for i in which:
            sensor, scenario = self._pose_sensors[i], self.scenarios[i]
            assert sensor is not None and scenario is not None
            pose = tuple(float(v) for v in poses[i])
            velocity = (float(velocities[i][0]), float(velocities[i][1]))
            told = sensor(pose)  # type: ignore[arg-type]
            observed(obs[i], told, scenario, frame, velocity, self.robots.params)
        return obs

    def _checked(self, actions: np.ndarray) -> np.ndarray:
        """``actions`` if they are one valid action per sub-environment, else a clear error
        (a unicycle's commands out of ``[-1, 1]`` are clipped by the step)."""
        shape = self.robots.actions.shape
        if actions.shape != shape:
            raise InputError(f"actions must have shape {shape}, got {actions.shape}")
        self._kind.check_batch(actions)
        return actions

    def _reset_rows(self, rows: np.ndarray) -> None:
        """Start a new episode in each sub-environment of ``rows``: on a map of the pool, or
        on a fresh one made by its generator."""
        if self.pool is not None:
            self._load_pooled(rows)
            return
        for i in rows.tolist():
            self._load(i, None)

    def _load(self, i: int, scenario: Scenario | None) -> None:
        if scenario is None:
            scenario = new_scenario(self.profile, self.config, self._generators[i])
        elif not isinstance(scenario, Scenario):
            raise InputError(f"scenario {i} must be a Scenario, got {type(scenario).__name__}")
        self.scenarios[i] = scenario
        self.robots.load(i, scenario)
        self._pose_sensors[i] = PoseSensor(scenario, self._pose_noise)

    def _load_pooled(self, rows: np.ndarray) -> None:
        """Reset ``rows`` on maps of the pool, each drawn by its sub-environment's generator,
        in one call (:meth:`RobotBatch.load_from_pool`)."""
        assert self.pool is not None
        rows = rows.astype(np.int64, copy=False)
        picks = np.array(
            [self._generators[i].integers(len(self.pool)) for i in rows.tolist()], dtype=np.int64
        )
        for i, k in zip(rows.tolist(), picks.tolist(), strict=True):
            scenario = self.scenarios[i] = self.pool[k]
            if self._pose_noise:
                self._pose_sensors[i] = PoseSensor(scenario, self._pose_noise)
        self.robots.load_from_pool(rows, picks)

    def _seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, int | np.integer):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise InputError(f"seed must hold {self.num_envs} seeds, got {len(seeds)}")
        return seeds


class TermColumns(Mapping[str, np.ndarray]):
    """Each reward term's column of a batch step's terms, by name (``infos["reward_terms"]``).

    The columns are sliced when read: the infos are built at every step and read rarely, and
    a dict of the seven columns cost a tenth of a batch step from a pool.
    """

    __slots__ = ("_terms",)

    def __init__(self, terms: np.ndarray) -> None:
        self._terms = terms

    def __getitem__(self, name: str) -> np.ndarray:
        return self._terms[:, _TERM_COLUMN[name]]

    def __iter__(self) -> Iterator[str]:
        return iter(REWARD_TERMS)

    def __len__(self) -> int:
        return len(REWARD_TERMS)


_TERM_COLUMN = {name: k for k, name in enumerate(REWARD_TERMS)}
