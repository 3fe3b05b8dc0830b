"""ORCA, compiled: optimal reciprocal collision avoidance (van den Berg, Guy, Lin and Manocha
2011), the algorithm of the RVO2 library that the ``pyrvo`` package binds, as one call that
chooses every agent's new velocity.

Each agent takes the velocity nearest its preferred one, within its top speed, that keeps it
out of every neighbour's and every nearby obstacle edge's velocity obstacle for the time
horizon: one half-plane (an ORCA line) per neighbour, each taking half the avoidance it needs
(the other agent takes the other half), and one per obstacle edge, taking all of it. The
velocity is the solution of a 2-D linear program over the half-planes and the speed disc
(the paper's programs 1 and 2); when they leave no velocity, program 3 minimises the deepest
violation of the agents' half-planes, keeping the obstacles' as hard constraints.

It is RVO2's algorithm to the bit, so that a crowd moves as ``pyrvo`` moves it
(tests/test_orca.py runs both for 200 steps):

- every quantity is a float32, as RVO2's, and every operation is RVO2's, in its order (a
  vector divided by a scalar is multiplied by the scalar's inverse, as its ``Vector2`` does);
- the neighbours: the ``max_neighbours`` nearest agents within ``neighbour_dist``, nearest
  first; the obstacle edges within ``time_horizon_obst * max_speed + radius`` whose outside
  the agent is on, nearest first, met in RVO2's obstacle tree's order
  (:mod:`navbench.env.world.orca_obstacles`, which also splits edges where RVO2 does);
- every construction of a line and every test of the three programs, with RVO2's tolerance.

One difference: agents at exactly equal distances from an agent are taken in index order,
where RVO2 takes them in its agent k-d tree's order (a tie of two float32 distances).
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import kernel
from navbench.env.world.orca_obstacles import EPSILON

#: Columns of a line: a point on it and its unit direction; the allowed half-plane is on the
#: direction's left.
LINE_PX, LINE_PY, LINE_DX, LINE_DY = 0, 1, 2, 3


_F = np.float32
ZERO, HALF, ONE = _F(0.0), _F(0.5), _F(1.0)
EPS = _F(EPSILON)
INF = _F(np.inf)


@kernel
def _det(ax, ay, bx, by):
    return ax * by - ay * bx


@kernel
def _scaled_down(x, y, s):
    """``(x, y) / s`` as RVO2 divides a vector: times the inverse."""
    inverse = ONE / s
    return x * inverse, y * inverse


@kernel
def _normalized(x, y):
    return _scaled_down(x, y, math.sqrt(x * x + y * y))


@kernel
def _program1(lines, line_no, radius, opt_x, opt_y, direction_opt, result):
    """The best velocity on line ``line_no`` within the speed disc and the earlier lines'
    half-planes, into ``result``; False when there is none (the paper's program 1)."""
    px, py = lines[line_no, LINE_PX], lines[line_no, LINE_PY]
    dx, dy = lines[line_no, LINE_DX], lines[line_no, LINE_DY]
    dot = px * dx + py * dy
    discriminant = dot * dot + radius * radius - (px * px + py * py)
    if discriminant < ZERO:
        return False
    root = math.sqrt(discriminant)
    t_left, t_right = -dot - root, -dot + root
    for i in range(line_no):
        ix, iy = lines[i, LINE_PX], lines[i, LINE_PY]
        jx, jy = lines[i, LINE_DX], lines[i, LINE_DY]
        denominator = _det(dx, dy, jx, jy)
        numerator = _det(jx, jy, px - ix, py - iy)
        if abs(denominator) <= EPS:  # parallel: wholly in or wholly out
            if numerator < ZERO:
                return False
            continue
        t = numerator / denominator
        if denominator >= ZERO:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False
    if direction_opt:
        t = t_right if opt_x * dx + opt_y * dy > ZERO else t_left
    else:
        t = dx * (opt_x - px) + dy * (opt_y - py)
        if t < t_left:
            t = t_left
        elif t > t_right:
            t = t_right
    result[0] = px + t * dx
    result[1] = py + t * dy
    return True


@kernel
def _program2(lines, count, radius, opt_x, opt_y, direction_opt, result):
    """The velocity nearest the optimal one (or furthest along it, ``direction_opt``) in the
    speed disc and the first ``count`` half-planes, into ``result``; the index of the line
    that left none, or ``count`` (the paper's program 2, its lines taken in order)."""
    if direction_opt:
        result[0], result[1] = opt_x * radius, opt_y * radius
    elif opt_x * opt_x + opt_y * opt_y > radius * radius:
        ux, uy = _normalized(opt_x, opt_y)
        result[0], result[1] = ux * radius, uy * radius
    else:
        result[0], result[1] = opt_x, opt_y
    for i in range(count):
        outside = _det(
            lines[i, LINE_DX],
            lines[i, LINE_DY],
            lines[i, LINE_PX] - result[0],
            lines[i, LINE_PY] - result[1],
        )
        if outside > ZERO:
            keep_x, keep_y = result[0], result[1]
            if not _program1(lines, i, radius, opt_x, opt_y, direction_opt, result):
                result[0], result[1] = keep_x, keep_y
                return i
    return count


@kernel
def _program3(lines, count, obstacle_lines, first_failed, radius, result, projected):
    """Where program 2 fails from line ``first_failed`` on: the velocity that minimises the
    largest violation of the agents' half-planes, the obstacles' kept (the paper's program 3).
    ``projected`` is room for ``count`` lines."""
    distance = ZERO
    for i in range(first_failed, count):
        px, py = lines[i, LINE_PX], lines[i, LINE_PY]
        dx, dy = lines[i, LINE_DX], lines[i, LINE_DY]
        if _det(dx, dy, px - result[0], py - result[1]) <= distance:
            continue
        used = obstacle_lines
        for j in range(obstacle_lines):  # the obstacles' lines stay as they are
            for c in range(4):
                projected[j, c] = lines[j, c]
        for j in range(obstacle_lines, i):
            qx, qy = lines[j, LINE_PX], lines[j, LINE_PY]
            ex, ey = lines[j, LINE_DX], lines[j, LINE_DY]
            determinant = _det(dx, dy, ex, ey)
            if abs(determinant) <= EPS:
                if dx * ex + dy * ey > ZERO:
                    continue  # parallel, the same way: line j's half-plane holds line i's
                at_x, at_y = HALF * (px + qx), HALF * (py + qy)
            else:
                along = _det(ex, ey, px - qx, py - qy) / determinant
                at_x, at_y = px + along * dx, py + along * dy
            wx, wy = _normalized(ex - dx, ey - dy)
            projected[used, LINE_PX], projected[used, LINE_PY] = at_x, at_y
            projected[used, LINE_DX], projected[used, LINE_DY] = wx, wy
            used += 1
        keep_x, keep_y = result[0], result[1]
        if _program2(projected, used, radius, -dy, dx, True, result) < used:
            result[0], result[1] = keep_x, keep_y
        distance = _det(dx, dy, px - result[0], py - result[1])


@kernel
def _put_line(lines, k, px, py, dx, dy):
    lines[k, LINE_PX], lines[k, LINE_PY] = px, py
    lines[k, LINE_DX], lines[k, LINE_DY] = dx, dy
    return k + 1


@kernel
def _obstacle_neighbours(x, y, range_sq, point, following, tree, order, dist, stack):
    """The obstacle edges within ``sqrt(range_sq)`` of ``(x, y)`` whose outside it is on,
    nearest first, into ``order``; their count. The tree is walked as RVO2 walks it (the
    agent's side of each node's line first), which orders edges at equal distances: two
    edges meeting at the vertex nearest the agent."""
    found = 0
    if tree.shape[0] == 0:
        return 0
    stack[0], stack[1] = 0, 0  # (node, visit): first, the subtree on the agent's side
    top = 1
    while top > 0:
        top -= 1
        node, visit = stack[2 * top], stack[2 * top + 1]
        v = tree[node, 0]
        ax, ay = point[v, 0], point[v, 1]
        w = following[v]
        ex, ey = point[w, 0] - ax, point[w, 1] - ay
        left = _det(ax - x, ay - y, ex, ey)
        near, far = (
            (tree[node, 1], tree[node, 2]) if left >= ZERO else (tree[node, 2], tree[node, 1])
        )
        if visit == 0:
            stack[2 * top], stack[2 * top + 1] = node, 1
            top += 1
            if near >= 0:
                stack[2 * top], stack[2 * top + 1] = near, 0
                top += 1
            continue
        if not left * left / (ex * ex + ey * ey) < range_sq:
            continue
        if left < ZERO:
            found = _insert_edge(x, y, range_sq, v, point, following, order, dist, found)
        if far >= 0:
            stack[2 * top], stack[2 * top + 1] = far, 0
            top += 1
    return found


@kernel
def _insert_edge(x, y, range_sq, v, point, following, order, dist, found):
    """Put the edge from vertex ``v`` among the ``found`` nearest, if it is within range."""
    ax, ay = point[v, 0], point[v, 1]
    w = following[v]
    bx, by = point[w, 0], point[w, 1]
    ex, ey = bx - ax, by - ay
    r = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)
    if r < ZERO:
        gx, gy = x - ax, y - ay
    elif r > ONE:
        gx, gy = x - bx, y - by
    else:
        gx, gy = x - (ax + r * ex), y - (ay + r * ey)
    d = gx * gx + gy * gy
    if d >= range_sq:
        return found
    k = found  # after those as near: RVO2's insertion keeps the order they were met in
    while k > 0 and d < dist[k - 1]:
        order[k], dist[k] = order[k - 1], dist[k - 1]
        k -= 1
    order[k], dist[k] = v, d
    return found + 1


