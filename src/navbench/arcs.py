"""The exact swept test of a disc driving a circular arc among rectangles and walls.

A unicycle's velocity ``(v, omega)`` is constant over a control period, so the robot's centre
moves on a circular arc of curvature ``kappa = omega / |v|``. This module answers, in closed
form, how far along such an arc the disc of radius ``r`` can drive before it touches a box or
a wall: :func:`arc_travel`, the arc's counterpart of :func:`navbench.geometry.disc_travel`.

The arc is written in its *rational* form. With ``m`` the unit direction of motion at the start,
``l`` that direction turned by +90 degrees and ``e = (2 / kappa) tan(kappa s / 2)`` for the arc
length ``s``::

    p(e) = p0 + (e m + (kappa e^2 / 2) l) / (1 + kappa^2 e^2 / 4)

which is the straight ray ``p0 + e m`` when ``kappa = 0``, and is well conditioned however
small the curvature (no centre of rotation at a huge distance is ever formed). Substituted
into a line's equation ``n . p = c``, or a circle's ``|p - q|^2 = r^2``, and multiplied by the
positive ``1 + kappa^2 e^2 / 4``, each contact condition becomes a *quadratic* in ``e``:

* a line, with ``f0 = n . p0 - c``: ``(f0 kappa^2 / 4 + kappa (n . l) / 2) e^2 + (n . m) e + f0``;
* a circle, with ``w = p0 - q`` and ``c0 = |w|^2 - r^2``:
  ``(c0 kappa^2 / 4 + kappa (w . l) + 1) e^2 + 2 (w . m) e + c0``.

As in the straight test, a box grown by the radius is two crossed boxes (entered through an
edge: a line root whose point lies on the edge) and four corner circles; the walls are four
lines. ``e`` grows with ``s`` while the swept angle is under pi, so longer arcs are taken in
quarter turns. The roots are found with the numerically stable form of the quadratic formula.
Every helper is a compiled function of its own, which LLVM inlines where it pays. Numba's own
inlining (``inline="always"``) of the per-box and wall tests made the unicycle's step take
25 s to compile; of the small helpers, it made the unicycle's first step take 31 s against
22 s now, and the step was no faster for it (benchmarks/env_throughput.py).
"""

from __future__ import annotations

import math

from navbench.compiled import kernel
from navbench.geometry import point_box_distance

INF = math.inf
TWO_PI = 2.0 * math.pi
#: An arc is taken in pieces that turn at most this much, so that ``e`` stays monotone (it
#: is, up to a half turn) and well away from the tangent's pole.
PIECE_TURN = 0.5 * math.pi
#: A root whose point lies this far (px) beyond an edge's ends still counts as on the edge:
#: there, the corner circle it meets has its boundary within the same hair.
EDGE_SLACK = 1e-9


@kernel
def _roots(a, b, c):
    """The real roots ``(r1 <= r2)`` of ``a e^2 + b e + c`` (``inf`` for none), stably."""
    if a == 0.0:
        if b == 0.0:
            return INF, INF
        r = -c / b
        return r, INF
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return INF, INF
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    if q == 0.0:
        return 0.0, 0.0
    r1 = q / a
    r2 = c / q
    if r1 > r2:
        r1, r2 = r2, r1
    return r1, r2


@kernel
def arc_point(ox, oy, mx, my, kappa, e):
    """The point at parameter ``e`` of the arc from ``(ox, oy)`` along ``(mx, my)`` with
    curvature ``kappa`` (see the module's note)."""
    lx = -my
    ly = mx
    scale = 1.0 / (1.0 + 0.25 * kappa * kappa * e * e)
    bend = 0.5 * kappa * e * e
    return ox + (e * mx + bend * lx) * scale, oy + (e * my + bend * ly) * scale


@kernel
def parameter_of(kappa, s):
    """The parameter ``e`` of arc length ``s`` (swept angle under pi)."""
    if kappa == 0.0:
        return s
    return 2.0 * math.tan(0.5 * kappa * s) / kappa


