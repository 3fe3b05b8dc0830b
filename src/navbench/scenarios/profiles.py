"""Difficulty profiles: how the maps of one difficulty are generated (the thesis values, and
custom profiles read from a mapping)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from navbench.errors import InputError
from navbench.validation import check_count, check_non_negative, check_positive, from_mapping


@dataclass(frozen=True)
class Profile:
    """How maps of one difficulty are generated. Sizes in px, angles in radians."""

    name: str
    """Name of the profile, used in scenario ids (``hard-123``) and the results' difficulty."""
    obstacle_count: int
    """Exactly this many rectangles are placed."""
    width_range: tuple[float, float]
    """Inclusive range of rectangle widths (whole pixels are drawn)."""
    height_range: tuple[float, float]
    """Inclusive range of rectangle heights (whole pixels are drawn)."""
    min_margin: float
    """Least free gap between two rectangles, and between a rectangle and a wall."""
    start: tuple[float, float] | None = None
    """Centre of the start band; ``None`` means 22 px from the left wall at mid-height."""
    goal: tuple[float, float] | None = None
    """Centre of the goal band; ``None`` means 28 px from the right wall at mid-height."""
    start_band: tuple[float, float] = (0.0, 0.0)
    """Half-widths in x and y of the uniform band the start is drawn from (0: fixed)."""
    goal_band: tuple[float, float] = (0.0, 0.0)
    """Half-widths in x and y of the uniform band the goal is drawn from (0: fixed)."""
    start_heading: float = 0.0
    """Centre of the start heading's band."""
    heading_band: float = 0.0
    """Half-width of the uniform band the start heading is drawn from; pi for any heading."""
    task: Literal["fixed", "random"] = "fixed"
    """``fixed``: the start and goal of the fields above (the thesis's task). ``random``: start,
    goal and heading drawn over the whole arena for every map, the start and goal at least 40 %
    of the arena's diagonal apart (the bands above are then unused)."""
    endpoint_clearance: float = 12.0
    """Least free gap between a rectangle and the robot's disc at the start, and between a
    rectangle and the goal point plus the robot radius."""
    tries_per_obstacle: int = 200
    """Candidate positions tried for one rectangle before the whole map is restarted."""
    max_restarts: int = 2000
    """Whole-map restarts before generation gives up with an error."""

    def __post_init__(self) -> None:
        where = f"profile {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise InputError("profile name must be a non-empty string")
        for name in ("obstacle_count", "tries_per_obstacle", "max_restarts"):
            check_count(f"{where}: {name}", getattr(self, name), minimum=0)
        for name in ("width_range", "height_range"):
            lo, hi = getattr(self, name)
            check_positive(f"{where}: {name}[0]", lo)
            check_positive(f"{where}: {name}[1]", hi)
            if math.ceil(lo) > math.floor(hi):
                raise InputError(f"{where}: {name} {lo}-{hi} holds no whole-pixel size")
        check_non_negative(f"{where}: min_margin", self.min_margin)
        check_non_negative(f"{where}: endpoint_clearance", self.endpoint_clearance)
        for name in ("start_band", "goal_band"):
            for axis, value in zip("xy", getattr(self, name)):
                check_non_negative(f"{where}: {name} {axis}", value)
        check_non_negative(f"{where}: heading_band", self.heading_band)
        if not math.isfinite(self.start_heading):
            raise InputError(f"{where}: start_heading must be finite")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Profile:
        """Build a custom profile from a mapping (say, a YAML section); unknown keys are errors."""
        return from_mapping(cls, data, "profile")

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form, as written into suite files and results."""
        return {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()
        }


#: The thesis difficulty profiles (docs/design.md).
PROFILES: dict[str, Profile] = {
    # No rectangles: the open space of CrowdNav's circle and square crossings (pedestrians).
    "open": Profile("open", 0, (36, 84), (60, 144), 44),
    "warmup": Profile("warmup", 4, (36, 84), (60, 144), 44),
    "medium": Profile("medium", 6, (42, 108), (72, 192), 48),
    "hard": Profile("hard", 8, (48, 132), (84, 220), 56),
}


def get_profile(difficulty: str | Profile | Mapping[str, Any]) -> Profile:
    """The profile named ``difficulty``, ``difficulty`` itself if it is a :class:`Profile`, or a
    custom profile built from a mapping."""
    if isinstance(difficulty, Profile):
        return difficulty
    if isinstance(difficulty, Mapping):
        return Profile.from_dict(difficulty)
    if isinstance(difficulty, str) and difficulty.endswith(RANDOM_SUFFIX):
        base = PROFILES.get(difficulty[: -len(RANDOM_SUFFIX)])
        if base is not None:
            return with_task(base, "random")
    try:
        return PROFILES[difficulty]
    except (KeyError, TypeError):
        known = ", ".join([*PROFILES, *(f"{p}{RANDOM_SUFFIX}" for p in PROFILES)])
        raise InputError(
            f"unknown difficulty {difficulty!r}; known difficulties are {known}"
        ) from None


#: A thesis profile's name with this ending is the same maps with the random task.
RANDOM_SUFFIX = "-random"


def with_task(profile: Profile, task: str) -> Profile:
    """``profile`` with the task ``task``; the random task's profile is named
    ``<name>-random``, so that its rows and suites never mix with the fixed task's."""
    if task not in ("fixed", "random"):
        raise InputError(f"task must be 'fixed' or 'random', got {task!r}")
    if task == profile.task:
        return profile
    name = profile.name.removesuffix(RANDOM_SUFFIX)
    return dataclasses.replace(
        profile, task=task, name=name + (RANDOM_SUFFIX if task == "random" else "")
    )
