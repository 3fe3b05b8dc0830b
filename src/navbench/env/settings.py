"""The groups of the environment's configuration, each a frozen dataclass with its units in its
field names: ``_px`` pixels, ``_m`` metres, ``_m_s`` metres per second, ``_m_s2`` metres per
second squared, ``_rad`` radians, ``_rad_s`` and ``_rad_s2`` radians per second (squared),
``_px_step`` pixels per step; a count or a probability has none. The reward's weights
(:class:`~navbench.env.config.RewardWeights`) keep their own names: the lengths among them are
in px.

Each field also has the flat name it had before the groups (``ray_range`` is
``lidar.range_px``): :data:`FLAT_NAMES` maps one to the other, and :class:`EnvConfig
<navbench.env.config.EnvConfig>` reads and writes both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal


@dataclass(frozen=True)
class ArenaSettings:
    """The arena and goal that generated maps are made for (a scenario carries its own)."""

    width_px: float = 768.0
    """Arena width for generated maps."""
    height_px: float = 576.0
    """Arena height for generated maps."""
    goal_radius_px: float = 18.0
    """The goal is reached when the robot's centre is within this distance of the goal point."""


@dataclass(frozen=True)
class RobotSettings:
    """The robot: its kind, its disc, the primitives' step and turn, the unicycle's limits
    (the defaults are a ROBOTIS TurtleBot3 Burger's: :mod:`navbench.env.robot.robots`)."""

    action: str = "primitives"
    """The robot's actions: the thesis's three ``primitives`` (``Discrete(3)``), or a
    ``unicycle``'s velocity command (``Box(-1, 1, (2,))`` scaled to ``(v, omega)``, limited by
    the accelerations over each control period; see the environment's card), or any kind
    registered since (:mod:`navbench.env.robot.kinds`)."""
    radius_px: float = 12.0
    """Radius of the disc robot for generated maps."""
    forward_step_px: float = 6.0
    """Distance travelled by the primitives' action 0 (forward)."""
    turn_angle_rad: float = math.pi / 14
    """Heading change of action 1 (left, +) and action 2 (right, -)."""
    v_min_m_s: float = 0.0
    """The unicycle's least linear velocity (negative to allow reverse)."""
    v_max_m_s: float = 0.22
    """The unicycle's greatest linear velocity (the TurtleBot3 Burger's 0.22)."""
    omega_max_rad_s: float = 2.84
    """The unicycle's greatest angular velocity either way (the Burger's 2.84)."""
    a_max_m_s2: float = 2.5
    """The unicycle's linear acceleration limit (the Burger's navigation setting)."""
    alpha_max_rad_s2: float = 3.2
    """The unicycle's angular acceleration limit (the Burger's navigation setting)."""


@dataclass(frozen=True)
class LidarSettings:
    """The range rays, the lidar's beams."""

    rays: int = 24
    """Number of rays, evenly spaced over ``fov_rad``: over a full turn from the heading, or
    from the right edge of a narrower field to its left."""
    range_px: float = 240.0
    """Maximum range of a ray, measured from the robot's centre."""
    fov_rad: float = 2 * math.pi
    """The rays' field of view, centred on the heading, in (0, 2 pi]. A full turn spaces the
    rays ``2 pi / rays`` apart from the heading (the thesis's); a narrower field puts the first
    ray at ``-fov / 2`` and the last at ``+fov / 2``."""


@dataclass(frozen=True)
class NoiseSettings:
    """Noise of sensing, motion and pose, each drawn from its own stream seeded by the
    scenario, so that every method meets the same draws. 0 everywhere: exact."""

    ray_px: float = 0.0
    """Standard deviation of Gaussian noise added to each ray reading (then clipped to
    [0, range]); what a learned policy sees."""
    dropout: float = 0.0
    """Probability that a ray reads its maximum range, whatever is there."""
    step_px: float = 0.0
    """Standard deviation of the length of a forward step (never below 0)."""
    turn_rad: float = 0.0
    """Standard deviation of a turn."""
    pose_px: float = 0.0
    """Standard deviation of the position every method is told each step in navbench's
    episode loop (per axis): a planner's tracker, an online planner, and a learned policy,
    whose observation's pose and goal entries the loop computes from the same draws. The robot
    itself moves from its true pose, and the environment's own observation stays exact."""


