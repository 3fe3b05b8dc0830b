"""The batched environment as a Stable-Baselines3 ``VecEnv`` (imports stable_baselines3)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from navbench.env.batched import BatchedNavigationEnv
from navbench.env.config import EnvConfig
from navbench.scenarios import Profile, Scenario


class NavigationVecEnv(VecEnv):
    """``num_envs`` navigation environments behind SB3's ``VecEnv`` interface.

    SB3 conventions apply: ``reset()`` returns only observations (seeds come from ``seed()``),
    ``step_wait()`` returns ``dones = terminated | truncated`` and one info dict per
    sub-environment; an ended episode's info holds ``terminal_observation``,
    ``TimeLimit.truncated``, ``is_success`` and ``outcome``. Per-step reward terms are left out
    of the infos unless ``reward_terms=True``, because building them costs more than the step.
    With a ``pool`` every reset draws one of its scenarios instead of making a map.
    """

    def __init__(
        self,
        num_envs: int,
        difficulty: str = "hard",
        config: EnvConfig | None = None,
        profile: Profile | None = None,
        reward_terms: bool = False,
        pool: Sequence[Scenario] | None = None,
    ) -> None:
        self.batch = BatchedNavigationEnv(num_envs, difficulty, config, profile, pool=pool)
        super().__init__(
            num_envs, self.batch.single_observation_space, self.batch.single_action_space
        )
        self.reward_terms = reward_terms
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, _ = self.batch.reset(seed=seeds)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        shape = self.batch.robots.actions.shape  # (N,) primitives, (N, 2) velocity commands
        dtype = self.batch.robots.actions.dtype
        self._actions = np.asarray(actions).reshape(shape).astype(dtype, copy=False)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        obs, rewards, terminated, truncated, info = self.batch.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if self.reward_terms:
            for name, values in info["reward_terms"].items():
                for i in range(self.num_envs):
                    infos[i].setdefault("reward_terms", {})[name] = float(values[i])
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i]["is_success"] = bool(info["is_success"][i])
            infos[i]["outcome"] = info["outcome"][i]
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.batch.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.batch, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.batch, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        method = getattr(self.batch, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs


class MixedVecEnv(VecEnv):
    """Several ``NavigationVecEnv`` groups (the domains of a training run, each with its own
    task and conditions) behind one ``VecEnv``: sub-environment ``i`` always belongs to the
    same group, and the groups' observations, rewards and infos are concatenated in order."""

    def __init__(self, groups: Sequence[NavigationVecEnv]) -> None:
        self.groups = list(groups)
        first = self.groups[0]
        for group in self.groups[1:]:
            if group.observation_space != first.observation_space:
                raise ValueError("every group of a MixedVecEnv must observe the same space")
        self._bounds = np.cumsum([0] + [g.num_envs for g in self.groups])
        super().__init__(int(self._bounds[-1]), first.observation_space, first.action_space)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        out: list[int | None] = []
        for k, group in enumerate(self.groups):
            out += group.seed(None if seed is None else seed + int(self._bounds[k]))
        return out

    def reset(self) -> np.ndarray:
        return np.concatenate([g.reset() for g in self.groups])

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions).reshape(self.num_envs, -1)
        if actions.shape[1] == 1:
            actions = actions[:, 0]  # one primitive a robot
        for k, group in enumerate(self.groups):
            group.step_async(actions[self._bounds[k] : self._bounds[k + 1]])

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        parts = [g.step_wait() for g in self.groups]
        infos = [info for part in parts for info in part[3]]
        obs, rewards, dones = (np.concatenate([p[i] for p in parts]) for i in range(3))
        return obs, rewards, dones, infos

    def close(self) -> None:
        for group in self.groups:
            group.close()

    def _group_of(self, index: int) -> tuple[NavigationVecEnv, int]:
        k = int(np.searchsorted(self._bounds, index, side="right")) - 1
        return self.groups[k], index - int(self._bounds[k])

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        out = []
        for i in self._get_indices(indices):
            group, j = self._group_of(i)
            out += group.get_attr(attr_name, [j])
        return out

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for i in self._get_indices(indices):
            group, j = self._group_of(i)
            group.set_attr(attr_name, value, [j])

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        out = []
        for i in self._get_indices(indices):
            group, j = self._group_of(i)
            out += group.env_method(method_name, *method_args, indices=[j], **method_kwargs)
        return out

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs
