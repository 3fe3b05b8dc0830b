"""Scenarios, difficulty profiles, the map generator and scenario suite files.

A :class:`Scenario` is the unit of fairness: every method is run on the same list of scenarios.
It holds the arena, the robot's and the goal's radii, the start pose, the goal and the
rectangles, and it has a content hash that is the same on every machine.

Maps are generated from a :class:`Profile` and a seed. Rectangles are placed by random
sequential placement, each at least ``min_margin`` from every other rectangle and from the walls
(the margin is applied once, unlike the thesis, which grew both rectangles by it). When a
rectangle does not fit after ``tries_per_obstacle`` candidates the whole map is restarted, up to
``max_restarts`` times; then generation stops with an error naming the constraint. Every map
returned is proven solvable by a search over the free space (:mod:`navbench.solvability`).

Suite files follow DESIGN §4 (``navbench.scenarios/1``).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np

from navbench.config import (
    InputError,
    check_count,
    check_non_negative,
    check_positive,
    from_mapping,
)
from navbench.env.config import EnvConfig
from navbench.geometry import boxes_from_rects
from navbench.solvability import PROOF_RESOLUTION, path_exists

SUITE_FORMAT = "navbench.scenarios/1"


# --------------------------------------------------------------------------- profiles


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


#: The thesis difficulty profiles (DESIGN §3).
PROFILES: dict[str, Profile] = {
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
    try:
        return PROFILES[difficulty]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown difficulty {difficulty!r}; known difficulties are {', '.join(PROFILES)}"
        ) from None


# --------------------------------------------------------------------------- scenarios


@dataclass(frozen=True, eq=True)
class Scenario:
    """One navigation problem. Coordinates in px (x right, y down), headings in radians."""

    id: str
    """Identifier, unique within its suite (``hard-123``)."""
    start: tuple[float, float]
    """The robot's starting centre."""
    goal: tuple[float, float]
    """The goal point; the goal is the disc of ``goal_radius`` around it."""
    obstacles: tuple[tuple[float, float, float, float], ...] = ()
    """Rectangles ``(x, y, width, height)``, (x, y) the corner of least coordinates."""
    start_heading: float = 0.0
    """The robot's starting heading (0 = +x)."""
    seed: int | None = None
    """The generator seed the scenario was made from, if any."""
    arena_width: float = 768.0
    """Arena width in px."""
    arena_height: float = 576.0
    """Arena height in px."""
    robot_radius: float = 12.0
    """Radius of the disc robot in px."""
    goal_radius: float = 18.0
    """Radius of the goal disc in px."""
    extras: dict[str, Any] = field(default_factory=dict, compare=True, hash=False)
    """Keys of the suite file this version of navbench does not interpret; kept on save."""

    _boxes: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        boxes = _validate_scenario(self)
        boxes.flags.writeable = False
        object.__setattr__(self, "_boxes", boxes)

    @property
    def arena(self) -> tuple[float, float]:
        """``(width, height)`` of the arena."""
        return (self.arena_width, self.arena_height)

    @property
    def boxes(self) -> np.ndarray:
        """Obstacles as a read-only ``(K, 4)`` array of boxes ``(x0, y0, x1, y1)``."""
        return self._boxes

    @property
    def content_hash(self) -> str:
        """A hash of what defines the problem (not its id, seed or extras): 16 hex digits of
        SHA-256 over canonical JSON, identical on every machine and Python version."""
        content = {
            "arena": [self.arena_width, self.arena_height],
            "robot_radius": self.robot_radius,
            "goal_radius": self.goal_radius,
            "start": list(self.start),
            "start_heading": self.start_heading,
            "goal": list(self.goal),
            "obstacles": [list(o) for o in self.obstacles],
        }
        text = json.dumps(_floats(content), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        """The scenario's entry in a suite file (geometry shared by the suite is left out)."""
        entry: dict[str, Any] = {"id": self.id}
        if self.seed is not None:
            entry["seed"] = self.seed
        entry["start"] = list(self.start)
        entry["start_heading"] = self.start_heading
        entry["goal"] = list(self.goal)
        entry["obstacles"] = [list(o) for o in self.obstacles]
        entry.update(self.extras)
        return entry


def _floats(value: Any) -> Any:
    """Numbers as floats, so that 180 and 180.0 hash alike."""
    if isinstance(value, list):
        return [_floats(v) for v in value]
    if isinstance(value, dict):
        return {k: _floats(v) for k, v in value.items()}
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return value


def _is_number(value: Any) -> bool:
    """A finite real number (bool excluded)."""
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool)
        and math.isfinite(value)
    )


