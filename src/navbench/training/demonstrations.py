"""Warm-starting a policy by cloning the exact solver's driven path (behaviour cloning).

A reactive policy left to PPO alone learns safe habits first, such as following the arena's
walls around the obstacles, and gives them up slowly. Cloning a near-optimal driver first
starts PPO from shortest paths instead. The teacher is the exact shortest path (planned with a
few px of extra radius, so that imitation's small errors have room) driven by the same path
tracker the planners use. Demonstrations are collected with noise injection: a share of the
steps take a random action while the label is still the teacher's, so that the clone also
learns how to get back onto the path (after Laskey et al., DART, 2017).

Only the policy's starting weights come from this; what is trained and shipped is a PPO model,
and it sees the observation alone at test time. Demonstration maps are training maps (seeds of
at least :data:`navbench.env.navigation.TRAIN_SEED_MIN`), disjoint from every test suite.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from navbench.controllers.tracker import PathTracker, RegulatedPurePursuit, follower
from navbench.env.config import EnvConfig
from navbench.env.navigation import TRAIN_SEED_MIN, NavigationEnv
from navbench.errors import InputError
from navbench.planners.optimal import shortest_path
from navbench.scenarios import Profile, Scenario, generate_scenario

#: Demonstration maps are drawn from seeds this far above the start of training seeds, with
#: their own generator, so a run's demonstrations never depend on its training maps.
DEMO_SEED_OFFSET = 500_000_000


@dataclass(frozen=True)
class Demonstrations:
    """Observations, the teacher's actions there, and the discounted returns that followed,
    episode after episode (``starts`` marks each episode's first sample)."""

    observations: np.ndarray
    actions: np.ndarray
    returns: np.ndarray
    starts: np.ndarray
    episodes: int
    successes: int

    @classmethod
    def joined(cls, parts: list[Demonstrations]) -> Demonstrations:
        """The demonstrations of several collections (the domains of a run), in order."""
        if len(parts) == 1:
            return parts[0]
        return cls(
            np.concatenate([p.observations for p in parts]),
            np.concatenate([p.actions for p in parts]),
            np.concatenate([p.returns for p in parts]),
            np.concatenate([p.starts for p in parts]),
            sum(p.episodes for p in parts),
            sum(p.successes for p in parts),
        )


def collect(
    profile: Profile | None,
    config: EnvConfig,
    episodes: int,
    seed: int,
    gamma: float,
    noise: float = 0.2,
    margin: float = 4.0,
    frames: int = 1,
    scenarios: Sequence[Scenario] | None = None,
) -> Demonstrations:
    """Drive ``episodes`` training maps of ``profile`` with the teacher (or, given
    ``scenarios``, episodes on scenarios drawn from them: a suite's training worlds).

    Args:
        noise: Probability of a random action instead of the teacher's (the label stays the
            teacher's).
        margin: Extra robot radius, px, of the teacher's plan and its collision checks.
        frames: Observations per sample, stacked as the policy will see them.
    """
    from navbench.agents.policies import FrameStack

    if (profile is None) == (scenarios is None):
        raise InputError("collect needs a profile or scenarios to draw from, not both")
    rng = np.random.default_rng(seed)
    env = NavigationEnv(config=config, profile=profile)
    observations, actions, returns, starts = [], [], [], []
    successes = 0
    for _ in range(episodes):
        if scenarios is not None:
            scenario = scenarios[int(rng.integers(len(scenarios)))]
        else:
            map_seed = int(rng.integers(TRAIN_SEED_MIN + DEMO_SEED_OFFSET, 2**31 - 1))
            scenario = generate_scenario(profile, map_seed, config.arena)
        teacher = _teacher(scenario, config, margin)
        if teacher is None:
            continue
        obs, _ = env.reset(options={"scenario": scenario})
        stack = FrameStack(frames, obs.shape[0])
        rewards = []
        while True:
            label = teacher.act(env.pose, env.velocity)
            action = config.kind.random_action(rng) if rng.random() < noise else label
            observations.append(stack.push(obs, not rewards))
            starts.append(not rewards)
            actions.append(label)
            obs, reward, terminated, truncated, info = env.step(action)
            rewards.append(reward)
            if terminated or truncated:
                successes += info["outcome"] == "goal"
                break
        returns.append(_discounted(np.asarray(rewards), gamma))
    return Demonstrations(
        observations=np.asarray(observations, dtype=np.float32),
        actions=np.asarray(actions, dtype=np.float32 if config.kind.continuous else np.int64),
        returns=np.concatenate(returns).astype(np.float32),
        starts=np.asarray(starts, dtype=bool),
        episodes=episodes,
        successes=successes,
    )


def _teacher(
    scenario: Any, config: EnvConfig, margin: float
) -> PathTracker | RegulatedPurePursuit | None:
    """The teacher's tracker on ``scenario``: the shortest path of a disc ``margin`` px wider,
    or of the robot itself where the wider disc does not fit (a random task's start or goal
    near a wall or a rectangle), driven by the path tracker (Regulated Pure Pursuit on the
    unicycle); ``None`` if neither has a path."""
    for extra in (margin, 0.0):
        try:
            wider = dataclasses.replace(scenario, robot_radius=scenario.robot_radius + extra)
            plan = shortest_path(wider)
        except InputError:  # the wider disc does not fit where the robot starts or ends
            continue
        if plan.feasible:
            return follower(plan.path, wider, config)
    return None


def _discounted(rewards: np.ndarray, gamma: float) -> np.ndarray:
    out = np.empty_like(rewards)
    running = 0.0
    for t in range(rewards.shape[0] - 1, -1, -1):
        running = rewards[t] + gamma * running
        out[t] = running
    return out


def clone(
    model: Any,
    demos: Demonstrations,
    epochs: int,
    batch_size: int = 1024,
    learning_rate: float = 1e-3,
    seed: int = 0,
) -> list[float]:
    """Fit ``model``'s policy to the teacher's actions (cross-entropy) and its value network to
    the returns (so that PPO's first advantages are not noise); returns each epoch's mean
    cross-entropy."""
    import torch

    from navbench.agents.weights import is_recurrent_policy

    policy = model.policy
    if not hasattr(policy, "evaluate_actions"):
        return _clone_actor(policy, demos, epochs, batch_size, learning_rate, seed)
    optimiser = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    obs = torch.as_tensor(demos.observations)
    actions = torch.as_tensor(demos.actions)
    returns = torch.as_tensor(demos.returns)
    starts = torch.as_tensor(demos.starts, dtype=torch.float32)
    generator = torch.Generator().manual_seed(seed)
    recurrent = is_recurrent_policy(policy)
    # A recurrent policy learns from runs of consecutive samples (its memory carried through
    # them, cleared where an episode starts); a feed-forward one from single samples.
    length = min(CHUNK, obs.shape[0]) if recurrent else 1
    chunks = _chunks(obs.shape[0], length)
    per_batch = max(1, batch_size // length)
    history = []
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = torch.randperm(chunks.shape[0], generator=generator)
        total, batches = 0.0, 0
        for first in range(0, chunks.shape[0], per_batch):
            index = chunks[order[first : first + per_batch]].reshape(-1)
            if recurrent:
                values, log_prob = _evaluate_sequences(
                    policy, obs[index], actions[index], starts[index], length
                )
            else:
                values, log_prob, _ = policy.evaluate_actions(obs[index], actions[index])
            imitation = -log_prob.mean()
            value_loss = torch.nn.functional.mse_loss(values.flatten(), returns[index])
            loss = imitation + 0.5 * value_loss
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(imitation.detach())
            batches += 1
        history.append(total / batches)
    policy.set_training_mode(False)
    return history


def _clone_actor(
    policy: Any,
    demos: Demonstrations,
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
) -> list[float]:
    """SAC's or TD3's actor fitted to the teacher's commands (mean squared error of its
    deterministic, squashed action); the critics learn from the run itself. Each epoch's mean
    error is returned."""
    import torch

    actor = policy.actor
    optimiser = torch.optim.Adam(actor.parameters(), lr=learning_rate)
    obs = torch.as_tensor(demos.observations)
    # A squashed action never reaches the bounds, so the labels stop a hair inside them.
    labels = torch.as_tensor(demos.actions).clamp(-0.98, 0.98)
    generator = torch.Generator().manual_seed(seed)
    history = []
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = torch.randperm(obs.shape[0], generator=generator)
        total, batches = 0.0, 0
        for first in range(0, obs.shape[0], batch_size):
            index = order[first : first + batch_size]
            if hasattr(actor, "action_dist"):  # SAC: the squashed mean
                predicted = actor(obs[index], deterministic=True)
            else:
                predicted = actor(obs[index])
            loss = torch.nn.functional.mse_loss(predicted, labels[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach())
            batches += 1
        history.append(total / batches)
    if hasattr(policy, "actor_target"):  # TD3 starts its target actor where the clone is
        policy.actor_target.load_state_dict(actor.state_dict())
    policy.set_training_mode(False)
    return history


#: Samples per run in a recurrent policy's cloning: longer than most turns to make, shorter
#: than most episodes. A run that starts within an episode starts with an empty memory, as a
#: recurrent PPO rollout's first step does not (a small difference, for the warm start only).
CHUNK = 64


def _chunks(samples: int, length: int) -> Any:
    """The sample indices in runs of ``length`` consecutive samples, one run per row (the
    last samples, fewer than ``length``, left out when ``length`` > 1)."""
    import torch

    runs = samples // length
    return torch.arange(runs * length).reshape(runs, length)


def _evaluate_sequences(
    policy: Any, obs: Any, actions: Any, starts: Any, length: int
) -> tuple[Any, Any]:
    """A recurrent policy's values and log-probabilities along runs of ``length`` consecutive
    samples, each from an empty memory (sb3-contrib's layout: the runs one after another)."""
    import torch
    from sb3_contrib.common.recurrent.type_aliases import RNNStates

    runs = obs.shape[0] // length
    starts = starts.clone()
    starts[::length] = 1.0  # each run begins with an empty memory

    def empty(lstm: Any) -> tuple[Any, Any]:
        shape = (lstm.num_layers, runs, lstm.hidden_size)
        return torch.zeros(shape), torch.zeros(shape)

    critic = policy.lstm_critic or policy.lstm_actor
    states = RNNStates(empty(policy.lstm_actor), empty(critic))
    values, log_prob, _ = policy.evaluate_actions(obs, actions, states, starts)
    return values, log_prob
