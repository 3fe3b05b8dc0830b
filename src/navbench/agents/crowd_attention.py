"""A features extractor with attention over the pedestrians a policy is given, in the spirit of
SARL (Chen, Liu, Everett and How, "Crowd-Robot Interaction", ICRA 2019).

The observation ends with ``slots`` pedestrians' states
(:data:`~navbench.env.layout.PERSON_SLOT_FEATURES`: position and velocity in the robot's
frame, and whether the slot holds someone). The extractor treats them as a set:

- each pedestrian's state, beside the robot's own (its first ``robot_features`` features: the
  goal and its motion), is embedded by one network, ``e_i``, and mapped to ``h_i``;
- each gets a score from ``e_i`` and the mean embedding of all seen, the crowd's context;
- the softmax of the scores over the seen pedestrians weighs the ``h_i`` into one vector.

An empty slot takes no part: the features depend only on who is seen, not on their order or on
what empty slots hold (a test). The output is the rest of the observation (the robot's
features and its rays, unchanged) followed by the crowd's vector. It is an SB3
``BaseFeaturesExtractor``, so PPO, SAC and the others take it through ``policy_kwargs``, and a
weights-only file rebuilds it by name.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from navbench.env.layout import PERSON_SLOT_FEATURES, SLOT_SIZE

#: The column of a slot that says whether it holds someone.
SEEN = [name for name, _ in PERSON_SLOT_FEATURES].index("person_seen")


class CrowdAttention(BaseFeaturesExtractor):
    """The robot's observation, then the attention-pooled crowd.

    Args:
        observation_space: the environment's, whose last ``slots`` x 5 entries are the slots.
        slots: the pedestrians' slots at the observation's end.
        robot_features: how many of the observation's first entries are the robot's own state,
            set beside each pedestrian's.
        embedding: the width of each pedestrian's embedding and of the crowd's vector.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Box,
        slots: int,
        robot_features: int,
        embedding: int = 64,
    ) -> None:
        size = int(observation_space.shape[0])
        robot = size - slots * SLOT_SIZE
        if slots < 1 or robot < robot_features or robot_features < 0:
            raise ValueError(
                f"an observation of {size} holds no {slots} slots after {robot_features} "
                "robot features"
            )
        super().__init__(observation_space, features_dim=robot + embedding)
        self.slots, self.robot, self.robot_features = slots, robot, robot_features
        person = SLOT_SIZE - 1 + robot_features
        self.embed = nn.Sequential(
            nn.Linear(person, embedding), nn.ReLU(), nn.Linear(embedding, embedding), nn.ReLU()
        )
        self.value = nn.Sequential(nn.Linear(embedding, embedding), nn.ReLU())
        self.score = nn.Sequential(
            nn.Linear(2 * embedding, embedding), nn.ReLU(), nn.Linear(embedding, 1)
        )
        #: The last call's attention weights, ``(batch, slots)`` (0 for an empty slot).
        self.attention: torch.Tensor | None = None

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        robot = observations[:, : self.robot]
        people = observations[:, self.robot :].reshape(-1, self.slots, SLOT_SIZE)
        seen = people[:, :, SEEN] > 0.5
        states = torch.cat([people[:, :, :SEEN], people[:, :, SEEN + 1 :]], dim=2)
        own = robot[:, None, : self.robot_features].expand(-1, self.slots, -1)
        embedded = self.embed(torch.cat([own, states], dim=2))
        weight = seen.to(embedded.dtype)[:, :, None]
        count = weight.sum(dim=1).clamp(min=1.0)
        context = (embedded * weight).sum(dim=1) / count
        scores = self.score(torch.cat([embedded, context[:, None].expand_as(embedded)], dim=2))
        scores = scores.squeeze(2).masked_fill(~seen, float("-inf"))
        # No one seen: every score -inf, whose softmax is undefined; their weights are 0.
        attention = torch.softmax(scores, dim=1).nan_to_num(0.0) * seen
        self.attention = attention.detach()
        crowd = (attention[:, :, None] * self.value(embedded)).sum(dim=1)
        return torch.cat([robot, crowd], dim=1)