@dataclass(frozen=True)
class MoverSettings:
    """Moving square obstacles (:mod:`navbench.env.world.movers`): they glide and bounce off
    walls and rectangles, their start and heading drawn from the scenario."""

    count: int = 0
    """Moving obstacles added to every map; 0: a static map."""
    speed_px_step: float = 2.0
    """Their speed (the robot's forward step is 6 px)."""
    size_px: float = 24.0
    """A moving obstacle's side."""


@dataclass(frozen=True)
class CrowdSettings:
    """Pedestrians (:mod:`navbench.env.world.crowd`): discs that walk to goals drawn from the
    scenario and back, avoiding the rectangles, each other and (if they see it) the robot, as
    their model has them. The rays see them; contact is a collision."""

    count: int = 0
    """Number of pedestrians; 0: none."""
    model: Literal["orca", "social_force"] = "orca"
    """``orca`` (optimal reciprocal collision avoidance, van den Berg et al. 2011) or
    ``social_force`` (Helbing and Molnar 1995)."""
    engine: Literal["auto", "compiled", "pyrvo", "pysocialforce"] = "auto"
    """What steps the model: ``compiled``, navbench's own kernel (ORCA's,
    :mod:`navbench.env.world.orca`, is RVO2's algorithm to the bit; the social force's,
    :mod:`navbench.env.world.social_force`, agrees with pysocialforce to rounding at each
    step), or the reference package, ``pyrvo`` for ORCA and ``pysocialforce`` for the social
    force model. ``auto``: the compiled ORCA, and pysocialforce for the social force model
    (whose shipped rows it made)."""
    layout: Literal["free", "circle", "square"] = "free"
    """Where they start and walk to: ``free``, both drawn from the map's free space;
    ``circle``, CrowdNav's circle crossing (on a circle round the arena's centre, each to the
    opposite point); ``square``, CrowdNav's square crossing (from one side to the other)."""
    speed_m_s: float = 0.25
    """Their preferred speed: by default about the robot's own (a TurtleBot3's 0.22 m/s; the
    primitives' 0.24), as CrowdNav has people and robot equally fast. People walk at about
    1.3 m/s; at twice the robot's speed or more, no method here avoids them for long."""
    radius_m: float = 0.2
    """Their radius."""
    see_robot: bool = True
    """Whether they avoid the robot; false is CrowdNav's invisible robot, where every method
    meets the same motions."""
    observed: int = 0
    """Slots in the observation, after the rays, for the states of the nearest pedestrians
    within the rays' range (their exact positions and last motions in the robot's frame, as
    CrowdNav's policies are given them; :data:`~navbench.env.layout.PERSON_SLOT_FEATURES`).
    0: the rays alone see them. A policy trained with slots runs with its own count."""
    occluded: bool = False
    """Whether the slots hold only the pedestrians whose centre the robot sees, no rectangle
    between (a sensor's view); false gives them through walls, as the first crowd policies
    were trained. A policy runs with its own, as its weights file says."""


#: The groups of :class:`~navbench.env.config.EnvConfig`, by their field names there.
GROUPS: dict[str, type] = {
    "area": ArenaSettings,
    "robot": RobotSettings,
    "lidar": LidarSettings,
    "noise": NoiseSettings,
    "movers": MoverSettings,
    "crowd": CrowdSettings,
}

