"""How the report's tables and sentences write an estimate and a p-value."""

from __future__ import annotations

from navbench.stats import Estimate


def interval_text(estimate: Estimate, form: str = ".2f") -> str:
    """``value [low, high]`` in the format ``form`` (``+.1f`` for a signed difference), or
    ``n/a``."""
    if estimate.value is None:
        return "n/a"
    if estimate.low is None or estimate.high is None:
        return f"{estimate.value:{form}}"
    return f"{estimate.value:{form}} [{estimate.low:{form}}, {estimate.high:{form}}]"


def p_text(p: float | None) -> str:
    """A p-value as a table shows it."""
    if p is None:
        return "—"
    return "<0.001" if p < 0.001 else f"{p:.3f}"


#: Plain names of the main job's variations and of the built-in profiles, for readers.
VARIATION_TITLES = {
    "default": "the map known",
    "random-known": "the map known",
    "random-unknown": "the map unknown",
    "random-noisy": "noisy rays, motion and pose",
    "random-moving": "moving obstacles",
    "random-crowd": "5 pedestrians who react",
    "random-crowd-invisible": "5 pedestrians who do not see the robot",
    "unicycle-known": "the unicycle robot, the map known",
    "unicycle-unknown": "the unicycle robot, the map unknown",
    "unicycle-noisy": "the unicycle robot, noisy rays, motion and pose",
    "unicycle-moving": "the unicycle robot, moving obstacles",
    "robots-known": "both robots on the same tasks, the map known",
    "barn-known": "the Jackal, the map known",
    "barn-unknown": "the Jackal, the map unknown",
}
DIFFICULTY_TITLES = {
    "open": "open space",
    "easy": "easy maps",
    "medium": "medium maps",
    "hard": "the thesis's hard maps",
    "hard-random": "random tasks",
    "barn": "BARN's worlds",
}


def condition_title(condition: str) -> str:
    """A condition (``difficulty / variation``) as a reader names it: ``hard-random /
    random-moving`` is "random tasks, moving obstacles"; a swept level ``ray_noise=2`` reads
    "ray noise 2"."""
    difficulty, _, variation = condition.partition(" / ")
    where = DIFFICULTY_TITLES.get(difficulty, difficulty)
    what = VARIATION_TITLES.get(variation)
    if what is None:
        what = variation.replace("_", " ").replace("=", " ").replace("/", ", ")
    return f"{where}, {what}"
