"""Planar geometry for a disc robot among axis-aligned rectangles.

Everything here is plain numpy arrays and numba-compiled scalar kernels; nothing knows about
Gymnasium. Rectangles are stored as *boxes* ``(x0, y0, x1, y1)`` with ``x0 < x1`` and ``y0 < y1``
(pixel coordinates, y down); suite files use ``(x, y, width, height)`` and :func:`boxes_from_rects`
converts. The arena is the box ``[0, width] x [0, height]`` and its walls bound both the robot and
the rays.

Two questions are answered exactly, in closed form, rather than by marching:

* how far a ray travels before it enters a box (the slab method), used for range sensing;
* how far a disc of radius ``r`` can translate along a direction before it touches a box, which is
  the ray test against the box grown by ``r`` with rounded corners (two crossed boxes and four
  corner circles). This is what makes a forward move *swept*: no step length can tunnel through
  an obstacle.

The small helpers are plain kernels, which LLVM inlines into their callers where it pays;
Numba's own inlining of them only lengthened every caller's compile (docs/speed.md).
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import kernel

INF = math.inf
#: A forward step a planner takes must leave this much room beyond the step (px), so that the
#: environment's own arithmetic, which differs in the last bits, never finds a contact.
SAFETY = 1e-6


def boxes_from_rects(rects: np.ndarray) -> np.ndarray:
    """Convert ``(x, y, width, height)`` rows to ``(x0, y0, x1, y1)`` rows (float64)."""
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 4)
    return np.column_stack(
        [rects[:, 0], rects[:, 1], rects[:, 0] + rects[:, 2], rects[:, 1] + rects[:, 3]]
    )


@kernel
def _slab(origin, direction, lo, hi, t_near, t_far):
    """Clip the ray's parameter interval ``[t_near, t_far]`` to one axis slab ``[lo, hi]``."""
    if direction == 0.0:
        if origin < lo or origin > hi:
            return INF, -INF
        return t_near, t_far
    ta = (lo - origin) / direction
    tb = (hi - origin) / direction
    if ta > tb:
        ta, tb = tb, ta
    return max(t_near, ta), min(t_far, tb)


@kernel
def _slab_reciprocal(origin, direction, inverse, lo, hi, t_near, t_far):
    """:func:`_slab` with ``inverse = 1 / direction`` computed once per ray rather than once per
    box. A parallel axis is tested on the origin, as in :func:`_slab`: multiplying by a huge
    stand-in for 1/0 would make 0 * huge = 0 of an origin exactly on an edge, and miss a ray
    that runs along the edge, as one from the default start can."""
    if direction == 0.0:
        if origin < lo or origin > hi:
            return INF, -INF
        return t_near, t_far
    ta = (lo - origin) * inverse
    tb = (hi - origin) * inverse
    return max(t_near, min(ta, tb)), min(t_far, max(ta, tb))


@kernel
def ray_box_entry(ox, oy, dx, dy, x0, y0, x1, y1):
    """Distance along the unit direction ``(dx, dy)`` at which the ray from ``(ox, oy)`` enters
    the closed box; 0 if the origin is inside it, ``inf`` if the ray misses."""
    t_near, t_far = _slab(ox, dx, x0, x1, 0.0, INF)
    t_near, t_far = _slab(oy, dy, y0, y1, t_near, t_far)
    if t_near > t_far:
        return INF
    return t_near


@kernel
def ray_circle_entry(ox, oy, dx, dy, cx, cy, r):
    """Distance along the unit direction at which the ray enters the closed disc; 0 if the
    origin is inside, ``inf`` if the ray misses or the disc is behind."""
    px = ox - cx
    py = oy - cy
    c = px * px + py * py - r * r
    if c <= 0.0:
        return 0.0
    b = px * dx + py * dy
    if b >= 0.0:
        return INF
    disc = b * b - c
    if disc < 0.0:
        return INF
    return -b - math.sqrt(disc)


@kernel
def ray_exit_box(ox, oy, dx, dy, x0, y0, x1, y1):
    """Distance along the unit direction at which a ray starting inside the box leaves it."""
    t = INF
    if dx > 0.0:
        t = min(t, (x1 - ox) / dx)
    elif dx < 0.0:
        t = min(t, (x0 - ox) / dx)
    if dy > 0.0:
        t = min(t, (y1 - oy) / dy)
    elif dy < 0.0:
        t = min(t, (y0 - oy) / dy)
    return max(t, 0.0)


@kernel
def ray_distance(ox, oy, dx, dy, boxes, n_boxes, width, height, max_range):
    """Distance from ``(ox, oy)`` along the unit direction to the nearest box or wall, capped at
    ``max_range``. The origin is assumed outside every box (the robot never overlaps one)."""
    t = min(ray_exit_box(ox, oy, dx, dy, 0.0, 0.0, width, height), max_range)
    return ray_boxes(ox, oy, dx, dy, boxes, n_boxes, t)


