"""How a step ends: the outcome codes, and the end flags both robots' steps write."""

from __future__ import annotations

from navbench.compiled import kernel
from navbench.env.parameters import P_MAX_STEPS

#: Outcome codes of :attr:`~navbench.env.layout.StepResult.outcome`.
RUNNING, GOAL, COLLISION, TIMEOUT = 0, 1, 2, 3
OUTCOME_NAMES = {GOAL: "goal", COLLISION: "collision", TIMEOUT: "timeout"}


@kernel
def end_step(i, result, steps, params, reached, collided):
    """Write robot ``i``'s end flags and outcome after its step (``result`` a
    :class:`~navbench.env.layout.StepResult`, ``steps`` the steps taken so far): the goal or a
    collision terminates, the step limit truncates."""
    done = reached or collided
    result.terminated[i] = done
    result.truncated[i] = (not done) and steps[i] >= params[P_MAX_STEPS]
    if reached:
        result.outcome[i] = GOAL
    elif collided:
        result.outcome[i] = COLLISION
    elif result.truncated[i]:
        result.outcome[i] = TIMEOUT
    else:
        result.outcome[i] = RUNNING
