"""navbench: a reproducible benchmark for mobile-robot navigation.

Importing the package registers the Gymnasium ids; nothing heavy (numba, torch, pygame,
matplotlib, OMPL, Ray) is imported until it is used.
"""

# Gymnasium's registry under another name: navbench.registry is navbench's method registry.
from gymnasium.envs.registration import register
from gymnasium.envs.registration import registry as gymnasium_registry

from navbench._version import __version__

ENV_ID = "navbench/Navigation-v0"

#: The step limit of the registered spec: EnvConfig's default max_steps (see the card).
MAX_EPISODE_STEPS = 400

# One place for every id (as in gymnasium/envs/__init__.py); variants are kwargs, not classes.
if ENV_ID not in gymnasium_registry:
    register(
        id=ENV_ID,
        entry_point="navbench.env.navigation:NavigationEnv",
        vector_entry_point="navbench.env.batched:BatchedNavigationEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )

__all__ = ["ENV_ID", "__version__"]
