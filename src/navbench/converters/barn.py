"""Suites from the BARN challenge's worlds (the Benchmark for Autonomous Robot Navigation,
Perille et al. 2020; the ICRA BARN Navigation Challenge), without ROS or Gazebo.

A BARN world is a Gazebo SDF file of static cylinders (``unit_cylinder_N``, radius 0.075 m)
whose centres lie on a 0.15 m lattice, with the challenge's reference path beside it
(``path_N.npy``: lattice cells). :func:`suite_from_barn` reads them with a real XML parser and
gives one scenario per world, as the challenge's ``run.py`` poses it:

- the start (-2.25, 3.0) m heading 1.57 rad, the goal 10 m ahead at (-2.25, 13.0) m, success
  within 1 m of it (the goal radius), in BARN's frame;
- the arena is BARN's field, x from -4.5 to 0 m and y from 0 to 14.1 m (the cylinders'
  lattice, the start and the goal's disc; 14.1 m is 94 lattice cells), at 1 px a centimetre;
  the arena's rows run down, so a BARN point ``(x, y)`` is the arena point ``((x + 4.5) /
  0.01, (14.1 - y) / 0.01)`` and a heading ``h`` is ``-h`` (:class:`BarnFrame` converts both
  ways, and the suite's source records it);
- each cylinder becomes the 0.15 m square of its lattice cell (navbench's geometry is
  rectangles; the square holds the disc and adds its four corners, 0.031 m at most), merged
  with its neighbours into maximal rectangles: the exact optimum's length against the
  reference path's, on every world, is measured by ``benchmarks/barn_conversion.py``;
- the reference path's length, the start and goal included, as ``run.py`` sums it, in the
  scenario's ``barn_reference_length_m`` (BARN's score divides it by 2 m/s:
  :func:`navbench.evaluation.measures.barn_score`).
"""

from __future__ import annotations

import dataclasses
import functools
import gzip
import hashlib
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from navbench.converters.movingai import blocked_rectangles
from navbench.errors import InputError
from navbench.scenarios import Scenario, Suite

#: BARN's cylinders: radius, and the lattice their centres lie on (m).
CYLINDER_RADIUS_M = 0.075
LATTICE_M = 2 * CYLINDER_RADIUS_M
#: ``run.py``'s protocol, in BARN's frame (m, rad): the start pose and the goal 10 m ahead.
START_M = (-2.25, 3.0)
START_HEADING = 1.57
GOAL_M = (-2.25, 13.0)
#: Success: within 1 m of the goal.
GOAL_RADIUS_M = 1.0
#: The arena: BARN's field and the goal's disc (m, BARN's frame), on the lattice's cell edges
#: (30 and 94 cells of 0.15 m).
ARENA_X_M = (-4.5, 0.0)
ARENA_Y_M = (0.0, 14.1)
#: The robot's disc by default: inscribed in the Jackal's 0.42 x 0.33 m footprint (BARN's
#: costmap footprint, without its 0.1 m padding).
JACKAL_DISC_M = 0.165
#: The scale: 1 px is 1 cm, navbench's default (the 0.15 m lattice is 15 px).
METRES_PER_PX = 0.01
#: ``run.py``'s map from a path cell ``(i, j)`` to BARN's frame: x = 0.15 i - 4.575,
#: y = 0.15 j + 5.075 (its ``path_coord_to_gazebo_coord``).
PATH_X0_M, PATH_Y0_M = -CYLINDER_RADIUS_M - 30 * LATTICE_M, CYLINDER_RADIUS_M + 5.0
#: The scenario extra that holds BARN's reference path length, in metres (the path file's
#: cells in world coordinates, the start and goal included, as ``run.py`` sums them), which
#: BARN's score divides by 2 m/s (:func:`navbench.evaluation.measures.barn_score`).
BARN_REFERENCE_KEY = "barn_reference_length_m"
#: The cylinder models' names in a world file.
CYLINDER_NAME = re.compile(r"unit_cylinder_\d+$")


#: The published worlds' split, as the challenge holds out 50 of its 300: of the 250 it
#: publishes (0 to 249), a fixed permutation (NumPy's default generator, seed 2022) gives 50
#: test worlds, 50 development worlds (tuning, checkpoints, every choice) and 150 training
#: worlds. Test worlds are evaluated once, at the end, and the ledger records it.
SPLIT_SEED = 2022
PUBLISHED_WORLDS = 250


@functools.cache
def barn_split(split: str) -> tuple[int, ...]:
    """The world numbers of ``split`` (``training``, ``development`` or ``test``), ascending.

    Raises:
        InputError: for another split's name.
    """
    order = np.random.default_rng(SPLIT_SEED).permutation(PUBLISHED_WORLDS)
    parts = {"test": order[:50], "development": order[50:100], "training": order[100:]}
    if split not in parts:
        raise InputError(f"a BARN split is one of {', '.join(parts)}, got {split!r}")
    return tuple(sorted(int(n) for n in parts[split]))


