"""The layout of the compiled step's parameter and reward-weight vectors.

Numba reads these indices as compile-time constants. The weights' indices are derived from
:class:`~navbench.env.config.RewardWeights`' fields, so that reordering or adding a field can
never swap two weights.
"""

from __future__ import annotations

from navbench.env.config import WEIGHT_FIELDS

# Indices into the parameter vector (RobotBatch.params).
(
    P_FORWARD,
    P_TURN,
    P_RANGE,
    P_MAX_STEPS,
    P_GEODESIC,
    P_CELL,
    P_HEADING,
    P_NOISY,
    P_RAY_NOISE,
    P_DROPOUT,
    P_STEP_NOISE,
    P_TURN_NOISE,
    P_HALF_SIZE,
) = range(13)

# Indices into the reward-weight vector (RewardWeights.as_array()).
WEIGHT_INDEX = {name: index for index, name in enumerate(WEIGHT_FIELDS)}
W_PROGRESS = WEIGHT_INDEX["progress"]
W_TIME_FORWARD = WEIGHT_INDEX["time_forward"]
W_TIME_TURN = WEIGHT_INDEX["time_turn"]
W_ALIGNMENT = WEIGHT_INDEX["alignment"]
W_SAFETY = WEIGHT_INDEX["safety"]
W_SAFETY_THRESHOLD = WEIGHT_INDEX["safety_threshold"]
W_DIRECTIONAL = WEIGHT_INDEX["directional"]
W_DIRECTIONAL_THRESHOLD = WEIGHT_INDEX["directional_threshold"]
W_OSCILLATION = WEIGHT_INDEX["oscillation"]
W_GOAL = WEIGHT_INDEX["goal"]
W_COLLISION = WEIGHT_INDEX["collision"]
W_CLEARANCE_MARGIN = WEIGHT_INDEX["clearance_margin"]
W_GEODESIC_HEADING = WEIGHT_INDEX["geodesic_heading"]