@kernel
def _agent_neighbours(a, position, n_agents, range_sq, most, order, dist):
    """The ``most`` nearest agents to agent ``a`` within ``sqrt(range_sq)``, nearest first
    (equal distances in index order), into ``order``; their count."""
    found = 0
    x, y = position[a, 0], position[a, 1]
    for b in range(n_agents):
        if b == a:
            continue
        gx, gy = x - position[b, 0], y - position[b, 1]
        d = gx * gx + gy * gy
        if d >= range_sq:
            continue
        if found < most:
            found += 1
        k = found - 1
        while k > 0 and d < dist[k - 1]:
            order[k], dist[k] = order[k - 1], dist[k - 1]
            k -= 1
        order[k], dist[k] = b, d
        if found == most:
            range_sq = dist[found - 1]
    return found


@kernel
def _leg(rx, ry, dist_sq, radius, left):
    """The unit direction of the left (or right) leg of the cone from the origin tangent to
    the disc of ``radius`` at ``(rx, ry)``."""
    leg = math.sqrt(dist_sq - radius * radius)
    if left:
        return _scaled_down(rx * leg - ry * radius, rx * radius + ry * leg, dist_sq)
    return _scaled_down(rx * leg + ry * radius, -rx * radius + ry * leg, dist_sq)