def _validate_scenario(s: Scenario) -> np.ndarray:
    """Refuse a scenario that is not a well-posed problem, naming the field.

    Returns the obstacles as ``(K, 4)`` boxes. This runs on every generated map too, so the
    obstacle checks are vectorised.
    """
    if not isinstance(s.id, str) or not s.id:
        raise InputError("id must be a non-empty string")
    for name in ("arena_width", "arena_height", "robot_radius", "goal_radius"):
        check_positive(name, getattr(s, name))
    _check_point("start", s.start)
    _check_point("goal", s.goal)
    if not _is_number(s.start_heading):
        raise InputError(f"start_heading must be a finite number, got {s.start_heading!r}")
    if s.seed is not None and (isinstance(s.seed, bool) or not isinstance(s.seed, int)):
        raise InputError(f"seed must be an integer, got {s.seed!r}")
    w, h, r = s.arena_width, s.arena_height, s.robot_radius
    sx, sy = s.start
    gx, gy = s.goal
    if not (r <= sx <= w - r and r <= sy <= h - r):
        raise InputError(f"start {list(s.start)} puts the robot (radius {r}) outside the arena")
    if not (0 <= gx <= w and 0 <= gy <= h):
        raise InputError(f"goal {list(s.goal)} lies outside the {w} x {h} arena")
    rects = _rect_array(s.obstacles)
    k, problem = _obstacle_problem(rects, w, h, r, sx, sy, gx, gy)
    if problem:
        messages = {
            1: "has a non-positive size",
            2: f"lies outside the {w} x {h} arena",
            3: f"covers the robot at start {list(s.start)}",
            4: f"covers the goal {list(s.goal)}",
        }
        raise InputError(f"obstacles[{k}] {list(s.obstacles[k])} {messages[problem]}")
    return boxes_from_rects(rects)


@numba.njit(cache=True)
def _obstacle_problem(rects, width, height, radius, sx, sy, gx, gy):
    """The first obstacle that breaks the scenario and why (0: none), as ``(index, code)``."""
    for k in range(rects.shape[0]):
        x, y, w, h = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
        if not (w > 0 and h > 0):
            return k, 1
        if x < 0 or y < 0 or x + w > width or y + h > height:
            return k, 2
        dx = max(x - sx, 0.0, sx - x - w)
        dy = max(y - sy, 0.0, sy - y - h)
        if dx * dx + dy * dy < radius * radius:
            return k, 3
        if x < gx < x + w and y < gy < y + h:
            return k, 4
    return -1, 0


def _rect_array(obstacles: Any) -> np.ndarray:
    """Obstacles as a float ``(K, 4)`` array, refusing anything but finite numbers."""
    try:
        rects = np.array(obstacles, dtype=np.float64)
        if rects.size == 0:
            return rects.reshape(0, 4)
        if rects.ndim == 2 and rects.shape[1] == 4 and np.isfinite(rects).all():
            return rects
    except (TypeError, ValueError):
        pass
    for k, rect in enumerate(obstacles):
        if not isinstance(rect, tuple | list) or len(rect) != 4 or not all(map(_is_number, rect)):
            raise InputError(
                f"obstacles[{k}] must be four finite numbers [x, y, width, height], got {rect!r}"
            )
    raise InputError(f"obstacles must be a list of [x, y, width, height], got {obstacles!r}")


def _check_point(name: str, point: Any) -> None:
    if not isinstance(point, tuple | list) or len(point) != 2 or not all(map(_is_number, point)):
        raise InputError(f"{name} must be two finite numbers [x, y], got {point!r}")


# --------------------------------------------------------------------------- generation


@numba.njit(cache=True, inline="always")
def _whole(rng, lo, hi):
    """A whole number drawn uniformly from ``lo..hi`` (``rng.integers`` is 10x slower here)."""
    return min(lo + int(rng.random() * (hi - lo + 1)), hi)


