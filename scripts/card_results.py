"""Write a learned method's test results into its seeds' model cards, from a shipped results
folder.

A card's ``test_results`` says how that model did on the test run it met once, at the end:
per condition, its success and the share of its episodes that ended in contact with a
pedestrian (where there were any). The figures come from the folder's episode rows of the
card's training seed, so that a card never holds a number the shipped rows do not give.

Usage::

    python scripts/card_results.py docs/results/crowd_question --algo ppo_crowd_attention \\
        --command "navbench benchmark examples/crowd_question.toml --out results/crowd_question"
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import defaultdict
from pathlib import Path
from typing import Any

from navbench.io import load_episodes, write_atomic
from navbench.model_cards import recipe_models
from navbench.store.columnar import episodes_file


def results_by_seed(rows: list[dict[str, Any]], algo: str) -> dict[int, dict[str, dict]]:
    """``seed -> condition -> {success, pedestrian_collisions, episodes}`` of ``algo``'s rows."""
    groups: dict[tuple[int, str], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        if row["algorithm"] == algo:
            groups[int(row["training_seed"]), str(row["variation"])].append(row)
    if not groups:
        raise SystemExit(f"no rows of {algo!r} in the results")
    out: dict[int, dict[str, dict]] = defaultdict(dict)
    for (seed, condition), group in sorted(groups.items()):
        hits = [r["pedestrian_collisions"] for r in group if r["pedestrian_collisions"] is not None]
        out[seed][condition] = {
            "success": round(statistics.fmean(bool(r["success"]) for r in group), 4),
            "pedestrian_collisions": (
                round(statistics.fmean(float(h) > 0 for h in hits), 4) if hits else None
            ),
            "episodes": len(group),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a results folder (episodes.csv[.gz])")
    parser.add_argument("--algo", required=True, help="the learned method")
    parser.add_argument("--command", required=True, help="the command that made the folder")
    parser.add_argument(
        "--when", default="run once, at the end", help="when the folder was run, and why"
    )
    args = parser.parse_args()
    rows = load_episodes(str(episodes_file(args.results)))
    found = results_by_seed(rows, args.algo)
    models = recipe_models(args.algo)
    missing = [seed for seed, _ in models if seed not in found]
    if missing:
        raise SystemExit(f"no rows of {args.algo} training seeds {missing} in {args.results}")
    # Every card also gives the recipe's spread: each seed's success, condition by condition.
    spread = {
        condition: {str(seed): found[seed][condition]["success"] for seed, _ in models}
        for condition in found[models[0][0]]
    }
    for seed, model in models:
        path = model.with_suffix(".json")
        card = json.loads(path.read_text())
        card["test_results"] = {
            "command": f"{args.command} ({args.when}; per condition, success and the share "
            "of episodes that ended in contact with a pedestrian)",
            **found[seed],
            "success_by_training_seed": spread,
        }
        write_atomic(path, json.dumps(card, indent=2) + "\n")
        print(f"{path.name}: seed {seed}: {json.dumps(found[seed])}")


if __name__ == "__main__":
    main()
