"""Planning time of D* Lite against A* from scratch over whole episodes on sensed maps.

Both planners drive the same hard random-task episodes (seed 4242) on grids their rays fill
in, replanning whenever the grid changes (:mod:`navbench.replanners.sensed`); what differs is
how: ``dstar_lite`` repairs its previous search, ``astar_replan`` searches again. The figure is
the planning time summed over an episode, averaged over the episodes, with the cells each
expanded; the ratio is A*'s time over D* Lite's, measured in the same run at each grid
resolution. The target on the 2-core reference machine is a ratio of at least 5 at the default
12 px.

Then the same on real maps of at least 256 x 256 cells, sensed (issue 29): MovingAI's
Boston_0_256 (a street map) and brc202d (a game map, 530 x 481) at 3 px a cell, from
``../shared/movingai`` beside the project, each grid planner on the map's own 3 px cells (the
default that fits it), over the same problems of the maps' ``.scen`` files.

Usage: ``python benchmarks/replanning.py [--episodes 30] [--resolutions 12,6,4] [--real 20]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navbench.env.config import EnvConfig
from navbench.evaluation.episode import run_episode
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import generate_suite

TARGET = 5.0
MOVINGAI = Path(__file__).resolve().parents[2] / "shared" / "movingai"


def measure(
    name: str, resolution: float, suite: list, config: EnvConfig | None = None
) -> tuple[float, float, float, float]:
    """Mean planning ms, cells expanded, replans and success per episode of ``name``."""
    config = config or EnvConfig()
    method = make_method(name, MethodOptions(resolution=resolution))
    run_episode(method, suite[0], 0, config)  # warm up: compile the kernels
    results = [run_episode(method, scenario, 0, config) for scenario in suite]
    return (
        float(np.mean([r.planning_time_s for r in results])) * 1000,
        float(np.mean([r.nodes_expanded for r in results])),
        float(np.mean([r.replans for r in results])),
        float(np.mean([r.success for r in results])),
    )


def real_maps(count: int) -> None:
    from navbench.converters.movingai import suite_from_movingai

    for name, scen in (
        ("Boston_0_256", "Boston_0_256-even-10.scen"),
        ("brc202d", "brc202d-even-1.scen"),
    ):
        if not (MOVINGAI / f"{name}.map").exists():
            print(f"{name}: not in {MOVINGAI}; skipped")
            continue
        suite, _ = suite_from_movingai(
            MOVINGAI / f"{name}.map", MOVINGAI / scen, cell=3.0, count=count
        )
        scenarios = list(suite)
        config = EnvConfig()  # both start from a sensed map: their map_knowledge "auto"
        dstar = measure("dstar_lite", 3.0, scenarios, config)
        astar = measure("astar_replan", 3.0, scenarios, config)
        ratio = astar[0] / dstar[0]
        verdict = "meets" if ratio >= TARGET else "MISSES"
        width, height = scenarios[0].arena
        print(
            f"{name} ({int(width // 3)} x {int(height // 3)} cells of 3 px, sensed): dstar_lite "
            f"{dstar[0]:7.2f} ms/episode ({dstar[1]:8.0f} cells, {dstar[2]:4.0f} replans, success "
            f"{dstar[3]:.2f})   astar_replan {astar[0]:7.2f} ms/episode ({astar[1]:8.0f} cells, "
            f"{astar[2]:4.0f} replans, success {astar[3]:.2f})   {ratio:4.2f}x less planning "
            f"time ({verdict} the {TARGET:g}x target)"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--resolutions", default="12,6,4", help="grid cell sides in px")
    parser.add_argument("--real", type=int, default=20, help="problems per real map (0: none)")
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
    if args.real:
        real_maps(args.real)


if __name__ == "__main__":
    main()
