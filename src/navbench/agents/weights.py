"""Learned policies as weights only: a file that cannot run code when it is loaded.

A Stable-Baselines3 ``.zip`` unpickles its ``data`` entry on loading, and a pickle can run any
code. navbench ships and loads policies as ``navbench.policy/1`` files (``.pt``) instead: one
``torch.save`` of a plain dictionary holding

- ``description``: JSON text naming the policy class, its architecture and the observation
  layout (size, bounds, stacked frames), each class by a name from the lists below;
- ``state_dict``: the network's tensors.

It is read with ``torch.load(weights_only=True)``, which accepts tensors and plain containers
only, and the policy is rebuilt from the description: a name outside the lists is refused. A
``.zip`` is unpickled only when the user passes ``--trust-model``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from navbench.errors import InputError
from navbench.io import atomic_file
from navbench.model_cards import WEIGHTS_SUFFIX

FORMAT = "navbench.policy/1"
SUFFIX = WEIGHTS_SUFFIX


def _classes() -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """The policy, activation and features-extractor classes a description may name."""
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from stable_baselines3.dqn.policies import DQNPolicy
    from stable_baselines3.sac.policies import SACPolicy
    from stable_baselines3.td3.policies import TD3Policy
    from torch import nn

    from navbench.agents.crowd_attention import CrowdAttention
    from navbench.agents.features import GoalFrameFeatures

    policies = {
        "ActorCriticPolicy": ActorCriticPolicy,
        "DQNPolicy": DQNPolicy,
        "SACPolicy": SACPolicy,
        "TD3Policy": TD3Policy,
    }
    try:
        from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
    except ImportError:  # sb3-contrib is in the rl extra; without it no LSTM policy loads
        pass
    else:
        policies["RecurrentActorCriticPolicy"] = RecurrentActorCriticPolicy
    activations = {c.__name__: c for c in (nn.Tanh, nn.ReLU, nn.LeakyReLU, nn.ELU, nn.SiLU)}
    extractors = {c.__name__: c for c in (FlattenExtractor, GoalFrameFeatures, CrowdAttention)}
    return policies, activations, extractors


#: Constructor settings kept in a description (the rest only matter for training).
_KEPT = (
    "net_arch",
    "normalize_images",
    "features_extractor_kwargs",
    # A recurrent policy's memory.
    "lstm_hidden_size",
    "n_lstm_layers",
    "shared_lstm",
    "enable_critic_lstm",
    # A continuous policy's: the Gaussian's starting spread, the critics of SAC and TD3.
    "log_std_init",
    "n_critics",
    "share_features_extractor",
)


def is_recurrent_policy(policy: Any) -> bool:
    """Whether an SB3 policy keeps a memory through an episode (sb3-contrib's LSTM policies)."""
    return hasattr(policy, "lstm_actor")


def describe(
    policy: Any, algo: str, observed_pedestrians: int = 0, occluded: bool = False
) -> dict[str, Any]:
    """The description of an SB3 ``policy`` of the learned method ``algo``, trained with
    ``observed_pedestrians`` slots in its observation (``EnvConfig.observed_pedestrians``),
    ``occluded`` or not by the rectangles (``EnvConfig.pedestrians_occluded``)."""
    params = policy._get_constructor_parameters()
    if is_recurrent_policy(policy):
        # sb3-contrib keeps the memory's settings out of the constructor parameters.
        params.update(
            lstm_hidden_size=policy.lstm_actor.hidden_size,
            n_lstm_layers=policy.lstm_actor.num_layers,
            shared_lstm=policy.shared_lstm,
            enable_critic_lstm=policy.enable_critic_lstm,
        )
    space = policy.observation_space
    # Only a policy that was given pedestrians' states says so: older files stay byte for byte.
    slots = {"observed_pedestrians": observed_pedestrians} if observed_pedestrians else {}
    if observed_pedestrians and occluded:
        slots["pedestrians_occluded"] = True
    return {
        **slots,
        "format": FORMAT,
        "algo": algo,
        "policy": type(policy).__name__,
        "observation": {
            "size": int(space.shape[0]),
            "low": np.asarray(space.low, dtype=float).tolist(),
            "high": np.asarray(space.high, dtype=float).tolist(),
        },
        **_action_description(policy.action_space),
        "activation": params["activation_fn"].__name__,
        "features_extractor": params["features_extractor_class"].__name__,
        "settings": {k: params[k] for k in _KEPT if k in params},
    }


def _action_description(space: Any) -> dict[str, Any]:
    """A discrete space by its count (``actions``), a continuous one by its bounds."""
    if hasattr(space, "n"):
        return {"actions": int(space.n)}
    return {
        "action_box": {
            "low": np.asarray(space.low, dtype=float).tolist(),
            "high": np.asarray(space.high, dtype=float).tolist(),
        }
    }


def _action_space(description: dict[str, Any]) -> Any:
    from gymnasium import spaces

    if "action_box" in description:
        box = description["action_box"]
        low = np.array(box["low"], dtype=np.float32)
        return spaces.Box(low, np.array(box["high"], dtype=np.float32), dtype=np.float32)
    return spaces.Discrete(int(description["actions"]))


def export_policy(
    model: Any, algo: str, path: Path, observed_pedestrians: int = 0, occluded: bool = False
) -> Path:
    """Write the policy of the SB3 ``model`` as a weights-only file at ``path``, atomically
    (with the pedestrians' slots its observation was trained with, and whether the rectangles
    occluded them)."""
    import torch

    path = Path(path)
    blob = {
        "format": FORMAT,
        "description": json.dumps(describe(model.policy, algo, observed_pedestrians, occluded)),
        "state_dict": {k: v.detach().cpu() for k, v in model.policy.state_dict().items()},
    }
    with atomic_file(path) as tmp:
        torch.save(blob, tmp)
    return path


def load_weights(path: Path, algo: str) -> Any:
    """The policy in the weights-only file ``path``, ready for ``predict``; its
    ``observed_pedestrians`` is the slots of pedestrians' states its observation holds.

    Raises:
        InputError: when the file is not such a file, is for another method, or names a class
            or setting navbench does not build.
    """
    import torch

    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # the unpickler refuses anything but tensors and plain data
        raise InputError(f"{path}: not a {FORMAT} policy file: {str(exc)[:200]}") from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} policy file")
    try:
        description = json.loads(blob["description"])
        state_dict = blob["state_dict"]
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{path}: a {FORMAT} file holds a description and a state_dict") from None
    policy = _build(description, path, algo)
    try:
        policy.load_state_dict(state_dict)
    except (RuntimeError, TypeError, AttributeError) as exc:
        raise InputError(f"{path}: the weights do not fit the described network: {exc}") from None
    policy.set_training_mode(False)
    slots = description.get("observed_pedestrians", 0)
    if not isinstance(slots, int) or slots < 0:
        raise InputError(f"{path}: observed_pedestrians must be a count, got {slots!r}")
    policy.observed_pedestrians = slots
    occluded = description.get("pedestrians_occluded", False)
    if not isinstance(occluded, bool):
        raise InputError(f"{path}: pedestrians_occluded must be true or false, got {occluded!r}")
    policy.pedestrians_occluded = occluded
    return policy


def _build(description: Any, path: Path, algo: str) -> Any:
    from gymnasium import spaces

    policies, activations, extractors = _classes()
    try:
        if description["algo"] != algo:
            raise InputError(f"{path} holds a {description['algo']} policy, not {algo}")
        cls = policies[description["policy"]]
        activation = activations[description["activation"]]
        extractor = extractors[description["features_extractor"]]
        observation = description["observation"]
        low = np.array(observation["low"], dtype=np.float32)
        high = np.array(observation["high"], dtype=np.float32)
        space = spaces.Box(low=low, high=high, dtype=np.float32)
        actions = _action_space(description)
        settings = {k: v for k, v in description["settings"].items() if k in _KEPT}
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{path}: the description names an unknown part: {exc}") from None
    if space.shape != (observation["size"],):
        raise InputError(f"{path}: the observation bounds do not have the described size")
    try:
        return cls(
            space,
            actions,
            lambda _: 0.0,
            activation_fn=activation,
            features_extractor_class=extractor,
            **settings,
        )
    except (TypeError, ValueError, AssertionError) as exc:
        raise InputError(f"{path}: cannot build the described network: {exc}") from None