def barn_family(scenario: Any) -> str | None:
    """The family of a BARN world's scenario in navbench's split (``training``,
    ``development`` or ``test``; the worlds the challenge withholds, 250 to 299, are test
    worlds), or ``None`` for a scenario that is no BARN world. Its seed is the world's number,
    so the seed's own family would call every BARN world a test map."""
    name = scenario.extras.get("barn_world") if isinstance(scenario.extras, dict) else None
    if not isinstance(name, str):
        return None
    number = world_number(Path(name))
    if not number.isdigit() or int(number) >= PUBLISHED_WORLDS:
        return "test"
    return next(s for s in ("training", "development", "test") if int(number) in barn_split(s))


def world_number(world: Path) -> str:
    """``N`` of ``world_N.world`` (or ``.world.gz``)."""
    return world.name.removesuffix(".gz").removesuffix(".world").removeprefix("world_")


def worlds_of_split(worlds: list[Path], split: str) -> list[Path]:
    """The files of ``worlds`` whose numbers are in ``split``, in the split's order.

    Raises:
        InputError: when a world of the split is missing from ``worlds``.
    """
    numbered = {world_number(w): w for w in worlds}
    wanted = [str(n) for n in barn_split(split)]
    missing = [n for n in wanted if n not in numbered]
    if missing:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise InputError(
            f"the {split} split needs worlds {shown} ({len(missing)} of {len(wanted)} missing "
            "from the files given)"
        )
    return [numbered[n] for n in wanted]


@dataclasses.dataclass(frozen=True)
class BarnFrame:
    """BARN's frame (m, y up) and the arena's (px, y down)."""

    x0: float = ARENA_X_M[0]
    y1: float = ARENA_Y_M[1]
    metres_per_px: float = METRES_PER_PX

    def to_arena(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x0) / self.metres_per_px, (self.y1 - y) / self.metres_per_px

    def to_barn(self, px: float, py: float) -> tuple[float, float]:
        return self.x0 + px * self.metres_per_px, self.y1 - py * self.metres_per_px

    @staticmethod
    def heading_to_arena(heading: float) -> float:
        return -heading

    def as_source(self) -> dict[str, Any]:
        return {
            "frame": "barn",
            "origin_m": [self.x0, self.y1],
            "metres_per_px": self.metres_per_px,
            "axes": "x right, y down: arena x = (barn x + 4.5) / 0.01, y = (14.1 - barn y) / 0.01",
        }


def read_world(world: Path) -> bytes:
    """A world file's bytes, as they lie on the disk (gzipped or not).

    Raises:
        InputError: naming the file, when it cannot be read.
    """
    try:
        return world.read_bytes()
    except OSError as exc:
        raise InputError(f"{world}: cannot read the world file: {exc.strerror or exc}") from None


def read_cylinders(world: Path, content: bytes | None = None) -> np.ndarray:
    """The centres ``(N, 2)`` (m, BARN's frame) of a world file's cylinder models, each once
    (a world lists every cylinder twice: as a model, and in its saved state). A file named
    ``.world.gz`` is gzipped. ``content`` is the file's bytes, when the caller has read them.

    Raises:
        InputError: naming the file, when it is not SDF, holds no cylinder, or a cylinder's
            pose is not six finite numbers.
    """
    content = read_world(world) if content is None else content
    try:
        if world.name.endswith(".gz"):
            content = gzip.decompress(content)
        root = ET.fromstring(content)
    except (ET.ParseError, gzip.BadGzipFile, EOFError) as exc:
        raise InputError(f"{world}: not an SDF world file (XML: {exc})") from None
    if root.tag != "sdf" or root.find("world") is None:
        raise InputError(f"{world}: not an SDF world file (its root is <{root.tag}>, not <sdf>)")
    centres = []
    for model in root.find("world").findall("model"):  # type: ignore[union-attr]
        name = model.get("name", "")
        if not CYLINDER_NAME.match(name):
            continue
        pose = model.find("pose")
        values = _pose_values(pose.text if pose is not None else None, world, name)
        radius = model.find(".//collision/geometry/cylinder/radius")
        if radius is not None and not math.isclose(float(radius.text or 0), CYLINDER_RADIUS_M):
            raise InputError(
                f"{world}: cylinder {name} has radius {radius.text}, not BARN's "
                f"{CYLINDER_RADIUS_M} m"
            )
        centres.append(values[:2])
    if not centres:
        raise InputError(f"{world}: the world has no cylinder (no model named unit_cylinder_N)")
    return np.asarray(centres, dtype=np.float64)


def _pose_values(text: str | None, world: Path, name: str) -> list[float]:
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        values = []
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise InputError(f"{world}: cylinder {name} has pose {text!r}, not six finite numbers")
    return values


