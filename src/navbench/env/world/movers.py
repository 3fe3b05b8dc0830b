"""Moving obstacles: squares that glide at constant speed and bounce off walls and rectangles.

A scenario's moving obstacles are a function of the scenario and the configuration alone: where
they start and which way they head are drawn from the scenario's counter-based stream
(:mod:`navbench.env.sensing.noise`), and they never react to the robot, so every method on a
scenario meets the same motions, step for step. They pass through one another.

**Bounces** are exact: over a step, a square's centre travels in a straight line until its
edge meets a wall or a rectangle's interior; there the velocity component across that face
flips (both at a corner) and the rest of the step continues. A step is thus a few segments of
constant velocity (:func:`segments`).

**Collision with the robot** is a swept test in relative motion: over each segment both the
robot and the square move at constant velocity, so in the square's frame the robot's disc
translates along a line, and the time of first contact is the ray test against the square
grown by the radius (:func:`navbench.geometry.disc_box_travel`). No speed tunnels through a
square, and a square driven into a turning robot hits it as surely as the reverse.

**Solvable at t = 0, by construction.** Squares start at least ``2 r + 1`` px (``r`` the
robot's radius) from every wall, rectangle and other square, the goal disc at least ``r``
from every square, and the robot well clear of them. Then the free space around each grown
square holds a ring the robot can drive round, so any path of the static map (which the
generator proved to exist) can be bent around the squares: the map with its squares frozen
where they start is solvable whenever the static map is (the tests check it with the prover).
"""

from __future__ import annotations

import math

import numba

from navbench.compiled import kernel
from navbench.env.sensing.noise import uniform
from navbench.geometry import box_gap2, disc_box_travel, point_box_distance

INF = math.inf
#: Bounces resolved within one step; a square that would bounce more rests for the step's rest.
MAX_BOUNCES = 8
#: Free space (px) beyond ``2 r`` kept around a square at the start (see the module's note).
SPAWN_MARGIN = 1.0
#: Contacts shorter than this (a fraction of a step) are a square leaving the face it bounced
#: off, a rounding error inside it, not a new contact.
CONTACT_SPAN = 1e-9
#: Attempts at placing one square before the scenario is declared too full for it.
SPAWN_ATTEMPTS = 2000
#: A square starts at least this many steps of its own travel (but no more than
#: :data:`SPAWN_CLEAR_CAP` px), plus three radii, from the robot.
SPAWN_STEPS_CLEAR = 10.0
SPAWN_CLEAR_CAP = 100.0


@kernel
def _first_contact(px, py, vx, vy, half, horizon, boxes, n_boxes, width, height):
    """When (within ``horizon``) the square of half-side ``half`` centred at ``(px, py)``,
    moving at ``(vx, vy)``, first meets a wall or enters a rectangle, and across which axes:
    ``(time, flip_x, flip_y)``; ``time`` is ``inf`` when nothing is met."""
    best = INF
    flip_x = False
    flip_y = False
    # Walls: the centre stays in [half, width - half] x [half, height - half].
    if vx > 0.0:
        t = (width - half - px) / vx
        if t < best:
            best, flip_x, flip_y = max(t, 0.0), True, False
    elif vx < 0.0:
        t = (half - px) / vx
        if t < best:
            best, flip_x, flip_y = max(t, 0.0), True, False
    if vy > 0.0:
        t = (height - half - py) / vy
        if t < best:
            best, flip_x, flip_y = max(t, 0.0), False, True
        elif t == best:
            flip_y = True
    elif vy < 0.0:
        t = (half - py) / vy
        if t < best:
            best, flip_x, flip_y = max(t, 0.0), False, True
        elif t == best:
            flip_y = True
    for k in range(n_boxes):
        # The centre against the rectangle grown by the half-side: entry into its interior.
        enter_x, leave_x = _axis_interval(px, vx, boxes[k, 0] - half, boxes[k, 2] + half)
        enter_y, leave_y = _axis_interval(py, vy, boxes[k, 1] - half, boxes[k, 3] + half)
        enter = max(enter_x, enter_y)
        leave = min(leave_x, leave_y)
        # A contact that lasts no time is a square leaving a face it rests on, a hair inside.
        if leave - max(enter, 0.0) > CONTACT_SPAN and enter <= best:
            time = max(enter, 0.0)
            fx = enter_x >= enter_y
            fy = enter_y >= enter_x
            if time < best:
                best, flip_x, flip_y = time, fx, fy
            else:
                flip_x = flip_x or fx
                flip_y = flip_y or fy
    if best > horizon:
        return INF, False, False
    return best, flip_x, flip_y


