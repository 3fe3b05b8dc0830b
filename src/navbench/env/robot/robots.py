"""Named robots and lidars: published limits, as settings an environment mapping can name.

An environment mapping (a benchmark file's ``env`` section, ``--env``, a training domain) may
say ``robot = "NAME"`` and ``lidar = "NAME"``; their fields are filled in beneath the ones the
mapping sets itself (:func:`expand_presets`), so ``--env robot=turtlebot3_burger
lidar=ust_10lx v_max=0.15`` is a Burger with a Hokuyo, slowed down. Ranges are in metres and
become px by the mapping's ``metres_per_px``.

The unicycle's defaults (:class:`~navbench.env.config.EnvConfig`) are ``turtlebot3_burger``:
ROBOTIS's TurtleBot3 Burger, the reference robot of ROS 2's Nav2 tutorials. Its speed limits are
ROBOTIS's specification (0.22 m/s, 2.84 rad/s); its acceleration limits are those of its Nav2
controller settings (2.5 m/s^2, 3.2 rad/s^2, the ROS navigation stack's defaults). Its footprint,
138 x 178 mm, fits the 12 px robot at 1 cm per px (a 0.12 m circle).

``jackal``: Clearpath's Jackal, BARN's robot, at the limits of BARN's published move_base DWA
baseline (``max_vel_x`` 0.5 m/s, ``max_vel_theta`` 1.57 rad/s, ``acc_lim_x`` 10 m/s^2,
``acc_lim_theta`` 20 rad/s^2): the baseline navbench's rows are set beside ran there, though the
Jackal itself reaches 2.0 m/s (BARN's score divides by that). ``min_vel_x`` 0.1 is the DWA's
sampling floor, not the robot's: the preset lets it stop (``v_min`` 0). Its footprint, 0.42 x
0.33 m, is BARN's scenarios' disc to choose (``navbench scenarios from-barn --robot-radius``,
0.165 m by default: the inscribed disc). Its lidar, ``jackal_lms1xx``: 270 degrees in 720
beams (the scan BARN's learned baselines observe), 20 m (a SICK LMS111's range).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from navbench.errors import InputError

#: Each robot's fields of :class:`~navbench.env.config.EnvConfig`.
ROBOTS: dict[str, dict[str, Any]] = {
    "turtlebot3_burger": {
        "action": "unicycle",
        "v_min": 0.0,
        "v_max": 0.22,
        "omega_max": 2.84,
        "a_max": 2.5,
        "alpha_max": 3.2,
    },
    "jackal": {
        "action": "unicycle",
        "v_min": 0.0,
        "v_max": 0.5,
        "omega_max": 1.57,
        "a_max": 10.0,
        "alpha_max": 20.0,
    },
}

#: Each lidar's field of view (rad), beams and range (m).
LIDARS: dict[str, dict[str, float]] = {
    # The thesis's 24 rays over a full turn, 240 px at 1 cm per px.
    "thesis": {"lidar_fov": 2 * math.pi, "n_rays": 24, "range_m": 2.4},
    # The TurtleBot3's LDS-01: a full turn at 1 degree, 3.5 m.
    "lds_01": {"lidar_fov": 2 * math.pi, "n_rays": 360, "range_m": 3.5},
    # Hokuyo UST-10LX: 270 degrees at 0.25 degree (1081 beams), 10 m.
    "ust_10lx": {"lidar_fov": math.radians(270), "n_rays": 1081, "range_m": 10.0},
    # The Jackal's in BARN: 270 degrees in 720 beams, 20 m (a SICK LMS111's range).
    "jackal_lms1xx": {"lidar_fov": math.radians(270), "n_rays": 720, "range_m": 20.0},
}


def preset_action(robot: Any) -> str | None:
    """The robot kind of the named robot ``robot`` (``None`` for no name, or one not known)."""
    preset = ROBOTS.get(robot) if isinstance(robot, str) else None
    return preset["action"] if preset else None


def expand_presets(settings: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``settings`` with its ``robot`` and ``lidar`` names replaced by their fields (the
    mapping's own fields win).

    Raises:
        InputError: naming ``where`` and the unknown name.
    """
    expanded = dict(settings)
    # A name is a preset; a mapping is the configuration's group of that name.
    robot = expanded.pop("robot") if isinstance(expanded.get("robot"), str) else None
    lidar = expanded.pop("lidar") if isinstance(expanded.get("lidar"), str) else None
    base: dict[str, Any] = {}
    if robot is not None:
        base.update(_named(ROBOTS, robot, f"{where}.robot"))
        action = expanded.get("action", base["action"])
        if action != base["action"]:
            raise InputError(
                f"{where}.robot={robot} is a {base['action']} robot, and {where}.action="
                f"{action} contradicts it (the primitives are the thesis's robot, in px)"
            )
    if lidar is not None:
        fields = dict(_named(LIDARS, lidar, f"{where}.lidar"))
        scale = expanded.get("metres_per_px", 0.01)
        if not isinstance(scale, int | float) or scale <= 0:
            raise InputError(f"{where}.metres_per_px must be a positive number, got {scale!r}")
        fields["ray_range"] = fields.pop("range_m") / scale
        base.update(fields)
    return {**base, **expanded}


def _named(table: Mapping[str, Any], name: Any, where: str) -> Mapping[str, Any]:
    if name not in table:
        raise InputError(f"{where} must be one of {', '.join(sorted(table))}, got {name!r}")
    return table[name]
