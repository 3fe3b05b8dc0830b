"""First-run timings: do a fresh clone's rows time the method, or Numba's compiler?

Runs the same ``navbench evaluate`` twice in subprocesses that share one empty Numba cache
folder (``NUMBA_CACHE_DIR``): the first compiles every kernel, the second finds them cached.
Each worker runs every method once, untimed, before its first timed episode, so the two runs'
timing columns should agree within noise. Prints each method's mean and largest planning and
decision time in both runs and the ratio of the means (first over warm); a compile in the
timing shows as a ratio
in the thousands (D* Lite's first episode took 8 s against 1 ms before the warm-up).

With ``--main-job`` it times the main job itself instead (``navbench benchmark``, its
embedded defaults, on 2 workers) from an empty cache and then warm, in the same two
subprocesses' way, and prints the wall times and their ratio against the target of issue 40:
the first run at most 1.25x the warm one.

Usage: ``python benchmarks/first_run.py [--episodes 10] [--algo dstar_lite,lattice,astar]``
or ``python benchmarks/first_run.py --main-job``
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(out: Path, cache: Path, algorithms: str, episodes: int, env: list[str]) -> list[dict]:
    """One ``navbench evaluate`` in a fresh process with Numba's cache in ``cache``."""
    command = [sys.executable, "-m", "navbench.cli", "evaluate", "--algo", algorithms]
    command += ["--episodes", str(episodes), "--difficulty", "hard", "--out", str(out)]
    command += ["--no-progress", *(f"--env={e}" for e in env)]
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    subprocess.run(command, check=True, env=environment, capture_output=True)
    with (out / "episodes.csv").open() as handle:
        return list(csv.DictReader(handle))


def timings(rows: list[dict], column: str) -> dict[str, tuple[float, float]]:
    """Per method, the mean and the largest of a timing column (over the rows that have it):
    a compile lands in one episode, which a median would hide."""
    out = {}
    for method in dict.fromkeys(r["algorithm"] for r in rows):
        values = [float(r[column]) for r in rows if r["algorithm"] == method and r[column]]
        if values:
            out[method] = (statistics.fmean(values), max(values))
    return out


def compare(algorithms: str, episodes: int, env: list[str]) -> dict[str, dict[str, tuple]]:
    """``column -> method -> (first, warm)``: the (mean, largest) timings of a cold and a warm
    run."""
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        first = run(root / "first", root / "cache", algorithms, episodes, env)
        warm = run(root / "warm", root / "cache", algorithms, episodes, env)
    out = {}
    for column in ("planning_time_s", "decision_time_s"):
        a, b = timings(first, column), timings(warm, column)
        out[column] = {m: (a[m], b[m]) for m in a if m in b}
    return out


#: The first run's wall time may be this much of the warm run's (issue 40).
MAIN_JOB_TARGET = 1.25


def main_job(cache: Path, out: Path) -> float:
    """Seconds of wall time for ``navbench benchmark`` with Numba's cache in ``cache``."""
    command = [sys.executable, "-m", "navbench.cli", "benchmark", "--out", str(out)]
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    started = time.perf_counter()
    subprocess.run(command, check=True, env=environment, capture_output=True)
    return time.perf_counter() - started


def compare_main_job() -> None:
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        first = main_job(root / "cache", root / "first")
        warm = main_job(root / "cache", root / "warm")
    ratio = first / warm
    verdict = "meets" if ratio <= MAIN_JOB_TARGET else "MISSES"
    print(
        f"the main job from an empty compile cache {first:6.1f} s, warm {warm:6.1f} s: "
        f"{ratio:.2f}x ({verdict} the {MAIN_JOB_TARGET}x target)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--algo", default="dstar_lite,astar_replan,lattice,astar")
    parser.add_argument("--main-job", action="store_true", help="time the main job instead")
    args = parser.parse_args()
    if args.main_job:
        compare_main_job()
        return
    for column, methods in compare(args.algo, args.episodes, []).items():
        print(column)
        for method, (first, warm) in methods.items():
            ratio = first[0] / warm[0] if warm[0] > 0 else float("inf")
            print(
                f"  {method:14s} first {first[0] * 1e3:9.3f} ms (largest {first[1] * 1e3:9.3f})"
                f"   warm {warm[0] * 1e3:9.3f} ms (largest {warm[1] * 1e3:9.3f})"
                f"   ratio of means {ratio:6.2f}"
            )


if __name__ == "__main__":
    main()
