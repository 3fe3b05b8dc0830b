"""First-run timings: do a fresh clone's rows time the method, or Numba's compiler?

Runs the same ``navbench evaluate`` twice in subprocesses that share one empty Numba cache
folder (``NUMBA_CACHE_DIR``): the first compiles every kernel, the second finds them cached.
Each worker runs every method once, untimed, before its first timed episode, so the two runs'
timing columns should agree within noise. Prints each method's mean and largest planning and
decision time in both runs and the ratio of the means (first over warm); a compile in the
timing shows as a ratio
in the thousands (D* Lite's first episode took 8 s against 1 ms before the warm-up).

Usage: ``python benchmarks/first_run.py [--episodes 10] [--algo dstar_lite,lattice,astar]``
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--algo", default="dstar_lite,astar_replan,lattice,astar")
    args = parser.parse_args()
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
