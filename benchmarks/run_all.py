"""The performance suite: every figure of benchmarks/, each with its ratio to a reference.

Runs, each in its own process so that one's caches and memory do not flatter another's:

- environment throughput (benchmarks/env_throughput.py, against CartPole-v1), and among
  pedestrians against the same environment without them (benchmarks/crowd_throughput.py);
- planners: A* against pyastar2d, the exact solver, OMPL (benchmarks/planners.py);
- real maps: conversion, the exact optimum and each episode outside planning
  (benchmarks/real_maps.py);
- PPO training throughput against a single env (benchmarks/train_throughput.py);
- start-up time (benchmarks/startup_time.py);
- the default benchmark's wall time, against its 3-minute budget;
- peak memory (max RSS) of a short training and of the default benchmark, against a bare
  interpreter's.

Usage: ``python benchmarks/run_all.py [--quick]``
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
BENCHMARK_BUDGET_S = 180.0


#: Runs a command and prints the peak RSS (KiB) of the largest process it waited for: a fresh
#: helper per measurement, so that no earlier run's peak is counted.
PEAK = (
    "import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True); "
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


def run(argv: list[str]) -> tuple[float, float]:
    """Wall time (s) and peak RSS (MiB) of a command, which must succeed."""
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", PEAK, *argv], check=True, text=True, stdout=subprocess.PIPE
    )
    seconds = time.perf_counter() - start
    return seconds, int(out.stdout.strip().splitlines()[-1]) / 1024


def section(title: str) -> None:
    print(f"\n== {title}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    args = parser.parse_args()
    python = sys.executable
    seconds = ["--seconds", "1"] if args.quick else []
    section("environment throughput")
    subprocess.run([python, str(HERE / "env_throughput.py"), *seconds], check=True)
    section("environment throughput among pedestrians")
    subprocess.run([python, str(HERE / "crowd_throughput.py"), *seconds], check=True)
    section("start-up")
    subprocess.run([python, str(HERE / "startup_time.py")], check=True)
    section("planners")
    subprocess.run(
        [python, str(HERE / "planners.py"), "--scenarios", "8" if args.quick else "20"], check=True
    )
    section("real maps")
    subprocess.run(
        [python, str(HERE / "real_maps.py"), "--count", "5" if args.quick else "20"], check=True
    )
    section("training throughput")
    # --quick measures navbench train's default batch (32 envs) only.
    steps = ["--steps", "16384", "--n-envs", "32"] if args.quick else []
    subprocess.run([python, str(HERE / "train_throughput.py"), *steps], check=True)

    section("peak memory and benchmark wall time")
    _, bare = run([python, "-c", "pass"])
    with tempfile.TemporaryDirectory() as folder:
        train_s, train_mib = run(
            [
                python,
                "-m",
                "navbench.cli",
                "train",
                "--difficulty",
                "hard",
                "--timesteps",
                "20000",
                "--out",
                f"{folder}/train",
                "--no-progress",
                "--set",
                "eval_freq=10000",
                "--set",
                "eval_episodes=5",
            ]
        )
        bench_s, bench_mib = run(
            [
                python,
                "-m",
                "navbench.cli",
                "benchmark",
                "--out",
                f"{folder}/results",
                "--no-progress",
            ]
        )
    verdict = "meets" if bench_s <= BENCHMARK_BUDGET_S else "MISSES"
    print(
        f"default benchmark: {bench_s:.0f} s wall, {bench_s / BENCHMARK_BUDGET_S:.2f}x its "
        f"{BENCHMARK_BUDGET_S:.0f} s budget ({verdict} it)"
    )
    print(
        f"peak memory: bare interpreter {bare:.0f} MiB; training 20k steps {train_mib:.0f} "
        f"MiB ({train_mib / bare:.0f}x, {train_s:.0f} s); benchmark {bench_mib:.0f} MiB "
        f"({bench_mib / bare:.0f}x)"
    )


if __name__ == "__main__":
    main()
