"""The unicycle's compiled step: velocity commands under acceleration limits, driven on arcs.

``EnvConfig.action = "unicycle"`` replaces the three primitives with a velocity command. An
action ``(a, b)`` in ``[-1, 1]^2`` (clipped there, Gymnasium's convention) asks for

    v = v_min + (a + 1) / 2 (v_max - v_min),    omega = b omega_max,

and a real base's controller grants it within its acceleration limits: each of ``v`` and
``omega`` moves toward the command by at most ``a_max dt`` and ``alpha_max dt`` in a control
period ``dt``. The granted ``(v, omega)`` then holds for the whole period, so the robot's centre
moves on a circular arc, swept exactly against the rectangles and walls
(:func:`navbench.arcs.arc_travel`): it never overlaps an obstacle and never tunnels, at any
speed and period. Moving obstacles move in straight pieces (:mod:`navbench.env.world.movers`), so in
their frame the robot's path is no longer an arc; there the contact is found by conservative
advancement, which steps by the exact distance over a bound on the relative speed and so
never steps past a contact (:func:`_mover_contact`). A zero-``omega`` step is the straight
sweep of :mod:`navbench.env.robot.motion`, to the bit.

Everything is in px and seconds inside; the parameter vector carries the limits converted by
``metres_per_px`` (:mod:`navbench.env.parameters`).
"""

from __future__ import annotations

import math

import numpy as np

from navbench.arcs import arc_end, arc_travel
from navbench.compiled import inlined_kernel, kernel
from navbench.env.layout import (
    ARENA_HEIGHT,
    ARENA_WIDTH,
    GOAL_RADIUS,
    HEADING,
    POTENTIAL_AIM,
    POTENTIAL_DISTANCE,
    ROBOT_RADIUS,
    UNI_GOAL_COS,
    UNI_RAYS,
    Movers,
    Noise,
    RobotState,
    Sensing,
    StepResult,
    World,
    X,
    Y,
)
from navbench.env.parameters import (
    P_A_MAX,
    P_ALPHA_MAX,
    P_DT,
    P_HALF_SIZE,
    P_NOISY,
    P_OMEGA_MAX,
    P_STEP_NOISE,
    P_TURN_NOISE,
    P_V_MAX,
    P_V_MIN,
    T_ALIGNMENT,
    T_DIRECTIONAL,
    T_OSCILLATION,
    T_PROGRESS,
    T_SAFETY,
    T_TERMINAL,
    T_TIME,
    W_OSCILLATION,
    W_TIME_FORWARD,
)
from navbench.env.robot.outcome import end_step
from navbench.env.robot.reward import shared_terms, terminal_term
from navbench.env.sensing.noise import STEP_CHANNEL, TURN_CHANNEL, normal
from navbench.env.sensing.observation import observe
from navbench.env.world import movers as moving
from navbench.env.world import people
from navbench.env.world.culling import refresh_near
from navbench.env.world.people import ADVANCE_STEPS, ADVANCE_TOUCH
from navbench.geometry import disc_travel, point_box_distance

#: How far short of a contact (px) the robot is left, as in :mod:`navbench.env.robot.motion`.
CONTACT_GAP = 1e-6
TWO_PI = 2.0 * math.pi


@kernel
def granted(current, command, limit, dt, low, high):
    """The velocity a base grants for ``command``: within ``[low, high]``, and at most
    ``limit * dt`` from ``current``."""
    wanted = min(max(command, low), high)
    step = limit * dt
    return min(max(wanted, current - step), current + step)


@kernel
def command_velocity(a, b, v, omega, params):
    """The ``(v, omega)`` (px/s, rad/s) granted for the action ``(a, b)`` (clipped to
    ``[-1, 1]``) from the current ``(v, omega)``."""
    a = min(max(a, -1.0), 1.0)
    b = min(max(b, -1.0), 1.0)
    v_min, v_max = params[P_V_MIN], params[P_V_MAX]
    omega_max, dt = params[P_OMEGA_MAX], params[P_DT]
    v_cmd = v_min + 0.5 * (a + 1.0) * (v_max - v_min)
    v_new = granted(v, v_cmd, params[P_A_MAX], dt, v_min, v_max)
    omega_new = granted(omega, b * omega_max, params[P_ALPHA_MAX], dt, -omega_max, omega_max)
    return v_new, omega_new


