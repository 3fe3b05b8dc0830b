"""Near sets: on a map of many rectangles, each robot tests only those within its reach.

The compiled step (:mod:`navbench.env.robot.dynamics`) calls :func:`refresh_near` before a robot's
step and :func:`exact_clearance` for its clearance; on maps of at most :data:`CULL_ABOVE`
rectangles the near set is every rectangle, and neither does any work.
"""

from __future__ import annotations

import math

from navbench.compiled import kernel
from navbench.env.layout import ARENA_HEIGHT, ARENA_WIDTH, ROBOT_RADIUS, X, Y
from navbench.env.parameters import P_RANGE, P_STEP_REACH
from navbench.geometry import clearance, point_box_distance

#: Maps with more rectangles than this are culled: the kernel tests only the robot's *near
#: set*, the rectangles within reach of an anchor point, rebuilt when the robot has moved more
#: than :data:`NEAR_SLACK` px from the anchor. Below it every rectangle is tested.
CULL_ABOVE = 32
#: How far (px) a robot may move from its near set's anchor before the set is rebuilt.
NEAR_SLACK = 48.0


@kernel
def _near_reach(i, geom, params):
    """Distance from the anchor within which the near set holds every rectangle: the ray range
    (rays), the step and the radius (the swept disc), and twice the slack (the robot may be a
    slack away from the anchor, and the other slack keeps the clearance's fallback rare)."""
    return params[P_RANGE] + params[P_STEP_REACH] + geom[i, ROBOT_RADIUS] + 2.0 * NEAR_SLACK


@kernel
def refresh_near(i, pose, world, params, force):
    """Rebuild robot ``i``'s near set (in ``world``, a :class:`~navbench.env.layout.World`)
    around its ``pose`` if it has left the anchor's slack (or ``force``). The near set keeps
    the rectangles' order, so every minimum over it is the same number as over all
    rectangles: culling never changes a result, only its cost."""
    if world.n_all[i] <= CULL_ABOVE:
        return
    x = pose[i, X]
    y = pose[i, Y]
    anchor = world.anchor
    dx = x - anchor[i, 0]
    dy = y - anchor[i, 1]
    if not force and dx * dx + dy * dy <= NEAR_SLACK * NEAR_SLACK:
        return
    anchor[i, 0] = x
    anchor[i, 1] = y
    reach = _near_reach(i, world.geom, params)
    count = 0
    for k in range(world.n_all[i]):
        b = world.all_boxes[i, k]
        if point_box_distance(x, y, b[0], b[1], b[2], b[3]) <= reach:
            for c in range(4):  # element by element: a kernel cannot assign a whole row
                world.boxes[i, count, c] = b[c]
            count += 1
    world.n_boxes[i] = count


@kernel
def exact_clearance(i, x, y, world, params):
    """Robot ``i``'s clearance at ``(x, y)``: over its near set when the nearest rectangle there
    is close enough to be the nearest of all, else over every rectangle."""
    radius = world.geom[i, ROBOT_RADIUS]
    width = world.geom[i, ARENA_WIDTH]
    height = world.geom[i, ARENA_HEIGHT]
    room = clearance(x, y, radius, world.boxes[i], world.n_boxes[i], width, height)
    if world.n_all[i] > CULL_ABOVE:
        dx = x - world.anchor[i, 0]
        dy = y - world.anchor[i, 1]
        # Every rectangle within this distance of (x, y) is in the near set.
        sure = _near_reach(i, world.geom, params) - math.sqrt(dx * dx + dy * dy)
        if room + radius > sure:
            room = clearance(x, y, radius, world.all_boxes[i], world.n_all[i], width, height)
    return room
