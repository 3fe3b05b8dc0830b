"""Ship one more training seed of a shipped recipe: its weights beside the shipped model, a card
of its own, and the shipped card's ``recipe_seeds`` updated to name it.

A learned method is a recipe, judged over its training seeds (``--training-seeds all`` runs
each seed's model). The shipped model stays the users' default; the other seeds' weights ship
beside it (a few hundred kB each) with a card that says the command that trained them, their
configuration (the recipe's, at that seed), their weights' hash and what their training had.

Usage, after ``navbench train --algo ppo --difficulty hard --seed 3 --out runs/ppo_hard_s3``::

    python scripts/seed_card.py runs/ppo_hard_s3 --shipped ppo_hard

writes ``src/navbench/models/ppo_hard_s3.pt`` and ``ppo_hard_s3.json`` and adds seed 3 to
``ppo_hard.json``'s ``recipe_seeds``. The shipped card's own seed is added too, if missing.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
import subprocess
import sys
from collections.abc import Sequence
from datetime import date
from pathlib import Path

MODELS = Path(__file__).resolve().parents[1] / "src" / "navbench" / "models"
#: What a seed's card takes over from the shipped card: what training had and on which maps.
INHERITED = ("privileged_inputs", "suites", "action", "observes", "warm_start_note")


def seed_of(card: dict) -> int:
    """The training seed a card's ``trained_with`` command names."""
    found = re.search(r"--seed (\d+)", str(card.get("trained_with", "")))
    if found is None:
        raise SystemExit(f"the card's trained_with names no --seed: {card.get('trained_with')!r}")
    return int(found[1])


def seed_card(run: Path, shipped: dict, name: str, seed: int, trained_at: str) -> dict:
    """The card of the seed trained in ``run``, from its resolved configuration and state."""
    resolved = json.loads((run / "config.json").read_text(encoding="utf-8"))
    state = resolved["state"]
    command = re.sub(r" --no-progress", "", state["command"])
    command = re.sub(r"--out \S+", f"--out runs/{run.name}", command)
    # The recipe's section, without what the shipped run itself set beside it.
    section = shipped["trained_with"].split("(", 1)[1].rstrip(")").split(";")[0]
    weights = (run / "best_model.pt").read_bytes()
    card = {
        "model": f"{name}.pt: the weights of best_model.pt of the run (the held-out evaluation "
        "with the highest mean success over its domains' development suites)",
        "trained_with": f"{command} ({section})",
        "training_seed": seed,
        "trained": f"{date.today().isoformat()}, with the code of commit {trained_at}, to ship "
        "its weights "
        "beside the shipped model's (a seed trained before while the recipe was chosen kept "
        "no weights: the shipped card's figures of it are of that first training)",
        "training_curve": f"{name}_training.csv (each domain's held-out evaluation)",
        "recipe": f"one training seed of the recipe of {shipped['model'].split(':')[0]}, "
        "whose card says how the shipped seed was chosen; evaluated with the others by "
        "--training-seeds all",
        "navbench_version": resolved.get("navbench_version"),
        "training_steps": resolved["config"]["total_timesteps"],
        "best_at_steps": state["best"]["timesteps"],
        "best_development_success": round(state["best"]["success_rate"], 4),
        "wall_clock_s": round(state["wall_clock_s"], 1),
        "machine": "2 cores, no GPU, one PyTorch thread; the other core ran another training "
        "of a shipped recipe's seed throughout",
        **{key: shipped[key] for key in INHERITED if key in shipped},
        "config": resolved["config"],
        "model_sha256": hashlib.sha256(weights).hexdigest(),
    }
    if state.get("cloned"):
        card["warm_start"] = state["cloned"]
    return card


def commit() -> str:
    """The commit the working tree is at."""
    done = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=MODELS
    )
    return done.stdout.strip() or "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="the training run's folder")
    parser.add_argument("--shipped", required=True, help="the shipped model's name: ppo_hard")
    parser.add_argument(
        "--commit", help="the commit whose code trained the run (default: the one checked out)"
    )
    args = parser.parse_args(argv)
    shipped_path = MODELS / f"{args.shipped}.json"
    shipped = json.loads(shipped_path.read_text(encoding="utf-8"))
    resolved = json.loads((args.run / "config.json").read_text(encoding="utf-8"))
    seed = int(resolved["config"]["seed"])
    if seed == seed_of(shipped):
        raise SystemExit(f"seed {seed} is the shipped model's own")
    name = f"{args.shipped}_s{seed}"
    card = seed_card(args.run, shipped, name, seed, args.commit or commit())
    shutil.copyfile(args.run / "best_model.pt", MODELS / f"{name}.pt")
    shutil.copyfile(args.run / "evaluations.csv", MODELS / f"{name}_training.csv")
    (MODELS / f"{name}.json").write_text(
        json.dumps(card, indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    seeds = dict(shipped.get("recipe_seeds") or {str(seed_of(shipped)): f"{args.shipped}.pt"})
    seeds[str(seed)] = f"{name}.pt"
    shipped["training_seed"] = seed_of(shipped)
    shipped["recipe_seeds"] = dict(sorted(seeds.items(), key=lambda item: int(item[0])))
    shipped_path.write_text(
        json.dumps(shipped, indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    print(f"{name}.pt and {name}.json written; {args.shipped}.json's recipe seeds: {seeds}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
