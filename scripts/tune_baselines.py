"""Tune the classical methods as the policy was tuned: on development maps only, with a budget,
and with a record.

For each method with a parameter to choose, every candidate value runs on the same development
suites (seeds 900,000 to 999,999, which no test suite uses), under the conditions the main job
runs the method in; the candidate of highest success, pooled over the suites, wins (SPL breaks
ties; for the sampling planners' iteration budget, the smallest within 0.01 of the best's
success and SPL, and for A*'s grid the coarsest, since both buy time with what they add).
Each method's tuning card,
``src/navbench/tuning/<method>.json``, records the candidates, their results, the suites, the
rule and the choice; ``tests/test_tuning.py`` checks that every method's default is its card's
choice, and the report's provenance shows the cards.

Usage: ``python scripts/tune_baselines.py [--episodes 100] [--workers 2] [--method NAME ...]``
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import multiprocessing
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from navbench import __version__
from navbench.env.records import condition_settings
from navbench.evaluation.episode import run_episode
from navbench.planners.optimal import shortest_path
from navbench.registry import MethodOptions, make_method, with_settings
from navbench.scenarios import generate_scenario
from navbench.scenarios.seeds import DEVELOPMENT_SEED_MIN, seed_family
from navbench.tuning_cards import CARDS

#: The development suites: (profile, environment) each, from the first development seed.
KNOWN = ("hard-random", {})
SENSED = ("hard-random", {"map_knowledge": "sensed"})
THESIS = ("hard", {})
UNICYCLE = ("hard-random", {"action": "unicycle"})
UNICYCLE_MOVING = ("hard-random", {"action": "unicycle", "moving_obstacles": 4})


@dataclass(frozen=True)
class Tuning:
    """One method's parameter, its candidates, and the development conditions they run in."""

    parameter: str
    values: tuple[Any, ...]
    conditions: tuple[tuple[str, dict[str, Any]], ...]
    rule: str = "highest success, then highest SPL"


TUNINGS = {
    "astar": Tuning(
        "resolution",
        (6.0, 8.0, 12.0, 16.0),
        (THESIS, KNOWN),
        "the coarsest resolution within 0.01 of the best's success and SPL",
    ),
    "astar_replan": Tuning("shield_margin", (0.0, 1.0, 2.0, 3.0, 4.0), (SENSED,)),
    "dstar_lite": Tuning("shield_margin", (0.0, 1.0, 2.0, 3.0, 4.0), (SENSED,)),
    "dwa": Tuning("clearance_weight", (0.0, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8), (KNOWN, SENSED)),
    "rrtstar": Tuning(
        "budget",
        (1500, 3000, 6000),
        (THESIS,),
        "the smallest budget within 0.01 of the best's success and SPL",
    ),
    "rrtconnect": Tuning(
        "budget",
        (1500, 3000, 6000),
        (THESIS,),
        "the smallest budget within 0.01 of the best's success and SPL",
    ),
    # Its samples (256) and horizon (12 periods, 3 s) are what 20 ms a step affords
    # (benchmarks/controllers.py); its temperature is tuned.
    "mppi": Tuning("mppi_temperature", (0.1, 0.3, 1.0, 3.0), (UNICYCLE, UNICYCLE_MOVING)),
}
#: Methods with nothing to tune, and why.
UNTUNED = {
    "optimal": "exact: the shortest path into the goal disc, whose one setting (8 polygon "
    "segments per quarter circle) bounds its error (0.04 % on the thesis maps), not its result",
    "lattice": "a search whose one setting (0.5 px duplicate detection) trades exactness for "
    "memory; its answer is called the fewest steps found, with a certified floor beside it",
}


def method_for(name: str, parameter: str, value: Any) -> Any:
    """The method ``name`` with ``parameter`` set to ``value``."""
    if name == "dwa":
        from navbench.controllers.dwa import DynamicWindow

        return DynamicWindow(**{parameter: value})
    if parameter == "budget":
        return make_method(name, MethodOptions())
    if parameter in {f.name for f in dataclasses.fields(MethodOptions)}:
        return make_method(name, MethodOptions(**{parameter: value}))
    # A method's own setting; the cards name mppi's temperature "mppi_temperature".
    field = parameter.removeprefix(f"{name}_")
    return make_method(name, with_settings(MethodOptions(), name, **{field: value}))


