"""One step of motion: the robot's primitive and the moving obstacles', to the first contact.

Called by the compiled step (:mod:`navbench.env.robot.dynamics`) for each robot. A forward move is
swept against the rectangles and walls (an exact time of impact) and, in relative motion,
against every moving obstacle over each segment of its step (:mod:`navbench.env.world.movers`);
whatever is touched first stops everything a hair short of the contact, and the step is a
collision.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.env.layout import ARENA_HEIGHT, ARENA_WIDTH, HEADING, ROBOT_RADIUS, X, Y
from navbench.env.parameters import (
    P_FORWARD,
    P_HALF_SIZE,
    P_NOISY,
    P_STEP_NOISE,
    P_TURN,
    P_TURN_NOISE,
)
from navbench.env.sensing.noise import STEP_CHANNEL, TURN_CHANNEL, normal
from navbench.env.world import movers as moving
from navbench.env.world import people
from navbench.geometry import disc_travel

#: A robot that makes contact is left this far short of it, so floating point never puts the
#: disc a hair inside an obstacle.
CONTACT_GAP = 1e-6

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def drive(i, action, state, world, movers, noise, params, counter):
    """Move robot ``i`` by ``action`` and its moving obstacles by one step, each stopped at
    the first contact between robot and anything; returns ``(collided, distance driven)``.
    The robot's near set is the rectangles it is swept against; the obstacles bounce off all
    of them."""
    pose = state.pose
    x = pose[i, X]
    y = pose[i, Y]
    heading = pose[i, HEADING]
    radius = world.geom[i, ROBOT_RADIUS]
    width = world.geom[i, ARENA_WIDTH]
    height = world.geom[i, ARENA_HEIGHT]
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
        free = disc_travel(x, y, dx, dy, radius, world.boxes[i], world.n_boxes[i], width, height)
        intended = params[P_FORWARD]
        if noisy:
            noise_step = normal(noise.keys[i], counter, STEP_CHANNEL)
            intended = max(intended + params[P_STEP_NOISE] * noise_step, 0.0)
        moved = intended
        if free <= intended:
            contact = free / intended if intended > 0.0 else 0.0
            moved = max(free - CONTACT_GAP, 0.0)
            stop = moved / intended if intended > 0.0 else 0.0
    else:
        turn = params[P_TURN]
        if noisy:
            turn += params[P_TURN_NOISE] * normal(noise.keys[i], counter, TURN_CHANNEL)
        heading += turn if action == 1 else -turn
        if heading >= math.pi:
            heading -= TWO_PI
        elif heading < -math.pi:
            heading += TWO_PI
    half = params[P_HALF_SIZE]
    movers_here = movers.count[i] > 0  # no calls (structures by value) without them
    if movers_here:
        moving.advance(i, movers, world, half, width, height)
    seg = movers.segments
    for j in range(movers.count[i]):
        count = int(movers.ends[j, 0])
        when, speed = moving.contact_time(
            x, y, intended * dx, intended * dy, radius, half, seg[j], count
        )
        if when < contact:
            contact = when
            # Stop a hair short of the contact, in the relative motion's own units.
            stop = max(when - CONTACT_GAP / speed, 0.0) if speed > 0.0 else when
            moved = intended * stop
    if movers_here:
        moving.place_at(i, movers, half, stop)
    movers.hit_person[i] = False
    # Only with pedestrians: without them the call would do nothing but take two structures
    # by value.
    if movers.n_people[i] > 0:
        contact, stop = people.first_contact(
            i, x, y, dx, dy, 0.0, intended, radius, movers, world, contact, stop
        )
    if movers.hit_person[i]:
        moved = intended * stop
    pose[i, X] = x + moved * dx
    pose[i, Y] = y + moved * dy
    pose[i, HEADING] = heading
    return contact <= 1.0, moved
