"""The layouts of the compiled step's arrays: every column has a name, defined here once.

The step (:mod:`navbench.env.robot.dynamics`) works on N robots at once, each robot a row of a
handful of arrays. The arrays are grouped into named structures, each built in one place
(:class:`~navbench.env.robot.dynamics.RobotBatch`), so that a kernel reads ``world.goal`` and
``pose[i, HEADING]`` rather than its 14th argument's column 2:

| structure | holds, per robot |
|---|---|
| :class:`RobotState` | pose, steps, last action, the reward's potentials, clearance |
| :class:`World` | rectangles (all, and the near set tested), goal, arena, radii, field |
| :class:`Sensing` | the observation row, and the rays' scratch and fixed directions |
| :class:`Noise` | the key every noise draw of the robot is hashed from |
| :class:`Movers` | the moving obstacles and the pedestrians, and the step's scratch |
| :class:`StepResult` | what a step returns: reward, its terms, the end flags and the outcome |

Numba reads the integer constants below as compile-time constants, and takes the structures as
NamedTuples. Its dispatcher types a plain tuple several times faster than a NamedTuple, so the
Python side hands each structure over as a plain tuple of its fields (``tuple(world)``) and the
kernel's entry names them again (``World(*world)``), which costs nothing once compiled.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: The primitives robot's three actions, the indices of its ``Discrete(3)`` (the one
#: definition: the step kernel, the environment, the lattice search and the crowd robots
#: import it).
FORWARD, LEFT, RIGHT = 0, 1, 2

#: The observation's leading features, in order, each with its least value (each is at most
#: 1); the rays follow them (``OBS_RAYS + k``), each in [0, 1].
OBSERVATION_FEATURES: tuple[tuple[str, float], ...] = (
    ("x", -1.0),
    ("y", -1.0),
    ("cos_heading", -1.0),
    ("sin_heading", -1.0),
    ("goal_distance", 0.0),
    ("goal_x", -1.0),
    ("goal_y", -1.0),
)
FEATURE_NAMES: tuple[str, ...] = tuple(name for name, _ in OBSERVATION_FEATURES)
OBS_X = FEATURE_NAMES.index("x")
"""Position x scaled to [-1, 1] by the arena's width (``OBS_Y``: y by its height)."""
OBS_Y = FEATURE_NAMES.index("y")
OBS_COS = FEATURE_NAMES.index("cos_heading")
OBS_SIN = FEATURE_NAMES.index("sin_heading")
OBS_GOAL_DISTANCE = FEATURE_NAMES.index("goal_distance")
"""The goal's distance over the arena's diagonal, clipped to [0, 1]."""
OBS_GOAL_X = FEATURE_NAMES.index("goal_x")
"""The unit vector to the goal, in the arena's frame (``OBS_GOAL_Y``: its y)."""
OBS_GOAL_Y = FEATURE_NAMES.index("goal_y")
#: Index of the first ray reading: ray ``k`` is ``obs[OBS_RAYS + k]``.
OBS_RAYS = len(OBSERVATION_FEATURES)

#: The unicycle's observation (``EnvConfig.action = "unicycle"``): its pose enters only
#: relative to the goal, and its velocity is part of it; the rays follow at ``UNI_RAYS``.
UNICYCLE_FEATURES: tuple[tuple[str, float], ...] = (
    ("goal_distance", 0.0),
    ("goal_cos", -1.0),
    ("goal_sin", -1.0),
    ("speed", -1.0),
    ("turn_rate", -1.0),
)
UNICYCLE_NAMES: tuple[str, ...] = tuple(name for name, _ in UNICYCLE_FEATURES)
UNI_GOAL_DISTANCE = UNICYCLE_NAMES.index("goal_distance")
"""The goal's distance over the arena's diagonal, clipped to [0, 1]."""
UNI_GOAL_COS = UNICYCLE_NAMES.index("goal_cos")
"""The goal's bearing in the robot's frame: its cosine (``UNI_GOAL_SIN``: its sine, positive
toward increasing heading)."""
UNI_GOAL_SIN = UNICYCLE_NAMES.index("goal_sin")
UNI_SPEED = UNICYCLE_NAMES.index("speed")
"""The linear velocity over the greatest speed either way, in [-1, 1]."""
UNI_TURN_RATE = UNICYCLE_NAMES.index("turn_rate")
"""The angular velocity over ``omega_max``, in [-1, 1]."""
UNI_RAYS = len(UNICYCLE_FEATURES)

