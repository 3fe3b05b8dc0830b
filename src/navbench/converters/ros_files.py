"""ROS map_server occupancy maps (a YAML file beside a PGM or PNG image), read and written.

The YAML names the ``image`` (relative to the YAML), its ``resolution`` in metres per pixel,
the ``origin`` ``[x, y, yaw]`` (the pose in the map frame of the image's lower-left corner),
``negate``, ``occupied_thresh``, ``free_thresh`` and the ``mode``: ``trinary`` (the default),
``scale`` or ``raw``. A pixel's shade ``p / 255`` (the mean of its colour channels) gives the
occupancy ``1 - p / 255`` (``p / 255`` when negated): above ``occupied_thresh`` the cell is
occupied, below ``free_thresh`` free (the map_server documentation's words), in between
unknown. In ``scale`` mode the cells in between hold a graded occupancy and a transparent
pixel is unknown; in ``raw`` mode the pixel is the occupancy in percent (0 to 100; any other
value unknown). navbench's maps are binary, so graded cells count with the unknown ones,
which are obstacles unless ``unknown_free``.

The image's first row is the map's top (the largest y of the map frame). :class:`MapFrame`
carries points and headings between the map frame (metres, y up) and an arena (px, y down).
:func:`write_ros_map` writes map_saver's conventions (free 254, occupied 0,
thresholds 0.65 and 0.25), so that a Nav2 stack can load the same map.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from navbench.errors import InputError
from navbench.io import read_mapping, write_atomic

MODES = ("trinary", "scale", "raw")
#: The largest image read, in pixels (a 100 m x 100 m map at 2 cm, or 5,000 x 5,000 px):
#: beyond it the grid, its rectangles and the solver's graph stop fitting a benchmark run.
MAX_PIXELS = 25_000_000
#: What each YAML file read here must be, as its errors say.
MAP_YAML = "a map_server YAML is a mapping of keys (image, resolution, origin, ...)"
TASKS_YAML = "a tasks file is a mapping with the key 'tasks': a list of {start, goal} entries"
#: What map_saver writes for a free and an occupied cell (navbench writes no unknown ones).
FREE_SHADE, OCCUPIED_SHADE = 254, 0
SAVED_THRESHOLDS = {"occupied_thresh": 0.65, "free_thresh": 0.25}


@dataclass(frozen=True)
class RosMap:
    """A map_server map as three-valued cells."""

    free: np.ndarray
    """``(rows, cols)`` bool, True where the cell is known free; row 0 is the image's top."""
    unknown: np.ndarray
    """``(rows, cols)`` bool, True where the cell is neither known free nor occupied."""
    resolution: float
    """Metres per cell."""
    origin: tuple[float, float, float]
    """``(x, y, yaw)`` of the image's lower-left corner in the map frame."""
    image: Path
    """The image file read."""

    def passable(self, unknown_free: bool = False) -> np.ndarray:
        """True where the robot may go: the free cells, and the unknown ones if asked."""
        return self.free | self.unknown if unknown_free else self.free.copy()


@dataclass(frozen=True)
class MapFrame:
    """Between a map frame (metres, y up, yaw from +x counter-clockwise) and an arena (px,
    y down, heading from +x clockwise on screen). ``origin`` is the pose of an image's
    lower-left corner in the map frame and ``height_m`` the image's height; the arena's
    top-left corner lies ``offset_px`` right of and below the image's top-left corner."""

    origin: tuple[float, float, float]
    height_m: float
    metres_per_px: float
    offset_px: tuple[float, float] = (0.0, 0.0)

    def to_arena(self, x: float, y: float) -> tuple[float, float]:
        """A map-frame point in px."""
        ox, oy, yaw = self.origin
        dx, dy = x - ox, y - oy
        # Into the image's own axes: metres right from its left edge, up from its bottom.
        u = math.cos(yaw) * dx + math.sin(yaw) * dy
        v = -math.sin(yaw) * dx + math.cos(yaw) * dy
        return (
            u / self.metres_per_px - self.offset_px[0],
            (self.height_m - v) / self.metres_per_px - self.offset_px[1],
        )

    def to_map(self, px: float, py: float) -> tuple[float, float]:
        """An arena point in the map frame, metres."""
        ox, oy, yaw = self.origin
        u = (px + self.offset_px[0]) * self.metres_per_px
        v = self.height_m - (py + self.offset_px[1]) * self.metres_per_px
        return (
            ox + math.cos(yaw) * u - math.sin(yaw) * v,
            oy + math.sin(yaw) * u + math.cos(yaw) * v,
        )

    def heading_to_arena(self, yaw: float) -> float:
        return _wrap(self.origin[2] - yaw)

    def heading_to_map(self, heading: float) -> float:
        return _wrap(self.origin[2] - heading)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def load_ros_map(path: str | Path) -> RosMap:
    """Read the map_server map whose YAML is at ``path``.

    Raises:
        InputError: naming the file and the key, for a missing or unreadable YAML or image, a
            resolution of at most 0, thresholds outside [0, 1] or free at least occupied, an
            unknown mode, an image that is not 8-bit grey or RGB(A), or one of over
            :data:`MAX_PIXELS` pixels.
    """
    path = Path(path)
    meta = _read_yaml(path)
    resolution = _number(meta, "resolution", path)
    if not resolution > 0:
        raise InputError(f"{path}: 'resolution' must be above 0 metres per pixel, got {resolution}")
    origin = _origin(meta, path)
    occupied = _number(meta, "occupied_thresh", path, default=0.65)
    free = _number(meta, "free_thresh", path, default=0.196)
    for key, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0 <= value <= 1:
            raise InputError(f"{path}: '{key}' must lie in [0, 1], got {value}")
    if free >= occupied:
        raise InputError(
            f"{path}: 'free_thresh' ({free}) must be below 'occupied_thresh' ({occupied})"
        )
    mode = str(meta.get("mode", "trinary")).strip().lower()
    if mode not in MODES:
        raise InputError(f"{path}: 'mode' must be one of {', '.join(MODES)}, got {mode!r}")
    negate = _flag(meta, "negate", path)
    image = path.parent / str(meta.get("image", "")).strip()
    if "image" not in meta or not str(meta["image"]).strip():
        raise InputError(f"{path}: the key 'image' (the map's PGM or PNG file) is missing")
    pixels, alpha = _read_image(image, path)
    free_cells, unknown = _classify(pixels, alpha, mode, negate, free, occupied)
    if not free_cells.any() and not unknown.any():
        raise InputError(f"{path}: the map {image.name} has no free cell")
    return RosMap(free_cells, unknown, resolution, origin, image)