@kernel
def _mover_contact(ox, oy, mx, my, kappa, length, radius, half, seg, count):
    """First time (0 to 1) at which the disc driving ``length`` px on the arc touches the
    square moving by ``seg``; ``inf`` if it does not. Also the bound on the relative speed
    (px per step) that the step's stop-short is measured in.

    Conservative advancement: at time ``s`` the gap is ``d``, and nothing closes a gap faster
    than the robot's speed plus the square's, so no contact comes before ``s + d / bound``."""
    fastest = 0.0
    for j in range(count):
        fastest = max(fastest, math.sqrt(seg[j, 3] * seg[j, 3] + seg[j, 4] * seg[j, 4]))
    bound = length + fastest
    s = 0.0
    for _ in range(ADVANCE_STEPS):
        px, py, _, _ = arc_end(ox, oy, mx, my, kappa, length * s)
        cx, cy = moving.position_at(seg, count, s)
        gap = point_box_distance(px, py, cx - half, cy - half, cx + half, cy + half)
        gap -= radius
        if gap <= ADVANCE_TOUCH:
            return s, bound
        s += gap / bound
        if s > 1.0:
            return np.inf, bound
    return s, bound


@inlined_kernel
def drive_arc(i, v, omega, state, world, movers, noise, params, counter):
    """Drive robot ``i`` at ``(v, omega)`` for one period and its moving obstacles with it,
    everything stopped at the first contact; returns ``(collided, distance driven)``."""
    pose = state.pose
    x, y, heading = pose[i, X], pose[i, Y], pose[i, HEADING]
    radius = world.geom[i, ROBOT_RADIUS]
    width, height = world.geom[i, ARENA_WIDTH], world.geom[i, ARENA_HEIGHT]
    dt = params[P_DT]
    length = abs(v) * dt
    turn = omega * dt
    if params[P_NOISY] != 0.0:
        key = noise.keys[i]
        length = max(length + params[P_STEP_NOISE] * normal(key, counter, STEP_CHANNEL), 0.0)
        turn += params[P_TURN_NOISE] * normal(key, counter, TURN_CHANNEL)
    sign = -1.0 if v < 0.0 else 1.0
    mx, my = sign * math.cos(heading), sign * math.sin(heading)
    kappa = turn / length if length > 0.0 else 0.0
    stop = 1.0  # the fraction of the period everything moves before the first contact
    contact = np.inf
    if length > 0.0:
        boxes, n_boxes = world.boxes[i], world.n_boxes[i]
        if kappa == 0.0:  # the straight sweep itself, so a straight step is the primitives'
            free = disc_travel(x, y, mx, my, radius, boxes, n_boxes, width, height)
        else:
            free = arc_travel(x, y, mx, my, kappa, length, radius, boxes, n_boxes, width, height)
        if free <= length:
            contact = free / length
            stop = max(free - CONTACT_GAP, 0.0) / length
    half = params[P_HALF_SIZE]
    movers_here = movers.count[i] > 0  # no calls (structures by value) without them
    if movers_here:
        moving.advance(i, movers, world, half, width, height)
    seg, ends = movers.segments, movers.ends
    for j in range(movers.count[i]):
        count = int(ends[j, 0])
        if kappa == 0.0:
            when, rate = moving.contact_time(
                x, y, length * mx, length * my, radius, half, seg[j], count
            )
        else:
            when, rate = _mover_contact(x, y, mx, my, kappa, length, radius, half, seg[j], count)
        if when < contact:
            contact = when
            stop = max(when - CONTACT_GAP / rate, 0.0) if rate > 0.0 else when
    if movers_here:
        moving.place_at(i, movers, half, stop)
    movers.hit_person[i] = False
    if movers.n_people[i] > 0:  # as the primitives' drive: no call for robots without them
        contact, stop = people.first_contact(
            i, x, y, mx, my, kappa, length, radius, movers, world, contact, stop
        )
    moved = length * stop
    ex, ey, _, _ = arc_end(x, y, mx, my, kappa, moved)
    heading += turn * stop
    # Into [-pi, pi): a period turns at most omega_max dt, which may be more than a turn.
    heading = (heading + math.pi) % TWO_PI - math.pi
    pose[i, X], pose[i, Y], pose[i, HEADING] = ex, ey, heading
    return contact <= 1.0, moved


