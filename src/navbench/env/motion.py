"""One step of motion: the robot's primitive and the moving obstacles', to the first contact.

Called by the compiled step (:mod:`navbench.env.dynamics`) for each robot. A forward move is
swept against the rectangles and walls (an exact time of impact, as before there were moving
obstacles) and, in relative motion, against every moving obstacle over each segment of its
step (:mod:`navbench.env.movers`); whatever is touched first stops everything a hair short of
the contact, and the step is a collision.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.env import movers as moving
from navbench.env.noise import STEP_CHANNEL, TURN_CHANNEL, normal
from navbench.env.parameters import (
    P_FORWARD,
    P_HALF_SIZE,
    P_NOISY,
    P_STEP_NOISE,
    P_TURN,
    P_TURN_NOISE,
)
from navbench.geometry import disc_travel

#: A robot that makes contact is left this far short of it, so floating point never puts the
#: disc a hair inside an obstacle.
CONTACT_GAP = 1e-6

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def drive(i, action, pose, geom, params, boxes, n_boxes, keys, counter, world, seg, ends):
    """Move robot ``i`` by ``action`` and the moving obstacles by one step, each stopped at
    the first contact between robot and anything; returns ``(collided, distance driven)``.
    ``world`` is ``(all_boxes, n_all, movers, n_movers, velocity)``."""
    all_boxes, n_all, movers, n_movers, velocity = world
    x = pose[i, 0]
    y = pose[i, 1]
    heading = pose[i, 2]
    radius = geom[i, 2]
    noisy = params[P_NOISY] != 0.0
    moved = 0.0
    intended = 0.0
    dx = 0.0
    dy = 0.0
    stop = 1.0  # the fraction of the step everything moves before the first contact
    contact = np.inf
    if action == 0:
        dx = math.cos(heading)
        dy = math.sin(heading)
        free = disc_travel(x, y, dx, dy, radius, boxes[i], n_boxes[i], geom[i, 0], geom[i, 1])
        intended = params[P_FORWARD]
        if noisy:
            noise = normal(keys[i], counter, STEP_CHANNEL)
            intended = max(intended + params[P_STEP_NOISE] * noise, 0.0)
        moved = intended
        if free <= intended:
            contact = free / intended if intended > 0.0 else 0.0
            moved = max(free - CONTACT_GAP, 0.0)
            stop = moved / intended if intended > 0.0 else 0.0
    else:
        turn = params[P_TURN]
        if noisy:
            turn += params[P_TURN_NOISE] * normal(keys[i], counter, TURN_CHANNEL)
        heading += turn if action == 1 else -turn
        if heading >= math.pi:
            heading -= TWO_PI
        elif heading < -math.pi:
            heading += TWO_PI
    half = params[P_HALF_SIZE]
    for j in range(n_movers[i]):
        b = movers[i, j]
        count, vx, vy = moving.segments(
            0.5 * (b[0] + b[2]),
            0.5 * (b[1] + b[3]),
            velocity[i, j, 0],
            velocity[i, j, 1],
            half,
            all_boxes[i],
            n_all[i],
            geom[i, 0],
            geom[i, 1],
            seg[j],
        )
        ends[j, 0] = count
        ends[j, 1] = vx
        ends[j, 2] = vy
        when, speed = moving.contact_time(
            x, y, intended * dx, intended * dy, radius, half, seg[j], count
        )
        if when < contact:
            contact = when
            # Stop a hair short of the contact, in the relative motion's own units.
            stop = max(when - CONTACT_GAP / speed, 0.0) if speed > 0.0 else when
            moved = intended * stop
    for j in range(n_movers[i]):
        count = int(ends[j, 0])
        cx, cy = moving.position_at(seg[j], count, stop)
        movers[i, j, 0] = cx - half
        movers[i, j, 1] = cy - half
        movers[i, j, 2] = cx + half
        movers[i, j, 3] = cy + half
        if stop < 1.0:
            s = moving.segment_at(seg[j], count, stop)
            velocity[i, j, 0] = seg[j, s, 3]
            velocity[i, j, 1] = seg[j, s, 4]
        else:
            velocity[i, j, 0] = ends[j, 1]
            velocity[i, j, 1] = ends[j, 2]
    pose[i, 0] = x + moved * dx
    pose[i, 1] = y + moved * dy
    pose[i, 2] = heading
    return contact <= 1.0, moved
