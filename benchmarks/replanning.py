"""Planning time of D* Lite against A* from scratch over whole episodes on sensed maps.

Both planners drive the same hard random-task episodes (seed 4242) on grids their rays fill
in, replanning whenever the grid changes (:mod:`navbench.planners.sensed`); what differs is
how: ``dstar_lite`` repairs its previous search, ``astar_replan`` searches again. The figure is
the planning time summed over an episode, averaged over the episodes, with the cells each
expanded; the ratio is A*'s time over D* Lite's, measured in the same run at each grid
resolution. The target on the 2-core reference machine is a ratio of at least 5 at the default
12 px.

Usage: ``python benchmarks/replanning.py [--episodes 30] [--resolutions 12,6,4]``
"""

from __future__ import annotations

import argparse

import numpy as np

from navbench.env.config import EnvConfig
from navbench.evaluation.episode import run_episode
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import generate_suite

TARGET = 5.0


def measure(name: str, resolution: float, suite: list) -> tuple[float, float, float]:
    """Mean planning ms, cells expanded and replans per episode of ``name`` on ``suite``."""
    method = make_method(name, MethodOptions(resolution=resolution))
    run_episode(method, suite[0], 0, EnvConfig())  # warm up: compile the kernels
    results = [run_episode(method, scenario, 0, EnvConfig()) for scenario in suite]
    return (
        float(np.mean([r.planning_time_s for r in results])) * 1000,
        float(np.mean([r.nodes_expanded for r in results])),
        float(np.mean([r.replans for r in results])),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--resolutions", default="12,6,4", help="grid cell sides in px")
    args = parser.parse_args()
    suite = list(generate_suite("hard-random", args.episodes, 4242))
    for resolution in (float(r) for r in args.resolutions.split(",")):
        dstar = measure("dstar_lite", resolution, suite)
        astar = measure("astar_replan", resolution, suite)
        ratio = astar[0] / dstar[0]
        verdict = "meets" if ratio >= TARGET else "MISSES"
        print(
            f"{resolution:4.0f} px  dstar_lite {dstar[0]:6.2f} ms/episode "
            f"({dstar[1]:7.0f} cells, {dstar[2]:4.0f} replans)   astar_replan {astar[0]:6.2f} "
            f"ms/episode ({astar[1]:7.0f} cells, {astar[2]:4.0f} replans)   "
            f"{ratio:4.2f}x less planning time ({verdict} the {TARGET:g}x target)"
        )


if __name__ == "__main__":
    main()
