"""The social force model, compiled: Helbing and Molnar's (1995) pedestrians, with the forces
and settings of the ``pysocialforce`` package (its reference implementation here), as one call
that steps every agent.

Each agent's acceleration is the sum of three forces, each scaled by its factor:

- the **desired force**, relaxing its velocity toward its top speed along the direction of its
  goal within ``relaxation_time`` (braking to rest within ``goal_threshold`` of the goal);
- the **social force** of every other agent (Moussaid et al. 2009, as pysocialforce has it):
  the interaction vector ``lambda * (v_b - v_a) + e_ab`` sets a repulsion along it and a turn
  to its side, each decaying as ``exp(-d / B - (n' B theta)^2)`` with ``B = gamma |i|``;
- the **obstacle force** of every sampled point of the obstacles' edges (ten a metre) within
  ``threshold`` of the agent's surface, ``exp(-d / sigma)`` along the direction away from it.

The velocity then changes by the force over one step, capped at the agent's top speed (1.3
times its first speed), and is zero within 0.5 m of the goal (pysocialforce's rule); the agent
moves by it. pysocialforce computes in NumPy, with its own vector norms: the two agree to
rounding (tests/test_social_force.py bounds it over 200 steps).
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import kernel

#: pysocialforce's settings (its defaults, the group forces off, the obstacles' reach as
#: :func:`navbench.env.world.crowd.social_force_config` sets it).
RELAXATION_TIME = 0.5
GOAL_THRESHOLD = 0.2
DESIRED_FACTOR = 1.0
SOCIAL_FACTOR = 5.1
LAMBDA_IMPORTANCE = 2.0
GAMMA = 0.35
N = 2.0
N_PRIME = 3.0
OBSTACLE_FACTOR = 10.0
OBSTACLE_SIGMA = 0.2
#: The sampled points of an edge a metre (pysocialforce's ``resolution``).
RESOLUTION = 10
#: Within this many metres of its goal an agent stands (pysocialforce's rule).
STAND_WITHIN = 0.5
#: Columns of an agent's state, as pysocialforce's: position, velocity, goal (metres, m/s).
X, Y, VX, VY, GX, GY = range(6)


def obstacle_points(edges: list[tuple[float, float, float, float]]) -> np.ndarray:
    """The obstacles' sampled points, ``(K, 2)`` metres, from edges ``(x1, x2, y1, y2)`` as
    pysocialforce samples them: ``int(length * 10)`` evenly spaced points each, ends included."""
    lines = []
    for x1, x2, y1, y2 in edges:
        samples = int(np.linalg.norm((x1 - x2, y1 - y2)) * RESOLUTION)
        lines.append(np.stack([np.linspace(x1, x2, samples), np.linspace(y1, y2, samples)], 1))
    return np.concatenate(lines) if lines else np.zeros((0, 2))


@kernel
def _unit(x, y):
    """The unit vector of ``(x, y)`` and its length; ``(0, 0)`` for a zero vector."""
    length = math.sqrt(x * x + y * y)
    if length == 0.0:
        return 0.0, 0.0, 0.0
    return x / length, y / length, length


@kernel
def _desired(state, a, max_speed):
    ux, uy, distance = _unit(state[a, GX] - state[a, X], state[a, GY] - state[a, Y])
    if distance > GOAL_THRESHOLD:
        fx = ux * max_speed - state[a, VX]
        fy = uy * max_speed - state[a, VY]
    else:
        fx, fy = -1.0 * state[a, VX], -1.0 * state[a, VY]
    return fx / RELAXATION_TIME * DESIRED_FACTOR, fy / RELAXATION_TIME * DESIRED_FACTOR


@kernel
def _social(state, a, n_agents):
    """The sum of the other agents' social forces on agent ``a``."""
    fx = fy = 0.0
    for b in range(n_agents):
        if b == a:
            continue
        ex, ey, d = _unit(state[a, X] - state[b, X], state[a, Y] - state[b, Y])
        wx = LAMBDA_IMPORTANCE * (-1.0 * (state[a, VX] - state[b, VX])) + ex
        wy = LAMBDA_IMPORTANCE * (-1.0 * (state[a, VY] - state[b, VY])) + ey
        ix, iy, length = _unit(wx, wy)
        theta = math.atan2(iy, ix) - math.atan2(ey, ex)
        b_ = GAMMA * length
        turn = N_PRIME * b_ * theta
        along = math.exp(-1.0 * d / b_ - turn * turn)
        turn = N * b_ * theta
        side = -np.sign(theta) * math.exp(-1.0 * d / b_ - turn * turn)
        fx += along * ix + side * -iy
        fy += along * iy + side * ix
    return fx * SOCIAL_FACTOR, fy * SOCIAL_FACTOR


@kernel
def _obstacle(state, a, points, radius, reach):
    """The obstacles' force on agent ``a``: every sampled point within ``reach`` of its
    surface pushes it away."""
    fx = fy = 0.0
    for k in range(points.shape[0]):
        ux, uy, d = _unit(state[a, X] - points[k, 0], state[a, Y] - points[k, 1])
        gap = d - radius
        if gap < reach:
            weight = math.exp(-gap / OBSTACLE_SIGMA)
            fx += ux * weight
            fy += uy * weight
    return fx * OBSTACLE_FACTOR, fy * OBSTACLE_FACTOR


@kernel
def social_force_step(state, n_agents, max_speed, moves, points, radius, reach, dt, force):
    """Step the agents whose ``moves`` is set by ``dt`` seconds (pysocialforce's
    ``step_once``): every force from the state as it is, then each velocity and position.
    ``state`` is ``(agents, 6)`` (:data:`X` ...), ``max_speed`` each one's cap, ``points`` the
    obstacles' sampled points, ``radius`` the agents', ``reach`` the obstacle force's beyond
    it; ``force`` is room for ``(agents, 2)``."""
    for a in range(n_agents):
        dx, dy = _desired(state, a, max_speed[a])
        sx, sy = _social(state, a, n_agents)
        ox, oy = _obstacle(state, a, points, radius, reach)
        force[a, 0] = dx + sx + ox
        force[a, 1] = dy + sy + oy
    for a in range(n_agents):
        if not moves[a]:
            continue
        vx = state[a, VX] + dt * force[a, 0]
        vy = state[a, VY] + dt * force[a, 1]
        speed = math.sqrt(vx * vx + vy * vy)
        scale = 0.0 if speed == 0.0 else min(1.0, max_speed[a] / speed)
        vx, vy = vx * scale, vy * scale
        _, _, to_goal = _unit(state[a, GX] - state[a, X], state[a, GY] - state[a, Y])
        if to_goal < STAND_WITHIN:
            vx = vy = 0.0
        state[a, X] += vx * dt
        state[a, Y] += vy * dt
        state[a, VX], state[a, VY] = vx, vy