def read_path(path: Path) -> np.ndarray:
    """The reference path's cells ``(K, 2)``, integers.

    Raises:
        InputError: naming the file, when it is not a ``.npy`` of shape ``(K, 2)``, K >= 1, of
            integers.
    """
    try:
        cells = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a NumPy .npy path file: {exc}") from None
    if cells.ndim != 2 or cells.shape[1] != 2 or cells.shape[0] == 0:
        raise InputError(f"{path}: a path is an array of shape (K, 2), got {cells.shape}")
    if cells.dtype.kind not in "iu":
        raise InputError(f"{path}: a path holds integer cells, got dtype {cells.dtype}")
    return cells.astype(np.int64)


def reference_length(cells: np.ndarray) -> float:
    """The reference path's length (m) as ``run.py`` sums it: its cells in BARN's frame, the
    start prepended and the goal appended."""
    points = np.column_stack(
        [cells[:, 0] * LATTICE_M + PATH_X0_M, cells[:, 1] * LATTICE_M + PATH_Y0_M]
    )
    points = np.vstack([START_M, points, GOAL_M])
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def world_obstacles(centres: np.ndarray, frame: BarnFrame) -> tuple[tuple[float, ...], ...]:
    """The cylinders as their lattice cells' squares, merged into maximal rectangles
    ``(x, y, width, height)`` in arena px."""
    cell = LATTICE_M / frame.metres_per_px
    columns = round((ARENA_X_M[1] - ARENA_X_M[0]) / LATTICE_M)
    rows = round((ARENA_Y_M[1] - ARENA_Y_M[0]) / LATTICE_M)
    passable = np.ones((rows, columns), dtype=bool)
    for x, y in centres:
        px, py = frame.to_arena(x, y)
        col, row = math.floor(px / cell), math.floor(py / cell)
        if not (0 <= col < columns and 0 <= row < rows):
            raise InputError(f"a cylinder at ({x:g}, {y:g}) m lies outside BARN's field")
        passable[row, col] = False
    return tuple(
        (c * cell, r * cell, w * cell, h * cell) for c, r, w, h in blocked_rectangles(passable)
    )


def barn_scenario(
    world: Path, robot_radius_px: float, frame: BarnFrame, content: bytes | None = None
) -> Scenario:
    """The scenario of one world file (of bytes ``content``, when the caller has read them),
    with its reference path's length where the path file ``path_N.npy`` lies beside
    ``world_N.world``."""
    centres = read_cylinders(world, content)
    obstacles = world_obstacles(centres, frame)
    number = world_number(world)
    extras: dict[str, Any] = {"barn_world": world.name.removesuffix(".gz")}
    path_file = world.with_name(f"path_{number}.npy")
    if path_file.is_file():
        extras[BARN_REFERENCE_KEY] = reference_length(read_path(path_file))
    start, goal = frame.to_arena(*START_M), frame.to_arena(*GOAL_M)
    for name, (x, y) in (("start", START_M), ("goal", GOAL_M)):
        inside = np.hypot(centres[:, 0] - x, centres[:, 1] - y) < CYLINDER_RADIUS_M
        if inside.any():
            raise InputError(f"{world}: the {name} ({x:g}, {y:g}) m lies inside a cylinder")
    return Scenario(
        id=f"barn-{number}",
        seed=int(number) if number.isdigit() else None,
        start=start,
        goal=goal,
        start_heading=frame.heading_to_arena(START_HEADING),
        obstacles=obstacles,
        arena_width=(ARENA_X_M[1] - ARENA_X_M[0]) / frame.metres_per_px,
        arena_height=(ARENA_Y_M[1] - ARENA_Y_M[0]) / frame.metres_per_px,
        robot_radius=robot_radius_px,
        goal_radius=GOAL_RADIUS_M / frame.metres_per_px,
        extras=extras,
    )


def suite_from_barn(
    worlds: list[Path], robot_radius_m: float = JACKAL_DISC_M, name: str = "barn"
) -> Suite:
    """One scenario per world file, in the order given, with the frame in the suite's source.

    Raises:
        InputError: for a world that is not SDF, has no cylinders or a bad pose, a path file of
            the wrong shape or dtype, or a start or goal inside a cylinder (each naming it).
    """
    if not worlds:
        raise InputError("from-barn needs at least one .world file")
    if not (isinstance(robot_radius_m, int | float) and 0 < robot_radius_m < 1):
        raise InputError(
            f"--robot-radius must be a radius in m above 0 and below 1, got {robot_radius_m!r}"
        )
    frame = BarnFrame()
    scenarios, digest = [], hashlib.sha256()
    for world in worlds:
        content = read_world(world)  # read once: parsed, and hashed for the source
        digest.update(content)
        scenarios.append(barn_scenario(world, robot_radius_m / frame.metres_per_px, frame, content))
    source = {
        "barn_worlds": [w.name for w in worlds],
        "sha256": digest.hexdigest(),
        **frame.as_source(),
        "cylinder": f"radius {CYLINDER_RADIUS_M} m, replaced by its {LATTICE_M} m lattice square",
        "protocol": "run.py: start (-2.25, 3.0) m heading 1.57, goal (-2.25, 13.0) m, success "
        "within 1 m, 100 s",
    }
    return Suite(name, tuple(scenarios), {"difficulty": "barn", "source": source})
