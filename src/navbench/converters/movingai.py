"""MovingAI's grid benchmark (Sturtevant 2012): its files, its maps as rectangles, the published
ground truth for grid A*, and suites of the problems the disc robot can solve on its maps.

``.map`` files hold an octile grid (``.`` and ``G``, ``S`` passable; every other letter
blocked); ``.scen`` files list problems, a start and a goal cell each, with their optimal
lengths under 8-connected moves (cost 1 and sqrt(2)) with corner cutting forbidden.
:func:`blocked_rectangles` merges a map's blocked cells into few maximal rectangles;
:func:`check_scen` solves every problem with :func:`navbench.planners.astar.grid_astar` and
compares; :func:`suite_from_movingai` turns a map and its problems into a suite for every method.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from navbench.errors import InputError
from navbench.geometry import boxes_from_rects, disc_clearance
from navbench.planners.astar import grid_astar
from navbench.planners.optimal import proven_length
from navbench.scenarios import Scenario, Suite
from navbench.validation import check_count, check_non_negative, check_positive

#: The converters keep a drawn problem only if a disc this many px wider a side could solve it
#: too (1 px, a centimetre at the default scale): a MovingAI street at 3 px a cell can leave
#: the robot's centre a band of a fraction of a px, which no tracker nor grid holds, and which
#: is not what a user means by a street (``benchmarks/real_maps.py`` measures both).
DEFAULT_CLEARANCE = 1.0

#: Terrain letters a MovingAI agent may stand on; every other letter is blocked.
PASSABLE = frozenset(".GS")


@dataclass(frozen=True)
class Problem:
    """One line of a ``.scen`` file."""

    bucket: int
    map_name: str
    start: tuple[int, int]
    """``(x, y)``: column and row."""
    goal: tuple[int, int]
    optimal_length: float


def load_map(path: str | Path) -> np.ndarray:
    """``(height, width)`` boolean grid, True where passable."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the map: {exc}") from None
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        i += 1
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputError(f"{path}: a MovingAI map needs 'height N' and 'width N' lines") from None
    if height < 1 or width < 1:
        raise InputError(f"{path}: a map of {width} x {height} cells holds no cell")
    rows = lines[i + 1 : i + 1 + height]
    if i >= len(lines) or len(rows) != height or any(len(r) < width for r in rows):
        raise InputError(f"{path}: expected {height} map rows of {width} characters")
    return np.array([[c in PASSABLE for c in row[:width]] for row in rows], dtype=bool)


def load_scen(path: str | Path) -> list[Problem]:
    """The problems of a ``.scen`` file (version 1)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the scenario file: {exc}") from None
    if not lines or not lines[0].startswith("version"):
        raise InputError(f"{path}: a MovingAI .scen file starts with a 'version' line")
    problems = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        try:
            bucket, name, _, _, sx, sy, gx, gy, optimal = fields
            problem = Problem(
                int(bucket), name, (int(sx), int(sy)), (int(gx), int(gy)), float(optimal)
            )
        except ValueError:
            raise InputError(
                f"{path}: line {number} is not a MovingAI problem: {line[:120]!r}"
            ) from None
        if not (math.isfinite(problem.optimal_length) and problem.optimal_length >= 0):
            raise InputError(
                f"{path}: line {number}: the optimal length must be a finite number of at "
                f"least 0, got {optimal!r}"
            )
        if min(*problem.start, *problem.goal) < 0:
            raise InputError(f"{path}: line {number}: cells have coordinates of at least 0")
        problems.append(problem)
    return problems


def blocked_rectangles(passable: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the blocked cells of a grid exactly by disjoint rectangles ``(col, row, width,
    height)`` in cells, greedily maximal: each grows right as far as the row allows, then down
    while every cell below is blocked and not yet covered. Far fewer rectangles than blocked
    cells, which is what keeps the environment's step fast on large maps."""
    free = np.asarray(passable, dtype=bool)
    covered = free.copy()  # passable cells never need covering
    height, width = covered.shape
    rectangles = []
    for row in range(height):
        col = 0
        while col < width:
            if covered[row, col]:
                col += 1
                continue
            end = col
            while end < width and not covered[row, end]:
                end += 1
            bottom = row + 1
            while bottom < height and not covered[bottom, col:end].any():
                bottom += 1
            covered[row:bottom, col:end] = True
            rectangles.append((col, row, end - col, bottom - row))
            col = end
    return rectangles


@dataclass(frozen=True)
class ScenCheck:
    """The result of solving every problem of a ``.scen`` file."""

    problems: int
    matches: int
    max_relative_error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return self.problems > 0 and self.matches == self.problems

    def summary(self) -> str:
        return (
            f"{self.problems} problems, {self.matches} match the published optimal length "
            f"within {self.tolerance:g} relative, largest relative error "
            f"{self.max_relative_error:.2e}"
        )


