"""What a robot senses and what its reward measures: the compiled observation of one robot.

:func:`observe` writes the observation row (pose, goal and the rays, noisy when the
configuration says so); :func:`potential` and :func:`aim` are what the progress and geodesic
heading terms compare from step to step. The step itself is :mod:`navbench.env.robot.dynamics`.
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import inlined_kernel, kernel
from navbench.env.layout import (
    ARENA_HEIGHT,
    ARENA_WIDTH,
    HEADING,
    OBS_COS,
    OBS_GOAL_DISTANCE,
    OBS_GOAL_X,
    OBS_GOAL_Y,
    OBS_RAYS,
    OBS_SIN,
    OBS_X,
    OBS_Y,
    POTENTIAL_AIM,
    POTENTIAL_DISTANCE,
    RAY_ANGLE_COS,
    RAY_ANGLE_SIN,
    RAY_COS,
    RAY_INV_COS,
    RAY_INV_SIN,
    RAY_REACH,
    RAY_ROWS,
    RAY_SIN,
    ROBOT_RADIUS,
    UNI_GOAL_COS,
    UNI_GOAL_DISTANCE,
    UNI_GOAL_SIN,
    UNI_RAYS,
    UNI_SPEED,
    UNI_TURN_RATE,
    Movers,
    Noise,
    RobotState,
    Sensing,
    World,
    X,
    Y,
)
from navbench.env.parameters import (
    P_CELL,
    P_DROPOUT,
    P_GEODESIC,
    P_HEADING,
    P_NOISY,
    P_OCCLUDED,
    P_OMEGA_MAX,
    P_RANGE,
    P_RAY_NOISE,
    P_ROBOT_FRAME,
    P_SPEED,
    P_STEP_REACH,
)
from navbench.env.sensing.noise import normal, uniform
from navbench.env.world.culling import exact_clearance, refresh_near
from navbench.env.world.geodesic import field_direction, field_distance
from navbench.env.world.people import cast_rays_people, observe_people, people_clearance
from navbench.geometry import cast_rays, point_box_distance, ray_exit_box

TWO_PI = 2.0 * math.pi


@kernel
def pose_features(row, x, y, heading, goal_x, goal_y, width, height):
    """Write the pose and goal entries of one observation ``row`` for a robot at ``(x, y)``
    with ``heading``; returns its distance to the goal. The episode loop calls it too, to hand
    a policy the same noisy pose the planners' trackers are given."""
    gx = goal_x - x
    gy = goal_y - y
    dist = math.sqrt(gx * gx + gy * gy)
    row[OBS_X] = 2.0 * x / width - 1.0
    row[OBS_Y] = 2.0 * y / height - 1.0
    row[OBS_COS] = math.cos(heading)
    row[OBS_SIN] = math.sin(heading)
    row[OBS_GOAL_DISTANCE] = min(dist / math.sqrt(width * width + height * height), 1.0)
    if dist > 0.0:
        row[OBS_GOAL_X] = gx / dist
        row[OBS_GOAL_Y] = gy / dist
    else:
        row[OBS_GOAL_X] = 0.0
        row[OBS_GOAL_Y] = 0.0
    return dist


@kernel
def unicycle_features(row, x, y, heading, v, omega, goal_x, goal_y, width, height, params):
    """Write the goal and velocity entries of one unicycle observation ``row`` (see
    :data:`~navbench.env.layout.UNICYCLE_FEATURES`); returns the distance to the goal. The
    episode loop calls it too, from the noisy pose the trackers are given."""
    gx = goal_x - x
    gy = goal_y - y
    dist = math.sqrt(gx * gx + gy * gy)
    row[UNI_GOAL_DISTANCE] = min(dist / math.sqrt(width * width + height * height), 1.0)
    if dist > 0.0:
        ch, sh = math.cos(heading), math.sin(heading)
        row[UNI_GOAL_COS] = (gx * ch + gy * sh) / dist
        row[UNI_GOAL_SIN] = (gy * ch - gx * sh) / dist
    else:
        row[UNI_GOAL_COS] = 1.0
        row[UNI_GOAL_SIN] = 0.0
    row[UNI_SPEED] = min(max(v / params[P_SPEED], -1.0), 1.0)
    row[UNI_TURN_RATE] = min(max(omega / params[P_OMEGA_MAX], -1.0), 1.0)
    return dist


