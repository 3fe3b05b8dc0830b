"""Drawing a scenario and the robot with pygame. Imported only when something is rendered."""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from navbench.scenarios import Scenario

try:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame
except ImportError as exc:  # pragma: no cover - pygame is a core dependency
    raise ImportError(
        "rendering needs pygame; install it with `pip install pygame` (or reinstall navbench)"
    ) from exc

BACKGROUND = (246, 246, 242)
OBSTACLE = (64, 70, 84)
MOVER = (196, 112, 64)
WALL = (40, 40, 40)
GOAL = (60, 170, 90)
ROBOT = (40, 110, 200)
HEADING = (250, 250, 250)
TRAIL = (120, 160, 225)
START = (200, 140, 40)


def ray_colour(fraction: float) -> tuple[int, int, int]:
    """Red for a ray that hits something close, through amber, to green for a clear one."""
    f = min(max(fraction, 0.0), 1.0)
    if f < 0.5:
        return (220, int(60 + 300 * f), 50)
    return (int(220 - 340 * (f - 0.5)), 210, 60)


class Renderer:
    """Draws frames of one arena, into a window (``"human"``) or an array (``"rgb_array"``).

    The window is created on the first frame, not before, so that a renderer that is never
    used costs nothing.
    """

    def __init__(self, size: tuple[int, int], mode: str, fps: int = 30) -> None:
        self.size = size
        self.mode = mode
        self.fps = fps
        self._window: pygame.Surface | None = None
        self._clock: pygame.time.Clock | None = None
        self._surface: pygame.Surface | None = None

    def draw(
        self,
        scenario: Scenario,
        pose: tuple[float, float, float] | None,
        rays: np.ndarray | None,
        trail: Sequence[tuple[float, float]] = (),
        ray_range: float = 240.0,
        plan: Sequence[tuple[float, float]] | None = None,
        movers: np.ndarray | None = None,
        people: np.ndarray | None = None,
        person_radius: float = 0.0,
    ) -> np.ndarray | None:
        """Draw one frame; returns an ``(H, W, 3)`` uint8 array in ``rgb_array`` mode.

        Args:
            scenario: The map, start and goal.
            pose: The robot's ``(x, y, heading)``; ``None`` draws the robot at the start.
            rays: Ray distances in px (from the centre), evenly spaced from the heading.
            trail: Centres visited so far, drawn as a line.
            ray_range: Range of a ray, for colouring by proximity.
            plan: A planner's waypoints, drawn dashed.
            movers: Boxes ``(x0, y0, x1, y1)`` of the moving obstacles where they are now.
            people: Centres of the pedestrians, drawn as discs of ``person_radius``.
        """
        if self._surface is None:
            self._surface = pygame.Surface(self.size)
        surface = self._surface
        draw_scene(surface, scenario, pose, rays, trail, ray_range, plan, movers)
        for px, py in people if people is not None else ():
            pygame.draw.circle(surface, MOVER, (float(px), float(py)), person_radius)
        if self.mode == "human":
            self._show(surface)
            return None
        return np.transpose(pygame.surfarray.array3d(surface), (1, 0, 2)).copy()

    @staticmethod
    def size_of(scenario: Scenario) -> tuple[int, int]:
        """Frame size in pixels for ``scenario``'s arena."""
        return (int(math.ceil(scenario.arena_width)), int(math.ceil(scenario.arena_height)))

    def _show(self, surface: pygame.Surface) -> None:
        if self._window is None:
            pygame.display.init()
            pygame.display.set_caption("navbench")
            self._window = pygame.display.set_mode(self.size)
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        self._window.blit(surface, (0, 0))
        pygame.display.flip()
        assert self._clock is not None
        self._clock.tick(self.fps)

    def close(self) -> None:
        if self._window is not None:
            pygame.display.quit()
            self._window = None
        self._surface = None


def draw_scene(
    surface: pygame.Surface,
    scenario: Scenario,
    pose: tuple[float, float, float] | None,
    rays: np.ndarray | None,
    trail: Sequence[tuple[float, float]],
    ray_range: float,
    plan: Sequence[tuple[float, float]] | None = None,
    movers: np.ndarray | None = None,
) -> None:
    """Draw the arena, obstacles (moving ones included), goal, start, plan, trail, rays and
    robot onto ``surface``."""
    surface.fill(BACKGROUND)
    width, height = surface.get_size()
    pygame.draw.rect(surface, WALL, pygame.Rect(0, 0, width, height), width=2)
    for x, y, w, h in scenario.obstacles:
        pygame.draw.rect(surface, OBSTACLE, pygame.Rect(round(x), round(y), round(w), round(h)))
    for x0, y0, x1, y1 in movers if movers is not None else ():
        rect = pygame.Rect(round(x0), round(y0), round(x1 - x0), round(y1 - y0))
        pygame.draw.rect(surface, MOVER, rect)
    gx, gy = scenario.goal
    pygame.draw.circle(surface, GOAL, (gx, gy), scenario.goal_radius)
    pygame.draw.circle(surface, START, scenario.start, 4)
    if plan is not None and len(plan) > 1:
        _dashed(surface, plan)
    if len(trail) > 1:
        pygame.draw.lines(surface, TRAIL, False, [(float(x), float(y)) for x, y in trail], 2)
    x, y, heading = pose if pose is not None else (*scenario.start, scenario.start_heading)
    if rays is not None:
        n = len(rays)
        for k, distance in enumerate(rays):
            angle = heading + k * 2 * math.pi / n
            end = (x + distance * math.cos(angle), y + distance * math.sin(angle))
            pygame.draw.line(surface, ray_colour(distance / ray_range), (x, y), end, 1)
    r = scenario.robot_radius
    pygame.draw.circle(surface, ROBOT, (x, y), r)
    nose = (x + r * math.cos(heading), y + r * math.sin(heading))
    pygame.draw.line(surface, HEADING, (x, y), nose, 3)


def _dashed(
    surface: pygame.Surface, points: Sequence[tuple[float, float]], dash: float = 8.0
) -> None:
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        length = math.hypot(x1 - x0, y1 - y0)
        for start in np.arange(0.0, length, 2 * dash):
            a = start / length
            b = min(start + dash, length) / length
            pygame.draw.line(
                surface,
                (200, 80, 160),
                (x0 + a * (x1 - x0), y0 + a * (y1 - y0)),
                (x0 + b * (x1 - x0), y0 + b * (y1 - y0)),
                2,
            )


def save_png(frame: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """Write an ``(H, W, 3)`` frame as a PNG file, atomically (temporary file, then rename)."""
    from navbench.io import atomic_file

    path = Path(path)
    surface = pygame.surfarray.make_surface(np.ascontiguousarray(np.transpose(frame, (1, 0, 2))))
    with atomic_file(path) as tmp:
        pygame.image.save(surface, os.fspath(tmp))
    return path