@numba.njit(cache=True, inline="always")
def _axis_interval(p, v, lo, hi):
    """The open time interval in which ``p + v t`` lies strictly inside ``(lo, hi)``."""
    if v == 0.0:
        if lo < p < hi:
            return -INF, INF
        return INF, -INF
    a = (lo - p) / v
    b = (hi - p) / v
    return min(a, b), max(a, b)


@kernel
def segments(px, py, vx, vy, half, boxes, n_boxes, width, height, seg):
    """The square's motion over one step as segments of constant velocity: row ``s`` of ``seg``
    is ``(start time, x, y, vx, vy)``. Returns the segment count and the velocity at the
    step's end."""
    t = 0.0
    count = 0
    for _ in range(MAX_BOUNCES):
        seg[count, 0] = t
        seg[count, 1] = px
        seg[count, 2] = py
        seg[count, 3] = vx
        seg[count, 4] = vy
        count += 1
        hit, flip_x, flip_y = _first_contact(
            px, py, vx, vy, half, 1.0 - t, boxes, n_boxes, width, height
        )
        if hit == INF:
            return count, vx, vy
        px += vx * hit
        py += vy * hit
        t += hit
        if flip_x:
            vx = -vx
        if flip_y:
            vy = -vy
    # Trapped: rest where the last bounce left it for the rest of the step.
    seg[count, 0] = t
    seg[count, 1] = px
    seg[count, 2] = py
    seg[count, 3] = 0.0
    seg[count, 4] = 0.0
    return count + 1, vx, vy


@kernel
def segment_at(seg, count, time):
    """The index of the segment (of ``count``) under way at ``time`` (0 to 1)."""
    s = count - 1
    while s > 0 and seg[s, 0] > time:
        s -= 1
    return s


@kernel
def position_at(seg, count, time):
    """The centre at ``time`` (0 to 1) of a step described by ``count`` segments."""
    s = segment_at(seg, count, time)
    dt = time - seg[s, 0]
    return seg[s, 1] + seg[s, 3] * dt, seg[s, 2] + seg[s, 4] * dt


@kernel
def contact_time(cx, cy, ux, uy, radius, half, seg, count):
    """First time (0 to 1) at which the robot's disc, centred at ``(cx, cy)`` at time 0 and
    moving by ``(ux, uy)`` over the step, touches the square; ``inf`` if it does not. Also the
    relative speed then (px per step), which sets how far short of contact the step stops."""
    for s in range(count):
        t0 = seg[s, 0]
        t1 = seg[s + 1, 0] if s + 1 < count else 1.0
        # In the square's frame: the disc's centre relative to the square's, and its velocity.
        qx = cx + ux * t0 - seg[s, 1]
        qy = cy + uy * t0 - seg[s, 2]
        rx = ux - seg[s, 3]
        ry = uy - seg[s, 4]
        speed = math.sqrt(rx * rx + ry * ry)
        if speed == 0.0:
            if point_box_distance(qx, qy, -half, -half, half, half) <= radius:
                return t0, 0.0
            continue
        free = disc_box_travel(qx, qy, rx / speed, ry / speed, radius, -half, -half, half, half)
        if free <= speed * (t1 - t0):
            return t0 + free / speed, speed
    return INF, 0.0


