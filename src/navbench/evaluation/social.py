"""The social metrics of an episode among pedestrians (``docs/metrics.md`` gives the formulas).

Measured step by step by the episode loop, for every method alike:

- ``min_pedestrian_distance``: the least distance from the robot's surface to a pedestrian's
  over the whole episode, each step's closest approach (px; metres on the unicycle's rows), as
  CrowdNav takes it: over a step both move at constant velocity, the robot along a straight
  line (the primitives) or its arc (the unicycle), so the closest approach is closed-form on a
  line and found by a fine grid and golden-section refinement on an arc;
- ``personal_space_share``: the share of the episode's time the robot spent nearer than the
  personal-space radius (the evaluation's ``personal_space_m``, 0.5 m by default) to a
  pedestrian (exact on a line, on :data:`ARC_SAMPLES` points of an arc), and
  ``personal_space_entries_per_s``: how often it entered a pedestrian's personal space, per
  second of the episode; ``personal_space_steps`` counts the steps that ended inside it (a raw
  count, which the episode's length confounds);
- ``pedestrian_collisions``: 1 when the episode ended in contact with a pedestrian, else 0;
- ``time_to_goal``: seconds to the goal on success (steps times the control period);
- ``pedestrian_delay_s``: how much later the pedestrians reach their first goals than in the
  same scenario without the robot (run beside the episode: the same starts, goals and model,
  stepped in lockstep, ``pedestrians_see_robot = false``), the mean over every pedestrian,
  each arrival censored at the episode's end (one that arrives in neither run has no delay);
  defined on every episode, and exactly 0 where the pedestrians do not see the robot (they
  walk the same motions).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from navbench.env.settings import EVALUATION_KEYS
from navbench.env.world.crowd import Crowd
from navbench.env.world.people import clipped

#: The personal-space radius in metres by default (Hall's personal distance begins at 0.45 m).
PERSONAL_SPACE_M = EVALUATION_KEYS["personal_space"]
#: Points of a step's arc on which its closest approach is bracketed (then refined) and its
#: time inside personal space counted.
ARC_SAMPLES = 65
#: Golden-section iterations refining an arc's closest approach (the bracket shrinks by 0.618
#: each: 40 leave it under 1e-8 of the step).
REFINEMENTS = 40


@dataclasses.dataclass
class SocialTrack:
    """What the episode loop measures of the pedestrians, step by step."""

    robot_radius: float
    person_radius: float
    personal_space_px: float
    crowd: Crowd
    alone: Crowd | None
    pose: tuple[float, float, float]
    """The robot's pose where the step began."""
    people: np.ndarray
    """The pedestrians' centres where the step began."""
    gaps: list[float] = dataclasses.field(default_factory=list)
    """Each step's end: the least surface distance to a pedestrian."""
    closest: list[float] = dataclasses.field(default_factory=list)
    """Each step's closest approach (surface distance)."""
    inside: float = 0.0
    """Steps' worth of time spent inside someone's personal space."""
    entries: int = 0
    """Entries into someone's personal space."""
    was_inside: bool = False

    @classmethod
    def of(cls, env: Any, personal_space_m: float = PERSONAL_SPACE_M) -> SocialTrack | None:
        """The track for ``env``'s episode (just reset), with a personal space of
        ``personal_space_m`` metres; ``None`` without pedestrians."""
        config = env.config
        crowd = env.crowd
        if crowd is None:
            return None
        alone = Crowd(env.scenario, config, see_robot=False) if crowd.see_robot else None
        track = cls(
            env.scenario.robot_radius,
            config.pedestrian_radius_px,
            personal_space_m / config.metres_per_px,
            crowd,
            alone,
            env.pose,
            env.pedestrians,
        )
        if len(track.people):  # a start inside someone's space is no entry
            x, y, _ = track.pose
            nearest = np.hypot(track.people[:, 0] - x, track.people[:, 1] - y).min()
            surface = track.robot_radius + track.person_radius
            track.was_inside = bool(nearest - surface < track.personal_space_px)
        return track

    def add(self, env: Any) -> None:
        """One step: the robot's distance to the pedestrians over it, and the run without it."""
        x, y, _ = env.pose
        people = env.pedestrians
        if len(people):
            nearest = float(np.hypot(people[:, 0] - x, people[:, 1] - y).min())
            self.gaps.append(nearest - self.robot_radius - self.person_radius)
            if people.shape == self.people.shape:
                self._over_step(env.pose, people)
            else:  # a crowd that changed its size: the step's end is all there is
                self.closest.append(self.gaps[-1])
        self.pose, self.people = env.pose, people
        if self.alone is not None:
            step_without_robot(self.alone, env.scenario)

    def _over_step(self, end: tuple[float, float, float], people: np.ndarray) -> None:
        """The step's closest approach, time inside personal space and entry into it."""
        surface = self.robot_radius + self.person_radius
        reach = self.personal_space_px + surface  # between centres
        closest, distances = step_distances(self.pose, end, self.people, people)
        self.closest.append(closest - surface)
        if on_a_line(self.pose, end):  # the exact share of the step spent inside
            self.inside += line_share_inside(self.pose, end, self.people, people, reach)
        else:  # an arc: the share of its sampled instants inside someone's space
            self.inside += float((distances < reach).any(axis=1).mean())
        if closest < reach and not self.was_inside:
            self.entries += 1
        self.was_inside = self.gaps[-1] < self.personal_space_px

    def metrics(self, steps: int, outcome: str, collided_with: str | None, dt: float) -> dict:
        """The episode's social metrics after ``steps`` steps ending in ``outcome``."""
        seconds = steps * dt
        return {
            "min_pedestrian_distance": min(self.closest) if self.closest else None,
            "personal_space_steps": sum(g < self.personal_space_px for g in self.gaps),
            "personal_space_share": self.inside / steps if steps else None,
            "personal_space_entries_per_s": self.entries / seconds if seconds else None,
            "pedestrian_collisions": int(outcome == "collision" and collided_with == "pedestrian"),
            "time_to_goal": steps * dt if outcome == "goal" else None,
            "pedestrian_delay_s": self._delay(steps, dt),
        }

    def _delay(self, steps: int, dt: float) -> float:
        """The mean delay over every pedestrian, arrivals censored at the episode's end."""
        if self.alone is None:
            return 0.0  # the pedestrians do not see the robot: they walk the same motions
        arrivals = zip(self.crowd.ways.arrived, self.alone.ways.arrived, strict=True)
        delays = [
            ((steps if walked is None else walked) - (steps if alone is None else alone)) * dt
            for walked, alone in arrivals
        ]
        return float(np.mean(delays)) if delays else 0.0