@functools.lru_cache(maxsize=1024)
def development_map(profile: str, index: int) -> tuple[Any, Any]:
    """Development map ``index`` of ``profile`` and its exact optimum, made once per worker:
    every candidate of every method meets the same maps."""
    scenario = generate_scenario(profile, DEVELOPMENT_SEED_MIN + index)
    return scenario, shortest_path(scenario)


def run_one(task: tuple[str, str, Any, str, dict[str, Any], int]) -> dict[str, Any]:
    """One episode of one candidate: success, SPL term, outcome."""
    name, parameter, value, profile, env, index = task
    scenario, optimum = development_map(profile, index)
    budget = value if parameter == "budget" else None
    config, extras = condition_settings(env, f"{profile}'s env")
    method = method_for(name, parameter, value)
    method.map_knowledge = extras["map_knowledge"]  # what the evaluation's registry would set
    result = run_episode(method, scenario, scenario.seed, config, budget)
    term = 0.0
    if result.success and optimum.feasible:
        term = optimum.length / max(result.path_length, optimum.length)
    return {"success": result.success, "spl": term, "outcome": result.outcome}


def tune(name: str, tuning: Tuning, episodes: int, pool: Any) -> dict[str, Any]:
    """Every candidate on every development suite, and the choice."""
    candidates = []
    for value in tuning.values:
        tasks = [
            (name, tuning.parameter, value, profile, env, i)
            for profile, env in tuning.conditions
            for i in range(episodes)
        ]
        results = pool.map(run_one, tasks)
        outcomes: dict[str, int] = {}
        for r in results:
            outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
        candidates.append(
            {
                "value": value,
                "episodes": len(results),
                "success": sum(r["success"] for r in results) / len(results),
                "spl": sum(r["spl"] for r in results) / len(results),
                "outcomes": dict(sorted(outcomes.items())),
            }
        )
        print(f"{name} {tuning.parameter}={value}: {candidates[-1]}", flush=True)
    return {
        "method": name,
        "parameter": tuning.parameter,
        "suites": [
            {
                "profile": profile,
                "env": env,
                "first_seed": DEVELOPMENT_SEED_MIN,
                "scenarios": episodes,
                "seed_family": seed_family(DEVELOPMENT_SEED_MIN),
            }
            for profile, env in tuning.conditions
        ],
        "rule": tuning.rule,
        "candidates": candidates,
        "chosen": choose(candidates, tuning.rule),
        "command": f"python scripts/tune_baselines.py --episodes {episodes} --method {name}",
        "navbench_version": __version__,
    }


def choose(candidates: Sequence[dict[str, Any]], rule: str) -> Any:
    """The chosen value under ``rule``."""
    best = max(candidates, key=lambda c: (c["success"], c["spl"]))
    close = [
        c["value"]
        for c in candidates
        if best["success"] - c["success"] <= 0.01 + 1e-12 and best["spl"] - c["spl"] <= 0.01 + 1e-12
    ]
    if rule.startswith("the smallest"):
        return min(close)
    if rule.startswith("the coarsest"):
        return max(close)
    return best["value"]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--method", action="append", choices=sorted([*TUNINGS, *UNTUNED]))
    args = parser.parse_args(argv)
    names = args.method or [*TUNINGS, *UNTUNED]
    CARDS.mkdir(parents=True, exist_ok=True)
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        for name in names:
            if name in UNTUNED:
                card = {"method": name, "tuned": "nothing", "why": UNTUNED[name]}
            else:
                card = tune(name, TUNINGS[name], args.episodes, pool)
            path = CARDS / f"{name}.json"
            path.write_text(json.dumps(card, indent=2, default=_plain) + "\n", encoding="utf-8")
            print(f"wrote {path}: chosen {card.get('chosen', '—')}")
    return 0


def _plain(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"{value!r} is not JSON")


if __name__ == "__main__":
    sys.exit(main())
