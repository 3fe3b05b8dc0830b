"""The three families of map seeds, so that no map is ever both trained on, used to choose,
and tested on (docs/training.md):

- test, below :data:`DEVELOPMENT_SEED_MIN`: evaluated once, at the end (the main job: 123);
- development, from :data:`DEVELOPMENT_SEED_MIN` to below :data:`TRAIN_SEED_MIN`: the
  held-out evaluations of training, choosing, tuning;
- training, from :data:`TRAIN_SEED_MIN`: every map drawn on a training reset.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from typing import Any

DEVELOPMENT_SEED_MIN = 900_000
TRAIN_SEED_MIN = 1_000_000


def seed_family(seed: int) -> str:
    """``test``, ``development`` or ``training``: the family of a map's seed."""
    if seed >= TRAIN_SEED_MIN:
        return "training"
    return "development" if seed >= DEVELOPMENT_SEED_MIN else "test"


def family_note(seeds: Iterable[int | None]) -> str | None:
    """What a reader of results on maps of these seeds should be told, or ``None`` when every
    seed (of those known) is a test seed."""
    families = {seed_family(s) for s in seeds if s is not None}
    if "training" in families:
        return (
            f"warning: the suite holds training maps (seeds from {TRAIN_SEED_MIN:,}), which a "
            "policy trained by navbench may have seen; test on seeds below "
            f"{DEVELOPMENT_SEED_MIN:,}"
        )
    if "development" in families:
        return (
            f"note: the suite holds development maps (seeds {DEVELOPMENT_SEED_MIN:,} to "
            f"{TRAIN_SEED_MIN - 1:,}): tune and choose on them, and test on seeds below "
            f"{DEVELOPMENT_SEED_MIN:,}"
        )
    return None


def family_of_row(row: Mapping[str, Any]) -> str:
    """A result row's seed family: its ``seed_family`` column, or (a row written before the
    column) the family of its seed."""
    return str(row.get("seed_family") or seed_family(int(row["seed"])))


def flagged_families(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """How many of ``rows`` are of development maps and of training maps, in words
    (``["2 on development maps"]``); empty when every row is of a test map."""
    counts = Counter(family_of_row(r) for r in rows)
    return [f"{counts[f]} on {f} maps" for f in ("development", "training") if counts[f]]
