"""Regulated Pure Pursuit: driving a plan with the unicycle's velocity commands.

On the unicycle robot (``EnvConfig.action = "unicycle"``) a planner's path is driven the way
Nav2 drives one, by Regulated Pure Pursuit (Macenski, Singh, Martin and Gines, "Regulated Pure
Pursuit for Robot Path Tracking", Autonomous Robots 2023). Each control period it

1. takes a *lookahead* distance that grows with the robot's speed (``lookahead_time`` seconds
   of travel, clamped to ``[min_lookahead, max_lookahead]``) and the *carrot*, the first point
   of the plan, beyond the progress made so far, that far from the robot;
2. steers on the arc through the carrot: curvature ``2 y / d^2``, with ``y`` the carrot's
   lateral offset in the robot's frame and ``d`` its distance; a carrot more than
   ``rotate_min_angle`` off the heading is first faced by turning in place;
3. regulates the speed: by *curvature* (arcs tighter than ``regulated_min_radius`` slow the
   robot in proportion), by *proximity* (closer than ``proximity_distance`` to an obstacle, in
   proportion to the clearance), never below ``regulated_min_speed``, and on the final
   approach to the goal;
4. checks the arc ahead for collision: the command the base will grant (the controller knows
   the robot's acceleration limits and reads its velocity, as odometry gives it) must leave
   room to drive one period and then brake. Where it does not, the nearest curvature that
   does is taken, then a slower speed, then a turn in place; Nav2's controller would stop and
   report a failure there, which in a benchmark episode would only be a stall.

Like the primitives' tracker (:mod:`navbench.controllers.tracker`) it knows the map the planner
was given (or, for a planner of sensed maps, the points its rays hit) and the pose it is told.
Its settings are in metres and seconds, the unicycle's units (``metres_per_px``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from navbench.arcs import arc_travel
from navbench.env.config import EnvConfig
from navbench.env.layout import UNI_SPEED, UNI_TURN_RATE
from navbench.env.parameters import parameter_vector
from navbench.env.robot.unicycle import command_velocity
from navbench.geometry import clearance, disc_travel
from navbench.plans import PlanCourse
from navbench.scenarios import Scenario
from navbench.validation import check_non_negative, check_positive

#: Curvatures tried, beside the pursuit's own, when its arc is blocked (1/m, nearest first).
DETOURS = tuple(sign * k * 0.5 for k in range(1, 25) for sign in (1, -1))
#: Headings (rad from the carrot's direction) a blocked robot may turn to, nearest first.
ESCAPES = (0.0, *(sign * math.radians(5 * k) for k in range(1, 37) for sign in (1, -1)))
#: How near (rad) the escape heading a turn in place ends.
ESCAPE_TOLERANCE = math.radians(4)


@dataclass(frozen=True)
class PursuitSettings:
    """Regulated Pure Pursuit's settings (Nav2's names; metres, seconds, radians)."""

    lookahead_time: float = 1.5
    """Seconds of travel at the current speed the carrot is ahead."""
    min_lookahead: float = 0.15
    """The least lookahead, m."""
    max_lookahead: float = 0.6
    """The greatest lookahead, m."""
    regulated_min_radius: float = 0.4
    """Arcs of a smaller radius (m) slow the robot in proportion (Nav2's 0.9 is for its larger
    robots; on 40 development maps, random tasks, 0.9 / 0.4 / 0.2 m with the proximity at
    0.05 m gave time ratios 1.32 / 1.30 / 1.29, every map solved)."""
    regulated_min_speed: float = 0.1
    """The least speed (m/s) the regulation leaves (Nav2's is half its default speed, as this
    is of the Burger's)."""
    proximity_distance: float = 0.05
    """Clearance (m) under which the robot slows in proportion (0.1 m: time ratio 1.38 on
    the same maps)."""
    approach_distance: float = 0.3
    """Distance (m) to the goal under which the robot slows in proportion."""
    rotate_min_angle: float = 0.785
    """A carrot further off the heading (rad) is first faced by turning in place."""
    rotate_speed: float = 1.8
    """Angular velocity (rad/s) of a turn in place (at most the robot's own limit)."""
    braking_margin: float = 0.005
    """Room (m) the collision check keeps beyond one period's travel and the braking."""

    def __post_init__(self) -> None:
        for name in (
            "lookahead_time",
            "min_lookahead",
            "max_lookahead",
            "regulated_min_radius",
            "proximity_distance",
            "approach_distance",
            "rotate_speed",
        ):
            check_positive(f"pursuit.{name}", getattr(self, name))
        for name in ("regulated_min_speed", "rotate_min_angle", "braking_margin"):
            check_non_negative(f"pursuit.{name}", getattr(self, name))


class RegulatedPurePursuit:
    """Follow ``path`` in ``scenario`` on the unicycle: ``act(pose, velocity)`` gives the next
    action ``(a, b)`` in ``[-1, 1]^2``.

    Args:
        path: Waypoints of the robot's centre (px), from the start toward the goal.
        scenario: The map the plan was made for.
        config: The environment configuration (the unicycle's limits, the scale).
        settings: The pursuit's settings.
        obstacles: The boxes ``(x0, y0, x1, y1)`` the collision check sees (default: the
            scenario's; a planner of sensed maps passes the points its rays hit).
    """

    def __init__(
        self,
        path: Sequence[tuple[float, float]],
        scenario: Scenario,
        config: EnvConfig,
        settings: PursuitSettings | None = None,
        obstacles: np.ndarray | None = None,
    ) -> None:
        self.config = config
        self.scenario = scenario
        self.settings = settings or PursuitSettings()
        self.params = parameter_vector(config)
        self._course = PlanCourse(path, scenario.goal)
        #: The heading a blocked robot turns to before it drives on (``None``: pursuing).
        self._escape: float | None = None
        self.shield(scenario.boxes if obstacles is None else obstacles)
        self._px = 1.0 / config.metres_per_px  # px per metre

    def shield(self, obstacles: np.ndarray) -> None:
        """Check the arcs ahead against ``obstacles`` (boxes) from now on."""
        self._boxes = np.ascontiguousarray(obstacles, dtype=np.float64).reshape(-1, 4)

    # -- the control law ---------------------------------------------------------------

    def act(
        self, pose: tuple[float, float, float], velocity: tuple[float, float] = (0.0, 0.0)
    ) -> np.ndarray:
        """The command for the robot at ``pose`` moving at ``velocity`` (px/s, rad/s)."""
        x, y, heading = pose
        s, p = self.settings, self._px
        lookahead = min(max(abs(velocity[0]) * s.lookahead_time, s.min_lookahead * p),
                        s.max_lookahead * p)  # fmt: skip
        cx, cy = self._carrot(x, y, lookahead)
        if self._escape is not None:
            return self._escaping(pose, velocity, math.atan2(cy - y, cx - x))
        dx, dy = cx - x, cy - y
        ahead = dx * math.cos(heading) + dy * math.sin(heading)
        lateral = dy * math.cos(heading) - dx * math.sin(heading)
        distance2 = dx * dx + dy * dy
        if distance2 == 0.0:
            return self._action(0.0, 0.0)
        if abs(math.atan2(lateral, ahead)) > s.rotate_min_angle:
            return self._turn_in_place(math.atan2(lateral, ahead))
        curvature = 2.0 * lateral / distance2
        speed = self._regulated_speed(x, y, curvature)
        return self._checked(pose, velocity, speed, curvature, math.atan2(dy, dx))

    def _regulated_speed(self, x: float, y: float, curvature: float) -> float:
        """The speed (px/s) after the curvature, proximity and approach regulation."""
        s, p, cfg = self.settings, self._px, self.config
        top = cfg.v_max * p
        speed = top
        radius = 1.0 / abs(curvature) if curvature != 0.0 else math.inf
        if radius < s.regulated_min_radius * p:
            speed *= radius / (s.regulated_min_radius * p)
        room = clearance(x, y, self.scenario.robot_radius, self._boxes, self._boxes.shape[0],
                         self.scenario.arena_width, self.scenario.arena_height)  # fmt: skip
        if room < s.proximity_distance * p:
            speed *= max(room, 0.0) / (s.proximity_distance * p)
        gx, gy = self.scenario.goal
        to_goal = math.hypot(gx - x, gy - y)
        if to_goal < s.approach_distance * p:
            speed *= to_goal / (s.approach_distance * p)
        return min(max(speed, s.regulated_min_speed * p), top)

    def _checked(
        self,
        pose: tuple[float, float, float],
        velocity: tuple[float, float],
        speed: float,
        curvature: float,
        aim: float,
    ) -> np.ndarray:
        """The command nearest the pursuit's whose granted arc leaves room to brake: its own
        curvature, then the detours nearest it, at its speed and then at half of it; else the
        robot turns in place to the free heading nearest the carrot's direction ``aim``."""
        p = self._px
        for v in (speed, 0.5 * speed):
            for bend in (0.0, *DETOURS):
                k = curvature + bend / p
                omega = min(max(v * k, -self.config.omega_max), self.config.omega_max)
                if self._free(pose, velocity, v, omega):
                    return self._action(v, omega)
        self._escape = self._free_heading(pose, aim)
        return self._escaping(pose, velocity, aim)

    def _free_heading(self, pose: tuple[float, float, float], aim: float) -> float:
        """The heading nearest ``aim`` along which a slow straight run is clear (the aim
        itself when none is)."""
        x, y, _ = pose
        slow = self.settings.regulated_min_speed * self._px
        need = slow * self.config.dt + self.settings.braking_margin * self._px
        for turn in ESCAPES:
            h = aim + turn
            free = disc_travel(x, y, math.cos(h), math.sin(h), self.scenario.robot_radius,
                               self._boxes, self._boxes.shape[0], self.scenario.arena_width,
                               self.scenario.arena_height)  # fmt: skip
            if free > need:
                return h
        return aim

    def _escaping(
        self, pose: tuple[float, float, float], velocity: tuple[float, float], aim: float
    ) -> np.ndarray:
        """Turn in place to the escape heading, then drive straight off slowly; the pursuit
        resumes once that run is clear (or the heading is reached and is not)."""
        error = math.remainder(self._escape - pose[2], 2 * math.pi)
        if abs(error) > ESCAPE_TOLERANCE:
            return self._turn_in_place(error)
        self._escape = None
        slow = self.settings.regulated_min_speed * self._px
        if self._free(pose, velocity, slow, 0.0):
            return self._action(slow, 0.0)
        return self._turn_in_place(math.remainder(aim - pose[2], 2 * math.pi))

    def _turn_in_place(self, error: float) -> np.ndarray:
        """Stop and turn by ``error`` (rad): at the rotation speed, slowed as the target
        nears so that the angular acceleration limit can stop the turn on it."""
        cfg = self.config
        rate = min(self.settings.rotate_speed, cfg.omega_max, abs(error) / cfg.dt,
                   math.sqrt(2.0 * cfg.alpha_max * abs(error)))  # fmt: skip
        return self._action(max(cfg.v_min, 0.0) * self._px, math.copysign(rate, error))

    def _free(
        self,
        pose: tuple[float, float, float],
        velocity: tuple[float, float],
        v: float,
        omega: float,
    ) -> bool:
        """Whether the command ``(v, omega)`` (px/s, rad/s), as the base will grant it from
        ``velocity``, drives one period and can then brake, clear of every obstacle."""
        brakes = Brakes(self.config, self.scenario, self.config.a_max * self._px,
                        self.settings.braking_margin * self._px, self.params)  # fmt: skip
        return brakes.clear(pose, velocity, self._action(v, omega), self._boxes)

    def _action(self, v: float, omega: float) -> np.ndarray:
        return velocity_action(self.config, v, omega)

    # -- the carrot ----------------------------------------------------------------------

    def _carrot(self, x: float, y: float, lookahead: float) -> tuple[float, float]:
        """The first point of the plan, beyond the progress so far, ``lookahead`` px from the
        robot (the goal if none is that far)."""
        p = np.array([x, y])
        course = self._course
        course.advance(p, 2 * lookahead)
        points = course.points
        first = max(int(np.searchsorted(course.cum, course.progress, side="right")) - 1, 0)
        for j in range(first, len(course.seg_len)):
            point = _circle_exit(p, points[j], points[j + 1], lookahead)
            if point is not None:
                return point
        return float(points[-1, 0]), float(points[-1, 1])


@dataclass(frozen=True)
class Brakes:
    """The check a controller of the unicycle makes of a command: the arc the base will grant
    for it, from the robot's velocity, must drive one period and then brake to a stop, ``margin``
    px short of every obstacle."""

    config: EnvConfig
    scenario: Scenario
    accel: float
    """The linear acceleration limit, px/s^2."""
    margin: float
    params: np.ndarray
    """The step's parameter vector, which the granted command is computed from."""

    def clear(
        self,
        pose: tuple[float, float, float],
        velocity: tuple[float, float],
        command: np.ndarray,
        boxes: np.ndarray,
    ) -> bool:
        """Whether ``command`` (the action ``(a, b)``) passes, from ``velocity`` (px/s, rad/s)
        at ``pose``, against ``boxes``."""
        v, omega = command_velocity(command[0], command[1], velocity[0], velocity[1], self.params)
        if v <= 0.0:
            return True  # turning in place never touches anything that stands still
        need = v * self.config.dt + v * v / (2.0 * self.accel) + self.margin
        x, y, heading = pose
        scenario = self.scenario
        free = arc_travel(x, y, math.cos(heading), math.sin(heading), omega / v, need,
                          scenario.robot_radius, boxes, boxes.shape[0],
                          scenario.arena_width, scenario.arena_height)  # fmt: skip
        return free > need


def velocity_action(config: EnvConfig, v: float, omega: float) -> np.ndarray:
    """The unicycle's action ``(a, b)`` that commands ``(v, omega)`` (px/s, rad/s)."""
    span = (config.v_max - config.v_min) / config.metres_per_px
    a = 2.0 * (v - config.v_min / config.metres_per_px) / span - 1.0
    return np.array([min(max(a, -1.0), 1.0), min(max(omega / config.omega_max, -1.0), 1.0)])


def observed_velocity(observation: np.ndarray, config: EnvConfig) -> tuple[float, float]:
    """The unicycle's ``(v, omega)`` (px/s, rad/s) as its observation gives it (odometry)."""
    return (
        float(observation[UNI_SPEED]) * config.speed_px,
        float(observation[UNI_TURN_RATE]) * config.omega_max,
    )


def _circle_exit(
    centre: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float
) -> tuple[float, float] | None:
    """Where the segment ``a -> b`` leaves the circle (its last crossing), if it ends outside."""
    d = b - a
    f = a - centre
    qa = float(d @ d)
    if qa == 0.0 or float((b - centre) @ (b - centre)) < radius * radius:
        return None
    qb = 2.0 * float(f @ d)
    qc = float(f @ f) - radius * radius
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return None
    t = (-qb + math.sqrt(disc)) / (2.0 * qa)
    if not 0.0 <= t <= 1.0:
        return None
    return float(a[0] + t * d[0]), float(a[1] + t * d[1])
