"""``examples/barn.toml``'s wall time, on the development worlds, against its 15-minute budget.

The file's test worlds are evaluated once, at the end (``docs/results/ledger.csv``), so its
speed is measured on the 50 development worlds of the same split, which the file's conditions
run unchanged otherwise: the same methods, environments and workers. It prints the wall time
of the whole command (compiling, planning, driving, the report) and its ratio to the budget,
then each method's mean episode time from the rows.

The budget (issue 43): one learned and four classical methods on 50 worlds in each of two
conditions, in at most 15 minutes on two cores. The file runs the learned recipe ``ppo_barn``
over its three training seeds (three policies) beside four classical methods in each
condition, so it runs more than the budget's five methods.

Usage: ``python benchmarks/barn_benchmark.py [--workers 2]``
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from navbench.io import load_episodes

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "barn.toml"
DEVELOPMENT = ROOT / "data" / "barn" / "barn-development.json"
BUDGET_S = 15 * 60.0


def development_file(folder: Path, workers: int) -> Path:
    """``examples/barn.toml`` with its suite replaced by the development worlds."""
    text = EXAMPLE.read_text(encoding="utf-8")
    text = text.replace('"../data/barn/barn-test.json"', f'"{DEVELOPMENT.as_posix()}"')
    text = text.replace("workers = 2", f"workers = {workers}")
    if DEVELOPMENT.as_posix() not in text:
        raise SystemExit(f"{EXAMPLE} no longer names ../data/barn/barn-test.json")
    path = folder / "barn-development.toml"
    path.write_text(text, encoding="utf-8")
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        spec = development_file(folder, args.workers)
        command = [str(Path(sys.executable).with_name("navbench")), "benchmark", str(spec)]
        start = time.perf_counter()
        subprocess.run([*command, "--out", str(folder / "out")], check=True, capture_output=True)
        seconds = time.perf_counter() - start
        rows = load_episodes(str(folder / "out" / "episodes.csv"))
    print(f"examples/barn.toml on the 50 development worlds, {args.workers} workers:")
    share = seconds / BUDGET_S
    print(f"  {len(rows)} episodes in {seconds:.0f} s: {share:.2f} of the 15-minute budget")
    times: dict[tuple[str, str], list[float]] = defaultdict(list)
    for row in rows:
        times[(str(row["variation"]), str(row["algorithm"]))].append(
            float(row["planning_time_s"] or 0.0)
            + float(row["decision_time_s"] or 0.0) * float(row["steps"] or 0)
        )
    for (condition, method), spent in sorted(times.items()):
        mean = statistics.mean(spent)
        print(f"  {condition:13} {method:13} {mean:7.3f} s deciding, per episode")
    return 0


if __name__ == "__main__":
    sys.exit(main())