def check_scen(
    scen: str | Path, map_path: str | Path | None = None, tolerance: float = 1e-4
) -> ScenCheck:
    """Solve every problem of ``scen`` (corner cutting forbidden) and compare lengths.

    The map defaults to the file named in the problems, beside the ``.scen`` file.
    """
    scen = Path(scen)
    problems = load_scen(scen)
    if not problems:
        raise InputError(
            f"{scen}: the problem file holds no problems, so there is nothing to check"
        )
    if map_path is None:
        names = {p.map_name for p in problems}
        if len(names) != 1:
            raise InputError(f"{scen}: problems name {len(names)} maps; pass --map")
        map_path = scen.parent / Path(names.pop()).name
    grid = load_map(map_path)
    matches, worst = 0, 0.0
    for p in problems:
        (sx, sy), (gx, gy) = p.start, p.goal
        for x, y in ((sx, sy), (gx, gy)):
            if not (0 <= y < grid.shape[0] and 0 <= x < grid.shape[1]):
                raise InputError(
                    f"{scen}: point ({x}, {y}) lies outside the "
                    f"{grid.shape[1]} x {grid.shape[0]} map"
                )
        cost, _, _, _ = grid_astar(grid, sy, sx, gy, gx, False)
        if p.optimal_length == 0:
            error = 0.0 if cost == 0 else math.inf
        else:
            error = abs(cost - p.optimal_length) / p.optimal_length
        worst = max(worst, error)
        matches += error <= tolerance
    return ScenCheck(len(problems), matches, worst, tolerance)


def suite_from_movingai(
    map_path: str | Path,
    scen_path: str | Path | None = None,
    cell: float = 32.0,
    count: int = 100,
    seed: int = 0,
    robot_radius: float = 12.0,
    goal_radius: float = 18.0,
    clearance: float | None = None,
    buckets: tuple[int, int] | None = None,
) -> tuple[Suite, int]:
    """A suite of up to ``count`` solvable problems on the MovingAI map at ``map_path``, and how
    many problems were tried. Problems come from ``scen_path`` (across its buckets, which it
    lists from the shortest up, :func:`spread_order`; or the ``buckets`` range ``(low, high)``
    alone, in file order) or are pairs of passable cells drawn with ``seed``. A problem whose
    start lies in the goal disc is dropped and counted (``dropped_start_in_goal``). Each start
    and goal is its cell's centre, the start heading facing the goal. A problem is kept when the
    robot's disc fits at the start and the exact solver finds a path into the goal disc, and a
    disc ``clearance`` px wider a side has one too (None: the converters' default); its length
    is kept in the scenario as ``optimal_length``.

    Raises:
        InputError: for an unreadable or empty map, a cell size or count out of range, a
            problem outside the map, or when no problem is solvable.
    """
    map_path = Path(map_path)
    check_positive("--cell", cell)
    check_count("--count", count)
    clearance = checked_clearance(clearance)
    passable = load_map(map_path)
    rows, cols = passable.shape
    obstacles = tuple(
        (c * cell, r * cell, w * cell, h * cell) for c, r, w, h in blocked_rectangles(passable)
    )
    candidates = (
        _scen_pairs(Path(scen_path), passable, buckets)
        if scen_path
        else drawn_pairs(passable, seed)
    )
    boxes = boxes_from_rects(np.array(obstacles, dtype=np.float64).reshape(-1, 4))
    arena = (cols * cell, rows * cell)
    scenarios, tried, in_goal = [], 0, 0
    for index, (start_cell, goal_cell) in candidates:
        if len(scenarios) == count:
            break
        tried += 1
        start = ((start_cell[0] + 0.5) * cell, (start_cell[1] + 0.5) * cell)
        goal = ((goal_cell[0] + 0.5) * cell, (goal_cell[1] + 0.5) * cell)
        if math.dist(start, goal) <= goal_radius:
            in_goal += 1  # already at the goal: a one-step episode that tests nothing
            continue
        if disc_clearance(start, robot_radius, boxes, arena) < 0:
            continue  # the disc does not fit in the start cell
        scenario = Scenario(
            id=f"{map_path.stem}-{index}",
            seed=index,
            start=start,
            goal=goal,
            start_heading=math.atan2(goal[1] - start[1], goal[0] - start[0]),
            obstacles=obstacles,
            arena_width=arena[0],
            arena_height=arena[1],
            robot_radius=robot_radius,
            goal_radius=goal_radius,
        )
        length = proven_length(scenario, clearance)
        if length is None:
            continue
        extras = {"optimal_length": length, "movingai_problem": index}
        scenarios.append(dataclasses.replace(scenario, extras=extras))
    if not scenarios:
        raise InputError(
            f"{map_path}: none of the {tried} problems tried is solvable for a robot of radius "
            f"{robot_radius} px at {cell:g} px per cell; use a larger --cell"
        )
    source = _movingai_source(map_path, cell, clearance, scen_path, buckets, seed, in_goal)
    extras = {"difficulty": f"movingai-{map_path.stem}", "source": source}
    return Suite(f"movingai-{map_path.stem}", tuple(scenarios), extras), tried


