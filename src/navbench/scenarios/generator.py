"""The map generator.

Maps are generated from a :class:`~navbench.scenarios.profiles.Profile` and a seed. Rectangles
are placed by random sequential placement, each at least ``min_margin`` from every other
rectangle and from the walls (the margin is applied once, unlike the thesis, which grew both
rectangles by it). When a rectangle does not fit after ``tries_per_obstacle`` candidates the
whole map is restarted, up to ``max_restarts`` times; then generation stops with an error naming
the constraint. Every map returned is proven solvable by a search over the free space
(:mod:`navbench.scenarios.solvability`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np

from navbench.errors import InputError
from navbench.geometry import point_box_gap2
from navbench.scenarios.profiles import Profile, get_profile
from navbench.scenarios.scenario import Arena, Scenario, Suite
from navbench.scenarios.solvability import PROOF_RESOLUTION, path_exists
from navbench.validation import check_count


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
                    gap2 = point_box_gap2(endpoints[j, 0], endpoints[j, 1], x0, y0, x1, y1)
                    if gap2 < endpoint_gap * endpoint_gap:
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
    min_separation,
):
    """Draw endpoints and rectangles until a map is proven solvable.

    ``sizes`` is ``(w_lo, w_hi, h_lo, h_hi)``; ``bands`` holds the start, goal and heading
    centres and half-widths ``(sx, sy, sbx, sby, gx, gy, gbx, gby, heading, heading_band)``.
    Writes the boxes into ``out`` and ``(sx, sy, gx, gy, heading)`` into ``endpoints``; returns
    the number of whole-map attempts used, or -1 after ``restarts + 1`` failures. Start and goal
    are redrawn until they lie at least ``min_separation`` px apart (0: any distance).
    """
    count = out.shape[0]
    points = np.empty((2, 2))
    for attempt in range(restarts + 1):
        while True:
            points[0, 0] = _in_band(rng, bands[0], bands[2])
            points[0, 1] = _in_band(rng, bands[1], bands[3])
            points[1, 0] = _in_band(rng, bands[4], bands[6])
            points[1, 1] = _in_band(rng, bands[5], bands[7])
            dx = points[1, 0] - points[0, 0]
            dy = points[1, 1] - points[0, 1]
            if min_separation <= 0.0 or dx * dx + dy * dy >= min_separation * min_separation:
                break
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


def _check_room(profile: Profile, arena: Arena) -> None:
    """Refuse, before any sampling, a profile whose rectangles cannot fit the arena."""
    w, h, m = arena.width, arena.height, profile.min_margin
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
    name: str, centre: tuple[float, float], band: tuple[float, float], arena: Arena, where: str
) -> None:
    """Refuse a start or goal band that reaches outside the robot's free arena."""
    r = arena.robot_radius
    x, y = centre
    bx, by = band
    if x - bx < r or x + bx > arena.width - r or y - by < r or y + by > arena.height - r:
        raise InputError(
            f"{where}: {name} {list(centre)} with band {list(band)} reaches outside the "
            f"{arena.width} x {arena.height} arena for a robot of radius {r}"
        )


def default_start(arena: Arena) -> tuple[float, float]:
    """The thesis start: 22 px from the left wall, at mid-height."""
    return (22.0, arena.height / 2)


def default_goal(arena: Arena) -> tuple[float, float]:
    """The thesis goal: 28 px from the right wall, at mid-height."""
    return (arena.width - 28.0, arena.height / 2)


@dataclass(frozen=True)
class _Recipe:
    """The checked, array-form parameters of one (profile, arena) pair."""

    sizes: np.ndarray
    bands: np.ndarray
    arena: np.ndarray
    endpoint_gap: float
    min_separation: float


