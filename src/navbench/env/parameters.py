"""The compiled step's parameter, reward-weight and reward-term vectors, each defined once.

Numba reads the indices as compile-time constants. Each vector's order is a tuple of names
here, and every index is looked up from it, so reordering or adding an entry can never swap
two values: the parameter vector is built from :data:`PARAMETERS`, the weights from
:class:`~navbench.env.config.RewardWeights`' fields, the terms in the order of
``REWARD_TERMS``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from navbench.env.config import REWARD_TERMS, WEIGHT_FIELDS, EnvConfig

#: The parameter vector (:attr:`RobotBatch.params`), in order: each entry's name and how it
#: is read off the environment's configuration.
PARAMETERS: tuple[tuple[str, Callable[[EnvConfig], float]], ...] = (
    ("forward_step", lambda c: c.forward_step),
    ("turn_angle", lambda c: c.turn_angle),
    ("ray_range", lambda c: c.ray_range),
    ("max_steps", lambda c: c.max_steps),
    ("geodesic", lambda c: float(c.reward.geodesic)),
    ("geodesic_cell", lambda c: c.reward.geodesic_cell),
    # The geodesic heading term's five field lookups a step are paid only when it counts.
    ("geodesic_heading", lambda c: float(c.reward.geodesic and c.reward.geodesic_heading != 0)),
    ("noisy", lambda c: float(c.noisy)),
    ("ray_noise", lambda c: c.ray_noise),
    ("ray_dropout", lambda c: c.ray_dropout),
    ("motion_noise_step", lambda c: c.motion_noise_step),
    ("motion_noise_turn", lambda c: c.motion_noise_turn),
    ("obstacle_half_size", lambda c: 0.5 * c.obstacle_size),
    ("step_reach", lambda c: c.step_reach),
    # The unicycle's limits, in px and seconds (the configuration's are in metres).
    ("robot_frame", lambda c: float(c.kind.robot_frame)),
    ("v_min", lambda c: c.v_min / c.metres_per_px),
    ("v_max", lambda c: c.v_max / c.metres_per_px),
    ("speed", lambda c: c.speed_px),
    ("omega_max", lambda c: c.omega_max),
    ("a_max", lambda c: c.a_max / c.metres_per_px),
    ("alpha_max", lambda c: c.alpha_max),
    ("dt", lambda c: c.dt),
    ("occluded", lambda c: float(c.crowd.occluded)),
)
PARAMETER_NAMES: tuple[str, ...] = tuple(name for name, _ in PARAMETERS)


def parameter_vector(config: EnvConfig) -> np.ndarray:
    """The parameter vector of ``config``, in the order of :data:`PARAMETERS`."""
    return np.array([read(config) for _, read in PARAMETERS], dtype=np.float64)


P_FORWARD = PARAMETER_NAMES.index("forward_step")
P_TURN = PARAMETER_NAMES.index("turn_angle")
P_RANGE = PARAMETER_NAMES.index("ray_range")
P_MAX_STEPS = PARAMETER_NAMES.index("max_steps")
P_GEODESIC = PARAMETER_NAMES.index("geodesic")
P_CELL = PARAMETER_NAMES.index("geodesic_cell")
P_HEADING = PARAMETER_NAMES.index("geodesic_heading")
P_NOISY = PARAMETER_NAMES.index("noisy")
P_RAY_NOISE = PARAMETER_NAMES.index("ray_noise")
P_DROPOUT = PARAMETER_NAMES.index("ray_dropout")
P_STEP_NOISE = PARAMETER_NAMES.index("motion_noise_step")
P_TURN_NOISE = PARAMETER_NAMES.index("motion_noise_turn")
P_HALF_SIZE = PARAMETER_NAMES.index("obstacle_half_size")
P_STEP_REACH = PARAMETER_NAMES.index("step_reach")
P_ROBOT_FRAME = PARAMETER_NAMES.index("robot_frame")
P_V_MIN = PARAMETER_NAMES.index("v_min")
P_V_MAX = PARAMETER_NAMES.index("v_max")
P_SPEED = PARAMETER_NAMES.index("speed")
P_OMEGA_MAX = PARAMETER_NAMES.index("omega_max")
P_A_MAX = PARAMETER_NAMES.index("a_max")
P_ALPHA_MAX = PARAMETER_NAMES.index("alpha_max")
P_DT = PARAMETER_NAMES.index("dt")
P_OCCLUDED = PARAMETER_NAMES.index("occluded")

# Indices into the reward-weight vector (RewardWeights.as_array()).
W_PROGRESS = WEIGHT_FIELDS.index("progress")
W_TIME_FORWARD = WEIGHT_FIELDS.index("time_forward")
W_TIME_TURN = WEIGHT_FIELDS.index("time_turn")
W_ALIGNMENT = WEIGHT_FIELDS.index("alignment")
W_SAFETY = WEIGHT_FIELDS.index("safety")
W_SAFETY_THRESHOLD = WEIGHT_FIELDS.index("safety_threshold")
W_DIRECTIONAL = WEIGHT_FIELDS.index("directional")
W_DIRECTIONAL_THRESHOLD = WEIGHT_FIELDS.index("directional_threshold")
W_OSCILLATION = WEIGHT_FIELDS.index("oscillation")
W_GOAL = WEIGHT_FIELDS.index("goal")
W_COLLISION = WEIGHT_FIELDS.index("collision")
W_CLEARANCE_MARGIN = WEIGHT_FIELDS.index("clearance_margin")
W_GEODESIC_HEADING = WEIGHT_FIELDS.index("geodesic_heading")

# Columns of the reward terms (StepResult.terms, info["reward_terms"]).
T_PROGRESS = REWARD_TERMS.index("progress")
T_TIME = REWARD_TERMS.index("time")
T_ALIGNMENT = REWARD_TERMS.index("alignment")
T_SAFETY = REWARD_TERMS.index("safety")
T_DIRECTIONAL = REWARD_TERMS.index("directional")
T_OSCILLATION = REWARD_TERMS.index("oscillation")
T_TERMINAL = REWARD_TERMS.index("terminal")