def _movingai_source(
    map_path: Path,
    cell: float,
    clearance: float,
    scen: Any,
    buckets: tuple[int, int] | None,
    seed: int,
    in_goal: int,
) -> dict[str, Any]:
    """What the suite's ``source`` says of where its scenarios came from."""
    return {
        "movingai_map": map_path.name,
        "sha256": hashlib.sha256(map_path.read_bytes()).hexdigest(),
        "cell_px": cell,
        **({"clearance_px": clearance} if clearance > 0 else {}),
        "problems": _problems_taken(scen, buckets, seed),
        "dropped_start_in_goal": in_goal,
    }


def _problems_taken(scen: Any, buckets: tuple[int, int] | None, seed: int) -> str:
    """How the suite's problems were chosen, as its source says it."""
    if not scen:
        return f"pairs of passable cells drawn with seed {seed}"
    if buckets is not None:
        return f"the .scen file's buckets {buckets[0]} to {buckets[1]}, in file order"
    return "the .scen file's problems across its buckets (spread_order), not its first N"


def spread_order(bucket_of: list[int]) -> list[int]:
    """The problems' indices in an order whose every prefix spans the buckets: the first of
    each bucket, then the second of each, and so on, the buckets in each round in van der
    Corput order (0, 1/2, 1/4, 3/4, ... of their range), so that even fewer problems than
    buckets reach from the shortest to the longest."""
    by_bucket: dict[int, list[int]] = {}
    for index, bucket in enumerate(bucket_of):
        by_bucket.setdefault(bucket, []).append(index)
    keys = sorted(by_bucket)
    ranks = sorted(range(len(keys)), key=lambda k: _van_der_corput(k))
    order = []
    for round_ in range(max((len(v) for v in by_bucket.values()), default=0)):
        for k in ranks:
            members = by_bucket[keys[k]]
            if round_ < len(members):
                order.append(members[round_])
    return order


def _van_der_corput(k: int) -> float:
    """The k-th point of the base-2 van der Corput sequence: k's bits mirrored after the point."""
    value, denominator = 0.0, 1.0
    while k:
        denominator *= 2
        value += (k & 1) / denominator
        k >>= 1
    return value


def checked_clearance(clearance: float | None) -> float:
    """The clearance asked for, or the converters' default
    (:data:`~navbench.converters.movingai.DEFAULT_CLEARANCE`); a negative one is refused."""
    clearance = DEFAULT_CLEARANCE if clearance is None else clearance
    check_non_negative("--clearance", clearance)
    return clearance


def _scen_pairs(
    path: Path, passable: np.ndarray, buckets: tuple[int, int] | None
) -> Iterator[tuple[int, Any]]:
    rows, cols = passable.shape
    problems = load_scen(path)
    if buckets is None:
        order = spread_order([p.bucket for p in problems])
    else:
        low, high = buckets
        order = [i for i, p in enumerate(problems) if low <= p.bucket <= high]
        if not order:
            raise InputError(f"{path}: no problem lies in the buckets {low} to {high}")
    for index in order:
        problem = problems[index]
        for x, y in (problem.start, problem.goal):
            if not (0 <= x < cols and 0 <= y < rows):
                raise InputError(
                    f"{path}: problem {index} has the cell ({x}, {y}) outside the "
                    f"{cols} x {rows} map"
                )
        yield index, (problem.start, problem.goal)


def drawn_pairs(passable: np.ndarray, seed: int) -> Iterator[tuple[int, Any]]:
    """Pairs of distinct passable cells ``(col, row)``, drawn uniformly with ``seed`` (a
    bounded number); the ROS maps' drawn tasks too."""
    rows, cols = np.nonzero(passable)
    if rows.size < 2:
        return
    rng = np.random.default_rng(seed)
    for index in range(100 * rows.size):
        a, b = rng.choice(rows.size, size=2, replace=False)
        yield index, ((int(cols[a]), int(rows[a])), (int(cols[b]), int(rows[b])))