def _turn(start: tuple[float, float, float], end: tuple[float, float, float]) -> float:
    """The step's change of heading, wrapped to [-pi, pi)."""
    return float((end[2] - start[2] + np.pi) % (2 * np.pi) - np.pi)


def on_a_line(start: tuple[float, float, float], end: tuple[float, float, float]) -> bool:
    """Whether a step from pose ``start`` to ``end`` is straight (or no move at all): the
    primitives' every step, the unicycle's without a turn."""
    return (end[0], end[1]) == (start[0], start[1]) or abs(_turn(start, end)) < 1e-9


def _relative_motion(
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    people_start: np.ndarray,
    people_end: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """On a straight step, each pedestrian's offset to the robot at its start ``(P, 2)`` and
    its change over the step ``(P, 2)``: the offset at fraction t is ``q + t w``."""
    q = np.asarray(start[:2]) - people_start
    w = (np.asarray(end[:2]) - np.asarray(start[:2])) - (people_end - people_start)
    return q, w


def robot_positions(
    start: tuple[float, float, float], end: tuple[float, float, float], t: np.ndarray
) -> np.ndarray:
    """The robot's centre at fractions ``t`` of a step from ``start`` to ``end`` (poses),
    along the straight line or the circular arc that leaves ``start`` at its heading: the
    arc's turn is the change of heading, its chord the displacement (``(len(t), 2)``)."""
    x0, y0, heading = start
    dx, dy = end[0] - x0, end[1] - y0
    if on_a_line(start, end):
        return np.stack([x0 + t * dx, y0 + t * dy], axis=-1)
    turn = _turn(start, end)
    radius = float(np.hypot(dx, dy)) / (2 * np.sin(turn / 2))  # signed: positive turns left
    angle = heading + turn * t
    return np.stack(
        [
            x0 + radius * (np.sin(angle) - np.sin(heading)),
            y0 - radius * (np.cos(angle) - np.cos(heading)),
        ],
        axis=-1,
    )


def step_distances(
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    people_start: np.ndarray,
    people_end: np.ndarray,
) -> tuple[float, np.ndarray]:
    """The least centre distance from the robot to any pedestrian over a step (both moving at
    constant velocity, the robot on its line or arc), and the distances it is read from: on a
    line, each pedestrian's at its closest approach ``(P,)``; on an arc, every pedestrian's at
    :data:`ARC_SAMPLES` fractions of the step ``(ARC_SAMPLES, P)``."""
    if on_a_line(start, end):
        q, w = _relative_motion(start, end, people_start, people_end)
        ww = np.einsum("ij,ij->i", w, w)
        t = np.where(
            ww > 0, np.clip(-np.einsum("ij,ij->i", q, w) / np.where(ww > 0, ww, 1), 0, 1), 0
        )
        gaps = np.hypot(*(q + t[:, None] * w).T)
        return float(gaps.min()), gaps
    t = np.linspace(0.0, 1.0, ARC_SAMPLES)

    def distances(times: np.ndarray) -> np.ndarray:
        robot = robot_positions(start, end, times)  # (T, 2)
        people = people_start[None] + times[:, None, None] * (people_end - people_start)[None]
        return np.hypot(*(robot[:, None, :] - people).transpose(2, 0, 1))  # (T, P)

    sampled = distances(t)
    k, j = np.unravel_index(int(np.argmin(sampled)), sampled.shape)
    low, high = t[max(k - 1, 0)], t[min(k + 1, ARC_SAMPLES - 1)]
    ratio = (np.sqrt(5) - 1) / 2
    for _ in range(REFINEMENTS):
        a, b = high - ratio * (high - low), low + ratio * (high - low)
        da, db = distances(np.array([a, b]))[:, j]
        low, high = (low, b) if da < db else (a, high)
    refined = float(distances(np.array([(low + high) / 2]))[0, j])
    return min(refined, float(sampled.min())), sampled


def line_share_inside(
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    people_start: np.ndarray,
    people_end: np.ndarray,
    reach: float,
) -> float:
    """The share of a straight step the robot's centre spends within ``reach`` of some
    pedestrian's: each pedestrian's interval inside solves a quadratic; their union is
    measured."""
    q, w = _relative_motion(start, end, people_start, people_end)
    a = np.einsum("ij,ij->i", w, w)
    b = 2 * np.einsum("ij,ij->i", q, w)
    c = np.einsum("ij,ij->i", q, q) - reach * reach
    intervals = []
    for ak, bk, ck in zip(a.tolist(), b.tolist(), c.tolist()):
        if ak == 0.0:
            if ck < 0:
                intervals.append((0.0, 1.0))
            continue
        disc = bk * bk - 4 * ak * ck
        if disc <= 0:
            continue
        root = np.sqrt(disc)
        lo, hi = max((-bk - root) / (2 * ak), 0.0), min((-bk + root) / (2 * ak), 1.0)
        if lo < hi:
            intervals.append((lo, hi))
    covered, reach_end = 0.0, 0.0
    for lo, hi in sorted(intervals):
        lo = max(lo, reach_end)
        if hi > lo:
            covered += hi - lo
            reach_end = hi
    return float(covered)


def step_without_robot(crowd: Crowd, scenario: Any) -> None:
    """Advance a crowd that does not see the robot by one step, cut short at the static map as
    the compiled step cuts the environment's (:func:`navbench.env.world.people.clip_people`)."""
    moves = crowd.displacements(np.asarray(scenario.start, dtype=np.float64))
    boxes = scenario.boxes
    width, height = scenario.arena
    positions = crowd.positions.copy()
    for k, (dx, dy) in enumerate(moves.tolist()):
        x, y = positions[k]
        scale = clipped(x, y, dx, dy, crowd.radius, boxes, len(boxes), width, height)
        positions[k] = (x + dx * scale, y + dy * scale)
    crowd.moved_to(positions)