@kernel
def cast_rays(ox, oy, rays, boxes, n_boxes):
    """Lower each ray's distance to where it enters the nearest of ``boxes``, for a fan of
    rays from ``(ox, oy)``: :func:`ray_boxes` for every ray at once, to the same numbers.

    ``rays`` is ``(5, R)``: the unit directions' x and y, their reciprocals (0 where a
    component is 0), and the distances so far, which are lowered in place. The boxes are the
    outer loop and the rays the inner, with no branch in it, so that the compiler can test
    several rays at once (SIMD): a ray's slab test is :func:`_slab_reciprocal`'s, written as
    selections."""
    dx, dy, inv_x, inv_y, t = rays[0], rays[1], rays[2], rays[3], rays[4]
    for k in range(n_boxes):
        x0, y0, x1, y1 = boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]
        # A ray parallel to an axis meets the slab everywhere or nowhere.
        in_x = not (ox < x0 or ox > x1)
        in_y = not (oy < y0 or oy > y1)
        for r in range(t.shape[0]):
            ta = (x0 - ox) * inv_x[r]
            tb = (x1 - ox) * inv_x[r]
            near = max(0.0, min(ta, tb))
            far = min(INF, max(ta, tb))
            if dx[r] == 0.0:
                near = 0.0 if in_x else INF
                far = INF if in_x else -INF
            ta = (y0 - oy) * inv_y[r]
            tb = (y1 - oy) * inv_y[r]
            near_y = max(near, min(ta, tb))
            far_y = min(far, max(ta, tb))
            if dy[r] == 0.0:
                near_y = near if in_y else INF
                far_y = far if in_y else -INF
            if near_y <= far_y and near_y < t[r]:
                t[r] = near_y


@kernel
def ray_boxes(ox, oy, dx, dy, boxes, n_boxes, t):
    """``t``, or the distance along the unit direction at which the ray enters the nearest of
    ``boxes`` if that is shorter (walls not included)."""
    # The slab test with the reciprocal direction computed once per ray, not once per box.
    inv_x = 1.0 / dx if dx != 0.0 else 0.0  # unused when 0 (see _slab_reciprocal)
    inv_y = 1.0 / dy if dy != 0.0 else 0.0
    for k in range(n_boxes):
        t_near, t_far = _slab_reciprocal(ox, dx, inv_x, boxes[k, 0], boxes[k, 2], 0.0, INF)
        t_near, t_far = _slab_reciprocal(oy, dy, inv_y, boxes[k, 1], boxes[k, 3], t_near, t_far)
        if t_near <= t_far and t_near < t:
            t = t_near
    return t


@kernel
def disc_travel(ox, oy, dx, dy, radius, boxes, n_boxes, width, height):
    """How far a disc centred at ``(ox, oy)`` can translate along the unit direction before it
    touches a box or a wall (``inf`` if never). 0 means it is already in contact."""
    t = ray_exit_box(ox, oy, dx, dy, radius, radius, width - radius, height - radius)
    for k in range(n_boxes):
        t = min(
            t,
            disc_box_travel(
                ox, oy, dx, dy, radius, boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]
            ),
        )
    return t


@kernel
def disc_box_travel(ox, oy, dx, dy, radius, x0, y0, x1, y1):
    """How far the disc can translate along the unit direction before it touches one box
    (``inf`` if never, 0 if in contact): the ray test against the box grown by the radius with
    rounded corners, two crossed boxes and four circles."""
    t = ray_box_entry(ox, oy, dx, dy, x0 - radius, y0, x1 + radius, y1)
    t = min(t, ray_box_entry(ox, oy, dx, dy, x0, y0 - radius, x1, y1 + radius))
    t = min(t, ray_circle_entry(ox, oy, dx, dy, x0, y0, radius))
    t = min(t, ray_circle_entry(ox, oy, dx, dy, x1, y0, radius))
    t = min(t, ray_circle_entry(ox, oy, dx, dy, x0, y1, radius))
    return min(t, ray_circle_entry(ox, oy, dx, dy, x1, y1, radius))


@kernel
def point_box_gap2(px, py, x0, y0, x1, y1):
    """The squared Euclidean distance from a point to a closed box (0 inside): the one
    point-to-box distance, squared for the callers that compare it with a squared radius."""
    gx = max(x0 - px, 0.0, px - x1)
    gy = max(y0 - py, 0.0, py - y1)
    return gx * gx + gy * gy


@kernel
def point_box_distance(px, py, x0, y0, x1, y1):
    """Euclidean distance from a point to a closed box (0 inside)."""
    return math.sqrt(point_box_gap2(px, py, x0, y0, x1, y1))


@kernel
def box_gap2(ax0, ay0, ax1, ay1, bx0, by0, bx1, by1):
    """The squared Euclidean distance between two closed boxes (0 when they touch or
    overlap)."""
    gx = max(bx0 - ax1, 0.0, ax0 - bx1)
    gy = max(by0 - ay1, 0.0, ay0 - by1)
    return gx * gx + gy * gy


@kernel
def clearance(px, py, radius, boxes, n_boxes, width, height):
    """Free distance from the surface of a disc at ``(px, py)`` to the nearest box or wall;
    negative when the disc overlaps one."""
    d = min(px, py, width - px, height - py)
    for k in range(n_boxes):
        d = min(d, point_box_distance(px, py, boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]))
    return d - radius


@kernel
def disc_motion_free(ax, ay, bx, by, radius, boxes, n_boxes, width, height):
    """Whether the disc, free at ``(ax, ay)``, can translate in a straight line to ``(bx, by)``
    without overlapping a box or a wall: free at the end (clearance at least 0), and swept the
    whole way exactly, as the robot's own steps are (no point of the way is skipped)."""
    if clearance(bx, by, radius, boxes, n_boxes, width, height) < 0.0:
        return False
    length = math.hypot(bx - ax, by - ay)
    if length == 0.0:
        return True
    dx, dy = (bx - ax) / length, (by - ay) / length
    return disc_travel(ax, ay, dx, dy, radius, boxes, n_boxes, width, height) >= length


def disc_clearance(
    point: tuple[float, float], radius: float, boxes: np.ndarray, arena: tuple[float, float]
) -> float:
    """Python entry point for :func:`clearance` with a ``(K, 4)`` box array."""
    boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 4)
    return float(
        clearance(
            float(point[0]),
            float(point[1]),
            float(radius),
            boxes,
            boxes.shape[0],
            float(arena[0]),
            float(arena[1]),
        )
    )
