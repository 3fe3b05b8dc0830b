"""MovingAI grid benchmark files (Sturtevant 2012), the published ground truth for grid A*.

``.map`` files hold an octile grid; ``.scen`` files list problems with their optimal lengths
under 8-connected moves (cost 1 and sqrt(2)) with corner cutting forbidden. :func:`check_scen`
solves every problem with :func:`navbench.planners.astar.grid_astar` and compares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from navbench.config import InputError
from navbench.planners.astar import grid_astar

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
            problems.append(
                Problem(int(bucket), name, (int(sx), int(sy)), (int(gx), int(gy)), float(optimal))
            )
        except ValueError:
            raise InputError(f"{path}: line {number} is not a MovingAI problem: {line!r}") from None
    return problems


def check_scen(
    scen: str | Path, map_path: str | Path | None = None, tolerance: float = 1e-4
) -> ScenCheck:
    """Solve every problem of ``scen`` (corner cutting forbidden) and compare lengths.

    The map defaults to the file named in the problems, beside the ``.scen`` file.
    """
    scen = Path(scen)
    problems = load_scen(scen)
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