@kernel
def length_of(kappa, e):
    """The arc length of parameter ``e``."""
    if kappa == 0.0:
        return e
    return 2.0 * math.atan(0.5 * kappa * e) / kappa


@kernel
def _line_entry(ox, oy, mx, my, kappa, nx, ny, offset, lo, hi, limit, spanned):
    """Least ``e`` in ``[0, limit]`` at which the arc crosses the line ``n . p = offset`` into
    its negative side (``n . p < offset``), at a point whose coordinate along the line lies in
    ``[lo, hi]`` when ``spanned``; ``inf`` if none."""
    f0 = nx * ox + ny * oy - offset
    n_m = nx * mx + ny * my
    n_l = -nx * my + ny * mx
    a = 0.25 * f0 * kappa * kappa + 0.5 * kappa * n_l
    r1, r2 = _roots(a, n_m, f0)
    best = INF
    for r in (r1, r2):
        if r < 0.0 or r > limit or r >= best:
            continue
        if 2.0 * a * r + n_m > 0.0:  # leaving the negative side, not entering it
            continue
        if spanned:
            px, py = arc_point(ox, oy, mx, my, kappa, r)
            along = py if nx != 0.0 else px
            if along < lo - EDGE_SLACK or along > hi + EDGE_SLACK:
                continue
        best = r
    return best


@kernel
def _box_entry(ox, oy, mx, my, kappa, x0, y0, x1, y1, limit):
    """Least ``e`` in ``[0, limit]`` at which the arc enters the box through an edge."""
    e = _line_entry(ox, oy, mx, my, kappa, -1.0, 0.0, -x0, y0, y1, limit, True)
    e = min(e, _line_entry(ox, oy, mx, my, kappa, 1.0, 0.0, x1, y0, y1, limit, True))
    e = min(e, _line_entry(ox, oy, mx, my, kappa, 0.0, -1.0, -y0, x0, x1, limit, True))
    return min(e, _line_entry(ox, oy, mx, my, kappa, 0.0, 1.0, y1, x0, x1, limit, True))


@kernel
def _circle_entry(ox, oy, mx, my, kappa, cx, cy, radius, limit):
    """Least ``e`` in ``[0, limit]`` at which the arc, starting outside, enters the disc."""
    wx = ox - cx
    wy = oy - cy
    c0 = wx * wx + wy * wy - radius * radius
    w_l = -wx * my + wy * mx
    a = 0.25 * c0 * kappa * kappa + kappa * w_l + 1.0
    r1, r2 = _roots(a, 2.0 * (wx * mx + wy * my), c0)
    for r in (r1, r2):
        if 0.0 <= r <= limit:
            return r
    return INF


@kernel
def _disc_box_arc(ox, oy, mx, my, kappa, radius, x0, y0, x1, y1, limit):
    """Least ``e`` in ``[0, limit]`` at which the disc, clear of the box at the start, touches
    it: the arc against the box grown by the radius (two crossed boxes, four circles)."""
    e = _box_entry(ox, oy, mx, my, kappa, x0 - radius, y0, x1 + radius, y1, limit)
    e = min(e, _box_entry(ox, oy, mx, my, kappa, x0, y0 - radius, x1, y1 + radius, limit))
    e = min(e, _circle_entry(ox, oy, mx, my, kappa, x0, y0, radius, limit))
    e = min(e, _circle_entry(ox, oy, mx, my, kappa, x1, y0, radius, limit))
    e = min(e, _circle_entry(ox, oy, mx, my, kappa, x0, y1, radius, limit))
    return min(e, _circle_entry(ox, oy, mx, my, kappa, x1, y1, radius, limit))


