"""The pedestrians' starts and goals drawn from a scenario's stream, compiled.

:func:`navbench.env.world.walking.place` draws each pedestrian's start and goal in one of three
layouts and keeps the first pair that passes its tests (:mod:`navbench.env.world.walking`
says which). On a hard map a pair is kept about one attempt in nine, and each attempt's draws
and tests in Python cost about 50 microseconds: most of a reset among 10 pedestrians. Here the
attempts run in one compiled call, on the same numbers.

**The same numbers.** Every draw of the layouts is NumPy's ``uniform`` or ``random`` on the
scenario's own ``Generator``: ``low + (high - low) * u`` of one double ``u`` each, in order.
The stream serves the placement alone, so its doubles are taken in blocks
(:class:`Doubles`: NumPy gives the same values drawn at once as one by one), and an attempt
takes a fixed count of them (:data:`DRAWS`). The geometry is the same compiled
:func:`~navbench.geometry.clearance`, and the goals' distances are C's ``hypot`` in both.

**Where the two could differ.** Python's ``math.dist`` (a start's distance from the robot's
and from other pedestrians' starts) is not C's ``hypot``: they may differ in the last bit. An
attempt whose distance lies within :data:`UNSURE_BAND` of its threshold is handed back
(:data:`UNSURE`), and the caller decides it with ``math.dist``. So the pairs kept are always
those of the draws in Python (a test compares them on every layout).

The last test, that a goal among rectangles can be reached from its start, needs the goal's
geodesic field, which the caller makes (and keeps): it stays outside, after the others.
"""

from __future__ import annotations

import math

import numpy as np

from navbench.compiled import kernel
from navbench.geometry import clearance

#: The layouts' codes in the compiled call.
LAYOUTS = {"circle": 0, "square": 1, "free": 2}
#: Goals drawn at once for a start in the free layout (the first far enough is kept).
FREE_GOAL_DRAWS = 16
#: The doubles one attempt takes, by layout code: the circle's angle and four jitters; the
#: square's side, two x and two y; the free start's two and its goals' two each.
DRAWS = (5, 5, 2 + 2 * FREE_GOAL_DRAWS)
#: The attempt found passed every test (the reachable goal aside), failed one for sure, was
#: within the band of a distance threshold (for the caller), or none was left.
FOUND, UNSURE, EXHAUSTED = 0, 1, 2
#: How near (relative) a distance may come to its threshold before ``math.dist`` decides.
UNSURE_BAND = 1e-12
#: Attempts' doubles drawn at a time.
BLOCK_ATTEMPTS = 64


class Doubles:
    """A stream's doubles, drawn in blocks as they are needed: ``take(k)`` is the array of
    the first ``k`` (the same as ``k`` single draws)."""

    def __init__(self, rng: np.random.Generator, per_attempt: int) -> None:
        self.rng, self.per_attempt = rng, per_attempt
        self.values = np.empty(0)

    def take(self, attempts: int) -> np.ndarray:
        need = attempts * self.per_attempt
        if need > self.values.size:
            more = max(need - self.values.size, BLOCK_ATTEMPTS * self.per_attempt)
            self.values = np.concatenate([self.values, self.rng.random(more)])
        return self.values


@kernel
def candidate(layout, u, at, width, height, radius, far, out):
    """The start and goal of the attempt whose doubles begin at ``u[at]``, into ``out``
    (``x0, y0, x1, y1``), as the layouts of :mod:`~navbench.env.world.walking` draw them; a free
    goal is the first of its draws at least ``far`` from the start (Python's ``math.hypot``
    of the arena's sides over 3, which C's need not equal to the bit)."""
    if layout == 0:  # circle
        ring = 0.5 * min(width, height) - 2 * radius
        angle = 0.0 + (2 * math.pi - 0.0) * u[at]
        jitter = 2 * radius  # uniform(-radius, radius): -radius + (radius - -radius) * u
        j0, j1 = -radius + jitter * u[at + 1], -radius + jitter * u[at + 2]
        j2, j3 = -radius + jitter * u[at + 3], -radius + jitter * u[at + 4]
        cx, cy = width / 2, height / 2
        out[0] = cx + ring * math.cos(angle) + j0
        out[1] = cy + ring * math.sin(angle) + j1
        out[2] = cx - ring * math.cos(angle) + j2
        out[3] = cy - ring * math.sin(angle) + j3
    elif layout == 1:  # square
        quarter = width / 4
        x0, x1 = 0.0 + (quarter - 0.0) * u[at + 1], 0.0 + (quarter - 0.0) * u[at + 2]
        span = (height - radius) - radius
        y0, y1 = radius + span * u[at + 3], radius + span * u[at + 4]
        left = u[at] < 0.5
        out[0], out[1] = (x0 if left else width - x0), y0
        out[2], out[3] = (width - x1 if left else x1), y1
    else:  # free
        span_x, span_y = (width - radius) - radius, (height - radius) - radius
        sx, sy = radius + span_x * u[at], radius + span_y * u[at + 1]
        out[0], out[1], out[2], out[3] = sx, sy, sx, sy
        for k in range(FREE_GOAL_DRAWS):
            gx = radius + span_x * u[at + 2 + 2 * k]
            gy = radius + span_y * u[at + 3 + 2 * k]
            if math.hypot(gx - sx, gy - sy) >= far:
                out[2], out[3] = gx, gy
                break


@kernel
def _at_least(distance, threshold, band):
    """1 when ``distance >= threshold`` for sure, 0 when it is less for sure, and -1 within
    the (relative) ``band``, where ``math.dist`` may round the other way."""
    if abs(distance - threshold) <= band * max(threshold, 1.0):
        return -1
    return 1 if distance >= threshold else 0


@kernel
def next_pair(u, first, last, layout, width, height, radius, far, gap, boxes, n_boxes, robot,
              keep_off, starts, n_starts, apart, band, out):  # fmt: skip
    """The first attempt from ``first`` to before ``last`` whose pair passes the tests (its
    start clear of the map by ``gap`` and of the robot's start ``robot`` by ``keep_off``, apart
    from the ``n_starts`` kept ``starts`` by ``apart``; its goal clear of the map by a radius),
    or is within ``band`` of a distance test: ``(attempt, FOUND or UNSURE)``, the pair in
    ``out``; ``(last, EXHAUSTED)`` when none is."""
    per = DRAWS[layout]
    for attempt in range(first, last):
        candidate(layout, u, attempt * per, width, height, radius, far, out)
        sx, sy, gx, gy = out[0], out[1], out[2], out[3]
        if clearance(sx, sy, radius, boxes, n_boxes, width, height) <= gap:
            continue
        if clearance(gx, gy, radius, boxes, n_boxes, width, height) <= radius:
            continue
        verdict = _at_least(math.hypot(sx - robot[0], sy - robot[1]), keep_off, band)
        unsure = verdict < 0
        for k in range(n_starts):
            if verdict == 0:
                break
            verdict = _at_least(math.hypot(sx - starts[k, 0], sy - starts[k, 1]), apart, band)
            unsure = unsure or verdict < 0
        if verdict == 0:
            continue
        return attempt, (UNSURE if unsure else FOUND)
    return last, EXHAUSTED
