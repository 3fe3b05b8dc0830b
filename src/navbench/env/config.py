"""Configuration of the navigation environment: dynamics, sensing, reward and episode length.

Defaults are the thesis reference implementation's (docs/design.md). Arena size and the robot's and
goal's radii live on the scenario (they are part of what makes two methods' runs comparable);
the values here are what the scenario generator uses when it makes new maps.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from navbench.env.layout import observation_size
from navbench.env.robot.kinds import RobotKind, robot_kind
from navbench.env.robot.robots import expand_presets
from navbench.env.settings import (
    EVALUATION_KEYS,
    FLAT_NAMES,
    FLAT_ORDER,
    GROUPS,
    TOP_FIELDS,
    ArenaSettings,
    CrowdSettings,
    LidarSettings,
    MoverSettings,
    NoiseSettings,
    RobotSettings,
    not_environment,
)
from navbench.errors import InputError
from navbench.scenarios.scenario import Arena
from navbench.validation import (
    check_count,
    check_non_negative,
    check_positive,
    coerce,
    from_mapping,
)

#: Names of the reward terms, in the order of ``info["reward_terms"]``.
REWARD_TERMS: tuple[str, ...] = (
    "progress",
    "time",
    "alignment",
    "safety",
    "directional",
    "oscillation",
    "terminal",
)


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms. Every term is reported in ``info["reward_terms"]``."""

    progress: float = 0.25
    """Reward per pixel of distance gained toward the goal; the same penalty per pixel lost."""
    time_forward: float = 0.01
    """Penalty for a forward step."""
    time_turn: float = 0.005
    """Penalty for a turn."""
    alignment: float = 0.02
    """Bonus times the cosine of the angle between heading and the direction to the goal."""
    safety: float = 0.05
    """Largest penalty for closeness; it ramps linearly from 0 at ``safety_threshold`` to this
    value when the nearest ray reads 0."""
    safety_threshold: float = 0.1
    """Nearest-ray reading, as a fraction of the ray range, under which the safety term applies."""
    directional: float = 0.02
    """Penalty for driving forward into a blocked front; the same bonus for turning toward the
    freer side while the front is blocked (and the penalty for turning toward the other)."""
    directional_threshold: float = 0.25
    """Front-ray reading, as a fraction of the range, under which the front counts as blocked."""
    oscillation: float = 0.02
    """Penalty for a turn that undoes the previous action's turn (left-right dithering)."""
    goal: float = 1.0
    """Terminal reward on reaching the goal."""
    collision: float = 1.0
    """Terminal penalty on a collision."""
    progress_distance: Literal["euclidean", "geodesic"] = "euclidean"
    """What ``progress`` measures the distance to the goal in: the straight line (the thesis's),
    or the shortest collision-free path (:mod:`navbench.env.world.geodesic`), which pays no step
    toward a dead end. Only the reward sees it; the observation is the same either way."""
    geodesic_cell: float = 8.0
    """Grid spacing in px of the geodesic distance field (one field per scenario: a finer grid
    is nearer the exact shortest path and slower to build; tests/test_geodesic.py bounds its
    error, benchmarks/env_throughput.py its cost)."""
    clearance_margin: float = 0.0
    """Surface clearance in px under which the safety term also applies, measured exactly (a
    ray can pass a corner by); it ramps from 0 at the margin to ``safety`` at contact. 0 (the
    thesis's) leaves safety to the rays."""
    geodesic_heading: float = 0.0
    """With geodesic progress: reward per unit gained in the cosine of the angle between the
    heading and the direction the shortest path leaves the robot's position (the same penalty
    for a loss). It is potential-based, like ``progress``, so it changes which turn pays now,
    not which path is best; it is reported in the ``alignment`` term."""

    def __post_init__(self) -> None:
        for name in WEIGHT_FIELDS:
            check_non_negative(f"reward.{name}", getattr(self, name))
        check_positive("reward.geodesic_cell", self.geodesic_cell)
        if self.progress_distance not in ("euclidean", "geodesic"):
            raise InputError(
                "reward.progress_distance must be 'euclidean' or 'geodesic', "
                f"got {self.progress_distance!r}"
            )
        for name in ("safety_threshold", "directional_threshold"):
            if getattr(self, name) > 1:
                raise InputError(f"reward.{name} is a fraction of the ray range and must be <= 1")

    def as_array(self) -> np.ndarray:
        """The weights in field order, as the compiled step expects them."""
        return np.array([getattr(self, name) for name in WEIGHT_FIELDS], np.float64)

    @property
    def geodesic(self) -> bool:
        """Whether progress is measured along the shortest collision-free path."""
        return self.progress_distance == "geodesic"