@kernel
def step_unicycle_batch(actions, state, world, movers, sensing, noise, result, params, weights):
    """Advance every robot by its velocity command ``actions[i] = (a, b)``; write
    observations, rewards and terms in place, as :func:`navbench.env.robot.dynamics.step_batch`
    does for the primitives (the same structures, see :mod:`navbench.env.layout`)."""
    state = RobotState(*state)
    world = World(*world)
    movers = Movers(*movers)
    sensing = Sensing(*sensing)
    noise = Noise(*noise)
    result = StepResult(*result)
    obs = sensing.obs
    n_rays = sensing.rays.shape[1]
    for i in range(actions.shape[0]):
        refresh_near(i, state.pose, world, params, False)
        counter = state.steps[i] + 1
        v0, omega0 = state.velocity[i, 0], state.velocity[i, 1]
        v, omega = command_velocity(actions[i, 0], actions[i, 1], v0, omega0, params)
        collided, moved = drive_arc(i, v, omega, state, world, movers, noise, params, counter)
        if collided:
            v, omega = 0.0, 0.0
        state.velocity[i, 0] = v
        state.velocity[i, 1] = omega
        state.steps[i] += 1
        state.travelled[i] = moved
        dist = observe(i, state, world, movers, sensing, noise, params, counter)
        reached = dist <= world.geom[i, GOAL_RADIUS]
        _reward(i, state, world, movers, obs, n_rays, result, params, weights, dist, omega0)
        t_terminal = terminal_term(reached, collided, weights)
        result.terms[i, T_TERMINAL] = t_terminal
        result.reward[i] += t_terminal
        end_step(i, result, state.steps, params, reached, collided)
        state.prev_action[i] = 0


@inlined_kernel
def _reward(i, state, world, movers, obs, n_rays, result, params, weights, dist, omega0):
    """The unicycle's reward terms but the terminal one (see the environment's card): the
    shared progress, alignment and safety (:func:`navbench.env.robot.reward.shared_terms`), a time
    cost per step; no directional term; the oscillation term charges a change of ``omega`` in
    proportion to its full range."""
    cos_error = obs[i, UNI_GOAL_COS] if dist > 0.0 else 1.0
    nearest = 1.0
    for k in range(n_rays):
        nearest = min(nearest, obs[i, UNI_RAYS + k])
    t_progress, t_alignment, t_safety, now, heading_aim, room = shared_terms(
        i, state, world, movers, nearest, cos_error, dist, params, weights
    )
    t_time = -weights[W_TIME_FORWARD]
    change = abs(state.velocity[i, 1] - omega0) / (2.0 * params[P_OMEGA_MAX])
    t_oscillation = -weights[W_OSCILLATION] * change
    terms = result.terms
    terms[i, T_PROGRESS] = t_progress
    terms[i, T_TIME] = t_time
    terms[i, T_ALIGNMENT] = t_alignment
    terms[i, T_SAFETY] = t_safety
    terms[i, T_DIRECTIONAL] = 0.0
    terms[i, T_OSCILLATION] = t_oscillation
    result.reward[i] = t_progress + t_time + t_alignment + t_safety + t_oscillation
    state.potential[i, POTENTIAL_DISTANCE] = now
    state.potential[i, POTENTIAL_AIM] = heading_aim
    state.clearance[i] = room
