"""The scenario model and suite files.

A :class:`Scenario` is the unit of fairness: every method is run on the same list of scenarios.
It holds the arena, the robot's and the goal's radii, the start pose, the goal and the
rectangles, and it has a content hash that is the same on every machine. A :class:`Suite` is a
named list of them, stored as a suite file (``navbench.scenarios/1``, see ``docs/formats.md``).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np

from navbench.errors import InputError
from navbench.geometry import boxes_from_rects, point_box_gap2
from navbench.hashing import COMPACT, content_hash, with_floats
from navbench.io import write_atomic
from navbench.validation import check_positive

SUITE_FORMAT = "navbench.scenarios/1"
#: The largest size or coordinate a suite may hold, in px: far beyond any map, small enough
#: that every computation on it stays finite.
MAX_EXTENT = 1_000_000.0
#: Seeds are below this (numpy's and OMPL's seeding take 64-bit integers).
MAX_SEED = 2**63


@dataclass(frozen=True)
class Arena:
    """The world a map is made for: its size and the two radii every scenario of a suite
    shares. The generator takes one; :attr:`navbench.env.config.EnvConfig.arena` gives the
    environment's."""

    width: float = 768.0
    """Arena width in px."""
    height: float = 576.0
    """Arena height in px."""
    robot_radius: float = 12.0
    """Radius of the disc robot in px."""
    goal_radius: float = 18.0
    """Radius of the goal disc in px."""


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
        return content_hash(with_floats(content), 16, COMPACT)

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
        if point_box_gap2(sx, sy, x, y, x + w, y + h) < radius * radius:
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


def dumps_suite(suite: Suite) -> str:
    """Suite file text: the header keys indented, one line per scenario (diff-friendly)."""
    data = suite.to_dict()
    scenarios = data.pop("scenarios")
    try:
        # The reader refuses NaN and infinities; the writer must not make a file it refuses.
        head = json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False)
        lines = ",\n".join(
            "    " + json.dumps(s, ensure_ascii=False, allow_nan=False) for s in scenarios
        )
    except ValueError:
        raise InputError(
            f"suite {suite.name}: a value is NaN or infinite, which a suite file cannot hold"
        ) from None
    return head[:-2] + ',\n  "scenarios": [\n' + lines + "\n  ]\n}\n"


def save_suite(suite: Suite, path: str | os.PathLike[str]) -> Path:
    """Write ``suite`` to ``path`` atomically (a temporary file, then a rename)."""
    return write_atomic(Path(path), dumps_suite(suite))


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
    except ValueError as exc:  # a refused constant, or an integer too long to read
        raise InputError(f"{path}: {exc}") from None
    except RecursionError:
        raise InputError(f"{path}: nested too deeply to be a suite file") from None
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
    if seed is not None and not 0 <= seed < MAX_SEED:
        raise InputError(f"seed must be in [0, 2**63), got {seed!r}")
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
        raise InputError(f"{where} must be a number, got {_brief(value)}")
    if isinstance(value, int) and abs(value) > MAX_EXTENT:
        raise InputError(f"{where} must be at most {MAX_EXTENT:g} in size, got {_brief(value)}")
    if not math.isfinite(value):
        raise InputError(f"{where} must be finite, got {value!r}")
    if abs(value) > MAX_EXTENT:
        raise InputError(f"{where} must be at most {MAX_EXTENT:g} in size, got {value!r}")
    return float(value)


def _brief(value: Any) -> str:
    """``repr`` of a value, cut short: a message should not repeat a 400-digit number."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:40]}... ({len(text)} characters)"


def _pair(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise InputError(f"{where} must be [x, y], got {value!r}")
    return (_number(value[0], where), _number(value[1], where))