@numba.njit(cache=True, inline="always")
def _in_band(rng, centre, half_width):
    if half_width > 0.0:
        return centre + rng.uniform(-half_width, half_width)
    return centre


@numba.njit(cache=True)
def _place_boxes(
    rng, count, w_lo, w_hi, h_lo, h_hi, margin, width, height, endpoints, endpoint_gap, tries, out
):
    """Random sequential placement of ``count`` boxes into ``out``; returns how many fit.

    Sizes and corners are whole pixels. Two boxes are accepted when they are at least ``margin``
    apart along one axis (so their Euclidean gap is at least ``margin`` too), each box at least
    ``margin`` from every wall and ``endpoint_gap`` from both endpoints.
    """
    lo = int(math.ceil(margin))
    for i in range(count):
        placed = False
        for _ in range(tries):
            bw = _whole(rng, w_lo, w_hi)
            bh = _whole(rng, h_lo, h_hi)
            x_hi = int(math.floor(width - margin - bw))
            y_hi = int(math.floor(height - margin - bh))
            if x_hi < lo or y_hi < lo:
                continue
            x0 = float(_whole(rng, lo, x_hi))
            y0 = float(_whole(rng, lo, y_hi))
            x1 = x0 + bw
            y1 = y0 + bh
            fits = True
            for j in range(i):
                if not (
                    x0 >= out[j, 2] + margin
                    or out[j, 0] >= x1 + margin
                    or y0 >= out[j, 3] + margin
                    or out[j, 1] >= y1 + margin
                ):
                    fits = False
                    break
            if fits:
                for j in range(endpoints.shape[0]):
                    gx = max(x0 - endpoints[j, 0], 0.0, endpoints[j, 0] - x1)
                    gy = max(y0 - endpoints[j, 1], 0.0, endpoints[j, 1] - y1)
                    if gx * gx + gy * gy < endpoint_gap * endpoint_gap:
                        fits = False
                        break
            if fits:
                out[i, 0] = x0
                out[i, 1] = y0
                out[i, 2] = x1
                out[i, 3] = y1
                placed = True
                break
        if not placed:
            return i
    return count


@numba.njit(cache=True)
def _generate_map(
    rng,
    sizes,
    margin,
    arena,
    robot_radius,
    goal_radius,
    bands,
    endpoint_gap,
    tries,
    restarts,
    cell,
    out,
    endpoints,
):
    """Draw endpoints and rectangles until a map is proven solvable.

    ``sizes`` is ``(w_lo, w_hi, h_lo, h_hi)``; ``bands`` holds the start, goal and heading
    centres and half-widths ``(sx, sy, sbx, sby, gx, gy, gbx, gby, heading, heading_band)``.
    Writes the boxes into ``out`` and ``(sx, sy, gx, gy, heading)`` into ``endpoints``; returns
    the number of whole-map attempts used, or -1 after ``restarts + 1`` failures.
    """
    count = out.shape[0]
    points = np.empty((2, 2))
    for attempt in range(restarts + 1):
        points[0, 0] = _in_band(rng, bands[0], bands[2])
        points[0, 1] = _in_band(rng, bands[1], bands[3])
        points[1, 0] = _in_band(rng, bands[4], bands[6])
        points[1, 1] = _in_band(rng, bands[5], bands[7])
        heading = _in_band(rng, bands[8], bands[9])
        placed = _place_boxes(
            rng,
            count,
            sizes[0],
            sizes[1],
            sizes[2],
            sizes[3],
            margin,
            arena[0],
            arena[1],
            points,
            endpoint_gap,
            tries,
            out,
        )
        if placed < count:
            continue
        if path_exists(
            out,
            count,
            arena[0],
            arena[1],
            robot_radius,
            points[0, 0],
            points[0, 1],
            points[1, 0],
            points[1, 1],
            goal_radius,
            cell,
        ):
            endpoints[0] = points[0, 0]
            endpoints[1] = points[0, 1]
            endpoints[2] = points[1, 0]
            endpoints[3] = points[1, 1]
            endpoints[4] = heading
            return attempt + 1
    return -1


