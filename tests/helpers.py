"""Helpers shared by the tests: hand-made scenarios and a brute-force ray march."""

import numpy as np

from navbench.scenarios import Scenario


def box_scenario(
    obstacles=(), start=(100.0, 288.0), goal=(700.0, 288.0), heading=0.0, **kwargs
) -> Scenario:
    """A hand-made scenario in the default arena."""
    return Scenario(
        id="hand",
        start=start,
        goal=goal,
        start_heading=heading,
        obstacles=tuple(tuple(map(float, o)) for o in obstacles),
        **kwargs,
    )


def ray_march(x, y, angle, boxes, width, height, max_range, step=0.05):
    """Distance to the first point of the ray inside a box or outside the arena, by marching."""
    t = np.arange(0.0, max_range + step, step)
    px = x + t * np.cos(angle)
    py = y + t * np.sin(angle)
    hit = (px < 0) | (px > width) | (py < 0) | (py > height)
    for x0, y0, x1, y1 in boxes:
        hit |= (px >= x0) & (px <= x1) & (py >= y0) & (py <= y1)
    index = np.flatnonzero(hit)
    return float(t[index[0]]) if index.size else float(max_range)


def ray_grazes(x, y, angle, boxes, max_range, tolerance=1e-6):
    """Whether the ray only touches a box: passes a corner, or runs along an edge, within
    ``tolerance`` px. There hit or miss is decided by rounding, and a march cannot tell."""
    dx, dy = np.cos(angle), np.sin(angle)
    for x0, y0, x1, y1 in boxes:
        for cx, cy in ((x0, y0), (x0, y1), (x1, y0), (x1, y1)):
            along = (cx - x) * dx + (cy - y) * dy
            across = abs((cx - x) * dy - (cy - y) * dx)
            if 0 <= along <= max_range and across < tolerance:
                return True
    return False
