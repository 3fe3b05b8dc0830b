"""Loading trained Stable-Baselines3 models as methods of the one episode loop."""

from __future__ import annotations

import dataclasses
import hashlib
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from navbench.agents import weights
from navbench.env.config import EnvConfig
from navbench.env.navigation import action_space, observation_space
from navbench.env.records import condition_settings
from navbench.env.robot.kinds import kind_names, robot_kind
from navbench.env.settings import engine_as_run
from navbench.errors import InputError
from navbench.methods import LearnedMethod
from navbench.model_cards import (
    card_of,
    model_name,
    run_record,
    shipped_model,
    training_domain,
    training_privileges,
)


class FrameStack:
    """The last ``frames`` observations side by side, oldest first, zeros before the episode's
    first: exactly what SB3's ``VecFrameStack`` feeds a model during training."""

    def __init__(self, frames: int, size: int) -> None:
        self.size = size
        self.stacked = np.zeros(frames * size, dtype=np.float32)

    def push(self, observation: np.ndarray, episode_start: bool) -> np.ndarray:
        if episode_start:
            self.stacked[:] = 0.0
        else:
            self.stacked = np.roll(self.stacked, -self.size)
        self.stacked[-self.size :] = observation
        return self.stacked.copy()


class LearnedPolicy(LearnedMethod):
    """A trained model answering ``predict(obs)`` deterministically (stacking the last
    ``frames`` observations first when it was trained on a stack, and carrying a recurrent
    policy's memory from step to step until the next ``episode_start``). A policy trained
    with pedestrians' states in its observation runs in an environment that gives it as
    many (:meth:`environment`)."""

    def __init__(
        self,
        algo: str,
        model: Any,
        path: Path | None,
        frames: int = 1,
        observed_pedestrians: int = 0,
        occluded: bool = False,
    ) -> None:
        self.algo = algo
        self.observed_pedestrians = observed_pedestrians
        self.occluded = occluded
        self.model = model
        self.path = path
        self.name = algo
        self.frames = frames
        size = model.observation_space.shape[0] // frames
        self._stack = FrameStack(frames, size) if frames > 1 else None
        # An SB3 model holds its policy; a weights-only load is the policy itself.
        self.policy = getattr(model, "policy", model)
        self.recurrent = weights.is_recurrent_policy(self.policy)
        self._memory: Any = None

    def check_environment(self, config: EnvConfig) -> None:
        """Refuse an environment whose action mode or spaces the model was not trained for.

        Raises:
            InputError: naming the model file, its action mode and the environment's.
        """
        config = self.environment(config)
        _check_set(self.policy, self.path, config)
        _check_spaces(self.model, self.path, config)

    def environment(self, config: EnvConfig) -> EnvConfig:
        """The environment ``config`` with the pedestrians' slots this policy observes, and
        their occlusion as it was trained with."""
        own = (self.observed_pedestrians, self.occluded)
        if (config.observed_pedestrians, config.pedestrians_occluded) == own:
            return config
        return dataclasses.replace(config, observed_pedestrians=own[0], pedestrians_occluded=own[1])

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[Any, Any]:
        start = episode_start is None or bool(np.asarray(episode_start).any())
        if self._stack is not None:
            observation = self._stack.push(np.asarray(observation), start)
        if not self.recurrent:
            return self._predict(observation), None
        # The LSTM state of the episode so far (the caller's, when it keeps one): SB3 zeroes
        # it where episode_start is set.
        memory = state if state is not None else (None if start else self._memory)
        action, self._memory = self.model.predict(
            observation, state=memory, episode_start=np.array([start]), deterministic=True
        )
        return action, self._memory

    def _predict(self, observation: np.ndarray) -> np.ndarray:
        """What SB3's ``predict(observation, deterministic=True)`` gives for a discrete action,
        by the same calls, less the walk over the network's modules that puts it in evaluation
        mode at every step (a network already in that mode), a large share of a step through a
        network this small."""
        import torch

        policy = self.policy
        if policy.training:
            policy.set_training_mode(False)
        tensor, vectorized = policy.obs_to_tensor(observation)
        with torch.no_grad():
            actions = policy._predict(tensor, deterministic=True)
        actions = actions.cpu().numpy().reshape((-1, *policy.action_space.shape))
        return actions if vectorized else actions.squeeze(axis=0)

    def options(self) -> dict[str, Any]:
        digest = hashlib.sha256(self.path.read_bytes()).hexdigest()[:16]
        return {"model": model_name(self.path), "model_sha256": digest}

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        """What the policy sees (its observation alone), and what its card says training
        gave it that testing does not."""
        card = card_of(self.path) if self.path is not None else None
        if config.pose_noise == 0:
            seen = "exact"
        else:
            seen = f"noisy ({config.pose_noise:g} px, the trackers' draws)"
        given = {
            "map": "none",
            "pose": f"{seen}, in its observation",
            "shield": "none",
            "trained with": training_privileges(card),
            # Matched as it runs: with the pedestrians' slots and occlusion it was trained with.
            "training domain": training_domain(
                card, self.environment(config).flat(), EnvConfig().flat(), engine_as_run
            ),
        }
        if config.pedestrians > 0:
            given["pedestrians"] = pedestrians_seen(self.observed_pedestrians, self.occluded)
        return given