@kernel
def _walls_exit(ox, oy, mx, my, kappa, radius, width, height, limit):
    """Least ``e`` in ``[0, limit]`` at which the centre leaves ``[r, W - r] x [r, H - r]``."""
    e = _line_entry(ox, oy, mx, my, kappa, 1.0, 0.0, radius, 0.0, 0.0, limit, False)
    east = radius - width
    e = min(e, _line_entry(ox, oy, mx, my, kappa, -1.0, 0.0, east, 0.0, 0.0, limit, False))
    e = min(e, _line_entry(ox, oy, mx, my, kappa, 0.0, 1.0, radius, 0.0, 0.0, limit, False))
    far = radius - height
    return min(e, _line_entry(ox, oy, mx, my, kappa, 0.0, -1.0, far, 0.0, 0.0, limit, False))


@kernel
def _pressing(ox, oy, mx, my, radius, x0, y0, x1, y1):
    """Whether the disc at ``(ox, oy)`` touches (or overlaps) the box and its motion along
    ``(mx, my)`` does not lead away from it: a contact at the arc's very start."""
    if point_box_distance(ox, oy, x0, y0, x1, y1) > radius:
        return False
    # Away from the box's nearest point (the direction of growing distance).
    gx = ox - min(max(ox, x0), x1)
    gy = oy - min(max(oy, y0), y1)
    return gx * mx + gy * my <= 0.0


@kernel
def arc_travel(ox, oy, mx, my, kappa, length, radius, boxes, n_boxes, width, height):
    """How far (arc length, at most ``length``) the disc centred at ``(ox, oy)`` can drive on
    the arc leaving along the unit ``(mx, my)`` with curvature ``kappa`` (1/px, positive
    turning toward +90 degrees) before it touches a box or a wall; ``inf`` if it drives the
    whole ``length`` clear. 0 means it is in contact and pressing on."""
    for k in range(n_boxes):
        if _pressing(ox, oy, mx, my, radius, boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]):
            return 0.0
    if (
        (ox <= radius and mx < 0.0)
        or (ox >= width - radius and mx > 0.0)
        or (oy <= radius and my < 0.0)
        or (oy >= height - radius and my > 0.0)
    ):
        return 0.0
    driven = 0.0
    piece = length if kappa == 0.0 else PIECE_TURN / abs(kappa)
    if abs(kappa) * length > TWO_PI:
        # Round and round a small circle (a command of almost no speed and some turn): after
        # one revolution the disc only passes where it has been, so one is all to test.
        length = TWO_PI / abs(kappa)
    while driven < length:
        s = min(piece, length - driven)
        limit = parameter_of(kappa, s)
        e = _walls_exit(ox, oy, mx, my, kappa, radius, width, height, limit)
        for k in range(n_boxes):
            e = min(
                e,
                _disc_box_arc(
                    ox, oy, mx, my, kappa, radius,
                    boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3], limit,
                ),
            )  # fmt: skip
        if e < INF:
            return driven + min(length_of(kappa, e), s)
        ox, oy = arc_point(ox, oy, mx, my, kappa, limit)
        turn = kappa * s
        c, t = math.cos(turn), math.sin(turn)
        mx, my = c * mx - t * my, t * mx + c * my
        driven += s
    return INF


@kernel
def arc_end(ox, oy, mx, my, kappa, s):
    """Where the arc's centre is after arc length ``s``, and the direction of motion there:
    ``(x, y, mx, my)``. Whole revolutions return to the start, so only the rest is driven."""
    total = kappa * s
    if abs(total) > TWO_PI:
        s = (abs(total) % TWO_PI) / abs(kappa)
    driven = 0.0
    piece = s if kappa == 0.0 else PIECE_TURN / abs(kappa)
    px, py, dx, dy = ox, oy, mx, my
    while driven < s:
        step = min(piece, s - driven)
        px, py = arc_point(px, py, dx, dy, kappa, parameter_of(kappa, step))
        turn = kappa * step
        c, t = math.cos(turn), math.sin(turn)
        dx, dy = c * dx - t * dy, t * dx + c * dy
        driven += step
    c, t = math.cos(total), math.sin(total)
    return px, py, c * mx - t * my, t * mx + c * my