@kernel
def _offset_line(lines, k, cx, cy, reach, dx, dy):
    """Add the line of direction ``(dx, dy)`` through the cut-off point ``(cx, cy)`` moved
    ``reach`` to the direction's left."""
    return _put_line(lines, k, cx + reach * -dy, cy + reach * dx, dx, dy)


@kernel
def _circle_line(lines, k, vx, vy, cx, cy, reach):
    """Add the line tangent to the cut-off circle of centre ``(cx, cy)`` nearest the
    velocity."""
    ux, uy = _normalized(vx - cx, vy - cy)
    return _put_line(lines, k, cx + reach * ux, cy + reach * uy, uy, -ux)


@kernel
def _covered(lines, k, r1x, r1y, r2x, r2y, inv_tau, radius):
    """Whether the lines made so far already keep the agent off both ends of an edge."""
    for j in range(k):
        px, py = lines[j, LINE_PX], lines[j, LINE_PY]
        dx, dy = lines[j, LINE_DX], lines[j, LINE_DY]
        first = _det(inv_tau * r1x - px, inv_tau * r1y - py, dx, dy) - inv_tau * radius
        second = _det(inv_tau * r2x - px, inv_tau * r2y - py, dx, dy) - inv_tau * radius
        if first >= -EPS and second >= -EPS:
            return True
    return False