def pedestrians_seen(slots: int, occluded: bool = False) -> str:
    """What a policy's observation holds of the pedestrians."""
    if slots == 0:
        return "through its rays only"
    sight = (
        "those it sees (occluded by the rectangles)"
        if occluded
        else ("through walls (not occluded)")
    )
    return (
        f"its rays, and the exact positions and velocities of the nearest {slots} within "
        f"their range, {sight}"
    )


def load_policy(
    algo: str,
    model_class: Any,
    path: str | Path | None = None,
    config: EnvConfig | None = None,
    trust: bool = False,
    action: str = "primitives",
) -> LearnedPolicy:
    """Load the ``algo`` policy at ``path`` (default: the shipped one) and check its spaces.

    A weights-only file (``.pt``, :mod:`navbench.agents.weights`) is always safe to load. A
    Stable-Baselines3 ``.zip`` is unpickled, which can run code, so it is loaded (as a
    ``model_class``, the SB3 class the registry names) only with ``trust``.

    Raises:
        InputError: when the file is missing or not a policy, a ``.zip`` without ``trust``, or
            when its observation or action space differs from the environment's (both named).
    """
    import torch

    # One observation at a time through a small network: extra threads only cost (and two
    # workers' thread pools would fight over two cores).
    torch.set_num_threads(1)

    shipped = shipped_model(algo, action)
    path = Path(path) if path is not None else shipped
    if not path.is_file():
        robot = "" if action == EnvConfig().action else f" on the {action} robot"
        others = [k for k in kind_names() if k != action and shipped_model(algo, k).is_file()]
        elsewhere = (
            f"; its {algo} model is the {others[0]} robot's (--env action={others[0]})"
            if others
            else ""
        )
        hint = "" if path != shipped else f" (navbench ships no {algo} model{robot}{elsewhere})"
        raise InputError(f"{path}: no such model file{hint}; train one with navbench train")
    # A weights-only file is a zip archive too (torch.save's format): its name decides.
    if path.suffix == weights.SUFFIX:
        model = weights.load_weights(path, algo)
    elif zipfile.is_zipfile(path):
        model = _load_archive(path, algo, model_class, trust)
    else:
        raise InputError(
            f"{path}: not a model: navbench loads {weights.FORMAT} files ({weights.SUFFIX}) "
            "and, with --trust-model, Stable-Baselines3 archives (.zip)"
        )
    # Without an environment, the model's own (its card's training environment: BARN's policy
    # sees the Jackal's 720 beams) where it is of the robot kind asked, else that kind's
    # defaults, which a model of another kind is refused against.
    if config is None:
        trained = _trained_environment(path)
        config = trained if trained and trained.action == action else EnvConfig(action=action)
    # A weights-only file says how many pedestrians' states its observation holds; an SB3
    # archive does not, so it takes the environment's.
    slots = getattr(model, "observed_pedestrians", config.observed_pedestrians)
    occluded = getattr(model, "pedestrians_occluded", config.pedestrians_occluded)
    config = dataclasses.replace(config, observed_pedestrians=slots, pedestrians_occluded=occluded)
    _check_set(getattr(model, "policy", model), path, config)
    frames = _check_spaces(model, path, config)
    return LearnedPolicy(algo, model, path, frames, slots, occluded)


def _load_archive(path: Path, algo: str, model_class: Any, trust: bool) -> Any:
    if not trust:
        raise InputError(
            f"{path} is a Stable-Baselines3 archive, and loading one unpickles it, which can run "
            f"any code. Use its weights-only {weights.SUFFIX} file (navbench train writes one "
            "beside every model), or pass --trust-model if you made the file or trust its "
            "source"
        )
    try:
        # Evaluation needs the weights, not the training schedules, whose pickles name
        # the module that defined them (which may since have moved).
        return model_class.load(path, device="cpu", custom_objects=_INFERENCE_ONLY)
    except Exception as exc:  # any failure to load is the file's fault
        raise InputError(f"{path}: cannot load it as a {algo} model: {exc}") from None


def _trained_environment(path: Path) -> EnvConfig | None:
    """The environment a model was trained in, as its card says (or, for a model in a
    training run's folder, the run's ``config.json``); ``None`` where neither says it."""
    record = card_of(path) or run_record(path)
    config = record.get("config") if record else None
    settings = config.get("env") if isinstance(config, dict) else None
    if not isinstance(settings, dict):
        return None
    try:
        # A card of navbench 0.2 holds the evaluation's keys among the environment's.
        return condition_settings(settings, f"the training environment of {path}")[0]
    except InputError:
        return None


