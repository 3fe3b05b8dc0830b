"""``dwa`` on the unicycle: the dynamic window in velocity space (Fox, Burgard and Thrun, 1997).

The paper's method, on the robot it was made for. Each control period:

1. **The dynamic window**: the velocities ``(v, omega)`` the robot can reach within one period
   from its current velocity under its acceleration limits, intersected with its speed limits,
   sampled on a ``v_samples`` x ``omega_samples`` grid (the granted command is then exactly the
   sample: it lies within the limits).
2. **Admissible velocities**: each sample, held for ``sim_time`` seconds, drives a circular
   arc; its distance to the first collision, ``dist``, is the exact swept test
   (:func:`navbench.arcs.arc_travel`) against what the method knows. A sample is admissible when
   the robot could still brake before that collision: ``v <= sqrt(2 dist a_max)``, with one
   period's travel and a small margin kept too.
3. **The objective** ``G = heading_weight * goal + clearance_weight * dist + velocity_weight *
   vel``, each term normalised to ``[0, 1]``: ``goal`` is the progress the arc's end makes
   toward the goal over the most one can make, measured by the navigation function of the
   known map (the geodesic distance to the goal, the global dynamic window of Brock and
   Khatib, 1999) or, on a sensed map, by the straight distance; ``dist`` the arc's free length
   over its greatest; ``vel`` the speed over ``v_max``. The best admissible sample is
   commanded; with none, the robot brakes and turns toward the goal.

It knows what the primitives' ``dwa`` knows (:mod:`navbench.controllers.dwa`): the static map
(with its navigation function) unless the map is sensed, and the points its rays hit now.
Settings are in metres and seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navbench.arcs import arc_end, arc_travel
from navbench.env.config import EnvConfig
from navbench.validation import check_count, check_non_negative, check_positive


@dataclass(frozen=True)
class WindowSettings:
    """The velocity-space dynamic window's settings."""

    sim_time: float = 1.5
    """Seconds each sampled velocity is held to score it."""
    v_samples: int = 7
    """Linear velocities sampled across the window."""
    omega_samples: int = 15
    """Angular velocities sampled across the window."""
    heading_weight: float = 1.0
    """Weight of the progress toward the goal."""
    clearance_weight: float = 0.2
    """Weight of the arc's free length."""
    velocity_weight: float = 0.1
    """Weight of the speed."""
    margin: float = 0.01
    """Room (m) kept beyond one period's travel and the braking distance."""

    def __post_init__(self) -> None:
        check_positive("dwa.sim_time", self.sim_time)
        for name in ("v_samples", "omega_samples"):
            check_count(f"dwa.{name}", getattr(self, name), minimum=2)
        for name in ("heading_weight", "clearance_weight", "velocity_weight", "margin"):
            check_non_negative(f"dwa.{name}", getattr(self, name))


class VelocityWindow:
    """Choose the unicycle's command by the dynamic window, given what is known now.

    Args:
        config: The environment configuration (limits, period, scale).
        radius: The robot's radius, px.
        arena: The arena's width and height, px.
        to_goal: The goal term's distance of a point (the navigation function, or straight).
        settings: The window's settings.
    """

    def __init__(
        self,
        config: EnvConfig,
        radius: float,
        arena: tuple[float, float],
        to_goal: object,
        settings: WindowSettings | None = None,
    ) -> None:
        self.config = config
        self.radius = radius
        self.arena = arena
        self.to_goal = to_goal
        self.settings = settings or WindowSettings()
        self.scored = 0
        px = 1.0 / config.metres_per_px
        self._v_min, self._v_max = config.v_min * px, config.v_max * px
        self._accel = config.a_max * px
        self._margin = self.settings.margin * px
        #: The farthest an arc of the window reaches, px: its top speed held for sim_time.
        self.reach = max(abs(self._v_min), self._v_max) * self.settings.sim_time

    def window(self, velocity: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        """The sampled linear (px/s) and angular (rad/s) velocities reachable in one period
        from ``velocity``."""
        cfg, s = self.config, self.settings
        v, omega = velocity
        reach_v, reach_w = self._accel * cfg.dt, cfg.alpha_max * cfg.dt
        low_v, high_v = max(self._v_min, v - reach_v), min(self._v_max, v + reach_v)
        low_w = max(-cfg.omega_max, omega - reach_w)
        high_w = min(cfg.omega_max, omega + reach_w)
        return np.linspace(low_v, high_v, s.v_samples), np.linspace(low_w, high_w, s.omega_samples)

    def choose(
        self,
        pose: tuple[float, float, float],
        velocity: tuple[float, float],
        obstacles: np.ndarray,
    ) -> tuple[float, float]:
        """The best admissible ``(v, omega)`` (px/s, rad/s), or a brake and a turn toward the
        goal when none is admissible."""
        s = self.settings
        x, y, heading = pose
        here = self.to_goal(x, y)
        longest = self._v_max * s.sim_time
        best, choice = -math.inf, None
        speeds, rates = self.window(velocity)
        for v in speeds:
            for omega in rates:
                self.scored += 1
                scored = self._score(x, y, heading, v, omega, obstacles, here, longest)
                if scored > best:
                    best, choice = scored, (float(v), float(omega))
        if choice is None:
            gx, gy = self._goal_direction(x, y)
            side = math.remainder(math.atan2(gy, gx) - heading, 2 * math.pi)
            return speeds[0], float(rates[-1] if side > 0 else rates[0])
        return choice

    def _score(self, x, y, heading, v, omega, obstacles, here, longest) -> float:
        """The objective of holding ``(v, omega)``, or ``-inf`` when it is not admissible."""
        cfg, s = self.config, self.settings
        sign = -1.0 if v < 0 else 1.0
        mx, my = sign * math.cos(heading), sign * math.sin(heading)
        length = abs(v) * s.sim_time
        kappa = omega / abs(v) if v != 0 else 0.0
        if length > 0:
            free = arc_travel(x, y, mx, my, kappa, length, self.radius, obstacles,
                              obstacles.shape[0], *self.arena)  # fmt: skip
            need = abs(v) * cfg.dt + v * v / (2.0 * self._accel) + self._margin
            if free < need:
                return -math.inf  # it could not brake before the collision
            ex, ey, _, _ = arc_end(x, y, mx, my, kappa, min(free, length))
        else:
            free, ex, ey = math.inf, x, y
        progress = (here - self.to_goal(ex, ey)) / longest
        room = min(free, longest) / longest
        return (
            s.heading_weight * progress
            + s.clearance_weight * room
            + s.velocity_weight * v / self._v_max
        )

    def _goal_direction(self, x: float, y: float) -> tuple[float, float]:
        # The way the goal term falls fastest, by central differences of a px.
        return (
            self.to_goal(x - 1.0, y) - self.to_goal(x + 1.0, y),
            self.to_goal(x, y - 1.0) - self.to_goal(x, y + 1.0),
        )
