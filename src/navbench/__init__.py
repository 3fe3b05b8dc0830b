"""navbench: a reproducible benchmark for mobile-robot navigation.

Importing the package registers the Gymnasium ids; nothing heavy (numba, torch, pygame,
matplotlib, OMPL, Ray) is imported until it is used.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

ENV_ID = "navbench/Navigation-v0"

# One place for every id (as in gymnasium/envs/__init__.py); variants are kwargs, not classes.
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="navbench.env.navigation:NavigationEnv")

__all__ = ["ENV_ID", "__version__"]
