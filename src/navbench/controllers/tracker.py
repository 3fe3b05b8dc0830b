"""Driving a plan with the robot's three motion primitives.

Planners are measured *executed*, under the same dynamics as a learned policy: the tracker turns
a geometric plan into actions, one step at a time, through the same episode loop a policy runs
in. Like the planner, it knows the map and the robot's exact pose (a planner is assumed to be
localised; the observation's float32 position is too coarse to slide along an obstacle at zero
clearance). It is a pure-pursuit follower on a quantised heading: it aims at the point of the
plan ``lookahead`` px beyond its closest point, and of the headings it can reach by whole turns
it picks the one nearest that aim for which a forward step is collision-free (it knows the map,
as the planner did). It drives forward when it faces that heading and turns toward it otherwise.
So it never drives into an obstacle; where a plan hugs a corner more tightly than the discrete
headings allow, it swings a little wide instead.

Pure pursuit on quantised headings zig-zags: where the plan runs between two headings it turns
back and forth, many steps more than the fewest the primitives allow. So where motion is exact
and the map static (:func:`make_tracker`), a plan is first *refined*: a lattice search over the
primitives finds few steps that keep the robot's centre within 12 px of the plan
(:func:`navbench.planners.lattice.refine`), and the tracker replays them. How many steps each
way takes is measured by ``benchmarks/steps_gap.py`` (quoted in :mod:`navbench.planners.lattice`).
The pursuit follower drives wherever the replay cannot: under motion or pose noise, among
moving obstacles, when the refinement finds no way, or if the robot is ever not where the
replay expects it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from navbench.controllers.pure_pursuit import RegulatedPurePursuit
from navbench.env.config import EnvConfig
from navbench.geometry import SAFETY, disc_travel
from navbench.planners import lattice
from navbench.plans import PlanCourse
from navbench.scenarios import Scenario


class PathTracker:
    """Follow ``path`` in ``scenario``: ``act(pose)`` gives the next action.

    Args:
        path: Waypoints of the robot's centre, from the start toward the goal.
        scenario: The map the plan was made for.
        config: The environment configuration (step, turn angle, ray range).
        lookahead: Distance along the plan, beyond the robot's closest point, to aim at.
        obstacles: The boxes ``(x0, y0, x1, y1)`` its collision shield checks (default: the
            scenario's; a planner of sensed maps passes the points its rays hit).
    """

    def __init__(
        self,
        path: Sequence[tuple[float, float]],
        scenario: Scenario,
        config: EnvConfig | None = None,
        lookahead: float = 18.0,
        obstacles: np.ndarray | None = None,
    ) -> None:
        self.config = config or EnvConfig()
        self.scenario = scenario
        self.lookahead = lookahead
        self._course = PlanCourse(path, scenario.goal)
        # The shield checks the map's boxes, or what the planner knows of them.
        self._boxes = np.ascontiguousarray(scenario.boxes if obstacles is None else obstacles)
        turns = math.ceil(math.pi / self.config.turn_angle)
        self._turns = list(range(-turns, turns + 1))

    def shield(self, obstacles: np.ndarray) -> None:
        """Check forward steps against ``obstacles`` (boxes) from now on."""
        self._boxes = np.ascontiguousarray(obstacles, dtype=np.float64).reshape(-1, 4)

    def act(
        self, pose: tuple[float, float, float], velocity: tuple[float, float] | None = None
    ) -> int:
        """The action for the robot at ``pose`` = ``(x, y, heading)`` (the primitives have no
        velocity: ``velocity`` is there for the one signature every tracker shares)."""
        x, y, heading = pose
        tx, ty = self._target(x, y)
        aim = math.atan2(ty - y, tx - x)
        cfg = self.config
        # The heading nearest the aim for which a forward step is free. Fewer turns win near
        # ties, so that the choice is stable step to step (an exact tie goes to the turn listed
        # first: the sort is stable). The candidates are tried nearest first, so the costlier
        # collision test runs only until one passes.
        scores = [
            abs(math.remainder(heading + k * cfg.turn_angle - aim, 2 * math.pi)) + 1e-9 * abs(k)
            for k in self._turns
        ]
        best_turn = None
        for i in sorted(range(len(scores)), key=scores.__getitem__):
            h = heading + self._turns[i] * cfg.turn_angle
            room = disc_travel(
                x,
                y,
                math.cos(h),
                math.sin(h),
                self.scenario.robot_radius,
                self._boxes,
                self._boxes.shape[0],
                self.scenario.arena_width,
                self.scenario.arena_height,
            )
            if room > cfg.forward_step + SAFETY:
                best_turn = self._turns[i]
                break
        if best_turn is None:
            # Boxed in on every heading: turn toward the aim and let the episode run out.
            return 1 if math.remainder(aim - heading, 2 * math.pi) > 0 else 2
        if best_turn == 0:
            return 0
        return 1 if best_turn > 0 else 2

    def _target(self, x: float, y: float) -> tuple[float, float]:
        """The plan's point ``lookahead`` px beyond the closest point at or after the progress
        made so far (progress never goes back, so loops in a plan are followed in order)."""
        course = self._course
        # Only look ahead of the progress so far, and not further than one lookahead beyond it.
        course.advance(np.array([x, y]), 2 * self.lookahead)
        points, cum, seg_len = course.points, course.cum, course.seg_len
        s = min(course.progress + self.lookahead, cum[-1])
        j = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg_len) - 1)
        u = 0.0 if seg_len[j] == 0 else (s - cum[j]) / seg_len[j]
        point = points[j] + u * (points[j + 1] - points[j])
        return float(point[0]), float(point[1])


class ReplayTracker:
    """Replay the actions of a refined plan; hand over to ``fallback`` (for good) the moment
    the robot is not where the replay put it."""

    def __init__(
        self, refined: lattice.LatticePlan, start: tuple[float, float], fallback: PathTracker
    ) -> None:
        self.actions = refined.actions
        self.expected = np.vstack([np.asarray(start, dtype=np.float64), refined.centres])
        self.fallback = fallback
        self.next = 0

    def act(
        self, pose: tuple[float, float, float], velocity: tuple[float, float] | None = None
    ) -> int:
        i = self.next
        if i < self.actions.shape[0]:
            ex, ey = self.expected[i]
            if abs(pose[0] - ex) <= 1e-6 and abs(pose[1] - ey) <= 1e-6:
                self.next += 1
                return int(self.actions[i])
            self.next = self.actions.shape[0]
        return self.fallback.act(pose)


def follower(
    path: Sequence[tuple[float, float]],
    scenario: Scenario,
    config: EnvConfig,
    obstacles: np.ndarray | None = None,
) -> PathTracker | RegulatedPurePursuit:
    """The follower of a plan, its collision check on ``obstacles`` (default: the
    scenario's): Regulated Pure Pursuit for a robot of velocity commands, the pure-pursuit
    follower on the primitives."""
    if config.kind.continuous:
        return RegulatedPurePursuit(path, scenario, config, obstacles=obstacles)
    return PathTracker(path, scenario, config, obstacles=obstacles)


def make_tracker(
    path: Sequence[tuple[float, float]], scenario: Scenario, config: EnvConfig
) -> PathTracker | ReplayTracker | RegulatedPurePursuit:
    """The tracker of a planner's ``path``: on the unicycle, Regulated Pure Pursuit; on the
    primitives, its lattice refinement replayed where motion is exact, the map static and the
    pose exact, else the pure-pursuit follower."""
    if config.kind.continuous:
        return RegulatedPurePursuit(path, scenario, config)
    pursuit = PathTracker(path, scenario, config)
    if config.pose_noise > 0 or not lattice.exact_motion(config):
        return pursuit
    refined = lattice.refine(np.asarray(path, dtype=np.float64), scenario, config)
    if not refined.found:
        return pursuit
    return ReplayTracker(refined, scenario.start, pursuit)