#: The noise of sensing, motion and pose, each drawn from its own stream seeded by the scenario.
NOISE_FIELDS = ("ray_noise", "ray_dropout", "motion_noise_step", "motion_noise_turn", "pose_noise")

#: The most moving obstacles a map can have.
MAX_MOVING_OBSTACLES = 32
#: The crowd models (:mod:`navbench.env.world.crowd`) and where their pedestrians walk.
PEDESTRIAN_MODELS = ("orca", "social_force")
#: What can step each crowd model (``EnvConfig.pedestrian_engine``; ``auto`` for any).
PEDESTRIAN_ENGINES = {
    "orca": ("auto", "compiled", "pyrvo"),
    "social_force": ("auto", "compiled", "pysocialforce"),
}
PEDESTRIAN_LAYOUTS = ("free", "circle", "square")
#: The most pedestrians a map may hold (each row of the compiled step is sized for them).
MAX_PEDESTRIANS = 64
#: Fields of :class:`EnvConfig` added after results were first published, each with the
#: default that keeps what came before (see :meth:`EnvConfig.identity`).
LATER_FIELDS = (
    "lidar_fov",
    "action",
    "v_min",
    "v_max",
    "omega_max",
    "a_max",
    "alpha_max",
    "dt",
    "metres_per_px",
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

#: The weights of :class:`RewardWeights`, in the order of the compiled step's vector.
WEIGHT_FIELDS: tuple[str, ...] = tuple(
    f.name
    for f in dataclasses.fields(RewardWeights)
    if f.name not in ("progress_distance", "geodesic_cell")
)


@dataclass(frozen=True, init=False)
class EnvConfig:
    """Everything that defines the environment's dynamics, sensing and reward, in groups
    (:mod:`navbench.env.settings`, each with its units in its field names) and the few
    settings that are the whole environment's.

    Every grouped field also answers to its flat name, the configuration's before the groups
    (:data:`~navbench.env.settings.FLAT_NAMES`): ``config.ray_range`` is
    ``config.lidar.range_px``, and ``EnvConfig(ray_range=300)``, ``dataclasses.replace(config,
    ray_range=300)`` and ``--env ray_range=300`` set it as ``--env lidar.range_px=300`` does.
    """

    area: ArenaSettings = field(default_factory=ArenaSettings)
    """The arena and goal radius generated maps are made for (:attr:`arena` adds the
    robot's radius)."""
    robot: RobotSettings = field(default_factory=RobotSettings)
    """The robot's kind, disc, step and limits."""
    lidar: LidarSettings = field(default_factory=LidarSettings)
    """The range rays."""
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    """The noise of sensing, motion and pose."""
    movers: MoverSettings = field(default_factory=MoverSettings)
    """Moving obstacles."""
    crowd: CrowdSettings = field(default_factory=CrowdSettings)
    """Pedestrians."""
    reward: RewardWeights = field(default_factory=RewardWeights)
    """Weights of the reward terms (its lengths in px)."""
    dt_s: float = 0.25
    """The control period in seconds, in (0, 1]: one step of either action mode. It turns
    steps into ``time_s``; at 0.25 s the primitives' 6 px step is 0.24 m/s at 1 cm/px."""
    metres_per_px: float = 0.01
    """Metres per pixel: the scale that makes the arena, radii, ray range, speeds and times
    metric (at 0.01 the 12 px robot is the Burger's 0.12 m circle, the arena 7.68 x 5.76 m)."""
    max_steps: int = 400
    """Episodes are truncated after this many steps."""

    def __init__(
        self,
        area: ArenaSettings | None = None,
        robot: RobotSettings | None = None,
        lidar: LidarSettings | None = None,
        noise: NoiseSettings | None = None,
        movers: MoverSettings | None = None,
        crowd: CrowdSettings | None = None,
        reward: RewardWeights | None = None,
        dt_s: float = 0.25,
        metres_per_px: float = 0.01,
        max_steps: int = 400,
        **flat: Any,
    ) -> None:
        given = {"area": area, "robot": robot, "lidar": lidar, "noise": noise}
        given.update(movers=movers, crowd=crowd)
        changes: dict[str, dict[str, Any]] = {name: {} for name in GROUPS}
        for name, value in flat.items():
            if name == "dt":
                dt_s = value
            elif name in FLAT_NAMES:
                group, key = FLAT_NAMES[name]
                changes[group][key] = value
            elif name in EVALUATION_KEYS:
                raise TypeError(f"EnvConfig got {name!r}: {not_environment(name)}")
            else:
                raise TypeError(f"EnvConfig got an unexpected keyword argument {name!r}")
        # A flat name wins over its group's field: dataclasses.replace(config, ray_range=r)
        # passes the old lidar group beside the new range.
        for name, group_class in GROUPS.items():
            group = given[name] if given[name] is not None else group_class()
            if changes[name]:
                group = dataclasses.replace(group, **changes[name])
            object.__setattr__(self, name, group)
        object.__setattr__(self, "reward", RewardWeights() if reward is None else reward)
        object.__setattr__(self, "dt_s", dt_s)
        object.__setattr__(self, "metres_per_px", metres_per_px)
        object.__setattr__(self, "max_steps", max_steps)
        self.__post_init__()

    @classmethod
    def from_settings(cls, settings: Mapping[str, Any], where: str) -> EnvConfig:
        """:func:`env_config`: a typed configuration read strictly from a mapping."""
        return env_config(settings, where)

    def flat(self) -> dict[str, Any]:
        """The fields by their flat names, in the order the configuration had them before the
        groups: what manifests, model cards and training runs record."""
        values = {name: getattr(self, name) for name in FLAT_ORDER}
        values["reward"] = dataclasses.asdict(self.reward)
        return values

    def __post_init__(self) -> None:
        for name in (
            "arena_width",
            "arena_height",
            "robot_radius",
            "goal_radius",
            "forward_step",
            "turn_angle",
            "ray_range",
        ):
            check_positive(name, getattr(self, name))
        for name in ("n_rays", "max_steps"):
            check_count(name, getattr(self, name))
        self._check_robot()
        for name in NOISE_FIELDS:
            check_non_negative(name, getattr(self, name))
        if self.ray_dropout > 1:
            raise InputError(
                f"ray_dropout is a probability and must be <= 1, got {self.ray_dropout}"
            )
        check_count("moving_obstacles", self.moving_obstacles, minimum=0)
        if self.moving_obstacles > MAX_MOVING_OBSTACLES:
            raise InputError(
                f"moving_obstacles must be at most {MAX_MOVING_OBSTACLES}, "
                f"got {self.moving_obstacles}"
            )
        check_non_negative("obstacle_speed", self.obstacle_speed)
        check_positive("obstacle_size", self.obstacle_size)
        self._check_moving_fit()
        self._check_pedestrians()
        if 2 * self.robot_radius >= min(self.arena_width, self.arena_height):
            raise InputError(
                f"robot_radius {self.robot_radius} does not fit in a "
                f"{self.arena_width} x {self.arena_height} arena"
            )

    def _check_robot(self) -> None:
        """Refuse an action mode, limit, period, scale or field of view that cannot be."""
        if not isinstance(self.action, str):
            raise InputError(f"action must be the name of a robot kind, got {self.action!r}")
        robot_kind(self.action)  # refuses an unknown kind, naming the known ones
        for name in ("v_max", "omega_max", "a_max", "alpha_max", "dt", "metres_per_px"):
            check_positive(name, getattr(self, name))
        if not (isinstance(self.v_min, int | float) and math.isfinite(self.v_min)):
            raise InputError(f"v_min must be a finite number, got {self.v_min!r}")
        if self.v_min > self.v_max:
            raise InputError(f"v_min={self.v_min:g} is above v_max={self.v_max:g}")
        if self.dt > 1:
            raise InputError(f"dt must be in (0, 1] seconds, got {self.dt!r}")
        fov = self.lidar_fov
        if not (isinstance(fov, int | float) and 0 < fov <= 2 * math.pi + 1e-12):
            raise InputError(f"lidar_fov must be in (0, 2 pi] radians, got {fov!r}")

    def _check_moving_fit(self) -> None:
        """Refuse more moving obstacles than the arena could hold with the room each needs
        (its side plus ``2 r`` on every side; see :mod:`navbench.env.world.movers`), before any
        map."""
        if self.moving_obstacles == 0:
            return
        fit = self._squares_that_fit(self.obstacle_size + 2 * (2 * self.robot_radius + 1))
        if self.moving_obstacles > fit:
            raise InputError(
                f"moving_obstacles={self.moving_obstacles} do not fit: a "
                f"{self.arena_width:g} x {self.arena_height:g} arena holds at most {fit} "
                f"obstacles of obstacle_size={self.obstacle_size:g} with the room a "
                f"{self.robot_radius:g} px robot needs around each"
            )

    def _check_pedestrians(self) -> None:
        """Refuse a count, model, layout, speed or radius that cannot be, and more
        pedestrians than the arena could hold (each in a square of its diameter), before any
        map; :mod:`navbench.env.world.crowd` refuses those a map's free space cannot hold."""
        check_count("pedestrians", self.pedestrians, minimum=0)
        if self.pedestrians > MAX_PEDESTRIANS:
            raise InputError(
                f"pedestrians must be at most {MAX_PEDESTRIANS}, got {self.pedestrians}"
            )
        for name, value, allowed in (
            ("pedestrian_model", self.pedestrian_model, PEDESTRIAN_MODELS),
            ("pedestrian_layout", self.pedestrian_layout, PEDESTRIAN_LAYOUTS),
        ):
            if value not in allowed:
                raise InputError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
        engines = PEDESTRIAN_ENGINES[self.pedestrian_model]
        if self.pedestrian_engine not in engines:
            raise InputError(
                f"pedestrian_engine for pedestrian_model={self.pedestrian_model} must be one of "
                f"{', '.join(engines)}, got {self.pedestrian_engine!r}"
            )
        check_non_negative("pedestrian_speed", self.pedestrian_speed)
        check_positive("pedestrian_radius", self.pedestrian_radius)
        check_count("observed_pedestrians", self.observed_pedestrians, minimum=0)
        if self.observed_pedestrians > MAX_PEDESTRIANS:
            raise InputError(
                f"observed_pedestrians must be at most {MAX_PEDESTRIANS}, "
                f"got {self.observed_pedestrians}"
            )
        for name in ("pedestrians_see_robot", "pedestrians_occluded"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"{name} must be true or false, got {getattr(self, name)!r}")
        fit = self._squares_that_fit(2 * self.pedestrian_radius / self.metres_per_px)
        if self.pedestrians > fit:
            raise InputError(
                f"pedestrians={self.pedestrians} do not fit: a {self.arena_width:g} x "
                f"{self.arena_height:g} px arena holds at most {fit} of pedestrian_radius="
                f"{self.pedestrian_radius:g} m"
            )

    def _squares_that_fit(self, side: float) -> int:
        """How many squares of ``side`` px the arena holds in a grid."""
        return math.floor(self.arena_width / side) * math.floor(self.arena_height / side)

    @property
    def pedestrian_radius_px(self) -> float:
        """A pedestrian's radius in px."""
        return self.pedestrian_radius / self.metres_per_px

    def identity(self) -> dict[str, Any]:
        """The fields as a mapping for a method's configuration hash, but for those added
        after results were first published (:data:`LATER_FIELDS`) while they keep their
        defaults: rows made before the fields existed keep their hashes, and a new setting
        changes them."""
        fields = self.flat()
        defaults = EnvConfig().flat()
        for name in LATER_FIELDS:
            if fields[name] == defaults[name]:
                del fields[name]
        return fields

    @property
    def noisy(self) -> bool:
        """Whether any noise acts on sensing or motion (the tracker's pose noise aside)."""
        return any(getattr(self, n) > 0 for n in NOISE_FIELDS if n != "pose_noise")

    @property
    def kind(self) -> RobotKind:
        """The robot's kind (:mod:`navbench.env.robot.kinds`): its actions, features, units,
        step."""
        return robot_kind(self.action)

    @property
    def speed_px(self) -> float:
        """The robot's greatest speed in px per second: ``v_max`` over the scale for the
        unicycle, a forward primitive per control period for the primitives."""
        return self.kind.speed_px(self)

    @property
    def step_reach(self) -> float:
        """The farthest the robot's centre can move in one step, px (the near set's margin)."""
        return self.kind.step_reach(self)

    @property
    def arena(self) -> Arena:
        """The arena and radii that generated maps are made for."""
        return Arena(self.arena_width, self.arena_height, self.robot_radius, self.goal_radius)

    @property
    def observation_size(self) -> int:
        """Length of the observation vector: the pose and goal features, the rays, then the
        pedestrians' slots."""
        return observation_size(self.n_rays, self.kind.features, self.observed_pedestrians)


def _flat_property(group: str, name: str) -> property:
    def read(config: EnvConfig) -> Any:
        return getattr(getattr(config, group), name)

    read.__doc__ = f"``{group}.{name}``, by its flat name."
    return property(read)


for _flat, (_group, _name) in FLAT_NAMES.items():
    setattr(EnvConfig, _flat, _flat_property(_group, _name))
EnvConfig.dt = property(lambda config: config.dt_s, doc="``dt_s``, by its flat name.")


def resolve_config(config: EnvConfig | Mapping[str, Any] | None) -> EnvConfig:
    """``config`` itself, the defaults for ``None``, or an :class:`EnvConfig` built strictly
    from a mapping (as read from a YAML, TOML or JSON file)."""
    if config is None:
        return EnvConfig()
    if isinstance(config, EnvConfig):
        return config
    if isinstance(config, Mapping):
        return env_config(config, "config")
    raise InputError(f"config must be an EnvConfig or a mapping, got {type(config).__name__}")


def env_config(settings: Mapping[str, Any], where: str) -> EnvConfig:
    """An :class:`EnvConfig` built strictly from ``settings``: flat names, groups (as mappings
    of their fields: ``{"lidar": {"range_px": 300}}``, which ``--env lidar.range_px=300``
    makes), and ``robot`` and ``lidar`` presets by name (:mod:`navbench.env.robot.robots`).
    ``where`` names the input in messages; a field given twice is refused."""
    data = expand_presets(settings, where)
    groups: dict[str, dict[str, Any]] = {name: {} for name in GROUPS}
    top: dict[str, Any] = {}
    for key, value in data.items():
        if key in GROUPS:
            if not isinstance(value, Mapping):
                raise InputError(
                    f"{where}.{key} is a group of fields (or, for robot and lidar, a preset's "
                    f"name), got {value!r}"
                )
            for name, item in value.items():
                _put(groups[key], GROUPS[key], name, item, f"{where}.{key}.{name}")
        elif key in FLAT_NAMES:
            group, name = FLAT_NAMES[key]
            _put(groups[group], GROUPS[group], name, value, f"{where}.{key}")
        elif key == "dt":
            top["dt_s"] = value
        elif key in TOP_FIELDS:
            top[key] = value
        elif key in EVALUATION_KEYS:
            raise InputError(f"{where}.{key}: {not_environment(key)}")
        else:
            known = ", ".join([*FLAT_NAMES, "dt", *TOP_FIELDS, *GROUPS])
            raise InputError(f"{where}: unknown key {key!r}; known keys are {known}")
    for name, group_class in GROUPS.items():
        top[name] = group_class(**groups[name])
    return from_mapping(EnvConfig, top, where, own_reader=False)


def _put(into: dict[str, Any], group: type, name: str, value: Any, where: str) -> None:
    """Set field ``name`` of ``group`` in ``into``, checked against its type."""
    hints = typing.get_type_hints(group)
    if name not in hints:
        raise InputError(f"{where}: unknown field; {group.__name__} has {', '.join(hints)}")
    if name in into:
        raise InputError(f"{where}: given twice (by its flat name and in its group)")
    into[name] = coerce(hints[name], value, where)
