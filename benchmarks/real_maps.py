"""Real maps at real size: converting them, the exact optimum on them, and each method's episode
outside its own planning, against the targets of issue 29.

Maps: MovingAI's Boston_0_256 (a street map), den520d and brc202d (game maps) at 3 px a cell
(``../shared/movingai``, beside the project), and Nav2's depot (a warehouse SLAM map,
``data/ros``). For each it prints:

- the conversion of ``--count`` solvable problems (``from-movingai`` / ``from-ros``), against
  60 s;
- the exact optimum's time per query on those scenarios once the map's graph is built (median
  against 100 ms, worst against 1 s), and the first query's, which builds it;
- each method's time per episode outside its own planning (the tracker, the environment's
  steps, sensing), median and worst, against 0.5 s; the planning time beside it.

The anchor: Polyanya (Cui, Harabor and Grastien, IJCAI 2017) answers exact any-angle shortest
paths for a point on MovingAI maps of this size in milliseconds (its paper's figures);
navbench's optimum is for a disc, certified by a lower bound, on a few thousand polygon vertices.

Usage: ``python benchmarks/real_maps.py [--count 20] [--methods optimal,astar,...]
[--clearance PX]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from navbench.converters.movingai import suite_from_movingai
from navbench.converters.ros import suite_from_ros
from navbench.env.config import EnvConfig
from navbench.evaluation.episode import run_episode
from navbench.planners.optimal import shortest_path
from navbench.registry import MethodOptions, fit_to_suite, make_method
from navbench.search.visibility import _cached

ROOT = Path(__file__).resolve().parents[1]
MOVINGAI = ROOT.parent / "shared" / "movingai"
CONVERT_TARGET_S = 60.0
MEDIAN_TARGET_MS = 100.0
WORST_TARGET_MS = 1000.0
OUTSIDE_TARGET_S = 0.5


def maps(count: int, clearance: float | None):
    """``(name, suite, seconds to convert)`` for each map found, each problem proven for the
    robot's radius plus ``clearance`` px (the converters' ``--clearance``)."""
    for name, scen in (
        ("Boston_0_256", "Boston_0_256-even-10.scen"),
        ("den520d", "den520d-even-1.scen"),
        ("brc202d", "brc202d-even-1.scen"),
    ):
        if not (MOVINGAI / f"{name}.map").exists():
            print(f"{name}: not in {MOVINGAI}; skipped")
            continue
        started = time.perf_counter()
        suite, _ = suite_from_movingai(
            MOVINGAI / f"{name}.map", MOVINGAI / scen, cell=3.0, count=count, clearance=clearance
        )
        yield name, suite, time.perf_counter() - started
    started = time.perf_counter()
    suite, _ = suite_from_ros(
        ROOT / "data" / "ros" / "depot.yaml", count=count, seed=1, clearance=clearance
    )
    yield "depot (ROS)", suite, time.perf_counter() - started


def verdict(value: float, target: float) -> str:
    return f"{value / target:.2f}x the target ({'meets' if value <= target else 'MISSES'})"


def exact_optimum(suite) -> None:
    _cached.cache_clear()  # the conversion built the map's graph; time building it again
    times = []
    for scenario in suite:
        started = time.perf_counter()
        shortest_path(scenario)
        times.append((time.perf_counter() - started) * 1000)
    first, rest = times[0], times[1:] or times
    median, worst = statistics.median(rest), max(rest)
    print(
        f"  exact optimum: first query (builds the map's graph) {first:.0f} ms; then median "
        f"{median:.1f} ms, {verdict(median, MEDIAN_TARGET_MS)}; worst {worst:.0f} ms, "
        f"{verdict(worst, WORST_TARGET_MS)}"
    )


def outside_planning(suite, methods: list[str]) -> None:
    options = fit_to_suite(MethodOptions(), suite)
    for name in methods:
        # The replanners start from their sensed map (map_knowledge "auto" is theirs).
        config = EnvConfig()
        method = make_method(name, options)
        run_episode(method, suite[0], suite[0].seed or 0, config)  # warm up: compiles
        outside, planning, successes = [], [], 0
        for scenario in suite:
            started = time.perf_counter()
            result = run_episode(method, scenario, scenario.seed or 0, config)
            total = time.perf_counter() - started
            plan = result.planning_time_s or 0.0
            outside.append(total - plan)
            planning.append(plan)
            successes += result.success
        worst = max(outside)
        print(
            f"  {name:<13} success {successes / len(suite):.2f}; outside planning median "
            f"{statistics.median(outside) * 1000:.0f} ms, worst {worst * 1000:.0f} ms, "
            f"{verdict(worst, OUTSIDE_TARGET_S)}; planning median "
            f"{statistics.median(planning) * 1000:.1f} ms"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20)
    parser.add_argument("--methods", default="optimal,astar,rrtconnect,astar_replan,dstar_lite")
    parser.add_argument(
        "--clearance",
        type=float,
        default=None,
        help="px a side each problem must spare (default: the converters', 1)",
    )
    args = parser.parse_args()
    for name, suite, seconds in maps(args.count, args.clearance):
        first = suite[0]
        print(
            f"{name}: {len(first.obstacles)} rectangles, {first.arena_width:g} x "
            f"{first.arena_height:g} px; {len(suite)} solvable problems converted in "
            f"{seconds:.1f} s, {verdict(seconds, CONVERT_TARGET_S)}"
        )
        exact_optimum(suite)
        outside_planning(suite, args.methods.split(","))


if __name__ == "__main__":
    main()
