"""Pedestrians in the compiled step: discs that move in a straight line over each step.

Where each pedestrian goes is decided outside the kernel, once a step, by a crowd model (ORCA
or the social force model, :mod:`navbench.env.world.crowd`), which writes each one's displacement
over the coming step into :attr:`~navbench.env.layout.Movers.people`. The kernel then treats
the step as the moving obstacles' is treated:

- **No pedestrian enters a rectangle or a wall.** Its displacement is first cut short at its
  first contact with the static map (the swept disc test the robot's own motion uses), so a
  model that would push one into a wall (the social force model's forces are soft) stops it
  at the wall.
- **Contact with the robot is exact in relative motion.** Over the step both discs move at
  constant velocity along straight lines (the primitives) or the robot along its arc (the
  unicycle): the first contact is the root of a quadratic for a straight step, and
  conservative advancement for an arc (nothing closes the gap faster than the two speeds'
  sum). The step stops at the first contact of the robot with anything, so a pedestrian never
  overlaps the robot either: the episode ends in a collision, recorded as a pedestrian's
  (:attr:`~navbench.env.layout.Movers.hit_person`).
- **The rays see them** (ray-circle intersection), and the exact clearance counts them.
- **An observation may hold their states** (``EnvConfig.observed_pedestrians``, as CrowdNav's
  policies are given them): the nearest within the rays' range, in the robot's frame
  (:func:`observe_people`).
"""

from __future__ import annotations

import math

from navbench.arcs import arc_end
from navbench.compiled import kernel
from navbench.env.layout import (
    ARENA_HEIGHT,
    ARENA_WIDTH,
    PED_DX,
    PED_DY,
    PED_RADIUS,
    PED_X,
    PED_Y,
    RAY_COS,
    RAY_REACH,
    RAY_SIN,
    SLOT_SIZE,
)
from navbench.geometry import disc_travel, ray_boxes

INF = math.inf
#: A pedestrian cut short by a wall stops this far before it (px), as the robot does.
CONTACT_GAP = 1e-6
#: Conservative advancement (a pedestrian's or a moving obstacle's contact with the unicycle's
#: arc) stops at this gap (px): a contact.
ADVANCE_TOUCH = 1e-9
#: Conservative advancement's most steps; a contact is declared where it stands after them
#: (short of the true contact, never past it).
ADVANCE_STEPS = 200


@kernel
def clipped(x, y, dx, dy, radius, boxes, n_boxes, width, height):
    """The fraction (0 to 1) of the displacement ``(dx, dy)`` that a disc of ``radius`` at
    ``(x, y)`` makes before its first contact with a rectangle or a wall, stopped
    :data:`CONTACT_GAP` short of it."""
    length = math.sqrt(dx * dx + dy * dy)
    if length == 0.0:
        return 1.0
    free = disc_travel(x, y, dx / length, dy / length, radius, boxes, n_boxes, width, height)
    return max(free - CONTACT_GAP, 0.0) / length if free < length else 1.0


@kernel
def clip_people(i, movers, world):
    """Cut each of robot ``i``'s pedestrians' displacements short at its first contact with
    a rectangle or a wall (every rectangle, not the robot's near set: they walk the whole
    map)."""
    people = movers.people
    width = world.geom[i, ARENA_WIDTH]
    height = world.geom[i, ARENA_HEIGHT]
    boxes, n_boxes = world.all_boxes[i], world.n_all[i]
    for j in range(movers.n_people[i]):
        p = people[i, j]
        scale = clipped(
            p[PED_X], p[PED_Y], p[PED_DX], p[PED_DY], p[PED_RADIUS], boxes, n_boxes, width, height
        )
        if scale < 1.0:
            p[PED_DX] *= scale
            p[PED_DY] *= scale


@kernel
def first_contact(i, x, y, mx, my, kappa, length, radius, movers, world, contact, stop):
    """The step's first contact and stop (fractions of the step) once robot ``i``'s
    pedestrians are counted, the robot driving ``length`` px from ``(x, y)`` along the unit
    direction ``(mx, my)``, straight (``kappa = 0``: the primitives, a straight arc) or on the
    arc of curvature ``kappa`` (the unicycle); ``contact`` and ``stop`` are those of
    everything else. Each pedestrian is cut short at the static map first, and all are placed
    where the step stops; :attr:`~navbench.env.layout.Movers.hit_person` says whether one was
    the first contact."""
    clip_people(i, movers, world)
    movers.hit_person[i] = False
    for j in range(movers.n_people[i]):
        p = movers.people[i, j]
        if kappa == 0.0:
            when, rate = line_contact(x, y, length * mx, length * my, radius, p)
        else:
            when, rate = arc_contact(x, y, mx, my, kappa, length, radius, p)
        if when < contact:
            contact = when
            stop = max(when - CONTACT_GAP / rate, 0.0) if rate > 0.0 else when
            movers.hit_person[i] = True
    place_people(i, movers, stop)
    return contact, stop


@kernel
def line_contact(cx, cy, ux, uy, radius, p):
    """First time (0 to 1) at which the robot's disc at ``(cx, cy)``, moving by ``(ux, uy)``
    over the step, touches the pedestrian ``p`` (a row of ``people``), and the relative speed
    then (px per step); ``inf`` if they do not touch."""
    qx = cx - p[PED_X]
    qy = cy - p[PED_Y]
    wx = ux - p[PED_DX]
    wy = uy - p[PED_DY]
    reach = radius + p[PED_RADIUS]
    c = qx * qx + qy * qy - reach * reach
    a = wx * wx + wy * wy
    speed = math.sqrt(a)
    if c <= 0.0:
        return 0.0, speed
    b = qx * wx + qy * wy
    if a == 0.0 or b >= 0.0:
        return INF, 0.0
    disc = b * b - a * c
    if disc < 0.0:
        return INF, 0.0
    t = (-b - math.sqrt(disc)) / a
    return (t, speed) if t <= 1.0 else (INF, 0.0)


