"""The methods ``navbench evaluate --algo`` knows, built from one typed set of options."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Literal

from navbench.config import InputError

#: Classical planners, in the order summaries list them.
PLANNERS = (
    "astar",
    "optimal",
    "rrt",
    "rrtconnect",
    "rrtstar",
    "informed_rrtstar",
    "bitstar",
    "prmstar",
)
#: Learned policies (Stable-Baselines3 models).
LEARNED = ("ppo", "a2c", "dqn")
ALGORITHMS = PLANNERS + LEARNED


@dataclass(frozen=True)
class MethodOptions:
    """Settings of the methods; each method reads the ones that concern it."""

    resolution: float = 12.0
    """A*: grid cell side in px."""
    inflation: Literal["round", "square"] = "round"
    """A*: exact rounded inflation of the rectangles, or the thesis's square one."""
    corner_cutting: bool = False
    """A*: allow a diagonal move past a blocked cell."""
    segments: int = 8
    """Exact solver: polygon segments per quarter circle of a rounded corner."""
    simplify: bool = False
    """OMPL planners: shortcut and smooth the path after planning."""
    model: str | None = None
    """Learned policies: the model file (default: the model navbench ships)."""


def parse_algorithms(text: str) -> tuple[str, ...]:
    """``"astar,rrtstar"`` -> ``("astar", "rrtstar")``; an unknown name is an error listing
    the known ones."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise InputError(f"--algo needs at least one algorithm; known: {', '.join(ALGORITHMS)}")
    for name in names:
        if name not in ALGORITHMS:
            raise InputError(
                f"unknown algorithm {name!r}; known algorithms are {', '.join(ALGORITHMS)}"
            )
    if len(set(names)) != len(names):
        raise InputError(f"--algo names an algorithm twice: {text!r}")
    return names


def make_method(name: str, options: MethodOptions) -> Any:
    """A fresh method ``name`` configured by ``options``."""
    if name == "astar":
        from navbench.planners.astar import GridAStar

        return GridAStar(options.resolution, options.inflation, options.corner_cutting)
    if name == "optimal":
        from navbench.planners.optimal import OptimalPlanner

        return OptimalPlanner(options.segments)
    if name in PLANNERS:
        from navbench.planners.ompl_base import make_ompl_planner

        return make_ompl_planner(name, simplify=options.simplify)
    if name in LEARNED:
        return _policy(name, options.model)
    raise InputError(f"unknown algorithm {name!r}; known algorithms are {', '.join(ALGORITHMS)}")


@functools.lru_cache(maxsize=8)
def _policy(name: str, model: str | None) -> Any:
    """Load each model once per process (a worker runs many scenarios with it)."""
    from navbench.agents.policies import load_policy

    return load_policy(name, model)