def _check_action(model: Any, path: Path | None, config: EnvConfig) -> None:
    """Refuse a model of another robot kind's actions than ``config``'s, naming both."""
    trained_for = next(
        (k for k in kind_names() if robot_kind(k).action_space() == model.action_space),
        "no robot kind navbench knows",
    )
    if trained_for != config.action:
        raise InputError(
            f"{path}: the model was trained for action={trained_for} "
            f"({_brief(model.action_space)}), the environment has action={config.action}; "
            f"evaluate it with --env action={trained_for}, or train one for action="
            f"{config.action}"
        )


def _check_spaces(model: Any, path: Path | None, config: EnvConfig | None) -> int:
    """The model's frame stack, after checking its spaces against the environment's."""
    config = config or EnvConfig()
    _check_action(model, path, config)
    single = observation_space(config)
    frames = max(1, model.observation_space.shape[0] // single.shape[0])
    expected_obs = stacked_space(single, frames)
    expected_act = action_space(config)
    if model.observation_space != expected_obs or model.action_space != expected_act:
        raise InputError(
            f"{path}: the model's spaces do not match the environment's: observation "
            f"{_brief(model.observation_space)} vs {_brief(expected_obs)}, action "
            f"{_brief(model.action_space)} vs {_brief(expected_act)}"
        )
    return frames


def _check_set(policy: Any, path: Path | None, config: EnvConfig) -> None:
    """Refuse an attention policy (:class:`~navbench.agents.crowd_attention.CrowdAttention`)
    whose set of pedestrians is not laid out as the environment's observation, or which would
    meet more pedestrians than its set holds: the set is meant to hold everyone in range, and
    a crowd larger than it would be seen only in part, nearest first, which it was not trained
    for."""
    from navbench.agents.crowd_attention import CrowdAttention

    extractor = getattr(policy, "features_extractor", None)
    if not isinstance(extractor, CrowdAttention):
        return
    robot = len(config.kind.features)
    if (extractor.slots, extractor.robot_features) != (config.observed_pedestrians, robot):
        raise InputError(
            f"{path}: the attention policy's observation layout does not match the "
            f"environment's: {extractor.slots} pedestrians' slots after {extractor.robot_features} "
            f"robot features, against observed_pedestrians={config.observed_pedestrians} after "
            f"{robot}"
        )
    if config.pedestrians > extractor.slots:
        raise InputError(
            f"pedestrians={config.pedestrians}: more than the {extractor.slots} slots of the "
            f"attention policy {path}'s set of pedestrians (observed_pedestrians) hold"
        )


#: Objects of a saved model that only training uses, replaced on loading for evaluation.
_INFERENCE_ONLY = {"learning_rate": 0.0, "lr_schedule": None}


def stacked_space(space: Any, frames: int) -> Any:
    """The observation space of ``frames`` stacked observations of ``space``."""
    from gymnasium import spaces

    if frames == 1:
        return space
    # As VecFrameStack declares it: bounds repeated element by element (np.repeat), although
    # the data are whole observations side by side.
    return spaces.Box(
        low=np.repeat(space.low, frames), high=np.repeat(space.high, frames), dtype=space.dtype
    )


def _brief(space: Any) -> str:
    """``Box(31,) float32 in [-1, 1]`` rather than the full bounds arrays."""
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return (
            f"Box{space.shape} {space.dtype} in [{float(np.min(space.low)):g}, "
            f"{float(np.max(space.high)):g}]"
        )
    return str(space)


def wrap_for_model(env: gym.Env, model: Any) -> gym.Env:
    """``env`` (one navigation env) presented in a model's observation layout: its last
    ``frames`` observations side by side, oldest first, zeros before the episode's first, as
    SB3's ``VecFrameStack`` fed it in training. ``model`` is an SB3 model or a
    :class:`LearnedPolicy`. Then ``stable_baselines3.common.evaluation.evaluate_policy(model,
    wrap_for_model(env, model))`` evaluates a shipped model with SB3's own loop."""
    from gymnasium.wrappers import FlattenObservation, FrameStackObservation

    sb3_model = getattr(model, "model", model)
    frames = max(1, sb3_model.observation_space.shape[0] // env.observation_space.shape[0])
    if frames == 1:
        return env
    stacked = FlattenObservation(FrameStackObservation(env, frames, padding_type="zero"))
    return DeclaredSpace(stacked, stacked_space(env.observation_space, frames))


class DeclaredSpace(gym.ObservationWrapper):
    """Declares ``space`` for the same observations: VecFrameStack repeats a stack's bounds
    element by element, Gymnasium's stack frame by frame, and SB3 compares declared spaces."""

    def __init__(self, env: gym.Env, space: gym.spaces.Box) -> None:
        super().__init__(env)
        self.observation_space = space

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return observation
