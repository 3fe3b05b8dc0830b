"""The step cap of an episode: the environment's ``max_steps``, or a multiple of the
scenario's exact optimum where that is more (maps converted from grids, whose paths run to
thousands of px)."""

from __future__ import annotations

import math

from navbench.env.config import EnvConfig

#: The step cap on a map converted from a grid, as a multiple of the exact optimum's steps at
#: the robot's top speed: a street or warehouse map's paths are thousands of px, where the 400
#: steps of the thesis's arena turn "slow" into "failed" for every method at once. Four times
#: the optimum leaves room for the turns and detours of every method here (BARN allows 100 s
#: where its optimal time is about 5 s at 2 m/s, and 20 s at its DWA's 0.5 m/s).
REAL_MAP_CAP_PER_OPTIMUM = 4.0


def step_cap(config: EnvConfig, multiple: float | None, optimal: float | None) -> int:
    """The step cap of an episode: ``config.max_steps``, or ``multiple`` times the optimum's
    steps at the robot's top speed where that is more."""
    if multiple is None or optimal is None or not math.isfinite(optimal):
        return config.max_steps
    return max(config.max_steps, math.ceil(multiple * optimal / config.step_reach))