#: What the observation holds of each pedestrian it is given (``EnvConfig.observed_pedestrians``
#: slots after the rays, nearest first), in the robot's frame: the centre's offset over the
#: ray range (x ahead, y to the left), its last step's displacement over twice the robot's
#: longest step, and 1 in a filled slot (all five 0 in an empty one).
PERSON_SLOT_FEATURES: tuple[tuple[str, float], ...] = (
    ("person_x", -1.0),
    ("person_y", -1.0),
    ("person_vx", -1.0),
    ("person_vy", -1.0),
    ("person_seen", 0.0),
)
SLOT_SIZE = len(PERSON_SLOT_FEATURES)

#: Columns of a pose: centre x, y (px) and heading (rad, in [-pi, pi)).
X, Y, HEADING = 0, 1, 2

#: Columns of :attr:`World.geom`: the arena's size, the robot's and the goal disc's radii.
GEOM_FIELDS: tuple[str, ...] = ("arena_width", "arena_height", "robot_radius", "goal_radius")
ARENA_WIDTH = GEOM_FIELDS.index("arena_width")
ARENA_HEIGHT = GEOM_FIELDS.index("arena_height")
ROBOT_RADIUS = GEOM_FIELDS.index("robot_radius")
GOAL_RADIUS = GEOM_FIELDS.index("goal_radius")

#: Columns of :attr:`RobotState.potential`: the goal distance that progress is measured in,
#: and the cosine the geodesic heading term compares (see :mod:`navbench.env.sensing.observation`).
POTENTIAL_DISTANCE, POTENTIAL_AIM = 0, 1

#: Rows of :attr:`Sensing.rays`: five of scratch for the cast, in the order
#: :func:`navbench.geometry.cast_rays` takes them (each ray's direction, its reciprocal and its
#: reach so far), then the cosine and sine of each ray's fixed angle to the heading.
RAY_ROWS: tuple[str, ...] = ("cos", "sin", "inv_cos", "inv_sin", "reach", "angle_cos", "angle_sin")
RAY_COS = RAY_ROWS.index("cos")
RAY_SIN = RAY_ROWS.index("sin")
RAY_INV_COS = RAY_ROWS.index("inv_cos")
RAY_INV_SIN = RAY_ROWS.index("inv_sin")
RAY_REACH = RAY_ROWS.index("reach")
RAY_ANGLE_COS = RAY_ROWS.index("angle_cos")
RAY_ANGLE_SIN = RAY_ROWS.index("angle_sin")

#: The columns of a pedestrian's row of :attr:`Movers.people`: its centre, its displacement
#: over the coming step (px; the crowd model writes it before the step), and its radius.
PERSON_FIELDS: tuple[str, ...] = ("x", "y", "dx", "dy", "radius")
PED_X = PERSON_FIELDS.index("x")
PED_Y = PERSON_FIELDS.index("y")
PED_DX = PERSON_FIELDS.index("dx")
PED_DY = PERSON_FIELDS.index("dy")
PED_RADIUS = PERSON_FIELDS.index("radius")


#: An observation's leading features, as a robot kind gives them (name, least value).
Features = tuple[tuple[str, float], ...]


def observation_low(
    n_rays: int, features: Features = OBSERVATION_FEATURES, slots: int = 0
) -> np.ndarray:
    """The least value of each entry of an observation of the leading ``features`` (a robot
    kind's), ``n_rays`` rays and ``slots`` pedestrians' states (float32)."""
    lows = [low for _, low in features] + [0.0] * n_rays
    lows += [low for _, low in PERSON_SLOT_FEATURES] * slots
    return np.array(lows, dtype=np.float32)


def observation_size(n_rays: int, features: Features = OBSERVATION_FEATURES, slots: int = 0) -> int:
    """Length of an observation of the leading ``features``, ``n_rays`` rays and ``slots``
    pedestrians' states."""
    return len(features) + n_rays + SLOT_SIZE * slots


def ray_distances(
    observation: np.ndarray,
    n_rays: int,
    ray_range: float,
    features: Features = OBSERVATION_FEATURES,
) -> np.ndarray:
    """An observation's ``n_rays`` ray readings in px (float64), in the order of the rays'
    angles (:func:`navbench.env.sensing.observation.ray_angles`), after its leading ``features``."""
    first = len(features)
    return np.asarray(observation[first : first + n_rays], dtype=np.float64) * ray_range