@kernel
def _obstacle_line(lines, k, x, y, vx, vy, radius, inv_tau, v1, point, following, before,
                   direction, convex):  # fmt: skip
    """Add the ORCA line of the obstacle edge from vertex ``v1`` for the agent at ``(x, y)``
    moving at ``(vx, vy)``, unless the lines made so far hold it; the new count."""
    v2 = following[v1]
    r1x, r1y = point[v1, 0] - x, point[v1, 1] - y
    r2x, r2y = point[v2, 0] - x, point[v2, 1] - y
    if _covered(lines, k, r1x, r1y, r2x, r2y, inv_tau, radius):
        return k
    dist_sq1 = r1x * r1x + r1y * r1y
    dist_sq2 = r2x * r2x + r2y * r2y
    radius_sq = radius * radius
    ox, oy = point[v2, 0] - point[v1, 0], point[v2, 1] - point[v1, 1]
    s = (-r1x * ox + -r1y * oy) / (ox * ox + oy * oy)
    gx, gy = -r1x - s * ox, -r1y - s * oy
    dist_sq_line = gx * gx + gy * gy
    # Already in contact: with the left vertex, the right one, or the edge between.
    if s < ZERO and dist_sq1 <= radius_sq:
        if not convex[v1]:
            return k
        dx, dy = _normalized(-r1y, r1x)
        return _put_line(lines, k, ZERO, ZERO, dx, dy)
    if s > ONE and dist_sq2 <= radius_sq:
        if not (convex[v2] and _det(r2x, r2y, direction[v2, 0], direction[v2, 1]) >= ZERO):
            return k
        dx, dy = _normalized(-r2y, r2x)
        return _put_line(lines, k, ZERO, ZERO, dx, dy)
    if ZERO <= s <= ONE and dist_sq_line <= radius_sq:
        return _put_line(lines, k, ZERO, ZERO, -direction[v1, 0], -direction[v1, 1])
    # The legs of the velocity obstacle; seen obliquely, both from one vertex.
    if s < ZERO and dist_sq_line <= radius_sq:
        if not convex[v1]:
            return k
        v2 = v1
        lx, ly = _leg(r1x, r1y, dist_sq1, radius, True)
        rx, ry = _leg(r1x, r1y, dist_sq1, radius, False)
    elif s > ONE and dist_sq_line <= radius_sq:
        if not convex[v2]:
            return k
        v1 = v2
        lx, ly = _leg(r2x, r2y, dist_sq2, radius, True)
        rx, ry = _leg(r2x, r2y, dist_sq2, radius, False)
    else:
        if convex[v1]:
            lx, ly = _leg(r1x, r1y, dist_sq1, radius, True)
        else:
            lx, ly = -direction[v1, 0], -direction[v1, 1]
        if convex[v2]:
            rx, ry = _leg(r2x, r2y, dist_sq2, radius, False)
        else:
            rx, ry = direction[v1, 0], direction[v1, 1]
    # A leg that points into a neighbouring edge is that edge's ("foreign").
    left_neighbour = before[v1]
    nx, ny = -direction[left_neighbour, 0], -direction[left_neighbour, 1]
    left_foreign = convex[v1] and _det(lx, ly, nx, ny) >= ZERO
    if left_foreign:
        lx, ly = nx, ny
    right_foreign = convex[v2] and _det(rx, ry, direction[v2, 0], direction[v2, 1]) <= ZERO
    if right_foreign:
        rx, ry = direction[v2, 0], direction[v2, 1]
    # The cut-off: the edge over the horizon; the velocity projected on it and on the legs.
    lcx, lcy = inv_tau * (point[v1, 0] - x), inv_tau * (point[v1, 1] - y)
    rcx, rcy = inv_tau * (point[v2, 0] - x), inv_tau * (point[v2, 1] - y)
    cx, cy = rcx - lcx, rcy - lcy
    same = v1 == v2
    t = HALF if same else ((vx - lcx) * cx + (vy - lcy) * cy) / (cx * cx + cy * cy)
    t_left = (vx - lcx) * lx + (vy - lcy) * ly
    t_right = (vx - rcx) * rx + (vy - rcy) * ry
    reach = radius * inv_tau
    if (t < ZERO and t_left < ZERO) or (same and t_left < ZERO and t_right < ZERO):
        return _circle_line(lines, k, vx, vy, lcx, lcy, reach)
    if t > ONE and t_right < ZERO:
        return _circle_line(lines, k, vx, vy, rcx, rcy, reach)
    d_cut = d_left = d_right = INF
    if not (t < ZERO or t > ONE or same):
        gx, gy = vx - (lcx + t * cx), vy - (lcy + t * cy)
        d_cut = gx * gx + gy * gy
    if not t_left < ZERO:
        gx, gy = vx - (lcx + t_left * lx), vy - (lcy + t_left * ly)
        d_left = gx * gx + gy * gy
    if not t_right < ZERO:
        gx, gy = vx - (rcx + t_right * rx), vy - (rcy + t_right * ry)
        d_right = gx * gx + gy * gy
    if d_cut <= d_left and d_cut <= d_right:  # nearest the cut-off line
        return _offset_line(lines, k, lcx, lcy, reach, -direction[v1, 0], -direction[v1, 1])
    if d_left <= d_right:  # nearest the left leg
        return k if left_foreign else _offset_line(lines, k, lcx, lcy, reach, lx, ly)
    return k if right_foreign else _offset_line(lines, k, rcx, rcy, reach, -rx, -ry)