@kernel
def arc_contact(ox, oy, mx, my, kappa, length, radius, p):
    """First time (0 to 1) at which the disc driving ``length`` px on the arc touches the
    pedestrian ``p``; ``inf`` if it does not; and the bound on the relative speed (px per
    step). Conservative advancement, as for a moving obstacle
    (:func:`navbench.env.robot.unicycle._mover_contact`): nothing closes the gap faster than the two
    speeds' sum."""
    bound = length + math.sqrt(p[PED_DX] * p[PED_DX] + p[PED_DY] * p[PED_DY])
    s = 0.0
    for _ in range(ADVANCE_STEPS):
        px, py, _, _ = arc_end(ox, oy, mx, my, kappa, length * s)
        dx = px - (p[PED_X] + s * p[PED_DX])
        dy = py - (p[PED_Y] + s * p[PED_DY])
        gap = math.sqrt(dx * dx + dy * dy) - radius - p[PED_RADIUS]
        if gap <= ADVANCE_TOUCH:
            return s, bound
        s += gap / bound
        if s > 1.0:
            return INF, bound
    return s, bound


@kernel
def place_people(i, movers, stop):
    """Robot ``i``'s pedestrians where they are at time ``stop`` of the step."""
    people = movers.people
    for j in range(movers.n_people[i]):
        people[i, j, PED_X] += stop * people[i, j, PED_DX]
        people[i, j, PED_Y] += stop * people[i, j, PED_DY]


@kernel
def cast_rays_people(x, y, rays, people, count):
    """Shorten each ray's reach to its first pedestrian along it."""
    for j in range(count):
        p = people[j]
        qx = x - p[PED_X]
        qy = y - p[PED_Y]
        c = qx * qx + qy * qy - p[PED_RADIUS] * p[PED_RADIUS]
        for k in range(rays.shape[1]):
            if c <= 0.0:  # the centre inside a pedestrian: never, but a reading of 0 if so
                rays[RAY_REACH, k] = 0.0
                continue
            b = qx * rays[RAY_COS, k] + qy * rays[RAY_SIN, k]
            if b >= 0.0:
                continue
            disc = b * b - c
            if disc < 0.0:
                continue
            t = -b - math.sqrt(disc)
            if t < rays[RAY_REACH, k]:
                rays[RAY_REACH, k] = t


@kernel
def people_clearance(i, x, y, radius, movers):
    """Free distance from the robot's surface at ``(x, y)`` to its nearest pedestrian's."""
    room = INF
    people = movers.people
    for j in range(movers.n_people[i]):
        dx = x - people[i, j, PED_X]
        dy = y - people[i, j, PED_Y]
        room = min(room, math.sqrt(dx * dx + dy * dy) - radius - people[i, j, PED_RADIUS])
    return room


@kernel
def in_sight(x, y, px, py, boxes, n_boxes):
    """Whether no rectangle stands between ``(x, y)`` and the point ``(px, py)``."""
    dx, dy = px - x, py - y
    length = math.sqrt(dx * dx + dy * dy)
    if length == 0.0:
        return True
    return ray_boxes(x, y, dx / length, dy / length, boxes, n_boxes, length) >= length


@kernel
def observe_people(i, x, y, heading, movers, row, first, reach, step_reach, boxes, n_boxes,
                   occluded):  # fmt: skip
    """Write into ``row`` from column ``first`` the states of robot ``i``'s nearest
    pedestrians whose surface is within ``reach`` of its centre at ``(x, y)`` (and, when
    ``occluded``, whose centre it sees past ``boxes``), nearest first, one slot of
    :data:`~navbench.env.layout.PERSON_SLOT_FEATURES` each (as many as ``row`` has room for;
    an empty slot is zeros). Offsets are over ``reach``, displacements over twice
    ``step_reach`` (a pedestrian up to twice the robot's speed keeps its scale), both clipped
    to [-1, 1] and turned into the robot's frame."""
    slots = (row.shape[0] - first) // SLOT_SIZE
    for k in range(first, row.shape[0]):
        row[k] = 0.0
    people = movers.people[i]
    count = movers.n_people[i]
    ch, sh = math.cos(heading), math.sin(heading)
    taken = -1.0  # the distance of the last slot filled: each slot takes the next farther
    last = -1
    for s in range(slots):
        best, best_j = INF, -1
        for j in range(count):
            dx = people[j, PED_X] - x
            dy = people[j, PED_Y] - y
            d = math.sqrt(dx * dx + dy * dy) - people[j, PED_RADIUS]
            later = d > taken or (d == taken and j > last)  # ties in index order
            if d <= reach and later and (d < best or (d == best and j < best_j)):
                if occluded and not in_sight(x, y, people[j, PED_X], people[j, PED_Y], boxes,
                                             n_boxes):  # fmt: skip
                    continue
                best, best_j = d, j
        if best_j < 0:
            return
        taken, last = best, best_j
        dx = people[best_j, PED_X] - x
        dy = people[best_j, PED_Y] - y
        vx, vy = people[best_j, PED_DX], people[best_j, PED_DY]
        scale = 2.0 * step_reach
        at = first + s * SLOT_SIZE
        row[at] = _unit((dx * ch + dy * sh) / reach)
        row[at + 1] = _unit((dy * ch - dx * sh) / reach)
        row[at + 2] = _unit((vx * ch + vy * sh) / scale)
        row[at + 3] = _unit((vy * ch - vx * sh) / scale)
        row[at + 4] = 1.0


@kernel
def _unit(value):
    return min(max(value, -1.0), 1.0)