class RobotState(NamedTuple):
    """Where each robot is and what its reward remembers from the step before."""

    pose: np.ndarray
    """``(N, 3)`` float: columns :data:`X`, :data:`Y`, :data:`HEADING`."""
    steps: np.ndarray
    """``(N,)`` int: steps taken in the episode."""
    prev_action: np.ndarray
    """``(N,)`` int: the last action, -1 after a reset."""
    potential: np.ndarray
    """``(N, 2)`` float: :data:`POTENTIAL_DISTANCE` and :data:`POTENTIAL_AIM`."""
    clearance: np.ndarray
    """``(N,)`` float: free distance from the robot's surface to the nearest obstacle."""
    travelled: np.ndarray
    """``(N,)`` float: distance driven in the last step."""
    velocity: np.ndarray
    """``(N, 2)`` float: the unicycle's linear (px/s) and angular (rad/s) velocity (zeros
    for the primitives)."""


class World(NamedTuple):
    """Each robot's map: its rectangles, its goal and its arena (K the largest count loaded)."""

    all_boxes: np.ndarray
    """``(N, K, 4)`` float: every rectangle as ``(x0, y0, x1, y1)``."""
    n_all: np.ndarray
    """``(N,)`` int: how many rows of ``all_boxes`` are the robot's."""
    boxes: np.ndarray
    """``(N, K, 4)`` float: the near set the kernel tests (every rectangle on small maps; see
    :mod:`navbench.env.world.culling`)."""
    n_boxes: np.ndarray
    """``(N,)`` int: the near set's size."""
    anchor: np.ndarray
    """``(N, 2)`` float: where the near set was built."""
    goal: np.ndarray
    """``(N, 2)`` float: the goal point."""
    geom: np.ndarray
    """``(N, 4)`` float: columns :data:`ARENA_WIDTH`, :data:`ARENA_HEIGHT`,
    :data:`ROBOT_RADIUS`, :data:`GOAL_RADIUS`."""
    fields: np.ndarray
    """``(N, H, W)`` float: the geodesic distance to the goal, when progress is geodesic."""


class Sensing(NamedTuple):
    """What the robots sense, and the rays' working space."""

    obs: np.ndarray
    """``(N, OBS_RAYS + R + 5 S)`` float32: the features of :data:`FEATURE_NAMES`, then the
    rays, then ``S`` pedestrians' states (:data:`PERSON_SLOT_FEATURES`)."""
    rays: np.ndarray
    """``(7, R)`` float: the rows of :data:`RAY_ROWS`."""


class Noise(NamedTuple):
    """Where each robot's noise comes from (see :mod:`navbench.env.sensing.noise`)."""

    keys: np.ndarray
    """``(N,)`` uint64: draw ``s`` of source ``c`` is a hash of ``(key, s, c)``."""


class Movers(NamedTuple):
    """The moving obstacles (M per robot), the pedestrians (P per robot) and the step's
    scratch."""

    boxes: np.ndarray
    """``(N, M, 4)`` float: each obstacle as ``(x0, y0, x1, y1)``."""
    count: np.ndarray
    """``(N,)`` int: how many rows of ``boxes`` are the robot's."""
    velocity: np.ndarray
    """``(N, M, 2)`` float: px per step."""
    segments: np.ndarray
    """``(M, B, 5)`` float: scratch, each obstacle's straight pieces between bounces."""
    ends: np.ndarray
    """``(M, 3)`` float: scratch, each obstacle's piece count and final velocity."""
    people: np.ndarray
    """``(N, P, 5)`` float: each pedestrian's row of :data:`PERSON_FIELDS`
    (:mod:`navbench.env.world.people`)."""
    n_people: np.ndarray
    """``(N,)`` int: how many rows of ``people`` are the robot's."""
    hit_person: np.ndarray
    """``(N,)`` bool: the last step ended in contact with a pedestrian."""


class StepResult(NamedTuple):
    """What the last step gave each robot."""

    reward: np.ndarray
    """``(N,)`` float."""
    terms: np.ndarray
    """``(N, T)`` float: the reward's terms, in the order of ``REWARD_TERMS``."""
    terminated: np.ndarray
    """``(N,)`` bool: at the goal or collided."""
    truncated: np.ndarray
    """``(N,)`` bool: out of steps."""
    outcome: np.ndarray
    """``(N,)`` int8: ``RUNNING``, ``GOAL``, ``COLLISION`` or ``TIMEOUT``."""