@inlined_kernel
def observe(i, state, world, movers, sensing, noise, params, counter):
    """Write robot ``i``'s observation row: its pose and goal features (the primitives') or
    its goal and velocity features (the unicycle's), then its rays (:func:`sense`), then the
    pedestrians' states when the row has slots for them
    (:func:`~navbench.env.world.people.observe_people`). Returns its distance to the goal."""
    obs = sensing.obs
    x = state.pose[i, X]
    y = state.pose[i, Y]
    heading = state.pose[i, HEADING]
    width = world.geom[i, ARENA_WIDTH]
    height = world.geom[i, ARENA_HEIGHT]
    gx, gy = world.goal[i, 0], world.goal[i, 1]
    if params[P_ROBOT_FRAME] != 0.0:
        v, omega = state.velocity[i, 0], state.velocity[i, 1]
        dist = unicycle_features(obs[i], x, y, heading, v, omega, gx, gy, width, height, params)
        first = UNI_RAYS
    else:
        dist = pose_features(obs[i], x, y, heading, gx, gy, width, height)
        first = OBS_RAYS
    sense(i, state, world, movers, sensing, noise, params, counter, first)
    slots_from = first + sensing.rays.shape[1]
    if slots_from < obs.shape[1]:
        reach, step_reach = params[P_RANGE], params[P_STEP_REACH]
        occluded = params[P_OCCLUDED] != 0.0
        boxes, n_boxes = world.all_boxes[i], world.n_all[i]
        observe_people(i, x, y, heading, movers, obs[i], slots_from, reach, step_reach, boxes,
                       n_boxes, occluded)  # fmt: skip
    return dist


@inlined_kernel
def sense(i, state, world, movers, sensing, noise, params, counter, first):
    """Write robot ``i``'s rays into its observation row from column ``first``: they see the
    rectangles, the walls and the moving obstacles, noisy when the configuration says so
    (draw ``counter`` of the robot's noise key)."""
    obs = sensing.obs
    rays = sensing.rays
    ray_range = params[P_RANGE]
    x = state.pose[i, X]
    y = state.pose[i, Y]
    heading = state.pose[i, HEADING]
    width = world.geom[i, ARENA_WIDTH]
    height = world.geom[i, ARENA_HEIGHT]
    n_rays = rays.shape[1]
    ch, sh = math.cos(heading), math.sin(heading)
    for k in range(n_rays):
        # The heading's direction turned by the ray's fixed angle (four products where a sine
        # and a cosine per ray cost ten times more).
        c = ch * rays[RAY_ANGLE_COS, k] - sh * rays[RAY_ANGLE_SIN, k]
        s = sh * rays[RAY_ANGLE_COS, k] + ch * rays[RAY_ANGLE_SIN, k]
        rays[RAY_COS, k] = c
        rays[RAY_SIN, k] = s
        rays[RAY_INV_COS, k] = 1.0 / c if c != 0.0 else 0.0  # unused when 0 (see cast_rays)
        rays[RAY_INV_SIN, k] = 1.0 / s if s != 0.0 else 0.0
        rays[RAY_REACH, k] = min(ray_exit_box(x, y, c, s, 0.0, 0.0, width, height), ray_range)
    # The rays' distances to the rectangles, then the moving obstacles: the same numbers as
    # ray_distance and ray_boxes ray by ray, a few rays at a time.
    cast_rays(x, y, rays, world.boxes[i], world.n_boxes[i])
    if movers.count[i] > 0:
        cast_rays(x, y, rays, movers.boxes[i], movers.count[i])
    if movers.n_people[i] > 0:
        cast_rays_people(x, y, rays, movers.people[i], movers.n_people[i])
    key = noise.keys[i]
    for k in range(n_rays):
        d = rays[RAY_REACH, k]
        if params[P_NOISY] != 0.0:
            # Channels: a ray's normal from uniforms 2k and 2k + 1, its dropout from 2R + k.
            if uniform(key, counter, 2 * n_rays + k) < params[P_DROPOUT]:
                d = ray_range
            else:
                d = min(max(d + params[P_RAY_NOISE] * normal(key, counter, k), 0.0), ray_range)
        obs[i, first + k] = min(d / ray_range, 1.0)


