"""The MovingAI grid benchmark's files (Sturtevant 2012), and its maps as rectangles.

``.map`` files hold an octile grid (``.`` and ``G``, ``S`` passable; every other letter
blocked); ``.scen`` files list problems, a start and a goal cell each, with their optimal
lengths on the grid. :func:`blocked_rectangles` merges a map's blocked cells into few maximal
rectangles; :func:`navbench.planners.movingai.suite_from_movingai` builds suites from them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from navbench.errors import InputError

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
