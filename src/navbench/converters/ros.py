"""Suites from ROS map_server maps, and scenarios back out as map_server maps with their tasks.

:func:`suite_from_ros` turns a SLAM map into rectangles (its blocked cells merged, as for
MovingAI maps), cropped to the cells the robot could ever reach, at the map's own metre scale:
a cell of ``resolution`` metres is ``resolution / metres_per_px`` px. Starts and goals come
from a tasks file in the map frame or are drawn; each is proven solvable and carries its exact
optimum. :func:`write_scenario_as_ros` writes any scenario as a map, its YAML and a tasks file
that :func:`suite_from_ros` reads back to the same obstacles (to within a cell) and optimum.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np

from navbench.converters.movingai import blocked_rectangles, checked_clearance, drawn_pairs
from navbench.converters.ros_files import (
    MapFrame,
    Task,
    load_ros_map,
    load_tasks,
    write_ros_map,
    write_tasks,
)
from navbench.errors import InputError
from navbench.geometry import boxes_from_rects, disc_clearance
from navbench.io import safe_file_name
from navbench.planners.optimal import proven_length
from navbench.scenarios import Scenario, Suite
from navbench.validation import check_count, check_positive

#: The environment's default scale: 1 px is 1 cm, so the 12 px robot is a 0.12 m disc.
DEFAULT_METRES_PER_PX = 0.01


def suite_from_ros(
    yaml_path: str | Path,
    tasks_path: str | Path | None = None,
    count: int = 100,
    seed: int = 0,
    unknown_free: bool = False,
    metres_per_px: float = DEFAULT_METRES_PER_PX,
    robot_radius: float = 12.0,
    goal_radius: float = 18.0,
    clearance: float | None = None,
) -> tuple[Suite, int]:
    """A suite on the map at ``yaml_path`` and how many tasks were tried.

    With ``tasks_path`` every task must lie inside the map, clear of obstacles and be
    solvable, or the whole call is refused; without it, up to ``count`` solvable pairs of
    free cells are drawn with ``seed``. A task must also be solvable by a disc ``clearance``
    px wider a side (:func:`navbench.planners.optimal.has_slack`): by default 0 for the given
    tasks (the user's own), :data:`~navbench.converters.movingai.DEFAULT_CLEARANCE` for
    drawn ones.
    """
    yaml_path = Path(yaml_path)
    check_positive("--metres-per-px", metres_per_px)
    check_count("--count", count)
    # The user's own tasks are taken as they are unless a clearance is asked for.
    clearance = checked_clearance(
        0.0 if clearance is None and tasks_path is not None else clearance
    )
    ros_map = load_ros_map(yaml_path)
    passable = ros_map.passable(unknown_free)
    if not passable.any():
        raise InputError(f"{yaml_path}: the map has no free cell (unknown cells are obstacles)")
    rows, cols = np.nonzero(passable)
    row0, row1, col0, col1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    cropped = passable[row0:row1, col0:col1]
    cell = ros_map.resolution / metres_per_px
    frame = MapFrame(
        ros_map.origin,
        passable.shape[0] * ros_map.resolution,
        metres_per_px,
        (float(col0 * cell), float(row0 * cell)),
    )
    obstacles = tuple(
        (c * cell, r * cell, w * cell, h * cell) for c, r, w, h in blocked_rectangles(cropped)
    )
    template = _Map(
        obstacles, cropped.shape[1] * cell, cropped.shape[0] * cell, robot_radius, goal_radius
    )
    if tasks_path is not None:
        scenarios, tried = _given_tasks(template, frame, Path(tasks_path), yaml_path, clearance)
    else:
        scenarios, tried = _drawn_tasks(template, cropped, count, seed, clearance)
        if not scenarios:
            raise InputError(
                f"{yaml_path}: none of the {tried} drawn tasks is solvable for a robot of "
                f"radius {robot_radius} px ({robot_radius * metres_per_px:g} m)"
            )
    digest = hashlib.sha256(yaml_path.read_bytes() + ros_map.image.read_bytes()).hexdigest()
    source = {
        "ros_map": yaml_path.name,
        "sha256": digest,
        "resolution_m": ros_map.resolution,
        "origin": list(ros_map.origin),
        "rows": int(passable.shape[0]),
        "crop": [int(col0), int(row0)],
        "metres_per_px": metres_per_px,
        "cell_px": cell,
        "unknown": "free" if unknown_free else "obstacle",
        **({"clearance_px": clearance} if clearance > 0 else {}),
    }
    extras = {"difficulty": f"ros-{yaml_path.stem}", "source": source}
    named = [dataclasses.replace(s, id=f"{yaml_path.stem}-{s.seed}") for s in scenarios]
    return Suite(f"ros-{yaml_path.stem}", tuple(named), extras), tried


def frame_of(suite: Suite, metres_per_px: float = DEFAULT_METRES_PER_PX) -> MapFrame:
    """The map frame a suite's coordinates came from: its ROS map's, or for any other suite a
    frame with its origin at the arena's lower-left corner."""
    source = _ros_source(suite)
    if source is not None:
        try:
            col0, row0 = source["crop"]
            cell = float(source["cell_px"])
            x, y, yaw = (float(v) for v in source["origin"])
            return MapFrame(
                (x, y, yaw),
                int(source["rows"]) * float(source["resolution_m"]),
                float(source["metres_per_px"]),
                (col0 * cell, row0 * cell),
            )
        except (KeyError, TypeError, ValueError):
            raise InputError(
                f"suite {suite.name}: its source names a ROS map but not its whole frame "
                "(crop, cell_px, origin, rows, resolution_m, metres_per_px)"
            ) from None
    height = max(s.arena_height for s in suite.scenarios)
    return MapFrame((0.0, 0.0, 0.0), height * metres_per_px, metres_per_px)


def _ros_source(suite: Suite) -> dict[str, Any] | None:
    source = suite.extras.get("source") if isinstance(suite.extras, dict) else None
    return source if isinstance(source, dict) and "ros_map" in source else None


@dataclasses.dataclass(frozen=True)
class _Map:
    """What every scenario of the suite shares."""

    obstacles: tuple[tuple[float, float, float, float], ...]
    arena_width: float
    arena_height: float
    robot_radius: float
    goal_radius: float

    @property
    def arena(self) -> tuple[float, float]:
        return self.arena_width, self.arena_height

    @property
    def boxes(self) -> np.ndarray:
        return boxes_from_rects(np.array(self.obstacles, dtype=np.float64).reshape(-1, 4))

    def scenario(
        self, index: int, start: tuple[float, float], goal: tuple[float, float], heading: float
    ) -> Scenario:
        return Scenario(
            id=f"task-{index}",
            seed=index,
            start=start,
            goal=goal,
            start_heading=heading,
            **dataclasses.asdict(self),
        )


def _covered(point: tuple[float, float], obstacles: Any) -> bool:
    x, y = point
    return any(ox < x < ox + w and oy < y < oy + h for ox, oy, w, h in obstacles)


def _with_optimum(scenario: Scenario, index: int, clearance: float) -> Scenario | None:
    length = proven_length(scenario, clearance)
    if length is None:
        return None
    extras = {"optimal_length": length, "task": index}
    return dataclasses.replace(scenario, extras=extras)


def _given_tasks(
    template: _Map, frame: MapFrame, tasks_path: Path, yaml_path: Path, clearance: float
) -> tuple[list[Scenario], int]:
    tasks = load_tasks(tasks_path)
    boxes = template.boxes
    scenarios = []
    for index, task in enumerate(tasks):
        start = frame.to_arena(task.start[0], task.start[1])
        goal = frame.to_arena(*task.goal)
        for name, point, metres in (("start", start, task.start[:2]), ("goal", goal, task.goal)):
            where = f"{tasks_path}: task {index}'s {name} ({metres[0]:g}, {metres[1]:g}) m"
            if not (
                0 <= point[0] <= template.arena_width and 0 <= point[1] <= template.arena_height
            ):
                raise InputError(f"{where} lies outside the map {yaml_path.name}'s free area")
            room = disc_clearance(point, template.robot_radius, boxes, template.arena)
            if name == "start" and room < 0:
                raise InputError(f"{where} is inside an obstacle or too close for the robot")
            if name == "goal" and _covered(point, template.obstacles):
                raise InputError(f"{where} is inside an obstacle")
        scenario = template.scenario(index, start, goal, frame.heading_to_arena(task.start[2]))
        proven = _with_optimum(scenario, index, clearance)
        if proven is None:
            wider = f" for a disc {clearance:g} px wider a side" if clearance > 0 else ""
            raise InputError(
                f"{tasks_path}: task {index} has no collision-free path to its goal{wider}"
            )
        scenarios.append(proven)
    return scenarios, len(tasks)


def _drawn_tasks(
    template: _Map, passable: np.ndarray, count: int, seed: int, clearance: float
) -> tuple[list[Scenario], int]:
    boxes = template.boxes
    cell = template.arena_width / passable.shape[1]
    scenarios, tried = [], 0
    for index, (a, b) in drawn_pairs(passable, seed):
        if len(scenarios) == count:
            break
        start = ((a[0] + 0.5) * cell, (a[1] + 0.5) * cell)
        goal = ((b[0] + 0.5) * cell, (b[1] + 0.5) * cell)
        if math.dist(start, goal) <= template.goal_radius:
            continue
        if (
            min(
                disc_clearance(p, template.robot_radius, boxes, template.arena)
                for p in (start, goal)
            )
            < 0
        ):
            continue
        tried += 1
        heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
        scenario = template.scenario(index, start, goal, heading)
        proven = _with_optimum(scenario, index, clearance)
        if proven is not None:
            scenarios.append(proven)
    return scenarios, tried


def rasterise(scenario: Scenario, cell_px: float) -> np.ndarray:
    """``(rows, cols)`` bool, True where a cell of ``cell_px`` overlaps a rectangle by any area
    or lies past the arena's edge; row 0 is the arena's top."""
    cols = math.ceil(scenario.arena_width / cell_px - 1e-9)
    rows = math.ceil(scenario.arena_height / cell_px - 1e-9)
    blocked = np.zeros((rows, cols), dtype=bool)
    for x, y, w, h in scenario.obstacles:
        c0, c1 = _cell_span(x, x + w, cell_px, cols)
        r0, r1 = _cell_span(y, y + h, cell_px, rows)
        blocked[r0:r1, c0:c1] = True
    edge_col = scenario.arena_width / cell_px
    edge_row = scenario.arena_height / cell_px
    if edge_col < cols - 1e-9:
        blocked[:, -1] = True
    if edge_row < rows - 1e-9:
        blocked[-1, :] = True
    return blocked


def _cell_span(low: float, high: float, cell_px: float, limit: int) -> tuple[int, int]:
    first = max(0, math.floor(low / cell_px + 1e-9))
    last = min(limit, math.ceil(high / cell_px - 1e-9))
    return first, last


def write_scenario_as_ros(
    suite: Suite,
    index: int,
    folder: Path,
    metres_per_px: float = DEFAULT_METRES_PER_PX,
    resolution: float | None = None,
) -> tuple[Path, Path, Path]:
    """Write scenario ``index`` of ``suite`` as ``folder/<id>.pgm``, ``<id>.yaml`` and
    ``<id>.tasks.yaml``, in the map frame its suite came from (a ROS suite's own) or with the
    origin at the arena's lower-left corner."""
    scenario = suite.scenarios[index]
    frame = frame_of(suite, metres_per_px)
    source = _ros_source(suite)
    if resolution is None:
        # A ROS suite's own cells; any other suite's px, so that integer rectangles (the
        # generator's) are written exactly.
        resolution = float(source["resolution_m"]) if source else frame.metres_per_px
    check_positive("--resolution", resolution)
    cell_px = resolution / frame.metres_per_px
    blocked = rasterise(scenario, cell_px)
    # The image's lower-left corner is the arena's bottom-left corner rotated into the map.
    corner = frame.to_map(0.0, blocked.shape[0] * cell_px)
    origin = (corner[0], corner[1], frame.origin[2])
    name = safe_file_name(scenario.id)
    folder.mkdir(parents=True, exist_ok=True)
    image, meta = write_ros_map(folder, name, blocked, resolution, origin)
    start = frame.to_map(*scenario.start)
    task = Task(
        (start[0], start[1], frame.heading_to_map(scenario.start_heading)),
        frame.to_map(*scenario.goal),
    )
    return image, meta, write_tasks(folder / f"{name}.tasks.yaml", [task])
