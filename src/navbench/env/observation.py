"""What a robot senses and what its reward measures: the compiled observation of one robot.

:func:`observe` writes the observation row (pose, goal and the rays, noisy when the
configuration says so); :func:`potential` and :func:`aim` are what the progress and geodesic
heading terms compare from step to step. The step itself is :mod:`navbench.env.dynamics`.
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import kernel
from navbench.env.culling import exact_clearance, refresh_near
from navbench.env.geodesic import field_direction, field_distance
from navbench.env.noise import normal, uniform
from navbench.env.parameters import (
    P_CELL,
    P_DROPOUT,
    P_GEODESIC,
    P_HEADING,
    P_NOISY,
    P_RANGE,
    P_RAY_NOISE,
)
from navbench.geometry import cast_rays, point_box_distance, ray_exit_box

TWO_PI = 2.0 * math.pi


@kernel
def observe(
    i, pose, goal, geom, boxes, n_boxes, movers, n_movers, params, obs, keys, counter, rays
):
    """Write robot ``i``'s observation row: its rays see the rectangles, the walls and the
    moving obstacles, noisy when the configuration says so (draws ``counter`` of the robot's
    noise key). ``rays`` is ``(7, R)``: scratch for :func:`navbench.geometry.cast_rays`, then
    the cosine and sine of each ray's angle to the heading (:func:`ray_table`). Returns its
    distance to the goal."""
    ray_range = params[P_RANGE]
    x = pose[i, 0]
    y = pose[i, 1]
    heading = pose[i, 2]
    width = geom[i, 0]
    height = geom[i, 1]
    gx = goal[i, 0] - x
    gy = goal[i, 1] - y
    dist = math.sqrt(gx * gx + gy * gy)
    obs[i, 0] = 2.0 * x / width - 1.0
    obs[i, 1] = 2.0 * y / height - 1.0
    obs[i, 2] = math.cos(heading)
    obs[i, 3] = math.sin(heading)
    obs[i, 4] = min(dist / math.sqrt(width * width + height * height), 1.0)
    if dist > 0.0:
        obs[i, 5] = gx / dist
        obs[i, 6] = gy / dist
    else:
        obs[i, 5] = 0.0
        obs[i, 6] = 0.0
    n_rays = obs.shape[1] - 7
    ch, sh = math.cos(heading), math.sin(heading)
    for k in range(n_rays):
        # The heading's direction turned by the ray's fixed angle, whose cosine and sine are
        # rows 5 and 6 (four products where a sine and a cosine per ray cost ten times more).
        c = ch * rays[5, k] - sh * rays[6, k]
        s = sh * rays[5, k] + ch * rays[6, k]
        rays[0, k] = c
        rays[1, k] = s
        rays[2, k] = 1.0 / c if c != 0.0 else 0.0  # unused when 0 (see cast_rays)
        rays[3, k] = 1.0 / s if s != 0.0 else 0.0
        rays[4, k] = min(ray_exit_box(x, y, c, s, 0.0, 0.0, width, height), ray_range)
    # The rays' distances to the rectangles, then the moving obstacles: the same numbers as
    # ray_distance and ray_boxes ray by ray, a few rays at a time.
    cast_rays(x, y, rays, boxes[i], n_boxes[i])
    if n_movers[i] > 0:
        cast_rays(x, y, rays, movers[i], n_movers[i])
    for k in range(n_rays):
        d = rays[4, k]
        if params[P_NOISY] != 0.0:
            # Channels: a ray's normal from uniforms 2k and 2k + 1, its dropout from 2R + k.
            if uniform(keys[i], counter, 2 * n_rays + k) < params[P_DROPOUT]:
                d = ray_range
            else:
                d = min(max(d + params[P_RAY_NOISE] * normal(keys[i], counter, k), 0.0), ray_range)
        obs[i, 7 + k] = min(d / ray_range, 1.0)
    return dist


def ray_table(n_rays: int) -> np.ndarray:
    """The ``(7, n_rays)`` array :func:`observe` works in: five rows of scratch, then the
    cosine and sine of ray ``k``'s angle ``2 pi k / n_rays`` to the heading."""
    table = np.zeros((7, n_rays))
    for k in range(n_rays):
        table[5, k] = math.cos(k * (TWO_PI / n_rays))
        table[6, k] = math.sin(k * (TWO_PI / n_rays))
    return table


@kernel
def potential(i, dist, pose, fields, params, previous):
    """The distance to the goal that the progress term measures: ``dist`` (straight), or the
    geodesic distance when it is on; ``previous`` where the field has no value (so a robot
    squeezed between grid cells gets no progress, rather than an infinite one)."""
    if params[P_GEODESIC] == 0.0:
        return dist
    value = field_distance(fields[i], params[P_CELL], pose[i, 0], pose[i, 1])
    return value if value < np.inf else previous


@kernel
def aim(i, pose, fields, params, previous):
    """Cosine of the angle between robot ``i``'s heading and the way its shortest path to the
    goal leaves (only when the geodesic heading term is on: five field lookups a step are not
    free; ``previous`` where that way is undefined)."""
    if params[P_HEADING] == 0.0:
        return 0.0
    dx, dy = field_direction(fields[i], params[P_CELL], pose[i, 0], pose[i, 1])
    if dx == 0.0 and dy == 0.0:
        return previous
    return math.cos(pose[i, 2]) * dx + math.sin(pose[i, 2]) * dy


@kernel
def clearance_of(i, x, y, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, movers, n_movers):
    """Free distance from robot ``i``'s surface at ``(x, y)`` to the nearest rectangle, wall or
    moving obstacle."""
    room = exact_clearance(i, x, y, geom, params, all_boxes, n_all, boxes, n_boxes, anchor)
    for j in range(n_movers[i]):
        b = movers[i, j]
        room = min(room, point_box_distance(x, y, b[0], b[1], b[2], b[3]) - geom[i, 2])
    return room


@kernel
def observe_row(i, state, params, obs, fields, potentials, clearances, keys, rays):
    """Compute robot ``i``'s near set, observation, goal potential and clearance (after a
    reset). ``state`` is the tuple of arrays :meth:`RobotBatch.state` gives."""
    pose, goal, geom, all_boxes, n_all, boxes, n_boxes, anchor, movers, n_movers = state
    refresh_near(i, pose, geom, params, all_boxes, n_all, boxes, n_boxes, anchor, True)
    dist = observe(
        i, pose, goal, geom, boxes, n_boxes, movers, n_movers, params, obs, keys, 0, rays
    )
    potentials[i, 0] = potential(i, dist, pose, fields, params, dist)
    potentials[i, 1] = aim(i, pose, fields, params, 0.0)
    clearances[i] = clearance_of(
        i,
        pose[i, 0],
        pose[i, 1],
        geom,
        params,
        all_boxes,
        n_all,
        boxes,
        n_boxes,
        anchor,
        movers,
        n_movers,
    )