def _read_yaml(path: Path, expected: str = MAP_YAML) -> dict[str, Any]:
    """The mapping a YAML file holds; ``expected`` says what the file should be, and so what a
    file of another shape is told it lacks."""
    return read_mapping(path, "the YAML file", form="YAML", shape=expected)


def _number(meta: dict[str, Any], key: str, path: Path, default: float | None = None) -> float:
    if key not in meta:
        if default is None:
            raise InputError(f"{path}: the key '{key}' is missing")
        return default
    value = meta[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{path}: '{key}' must be a finite number, got {value!r}")
    return float(value)


def _origin(meta: dict[str, Any], path: Path) -> tuple[float, float, float]:
    value = meta.get("origin", [0.0, 0.0, 0.0])
    if (
        not isinstance(value, list)
        or len(value) not in (2, 3)
        or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    ):
        raise InputError(f"{path}: 'origin' must be [x, y, yaw] in finite numbers, got {value!r}")
    x, y, *rest = (float(v) for v in value)
    return x, y, rest[0] if rest else 0.0


def _flag(meta: dict[str, Any], key: str, path: Path) -> bool:
    value = meta.get(key, 0)
    if value in (0, 1, True, False):
        return bool(value)
    raise InputError(f"{path}: '{key}' must be 0 or 1, got {value!r}")


def _read_image(image: Path, yaml_path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """The image's shades (0 to 255, ``(rows, cols)``) and its alpha channel, if any."""
    from PIL import Image, UnidentifiedImageError

    # navbench's own limit, not Pillow's: Pillow refuses an image of over twice its
    # MAX_IMAGE_PIXELS with a DecompressionBombError before its size can be told, and warns
    # under that. Opening reads the header alone; the size is checked before any pixel is.
    limit, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
    try:
        with Image.open(image) as img:
            if img.width * img.height > MAX_PIXELS:
                raise InputError(
                    f"{yaml_path}: 'image' {image.name} has {img.width} x {img.height} pixels, "
                    f"over the limit of {MAX_PIXELS:,}"
                )
            if img.mode not in ("L", "LA", "RGB", "RGBA", "P"):
                raise InputError(
                    f"{yaml_path}: 'image' {image.name} is in Pillow mode {img.mode}; a map is "
                    "8-bit grey or RGB(A)"
                )
            if img.mode == "P":
                img = img.convert("RGBA")
            data = np.asarray(img)
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(f"{yaml_path}: 'image' {image} does not exist") from None
    except (OSError, UnidentifiedImageError, ValueError) as exc:
        raise InputError(f"{yaml_path}: 'image' {image} cannot be read: {exc}") from None
    finally:
        Image.MAX_IMAGE_PIXELS = limit
    if data.ndim == 2:
        return data.astype(np.float64), None
    colour = data[..., :3] if data.shape[2] >= 3 else data[..., :1]
    alpha = data[..., -1] if data.shape[2] in (2, 4) else None
    return colour.astype(np.float64).mean(axis=2), alpha


def _classify(
    pixels: np.ndarray,
    alpha: np.ndarray | None,
    mode: str,
    negate: bool,
    free_thresh: float,
    occupied_thresh: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The free and unknown cells, as map_server reads them; the rest are occupied."""
    if mode == "raw":
        known = pixels <= 100
        occupancy = pixels / 100.0
    else:
        shade = pixels / 255.0
        occupancy = shade if negate else 1.0 - shade
        known = np.ones(pixels.shape, dtype=bool)
        if mode == "scale" and alpha is not None:
            known = alpha == 255
    free = known & (occupancy < free_thresh)
    occupied = known & (occupancy > occupied_thresh)
    return free, ~free & ~occupied


def write_ros_map(
    folder: Path,
    name: str,
    blocked: np.ndarray,
    resolution: float,
    origin: tuple[float, float, float],
) -> tuple[Path, Path]:
    """Write ``folder/name.pgm`` and ``folder/name.yaml`` (map_saver's trinary conventions);
    ``blocked`` is ``(rows, cols)``, row 0 the top. Each file is written atomically."""
    from PIL import Image

    shades = np.where(blocked, OCCUPIED_SHADE, FREE_SHADE).astype(np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(shades, mode="L").save(buffer, format="PPM")
    image = write_atomic(folder / f"{name}.pgm", buffer.getvalue())
    x, y, yaw = origin
    text = (
        f"image: {name}.pgm\n"
        "mode: trinary\n"
        f"resolution: {resolution!r}\n"
        f"origin: [{x!r}, {y!r}, {yaw!r}]\n"
        "negate: 0\n"
        f"occupied_thresh: {SAVED_THRESHOLDS['occupied_thresh']}\n"
        f"free_thresh: {SAVED_THRESHOLDS['free_thresh']}\n"
    )
    return image, write_atomic(folder / f"{name}.yaml", text)


@dataclass(frozen=True)
class Task:
    """A start pose and a goal in the map frame, metres and radians."""

    start: tuple[float, float, float]
    """``(x, y, yaw)``."""
    goal: tuple[float, float]


def load_tasks(path: str | Path) -> list[Task]:
    """Start and goal poses from a YAML file (``tasks: [{start: [x, y, yaw], goal: [x, y]},
    ...]``, a goal's third number, its yaw, is allowed and ignored) or a CSV file with the
    columns ``start_x, start_y, start_yaw, goal_x, goal_y``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the tasks: {exc}") from None
    entries = _csv_tasks(text, path) if path.suffix.lower() == ".csv" else _yaml_tasks(path)
    if not entries:
        raise InputError(f"{path}: the file holds no task")
    return entries


def _yaml_tasks(path: Path) -> list[Task]:
    meta = _read_yaml(path, TASKS_YAML)
    entries = meta.get("tasks")
    if not isinstance(entries, list):
        raise InputError(f"{path}: the key 'tasks' must be a list of {{start, goal}} entries")
    tasks = []
    for number, entry in enumerate(entries):
        where = f"{path}: tasks[{number}]"
        if not isinstance(entry, dict) or set(entry) - {"start", "goal"}:
            raise InputError(f"{where} must be a mapping with the keys start and goal")
        start = _pose(entry.get("start"), f"{where}.start", (3,))
        goal = _pose(entry.get("goal"), f"{where}.goal", (2, 3))
        tasks.append(Task((start[0], start[1], start[2]), (goal[0], goal[1])))
    return tasks


def _csv_tasks(text: str, path: Path) -> list[Task]:
    import csv

    columns = ("start_x", "start_y", "start_yaw", "goal_x", "goal_y")
    rows = list(csv.DictReader(io.StringIO(text)))
    if rows and not set(columns) <= set(rows[0]):
        raise InputError(f"{path}: the CSV needs the columns {', '.join(columns)}")
    tasks = []
    for number, row in enumerate(rows, start=2):
        values = _pose([_float(row[c]) for c in columns], f"{path}: line {number}", (5,))
        tasks.append(Task(tuple(values[:3]), tuple(values[3:])))  # type: ignore[arg-type]
    return tasks


def _float(text: Any) -> Any:
    try:
        return float(text)
    except (TypeError, ValueError):
        return text


def _pose(value: Any, where: str, lengths: tuple[int, ...]) -> list[float]:
    if (
        not isinstance(value, list)
        or len(value) not in lengths
        or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    ):
        raise InputError(f"{where} must be {_shape(lengths)} finite numbers, got {value!r}")
    return [float(v) for v in value]


def _shape(lengths: tuple[int, ...]) -> str:
    return " or ".join(str(n) for n in lengths)


def write_tasks(path: Path, tasks: list[Task]) -> Path:
    """Write ``tasks`` in the YAML form :func:`load_tasks` reads, atomically."""
    lines = ["# start: [x, y, yaw] in the map frame (m, rad); goal: [x, y] (a disc around it)"]
    lines.append("tasks:")
    for task in tasks:
        sx, sy, syaw = task.start
        gx, gy = task.goal
        lines.append(f"  - start: [{sx!r}, {sy!r}, {syaw!r}]")
        lines.append(f"    goal: [{gx!r}, {gy!r}]")
    return write_atomic(path, "\n".join(lines) + "\n")
