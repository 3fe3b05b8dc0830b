"""Start-up cost: ``import navbench`` and ``navbench --help`` against a bare interpreter.

Each command is run in a fresh interpreter several times and the median wall time is printed,
with its ratio to ``python -c pass`` measured in the same run. The goal is under one second for
both; heavy libraries (torch, numba, pygame, matplotlib, OMPL, Ray) must not load at import.

Usage: ``python benchmarks/startup_time.py [--repeats 7]``
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

GOAL_S = 1.0


def median_wall_time(argv: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    python = [sys.executable]
    reference = median_wall_time([*python, "-c", "pass"], args.repeats)
    print(f"python -c pass: {reference * 1000:.0f} ms (reference)")
    for label, argv in (
        ("import navbench", [*python, "-c", "import navbench"]),
        ("navbench --help", [*python, "-m", "navbench.cli", "--help"]),
    ):
        seconds = median_wall_time(argv, args.repeats)
        verdict = "meets" if seconds < GOAL_S else "MISSES"
        print(
            f"{label}: {seconds * 1000:.0f} ms, {seconds / reference:.1f}x the bare "
            f"interpreter ({verdict} the {GOAL_S:.0f} s goal)"
        )


if __name__ == "__main__":
    main()