def ray_angles(n_rays: int, fov: float = TWO_PI) -> np.ndarray:
    """Each ray's angle to the heading: ``2 pi k / n_rays`` over a full turn (the thesis's),
    else evenly from ``-fov / 2`` to ``+fov / 2`` (the heading itself for one ray)."""
    if fov >= TWO_PI:
        return np.array([k * (TWO_PI / n_rays) for k in range(n_rays)])
    if n_rays == 1:
        return np.zeros(1)
    return np.array([-0.5 * fov + k * (fov / (n_rays - 1)) for k in range(n_rays)])


def ray_table(n_rays: int, fov: float = TWO_PI) -> np.ndarray:
    """The rays array :func:`sense` works in (:attr:`~navbench.env.layout.Sensing.rays`):
    five rows of scratch, then the cosine and sine of each ray's angle to the heading
    (:func:`ray_angles`)."""
    table = np.zeros((len(RAY_ROWS), n_rays))
    for k, angle in enumerate(ray_angles(n_rays, fov)):
        table[RAY_ANGLE_COS, k] = math.cos(angle)
        table[RAY_ANGLE_SIN, k] = math.sin(angle)
    return table


@kernel
def potential(i, dist, pose, fields, params, previous):
    """The distance to the goal that the progress term measures: ``dist`` (straight), or the
    geodesic distance when it is on; ``previous`` where the field has no value (so a robot
    squeezed between grid cells gets no progress, rather than an infinite one)."""
    if params[P_GEODESIC] == 0.0:
        return dist
    value = field_distance(fields[i], params[P_CELL], pose[i, X], pose[i, Y])
    return value if value < np.inf else previous


@kernel
def aim(i, pose, fields, params, previous):
    """Cosine of the angle between robot ``i``'s heading and the way its shortest path to the
    goal leaves (only when the geodesic heading term is on: five field lookups a step are not
    free; ``previous`` where that way is undefined)."""
    if params[P_HEADING] == 0.0:
        return 0.0
    dx, dy = field_direction(fields[i], params[P_CELL], pose[i, X], pose[i, Y])
    if dx == 0.0 and dy == 0.0:
        return previous
    return math.cos(pose[i, HEADING]) * dx + math.sin(pose[i, HEADING]) * dy


@inlined_kernel
def clearance_of(i, x, y, world, movers, params):
    """Free distance from robot ``i``'s surface at ``(x, y)`` to the nearest rectangle, wall,
    moving obstacle or pedestrian."""
    room = exact_clearance(i, x, y, world, params)
    radius = world.geom[i, ROBOT_RADIUS]
    for j in range(movers.count[i]):
        b = movers.boxes[i, j]
        room = min(room, point_box_distance(x, y, b[0], b[1], b[2], b[3]) - radius)
    if movers.n_people[i] > 0:  # no call (a structure by value) for robots without them
        room = min(room, people_clearance(i, x, y, radius, movers))
    return room


@kernel
def observe_row(i, state, world, movers, sensing, noise, params):
    """Compute robot ``i``'s near set, observation, goal potential and clearance (after a
    reset). Each structure comes as a plain tuple of its fields (see
    :mod:`navbench.env.layout`)."""
    state = RobotState(*state)
    world = World(*world)
    movers = Movers(*movers)
    sensing = Sensing(*sensing)
    noise = Noise(*noise)
    refresh_near(i, state.pose, world, params, True)
    dist = observe(i, state, world, movers, sensing, noise, params, 0)
    pose, fields = state.pose, world.fields
    state.potential[i, POTENTIAL_DISTANCE] = potential(i, dist, pose, fields, params, dist)
    state.potential[i, POTENTIAL_AIM] = aim(i, pose, fields, params, 0.0)
    state.clearance[i] = clearance_of(i, state.pose[i, X], state.pose[i, Y], world, movers, params)