def _check_room(profile: Profile, config: EnvConfig) -> None:
    """Refuse, before any sampling, a profile whose rectangles cannot fit the arena."""
    w, h, m = config.arena_width, config.arena_height, profile.min_margin
    w_lo = math.ceil(profile.width_range[0])
    h_lo = math.ceil(profile.height_range[0])
    where = f"profile {profile.name!r}"
    if profile.obstacle_count == 0:
        return
    if w_lo + 2 * m > w or h_lo + 2 * m > h:
        raise InputError(
            f"{where}: arena {w} x {h} is too small for one {w_lo} x {h_lo} rectangle "
            f"with min_margin {m} to every wall"
        )
    # Each rectangle grown by m/2 is disjoint from the others and lies inside the arena shrunk
    # by m/2, so their areas bound how many can fit.
    need = profile.obstacle_count * (w_lo + m) * (h_lo + m)
    room = (w - m) * (h - m)
    if need > room:
        raise InputError(
            f"{where}: arena {w} x {h} is too small for obstacle_count "
            f"{profile.obstacle_count} rectangles of at least {w_lo} x {h_lo} with min_margin {m}"
        )


def _endpoint_band(
    name: str, centre: tuple[float, float], band: tuple[float, float], config: EnvConfig, where: str
) -> None:
    """Refuse a start or goal band that reaches outside the robot's free arena."""
    r = config.robot_radius
    x, y = centre
    bx, by = band
    if (
        x - bx < r
        or x + bx > config.arena_width - r
        or y - by < r
        or y + by > config.arena_height - r
    ):
        raise InputError(
            f"{where}: {name} {list(centre)} with band {list(band)} reaches outside the "
            f"{config.arena_width} x {config.arena_height} arena for a robot of radius {r}"
        )


def default_start(config: EnvConfig) -> tuple[float, float]:
    """The thesis start: 22 px from the left wall, at mid-height."""
    return (22.0, config.arena_height / 2)


def default_goal(config: EnvConfig) -> tuple[float, float]:
    """The thesis goal: 28 px from the right wall, at mid-height."""
    return (config.arena_width - 28.0, config.arena_height / 2)


@dataclass(frozen=True)
class _Recipe:
    """The checked, array-form parameters of one (profile, config) pair."""

    sizes: np.ndarray
    bands: np.ndarray
    arena: np.ndarray
    endpoint_gap: float


@functools.lru_cache(maxsize=64)
def _recipe(profile: Profile, config: EnvConfig) -> _Recipe:
    """Check ``profile`` against ``config`` once and keep the arrays the generator needs."""
    _check_room(profile, config)
    where = f"profile {profile.name!r}"
    start_centre = profile.start or default_start(config)
    goal_centre = profile.goal or default_goal(config)
    _endpoint_band("start", start_centre, profile.start_band, config, where)
    _endpoint_band("goal", goal_centre, profile.goal_band, config, where)
    sizes = np.array(
        [
            math.ceil(profile.width_range[0]),
            math.floor(profile.width_range[1]),
            math.ceil(profile.height_range[0]),
            math.floor(profile.height_range[1]),
        ],
        dtype=np.int64,
    )
    bands = np.array(
        [
            *start_centre,
            *profile.start_band,
            *goal_centre,
            *profile.goal_band,
            profile.start_heading,
            profile.heading_band,
        ],
        dtype=np.float64,
    )
    arena = np.array([config.arena_width, config.arena_height])
    for array in (sizes, bands, arena):
        array.flags.writeable = False
    return _Recipe(sizes, bands, arena, profile.endpoint_clearance + config.robot_radius)


_DEFAULT_CONFIG = EnvConfig()