@kernel
def _agent_line(lines, k, a, b, position, velocity, radius, inv_tau, dt):
    """Add the ORCA line that agent ``b`` imposes on agent ``a``: half the change of relative
    velocity that takes ``a`` out of their velocity obstacle; the new count."""
    rx, ry = position[b, 0] - position[a, 0], position[b, 1] - position[a, 1]
    vx, vy = velocity[a, 0] - velocity[b, 0], velocity[a, 1] - velocity[b, 1]
    dist_sq = rx * rx + ry * ry
    combined = radius[a] + radius[b]
    combined_sq = combined * combined
    if dist_sq > combined_sq:
        wx, wy = vx - inv_tau * rx, vy - inv_tau * ry  # from the cut-off centre
        w_sq = wx * wx + wy * wy
        dot = wx * rx + wy * ry
        if dot < ZERO and dot * dot > combined_sq * w_sq:  # project on the cut-off circle
            w_length = math.sqrt(w_sq)
            ux, uy = _scaled_down(wx, wy, w_length)
            dx, dy = uy, -ux
            scale = combined * inv_tau - w_length
            px, py = scale * ux, scale * uy
        else:  # project on a leg
            leg = math.sqrt(dist_sq - combined_sq)
            if _det(rx, ry, wx, wy) > ZERO:
                dx, dy = _scaled_down(rx * leg - ry * combined, rx * combined + ry * leg, dist_sq)
            else:
                dx, dy = _scaled_down(
                    -(rx * leg + ry * combined), -(-rx * combined + ry * leg), dist_sq
                )
            along = vx * dx + vy * dy
            px, py = along * dx - vx, along * dy - vy
    else:  # in contact: out of it within one step
        inv_dt = ONE / dt
        wx, wy = vx - inv_dt * rx, vy - inv_dt * ry
        w_length = math.sqrt(wx * wx + wy * wy)
        ux, uy = _scaled_down(wx, wy, w_length)
        dx, dy = uy, -ux
        scale = combined * inv_dt - w_length
        px, py = scale * ux, scale * uy
    return _put_line(lines, k, velocity[a, 0] + HALF * px, velocity[a, 1] + HALF * py, dx, dy)


@kernel
def orca_velocities(position, velocity, preferred, radius, max_speed, chooses, n_agents,
                    point, following, before, direction, convex, tree, neighbour_dist,
                    max_neighbours, time_horizon, time_horizon_obst, dt, new_velocity, lines,
                    projected, order, dist, stack, result):  # fmt: skip
    """Every choosing agent's new velocity into ``new_velocity`` (m/s), from the agents'
    ``position`` (m), ``velocity`` and ``preferred`` velocity, ``radius`` and ``max_speed``,
    among the obstacle vertices and their tree
    (:class:`~navbench.env.world.orca_obstacles.Obstacles`); every float a float32.

    An agent that does not choose (``chooses`` false: the robot, whose motion is its own)
    keeps its velocity there. The rest is room: ``lines`` and ``projected`` for as many lines
    as vertices and agents, ``order`` and ``dist`` for as many neighbours, ``stack`` for twice
    as many tree nodes, ``result`` for one velocity."""
    inv_tau_obst = ONE / time_horizon_obst
    inv_tau = ONE / time_horizon
    for a in range(n_agents):
        if not chooses[a]:
            new_velocity[a, 0], new_velocity[a, 1] = velocity[a, 0], velocity[a, 1]
            continue
        x, y = position[a, 0], position[a, 1]
        vx, vy = velocity[a, 0], velocity[a, 1]
        reach = time_horizon_obst * max_speed[a] + radius[a]
        found = _obstacle_neighbours(x, y, reach * reach, point, following, tree, order, dist,
                                     stack)  # fmt: skip
        # Typed from the start: from a literal 0, Numba would compile every callee of ``k``
        # twice, once for the literal (its first pass, before the loop's type is known).
        k = np.int64(0)
        for n in range(found):
            k = _obstacle_line(lines, k, x, y, vx, vy, radius[a], inv_tau_obst, order[n], point,
                               following, before, direction, convex)  # fmt: skip
        obstacle_lines = k
        if max_neighbours > 0:
            found = _agent_neighbours(a, position, n_agents, neighbour_dist * neighbour_dist,
                                      max_neighbours, order, dist)  # fmt: skip
            for n in range(found):
                k = _agent_line(lines, k, a, order[n], position, velocity, radius, inv_tau, dt)
        failed = _program2(lines, k, max_speed[a], preferred[a, 0], preferred[a, 1], False,
                           result)  # fmt: skip
        if failed < k:
            _program3(lines, k, obstacle_lines, failed, max_speed[a], result, projected)
        new_velocity[a, 0], new_velocity[a, 1] = result[0], result[1]


@kernel
def advance(position, velocity, new_velocity, chooses, n_agents, dt):
    """RVO2's update: each choosing agent takes its new velocity and moves by it for ``dt``."""
    for a in range(n_agents):
        if chooses[a]:
            velocity[a, 0], velocity[a, 1] = new_velocity[a, 0], new_velocity[a, 1]
            position[a, 0] += velocity[a, 0] * dt
            position[a, 1] += velocity[a, 1] * dt
