"""The classical methods' tuning cards: what was tried for each, on which development suites,
and what was chosen (``scripts/tune_baselines.py`` writes them; the report's provenance shows
them beside the learned policies' model cards)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from navbench.io import read_json_object

#: Where the cards live: one ``<method>.json`` each, in the package.
CARDS = Path(__file__).parent / "tuning"


def tuning_card(method: str) -> dict[str, Any] | None:
    """The tuning card of ``method``, or ``None`` when it has none (a learned method has a model
    card instead; a plug-in, its own)."""
    return read_json_object(CARDS / f"{method}.json")


def card_summary(card: dict[str, Any]) -> dict[str, Any]:
    """What the report's provenance shows of a card: the parameter, the candidates' success
    and SPL, the suites, the rule and the choice."""
    if "parameter" not in card:
        return {"tuned": card.get("tuned"), "why": card.get("why")}
    return {
        "parameter": card["parameter"],
        "chosen": card.get("chosen"),
        "rule": card.get("rule"),
        "suites": [
            f"{s['profile']} {s.get('env') or {}} from seed {s['first_seed']}, "
            f"{s['scenarios']} maps ({s['seed_family']})"
            for s in card.get("suites", [])
        ],
        "candidates": {
            str(c["value"]): f"success {c['success']:.3f}, SPL {c['spl']:.3f}"
            for c in card.get("candidates", [])
        },
        "command": card.get("command"),
    }