def generate_scenario(
    difficulty: str | Profile, seed: int, config: EnvConfig | None = None
) -> Scenario:
    """Generate the scenario of ``difficulty`` for ``seed``; the same seed gives the same map.

    Raises:
        InputError: when the profile cannot be met: the arena is too small for the requested
            rectangles, a start or goal band leaves the arena, or no placement was found within
            ``max_restarts`` whole-map attempts.
    """
    profile = get_profile(difficulty)
    config = config if config is not None else _DEFAULT_CONFIG
    check_count("seed", seed, minimum=0)
    recipe = _recipe(profile, config)
    where = f"profile {profile.name!r}"
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    boxes = np.zeros((profile.obstacle_count, 4), dtype=np.float64)
    endpoints = np.zeros(5)
    attempts = _generate_map(
        rng,
        recipe.sizes,
        float(profile.min_margin),
        recipe.arena,
        config.robot_radius,
        config.goal_radius,
        recipe.bands,
        recipe.endpoint_gap,
        profile.tries_per_obstacle,
        profile.max_restarts,
        PROOF_RESOLUTION,
        boxes,
        endpoints,
    )
    if attempts < 0:
        raise InputError(
            f"{where}: could not place obstacle_count {profile.obstacle_count} rectangles with "
            f"min_margin {profile.min_margin} in a {config.arena_width} x "
            f"{config.arena_height} arena as a solvable map after max_restarts "
            f"{profile.max_restarts} whole-map attempts (seed {seed}); lower obstacle_count, "
            "min_margin or the size ranges"
        )
    sx, sy, gx, gy, heading = endpoints.tolist()
    return Scenario(
        id=f"{profile.name}-{seed}",
        seed=int(seed),
        start=(sx, sy),
        goal=(gx, gy),
        start_heading=heading,
        obstacles=tuple((x0, y0, x1 - x0, y1 - y0) for x0, y0, x1, y1 in boxes.tolist()),
        arena_width=config.arena_width,
        arena_height=config.arena_height,
        robot_radius=config.robot_radius,
        goal_radius=config.goal_radius,
    )


# --------------------------------------------------------------------------- suites


@dataclass(frozen=True)
class Suite:
    """A named list of scenarios sharing one arena and robot, as stored in a suite file."""

    name: str
    scenarios: tuple[Scenario, ...]
    extras: dict[str, Any] = field(default_factory=dict)
    """Top-level keys the format does not define (difficulty, profile, generator); kept."""

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise InputError(f"suite {self.name!r} holds no scenarios")
        first = self.scenarios[0]
        ids = set()
        for i, s in enumerate(self.scenarios):
            for name in ("arena_width", "arena_height", "robot_radius", "goal_radius"):
                if getattr(s, name) != getattr(first, name):
                    raise InputError(
                        f"suite {self.name!r}: scenario {i} ({s.id}) has {name} "
                        f"{getattr(s, name)}, the suite {getattr(first, name)}"
                    )
            if s.id in ids:
                raise InputError(f"suite {self.name!r}: scenario {i} repeats the id {s.id!r}")
            ids.add(s.id)

    def __len__(self) -> int:
        return len(self.scenarios)

    def __getitem__(self, index: int) -> Scenario:
        return self.scenarios[index]

    def to_dict(self) -> dict[str, Any]:
        """The suite file's JSON object."""
        first = self.scenarios[0]
        return {
            "format": SUITE_FORMAT,
            "name": self.name,
            "arena": {"width": first.arena_width, "height": first.arena_height},
            "robot_radius": first.robot_radius,
            "goal_radius": first.goal_radius,
            **self.extras,
            "scenarios": [s.to_dict() for s in self.scenarios],
        }


def generate_suite(
    difficulty: str | Profile, count: int, seed: int, config: EnvConfig | None = None
) -> Suite:
    """``count`` scenarios of ``difficulty`` with seeds ``seed, seed + 1, ...``."""
    profile = get_profile(difficulty)
    check_count("count", count)
    check_count("seed", seed, minimum=0)
    scenarios = tuple(generate_scenario(profile, seed + i, config) for i in range(count))
    extras = {"difficulty": profile.name, "profile": profile.to_dict()}
    return Suite(name=f"{profile.name}-seed{seed}", scenarios=scenarios, extras=extras)


def dumps_suite(suite: Suite) -> str:
    """Suite file text: the header keys indented, one line per scenario (diff-friendly)."""
    data = suite.to_dict()
    scenarios = data.pop("scenarios")
    head = json.dumps(data, indent=2, ensure_ascii=False)
    lines = ",\n".join("    " + json.dumps(s, ensure_ascii=False) for s in scenarios)
    return head[:-2] + ',\n  "scenarios": [\n' + lines + "\n  ]\n}\n"