#: Every grouped field's flat name (the configuration's before the groups, which ``--env``,
#: benchmark files, recipes and model cards still write) and its ``(group, field)``.
FLAT_NAMES: dict[str, tuple[str, str]] = {
    "arena_width": ("area", "width_px"),
    "arena_height": ("area", "height_px"),
    "goal_radius": ("area", "goal_radius_px"),
    "action": ("robot", "action"),
    "robot_radius": ("robot", "radius_px"),
    "forward_step": ("robot", "forward_step_px"),
    "turn_angle": ("robot", "turn_angle_rad"),
    "v_min": ("robot", "v_min_m_s"),
    "v_max": ("robot", "v_max_m_s"),
    "omega_max": ("robot", "omega_max_rad_s"),
    "a_max": ("robot", "a_max_m_s2"),
    "alpha_max": ("robot", "alpha_max_rad_s2"),
    "n_rays": ("lidar", "rays"),
    "ray_range": ("lidar", "range_px"),
    "lidar_fov": ("lidar", "fov_rad"),
    "ray_noise": ("noise", "ray_px"),
    "ray_dropout": ("noise", "dropout"),
    "motion_noise_step": ("noise", "step_px"),
    "motion_noise_turn": ("noise", "turn_rad"),
    "pose_noise": ("noise", "pose_px"),
    "moving_obstacles": ("movers", "count"),
    "obstacle_speed": ("movers", "speed_px_step"),
    "obstacle_size": ("movers", "size_px"),
    "pedestrians": ("crowd", "count"),
    "pedestrian_model": ("crowd", "model"),
    "pedestrian_engine": ("crowd", "engine"),
    "pedestrian_layout": ("crowd", "layout"),
    "pedestrian_speed": ("crowd", "speed_m_s"),
    "pedestrian_radius": ("crowd", "radius_m"),
    "pedestrians_see_robot": ("crowd", "see_robot"),
    "observed_pedestrians": ("crowd", "observed"),
    "pedestrians_occluded": ("crowd", "occluded"),
}

#: The flat names in the order of the configuration before the groups (its records keep it).
FLAT_ORDER: tuple[str, ...] = (
    "arena_width",
    "arena_height",
    "robot_radius",
    "goal_radius",
    "forward_step",
    "turn_angle",
    "n_rays",
    "ray_range",
    "lidar_fov",
    "action",
    "v_min",
    "v_max",
    "omega_max",
    "a_max",
    "alpha_max",
    "dt",
    "metres_per_px",
    "max_steps",
    "ray_noise",
    "ray_dropout",
    "motion_noise_step",
    "motion_noise_turn",
    "pose_noise",
    "moving_obstacles",
    "obstacle_speed",
    "obstacle_size",
    "pedestrians",
    "pedestrian_model",
    "pedestrian_layout",
    "pedestrian_speed",
    "pedestrian_radius",
    "pedestrians_see_robot",
    "observed_pedestrians",
    "pedestrian_engine",
    "pedestrians_occluded",
)
#: The settings that are the whole environment's, not a group's.
TOP_FIELDS = ("reward", "dt_s", "metres_per_px", "max_steps")


#: Keys that a condition's settings (``--env``, a benchmark file's ``env`` table) hold beside
#: the environment's, as the records of navbench 0.2 (manifests, model and tuning cards) do,
#: though they are the evaluation's: what the methods are given of the map (the evaluation
#: hands it to each method: :attr:`navbench.method_options.MethodOptions.map_knowledge`) and
#: the social metrics' personal-space radius in metres
#: (:attr:`navbench.evaluation.runner.Evaluation.personal_space_m`). Each with its default.
EVALUATION_KEYS: dict[str, Any] = {"map_knowledge": "auto", "personal_space": 0.5}
#: What an evaluation can give a method of the map (``map_knowledge``): ``auto`` is each
#: method's own (``sensed`` for the replanners, ``full`` for ``dwa`` and ``mppi``), ``full``
#: the whole static map, ``sensed`` only what its rays reveal. A policy never sees the map.
MAP_KNOWLEDGE = ("auto", "full", "sensed")


def not_environment(key: str) -> str:
    """Why ``key`` is refused where an environment is built alone."""
    return (
        f"{key} is the evaluation's, not the environment's: --env and a benchmark file's env "
        "table still set it for a run (navbench.env.records.condition_settings)"
    )


#: The engine ``auto`` picks for each model: the compiled ORCA, pysocialforce's social force.
AUTO_ENGINE = {"orca": "compiled", "social_force": "pysocialforce"}


def engine_run(model: str, engine: str) -> str:
    """The engine that steps crowd ``model`` when ``pedestrian_engine`` is ``engine``."""
    return AUTO_ENGINE.get(model, engine) if engine == "auto" else engine


def engine_as_run(fields: dict[str, Any]) -> dict[str, Any]:
    """A configuration's ``fields`` (:meth:`EnvConfig.flat`'s keys) with the crowd's engine
    as the one that runs: a domain trained on ``compiled`` ORCA is the world ``auto`` steps."""
    if "pedestrian_engine" in fields and "pedestrian_model" in fields:
        model, engine = fields["pedestrian_model"], fields["pedestrian_engine"]
        fields["pedestrian_engine"] = engine_run(model, engine)
    return fields