@functools.lru_cache(maxsize=64)
def _recipe(profile: Profile, arena: Arena) -> _Recipe:
    """Check ``profile`` against ``arena`` once and keep the arrays the generator needs."""
    _check_room(profile, arena)
    where = f"profile {profile.name!r}"
    start_centre = profile.start or default_start(arena)
    goal_centre = profile.goal or default_goal(arena)
    start_band, goal_band, heading_band = (
        profile.start_band,
        profile.goal_band,
        profile.heading_band,
    )
    if profile.task == "random":
        # The whole arena a robot's disc fits in, and any heading.
        start_centre = goal_centre = (arena.width / 2, arena.height / 2)
        start_band = goal_band = (
            arena.width / 2 - arena.robot_radius,
            arena.height / 2 - arena.robot_radius,
        )
        heading_band = math.pi
    _endpoint_band("start", start_centre, start_band, arena, where)
    _endpoint_band("goal", goal_centre, goal_band, arena, where)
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
            *start_band,
            *goal_centre,
            *goal_band,
            profile.start_heading,
            heading_band,
        ],
        dtype=np.float64,
    )
    arena_size = np.array([arena.width, arena.height])
    for array in (sizes, bands, arena_size):
        array.flags.writeable = False
    separation = 0.0
    if profile.task == "random":
        separation = RANDOM_TASK_SEPARATION * math.hypot(arena.width, arena.height)
    return _Recipe(
        sizes, bands, arena_size, profile.endpoint_clearance + arena.robot_radius, separation
    )


_DEFAULT_ARENA = Arena()

#: A random task's start and goal lie at least this fraction of the arena's diagonal apart.
RANDOM_TASK_SEPARATION = 0.4

#: The most scenarios one generated suite holds: every scenario of a run is held in memory.
MAX_SCENARIOS = 100_000


def generate_scenario(difficulty: str | Profile, seed: int, arena: Arena | None = None) -> Scenario:
    """Generate the scenario of ``difficulty`` for ``seed``; the same seed gives the same map.

    Raises:
        InputError: when the profile cannot be met: the arena is too small for the requested
            rectangles, a start or goal band leaves the arena, or no placement was found within
            ``max_restarts`` whole-map attempts.
    """
    profile = get_profile(difficulty)
    arena = arena if arena is not None else _DEFAULT_ARENA
    check_count("seed", seed, minimum=0)
    recipe = _recipe(profile, arena)
    where = f"profile {profile.name!r}"
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    boxes = np.zeros((profile.obstacle_count, 4), dtype=np.float64)
    endpoints = np.zeros(5)
    attempts = _generate_map(
        rng,
        recipe.sizes,
        float(profile.min_margin),
        recipe.arena,
        arena.robot_radius,
        arena.goal_radius,
        recipe.bands,
        recipe.endpoint_gap,
        profile.tries_per_obstacle,
        profile.max_restarts,
        PROOF_RESOLUTION,
        boxes,
        endpoints,
        recipe.min_separation,
    )
    if attempts < 0:
        raise InputError(
            f"{where}: could not place obstacle_count {profile.obstacle_count} rectangles with "
            f"min_margin {profile.min_margin} in a {arena.width} x "
            f"{arena.height} arena as a solvable map after max_restarts "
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
        arena_width=arena.width,
        arena_height=arena.height,
        robot_radius=arena.robot_radius,
        goal_radius=arena.goal_radius,
    )


def generate_suite(
    difficulty: str | Profile, count: int, seed: int, arena: Arena | None = None
) -> Suite:
    """``count`` scenarios of ``difficulty`` with seeds ``seed, seed + 1, ...``."""
    profile = get_profile(difficulty)
    check_count("count", count)
    if count > MAX_SCENARIOS:
        raise InputError(
            f"count {count} is more than a suite holds (at most {MAX_SCENARIOS:,} scenarios); "
            "split the work into several suites"
        )
    check_count("seed", seed, minimum=0)
    scenarios = tuple(generate_scenario(profile, seed + i, arena) for i in range(count))
    extras = {"difficulty": profile.name, "profile": profile.to_dict()}
    return Suite(name=f"{profile.name}-seed{seed}", scenarios=scenarios, extras=extras)
