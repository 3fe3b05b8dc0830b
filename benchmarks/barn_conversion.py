"""BARN's worlds converted: the time to convert them (the target: 250 worlds in at most 60 s),
and what replacing each cylinder by its lattice square changes: the exact optimum's length
(to the 1 m goal disc, for the disc robot) against the challenge's reference path's (the start
and goal included, as ``run.py`` sums it), and the worlds the disc can solve, on every world.

Then what the disc stands for: the Jackal's 0.42 x 0.33 m footprint lies between its inscribed
disc (0.165 m: a world it cannot solve, the footprint cannot either) and its circumscribed one
(0.267 m: a world it solves, the footprint does too), and BARN's costmap pads the footprint by
0.1 m (0.367 m circumscribed). The worlds each disc solves bracket the footprint's.

The worlds are ``../shared/barn/barn-worlds-0-249.tar.gz`` beside the project (250 of the
challenge's 300, MIT), unpacked into a temporary folder; or a folder of ``world_N.world``
files given with ``--worlds``.

Usage: ``python benchmarks/barn_conversion.py [--worlds FOLDER] [--robot-radius 0.165]``
"""

from __future__ import annotations

import argparse
import statistics
import tarfile
import tempfile
import time
from pathlib import Path

from navbench.converters.barn import JACKAL_DISC_M, METRES_PER_PX, suite_from_barn
from navbench.evaluation.measures import BARN_REFERENCE_KEY
from navbench.planners.optimal import shortest_path
from navbench.scenarios import Suite

ARCHIVE = Path(__file__).resolve().parents[2] / "shared" / "barn" / "barn-worlds-0-249.tar.gz"
#: The conversion's target for 250 worlds, s.
TARGET_S = 60.0
#: The discs that bracket the Jackal's footprint (m).
FOOTPRINT_DISCS = (
    ("the inscribed disc", 0.165),
    ("the circumscribed disc", (0.21**2 + 0.165**2) ** 0.5),
    ("the circumscribed disc of the padded footprint", (0.31**2 + 0.265**2) ** 0.5),
)


def world_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("world_*.world"), key=lambda p: int(p.stem.split("_")[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", type=Path, help="a folder of world_N.world files")
    parser.add_argument("--robot-radius", type=float, default=JACKAL_DISC_M, help="m")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.worlds
        if folder is None:
            with tarfile.open(ARCHIVE) as archive:
                archive.extractall(scratch, filter="data")
            folder = Path(scratch)
        worlds = world_files(folder)
        started = time.perf_counter()
        suite = suite_from_barn(worlds, args.robot_radius)
        seconds = time.perf_counter() - started
        print(
            f"converted {len(worlds)} worlds in {seconds:.1f} s ({seconds / TARGET_S:.2f} of "
            f"the {TARGET_S:.0f} s target; {seconds / len(worlds) * 1000:.0f} ms a world)"
        )
        compare_with_reference(suite, args.robot_radius)
        for label, radius in FOOTPRINT_DISCS:
            bracket = suite_from_barn(worlds, radius)
            solved = sum(shortest_path(s).feasible for s in bracket)
            print(f"{label} ({radius:.3f} m) solves {solved} of {len(bracket)} worlds")


def compare_with_reference(suite: Suite, radius: float) -> None:
    """The worlds the disc solves, and its exact optimum against the reference path."""
    ratios, unsolved = [], []
    for scenario in suite:
        optimum = shortest_path(scenario)
        if not optimum.feasible:
            unsolved.append(scenario.id)
            continue
        reference = scenario.extras.get(BARN_REFERENCE_KEY)
        if reference is not None:
            ratios.append(optimum.length * METRES_PER_PX / reference)
    missing = f": not {', '.join(unsolved)}" if unsolved else ""
    print(f"the disc of {radius} m solves {len(suite) - len(unsolved)} of {len(suite)}{missing}")
    if ratios:
        quartiles = statistics.quantiles(ratios, n=4)
        print(
            f"exact optimum / reference path: median {statistics.median(ratios):.3f}, quartiles "
            f"{quartiles[0]:.3f} to {quartiles[2]:.3f}, range {min(ratios):.3f} to "
            f"{max(ratios):.3f} (the optimum stops at the 1 m goal disc; the reference runs "
            "to the goal point along lattice cells)"
        )


if __name__ == "__main__":
    main()
