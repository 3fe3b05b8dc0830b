"""The reward terms every robot kind shares, compiled once: progress toward the goal,
alignment with it, safety near obstacles, and the terminal reward or penalty.

Each kind's step (:func:`navbench.env.robot.dynamics.step_batch` for the primitives,
:func:`navbench.env.robot.unicycle.step_unicycle_batch`) adds the terms of its own (the time a step
costs, the primitives' directional heuristic, each kind's oscillation) and sums them in its own
order. The environment's card gives the formulas.
"""

from __future__ import annotations

from navbench.compiled import inlined_kernel
from navbench.env.layout import POTENTIAL_AIM, POTENTIAL_DISTANCE, X, Y
from navbench.env.parameters import (
    W_ALIGNMENT,
    W_CLEARANCE_MARGIN,
    W_COLLISION,
    W_GEODESIC_HEADING,
    W_GOAL,
    W_PROGRESS,
    W_SAFETY,
    W_SAFETY_THRESHOLD,
)
from navbench.env.sensing.observation import aim, clearance_of, potential


def _shared_terms(i, state, world, movers, nearest, cos_error, dist, params, weights):
    """Robot ``i``'s progress, alignment and safety terms after its step, then what it is to
    remember for the next one (its two potentials and its clearance), as one tuple, which the
    caller stores at the end of its step.

    ``nearest`` is the least of the new observation's ray readings (each kind finds it in its
    own layout); ``cos_error`` is the cosine between the heading and the goal's bearing as the
    kind's features give it (1 at the goal); ``dist`` is the distance to the goal. The safety
    term charges the nearest ray under its threshold, and the exact clearance under its
    margin: the clearance sees a corner between two rays, which the rays may not.
    """
    before = state.potential[i, POTENTIAL_DISTANCE]
    now = potential(i, dist, state.pose, world.fields, params, before)
    t_progress = weights[W_PROGRESS] * (before - now)
    aim_before = state.potential[i, POTENTIAL_AIM]
    heading_aim = aim(i, state.pose, world.fields, params, aim_before)
    t_alignment = weights[W_ALIGNMENT] * cos_error
    t_alignment += weights[W_GEODESIC_HEADING] * (heading_aim - aim_before)
    threshold = weights[W_SAFETY_THRESHOLD]
    t_safety = 0.0
    if nearest < threshold:
        t_safety = -weights[W_SAFETY] * (threshold - nearest) / threshold
    room = clearance_of(i, state.pose[i, X], state.pose[i, Y], world, movers, params)
    margin = weights[W_CLEARANCE_MARGIN]
    if room < margin:
        t_safety -= weights[W_SAFETY] * (margin - max(room, 0.0)) / margin
    return t_progress, t_alignment, t_safety, now, heading_aim, room


def _terminal_term(reached, collided, weights):
    """The goal's reward, or the collision's penalty, or nothing."""
    if reached:
        return weights[W_GOAL]
    if collided:
        return -weights[W_COLLISION]
    return 0.0


# Compiled by name rather than by decorator, so that mutation testing (mutmut, which leaves
# decorated functions alone) can change the terms themselves: docs/testing.md.
shared_terms = inlined_kernel(_shared_terms)
terminal_term = inlined_kernel(_terminal_term)
