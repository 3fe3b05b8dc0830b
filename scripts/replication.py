"""Which of the README's verdicts replicate: the verdicts of ``docs/results/conditions`` (the
claims' test range) judged again on ``docs/results/replication`` (a second, independent range,
run with the same benchmark file and the same code), by :mod:`navbench.report.replication`.

Usage: ``python scripts/replication.py [FIRST_FOLDER SECOND_FOLDER]``; prints each verdict
with what became of it, then the share that held (the sentence the README quotes).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from navbench.io import load_episodes
from navbench.report.replication import counts, replicate, replication_sentence
from navbench.report.summary import markdown
from navbench.report.text import condition_title

ROOT = Path(__file__).resolve().parents[1]
FIRST = ROOT / "docs" / "results" / "conditions"
SECOND = ROOT / "docs" / "results" / "replication"


def rows_of(folder: Path) -> list[dict]:
    """The episodes of a shipped results folder (gzipped) or of a run's (plain)."""
    packed = folder / "episodes.csv.gz"
    return load_episodes(str(packed if packed.is_file() else folder / "episodes.csv"))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", nargs="?", type=Path, default=FIRST, help="the claims' range")
    parser.add_argument("second", nargs="?", type=Path, default=SECOND, help="the second range")
    args = parser.parse_args(argv)
    replications = replicate(rows_of(args.first), rows_of(args.second))
    table = [
        [
            condition_title(r.verdict.condition),
            f"{r.verdict.winner} beats {r.verdict.loser}",
            "success" if r.verdict.ground == "success" else "mean SPL",
            r.outcome,
        ]
        for r in replications
    ]
    print(markdown(("condition", "verdict", "on", "on the second range"), table))
    print()
    print(", ".join(f"{k}: {v}" for k, v in counts(replications).items()))
    print(replication_sentence(replications))
    return 0


if __name__ == "__main__":
    sys.exit(main())