def save_suite(suite: Suite, path: str | os.PathLike[str]) -> Path:
    """Write ``suite`` to ``path`` atomically (a temporary file, then a rename)."""
    return write_atomic(Path(path), dumps_suite(suite))


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` so that a reader sees the old file or the new, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    # mkstemp makes the file private; results are ordinary files, readable as the umask allows.
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_suite(path: str | os.PathLike[str]) -> Suite:
    """Read and validate a suite file.

    Raises:
        InputError: naming the file, the scenario index and the field when anything is wrong.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such suite file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the suite file: {exc}") from None
    try:
        data = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON: {exc}") from None
    except ValueError as exc:
        raise InputError(f"{path}: {exc}") from None
    try:
        return suite_from_dict(data)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def _refuse_constant(name: str) -> float:
    raise ValueError(f"non-finite number {name} is not allowed")


_SUITE_KEYS = ("format", "name", "arena", "robot_radius", "goal_radius", "scenarios")
_SCENARIO_KEYS = ("id", "seed", "start", "start_heading", "goal", "obstacles")


def suite_from_dict(data: Any) -> Suite:
    """Build a :class:`Suite` from a parsed suite file, validating every field."""
    if not isinstance(data, dict):
        raise InputError("a suite file must hold one JSON object")
    for key in _SUITE_KEYS:
        if key not in data:
            raise InputError(f"missing field {key!r}")
    if data["format"] != SUITE_FORMAT:
        raise InputError(f"format must be {SUITE_FORMAT!r}, got {data['format']!r}")
    if not isinstance(data["name"], str):
        raise InputError(f"name must be a string, got {data['name']!r}")
    arena = data["arena"]
    if not isinstance(arena, dict) or set(arena) != {"width", "height"}:
        raise InputError(f'arena must be {{"width": ..., "height": ...}}, got {arena!r}')
    geometry = {
        "arena_width": _number(arena["width"], "arena.width"),
        "arena_height": _number(arena["height"], "arena.height"),
        "robot_radius": _number(data["robot_radius"], "robot_radius"),
        "goal_radius": _number(data["goal_radius"], "goal_radius"),
    }
    entries = data["scenarios"]
    if not isinstance(entries, list) or not entries:
        raise InputError("scenarios must be a non-empty list")
    scenarios = []
    for index, entry in enumerate(entries):
        try:
            scenarios.append(_scenario_from_entry(entry, geometry))
        except InputError as exc:
            label = entry.get("id") if isinstance(entry, dict) else None
            name = f"scenario {index}" + (f" ({label})" if isinstance(label, str) else "")
            raise InputError(f"{name}: {exc}") from None
    extras = {k: v for k, v in data.items() if k not in _SUITE_KEYS}
    return Suite(name=data["name"], scenarios=tuple(scenarios), extras=extras)


def _scenario_from_entry(entry: Any, geometry: dict[str, float]) -> Scenario:
    if not isinstance(entry, dict):
        raise InputError(f"must be a JSON object, got {type(entry).__name__}")
    for key in ("id", "start", "goal", "obstacles"):
        if key not in entry:
            raise InputError(f"missing field {key!r}")
    if not isinstance(entry["id"], str):
        raise InputError(f"id must be a string, got {entry['id']!r}")
    seed = entry.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise InputError(f"seed must be an integer, got {seed!r}")
    obstacles = entry["obstacles"]
    if not isinstance(obstacles, list):
        raise InputError(f"obstacles must be a list, got {type(obstacles).__name__}")
    rects = []
    for k, rect in enumerate(obstacles):
        if not isinstance(rect, list) or len(rect) != 4:
            raise InputError(f"obstacles[{k}] must be [x, y, width, height], got {rect!r}")
        rects.append(tuple(_number(v, f"obstacles[{k}]") for v in rect))
    return Scenario(
        id=entry["id"],
        seed=seed,
        start=_pair(entry["start"], "start"),
        goal=_pair(entry["goal"], "goal"),
        start_heading=_number(entry.get("start_heading", 0.0), "start_heading"),
        obstacles=tuple(rects),
        extras={k: v for k, v in entry.items() if k not in _SCENARIO_KEYS},
        **geometry,
    )


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise InputError(f"{where} must be finite, got {value!r}")
    return float(value)


def _pair(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise InputError(f"{where} must be [x, y], got {value!r}")
    return (_number(value[0], where), _number(value[1], where))
