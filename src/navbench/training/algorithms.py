"""The algorithms navbench trains and their typed hyperparameters (the ``hyperparams`` of a
recipe, :mod:`navbench.training.config`), by Stable-Baselines3 class."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

from navbench.errors import InputError
from navbench.registry import BUILTIN_METHODS, get_method

Features = Literal["observation", "goal_frame", "crowd_attention"]
Schedule = Literal["constant", "linear"]


@dataclass(frozen=True)
class PPOHyperparams:
    """Stable-Baselines3 PPO; the defaults are the thesis's."""

    n_steps_total: int = 4096
    """Rollout length summed over all environments (each env collects n_steps_total / n_envs)."""
    batch_size: int = 1024
    learning_rate: float = 3e-4
    lr_schedule: Schedule = "constant"
    """``constant``, or ``linear``: decay the learning rate to 0 over the run."""
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    n_epochs: int = 10
    policy_layers: tuple[int, ...] = (128, 128)
    """Hidden layers of the policy network."""
    value_layers: tuple[int, ...] = (128, 128)
    """Hidden layers of the separate value network."""
    features: Features = "observation"
    """What the networks see: the observation; ``goal_frame``: the observation plus the goal
    direction rotated into the robot's frame (see :mod:`navbench.agents.features`); or
    ``crowd_attention``: the robot's observation and the pedestrians' slots pooled by
    attention (:mod:`navbench.agents.crowd_attention`; the environment needs slots)."""


@dataclass(frozen=True)
class RecurrentPPOHyperparams(PPOHyperparams):
    """sb3-contrib's RecurrentPPO: PPO with an LSTM between the features and the policy head,
    so the policy carries a memory of the episode instead of a stack of recent frames."""

    lstm_hidden_size: int = 64
    """Units of the LSTM (one layer per ``n_lstm_layers``)."""
    n_lstm_layers: int = 1
    enable_critic_lstm: bool = False
    """Give the value network an LSTM of its own (twice the recurrent work); without it the
    value network sees the features alone, as the MLP's does."""
    policy_layers: tuple[int, ...] = (128,)
    """Hidden layers of the policy head after the LSTM."""
    value_layers: tuple[int, ...] = (128, 128)


@dataclass(frozen=True)
class A2CHyperparams:
    """Stable-Baselines3 A2C."""

    n_steps_total: int = 80
    """Rollout length summed over all environments."""
    learning_rate: float = 7e-4
    lr_schedule: Schedule = "constant"
    gamma: float = 0.99
    gae_lambda: float = 1.0
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    policy_layers: tuple[int, ...] = (128, 128)
    value_layers: tuple[int, ...] = (128, 128)
    features: Features = "observation"


@dataclass(frozen=True)
class DQNHyperparams:
    """Stable-Baselines3 DQN."""

    learning_rate: float = 1e-4
    lr_schedule: Schedule = "constant"
    buffer_size: int = 200_000
    learning_starts: int = 10_000
    batch_size: int = 256
    gamma: float = 0.99
    train_freq: int = 4
    gradient_steps: int = 1
    target_update_interval: int = 5_000
    exploration_fraction: float = 0.2
    exploration_final_eps: float = 0.05
    q_layers: tuple[int, ...] = (128, 128)
    features: Features = "observation"


@dataclass(frozen=True)
class OffPolicyHyperparams:
    """What Stable-Baselines3's SAC and TD3 share (continuous actions: the unicycle robot):
    SB3's defaults but for the networks' width and a buffer sized to the runs."""

    learning_rate: float = 3e-4
    lr_schedule: Schedule = "constant"
    buffer_size: int = 300_000
    learning_starts: int = 10_000
    batch_size: int = 256
    tau: float = 0.005
    gamma: float = 0.99
    train_freq: int = 1
    gradient_steps: int = 1
    policy_layers: tuple[int, ...] = (256, 256)
    """Hidden layers of the actor."""
    q_layers: tuple[int, ...] = (256, 256)
    """Hidden layers of each critic."""
    features: Features = "observation"


@dataclass(frozen=True)
class SACHyperparams(OffPolicyHyperparams):
    """Stable-Baselines3 SAC."""

    ent_coef: str = "auto"
    """The entropy weight, or ``auto`` to tune it to the target entropy."""


@dataclass(frozen=True)
class TD3Hyperparams(OffPolicyHyperparams):
    """Stable-Baselines3 TD3, with Gaussian exploration noise of ``action_noise`` on each
    command."""

    learning_rate: float = 1e-3
    policy_delay: int = 2
    target_policy_noise: float = 0.2
    target_noise_clip: float = 0.5
    action_noise: float = 0.1
    """Standard deviation of the exploration noise, of the [-1, 1] range."""


#: Hyperparameters by Stable-Baselines3 class: a learned method of the registry can be trained
#: when its class is one of these.
HYPERPARAMS: dict[str, type] = {
    "PPO": PPOHyperparams,
    "RecurrentPPO": RecurrentPPOHyperparams,
    "A2C": A2CHyperparams,
    "DQN": DQNHyperparams,
    "SAC": SACHyperparams,
    "TD3": TD3Hyperparams,
}

#: The Stable-Baselines3 classes of continuous actions only (the unicycle robot), and of
#: discrete actions only (the primitives).
CONTINUOUS_ONLY = frozenset({"SAC", "TD3"})
DISCRETE_ONLY = frozenset({"DQN"})

#: The Stable-Baselines3 classes whose policy is recurrent (an LSTM state per episode).
RECURRENT = frozenset({"RecurrentPPO"})


def is_recurrent(algo: str) -> bool:
    """Whether the learned method ``algo`` keeps a memory (an LSTM state) through an episode."""
    return get_method(algo).sb3_class in RECURRENT


def trainable() -> tuple[str, ...]:
    """The registered methods that ``navbench train`` can train."""
    return tuple(
        m.name for m in BUILTIN_METHODS if m.kind == "learned" and m.sb3_class in HYPERPARAMS
    )


def has_policy_network(algo: str) -> bool:
    """Whether ``algo`` trains a policy network (which demonstrations can warm-start)."""
    return "policy_layers" in {f.name for f in dataclasses.fields(hyperparams_class(algo))}


def hyperparams_class(algo: str) -> type:
    """The hyperparameter dataclass of the trainable method ``algo``."""
    if algo not in trainable():
        raise InputError(f"unknown algorithm {algo!r} to train; known: {', '.join(trainable())}")
    return HYPERPARAMS[get_method(algo).sb3_class]
