"""What moved between two runs of the same benchmark: per condition and method, the success
and the share of episodes that touched a pedestrian, in each, where either differs.

The rows are matched by run, scenario, method and training seed, so the two files must hold
the same tasks (the same benchmark file and seeds); a row of one without its twin in the
other is an error. A file given as ``REV:PATH`` is read from git (the shipped results as a
commit had them), so a change's effect is one command:

    python scripts/results_diff.py 9d1dce5:docs/results/crowds/episodes.csv.gz \
        docs/results/crowds/episodes.csv.gz
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from collections import defaultdict
from pathlib import Path
from typing import Any

from navbench.io import load_episodes

KEY = ("run_id", "scenario_id", "algorithm", "training_seed", "seed")


def read_rows(source: str) -> list[dict[str, Any]]:
    """The typed episode rows (:func:`navbench.io.load_episodes`) of ``source``: a path, or
    ``REV:PATH`` in this repository's history."""
    revision, _, inside = source.partition(":")
    if not inside or Path(source).exists():
        return load_episodes(source)
    data = subprocess.run(
        ["git", "show", f"{revision}:{inside}"], capture_output=True, check=True
    ).stdout
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / Path(inside).name  # its name says whether it is gzipped
        copy.write_bytes(data)
        return load_episodes(str(copy))


def shares(rows: list[dict[str, Any]]) -> dict[tuple[str, str], tuple[int, float, float]]:
    """Per (condition, method): episodes, success, share with a pedestrian collision."""
    counts: dict[tuple[str, str], list[int]] = defaultdict(lambda: [0, 0, 0])
    for row in rows:
        entry = counts[(row["variation"], row["algorithm"])]
        entry[0] += 1
        entry[1] += row["success"]
        entry[2] += (row["pedestrian_collisions"] or 0) > 0
    return {k: (n, won / n, hit / n) for k, (n, won, hit) in counts.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", help="episodes file (or REV:PATH) before the change")
    parser.add_argument("after", help="episodes file (or REV:PATH) after it")
    args = parser.parse_args()
    before, after = read_rows(args.before), read_rows(args.after)
    keys = [{tuple(r[k] for k in KEY) for r in rows} for rows in (before, after)]
    if keys[0] != keys[1]:
        raise SystemExit(
            f"the files hold different tasks: {len(keys[0] - keys[1])} rows only before, "
            f"{len(keys[1] - keys[0])} only after"
        )
    old, new = shares(before), shares(after)
    print("| condition | method | episodes | success before | after |", end=" ")
    print("pedestrian collisions before | after |")
    print("|---|---|---|---|---|---|---|")
    moved = [k for k in old if old[k] != new[k]]
    for k in moved:
        (n, s0, p0), (_, s1, p1) = old[k], new[k]
        print(f"| {k[0]} | {k[1]} | {n} | {s0:.2f} | {s1:.2f} | {p0:.2f} | {p1:.2f} |")
    print(f"\n{len(old) - len(moved)} of {len(old)} condition-method pairs unchanged")


if __name__ == "__main__":
    main()