@kernel
def advance(i, movers, world, half, width, height):
    """Robot ``i``'s moving obstacles' straight pieces over the step, into the movers' scratch
    (``movers`` a :class:`~navbench.env.layout.Movers`, ``world`` a
    :class:`~navbench.env.layout.World`)."""
    boxes, velocity, seg, ends = movers.boxes, movers.velocity, movers.segments, movers.ends
    for j in range(movers.count[i]):
        b = boxes[i, j]
        count, vx, vy = segments(
            0.5 * (b[0] + b[2]),
            0.5 * (b[1] + b[3]),
            velocity[i, j, 0],
            velocity[i, j, 1],
            half,
            world.all_boxes[i],
            world.n_all[i],
            width,
            height,
            seg[j],
        )
        ends[j, 0] = count
        ends[j, 1] = vx
        ends[j, 2] = vy


@kernel
def place_at(i, movers, half, stop):
    """Robot ``i``'s moving obstacles where they are at time ``stop`` of the step (after
    :func:`advance`), each with its velocity then."""
    boxes, velocity, seg, ends = movers.boxes, movers.velocity, movers.segments, movers.ends
    for j in range(movers.count[i]):
        count = int(ends[j, 0])
        cx, cy = position_at(seg[j], count, stop)
        boxes[i, j, 0] = cx - half
        boxes[i, j, 1] = cy - half
        boxes[i, j, 2] = cx + half
        boxes[i, j, 3] = cy + half
        if stop < 1.0:
            s = segment_at(seg[j], count, stop)
            velocity[i, j, 0] = seg[j, s, 3]
            velocity[i, j, 1] = seg[j, s, 4]
        else:
            velocity[i, j, 0] = ends[j, 1]
            velocity[i, j, 1] = ends[j, 2]


@kernel
def place(
    key,
    count,
    size,
    speed,
    boxes,
    n_boxes,
    width,
    height,
    radius,
    start,
    goal,
    g_radius,
    out_boxes,
    out_velocity,
):
    """Place ``count`` squares of side ``size`` (see the module's note for the rules), heading
    in directions drawn from ``key``; returns how many fit."""
    half = 0.5 * size
    keep = 2.0 * radius + SPAWN_MARGIN
    robot_clear = 3.0 * radius + min(SPAWN_STEPS_CLEAR * speed, SPAWN_CLEAR_CAP)
    lo_x, hi_x = half + keep, width - half - keep
    lo_y, hi_y = half + keep, height - half - keep
    if lo_x > hi_x or lo_y > hi_y:
        return 0
    placed = 0
    attempt = 0
    while placed < count and attempt < SPAWN_ATTEMPTS * count:
        x = lo_x + (hi_x - lo_x) * uniform(key, attempt, 0)
        y = lo_y + (hi_y - lo_y) * uniform(key, attempt, 1)
        angle = 2.0 * math.pi * uniform(key, attempt, 2)
        attempt += 1
        x0, y0, x1, y1 = x - half, y - half, x + half, y + half
        if point_box_distance(start[0], start[1], x0, y0, x1, y1) < robot_clear:
            continue
        if point_box_distance(goal[0], goal[1], x0, y0, x1, y1) < radius + g_radius:
            continue
        ok = True
        for k in range(n_boxes):
            if _box_gap(x0, y0, x1, y1, boxes[k]) < keep:
                ok = False
                break
        for k in range(placed):
            b = out_boxes[k]
            if ok and _box_gap(x0, y0, x1, y1, b) < keep:
                ok = False
        if not ok:
            continue
        out_boxes[placed, 0] = x0
        out_boxes[placed, 1] = y0
        out_boxes[placed, 2] = x1
        out_boxes[placed, 3] = y1
        out_velocity[placed, 0] = speed * math.cos(angle)
        out_velocity[placed, 1] = speed * math.sin(angle)
        placed += 1
    return placed


@numba.njit(cache=True, inline="always")
def _box_gap(x0, y0, x1, y1, box):
    """Euclidean distance between the box ``(x0, y0, x1, y1)`` and ``box``."""
    return math.sqrt(box_gap2(x0, y0, x1, y1, box[0], box[1], box[2], box[3]))
