"""The one result type every planner returns (the protocol it answers is
:class:`navbench.methods.PlannerMethod`), and the length of a plan to the goal disc."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

#: How a planning query can end. ``budget``: the planner stopped at its budget without a path;
#: ``no_path``: it proved (or decided) there is none; ``infeasible``: the exact solver proved no
#: path exists at all; ``error``: the planner raised.
PlanOutcome = Literal["planned", "no_path", "budget", "infeasible", "error"]


@dataclass(frozen=True)
class PlanResult:
    """What a planner reports about one query, before anything is executed."""

    outcome: PlanOutcome
    """``planned`` when a path was found, else why not."""
    path: tuple[tuple[float, float], ...] = ()
    """Waypoints of the robot's centre from the start to (into) the goal disc, in px."""
    planned_length: float | None = None
    """Length of ``path`` up to where it first enters the goal disc, in px."""
    nodes_expanded: int | None = None
    """Search effort; each planner's docstring says exactly what it counts."""
    collision_checks: int | None = None
    """Number of validity tests the planner made (of states, or of motions); each planner's
    docstring says which."""
    planning_time_s: float | None = None
    """Wall time of the query, as the planner measured it (an OMPL query: from its set-up, in
    its own process)."""
    reason: str | None = None
    """Why the query failed, in words; ``None`` on success."""
    details: dict[str, Any] = field(default_factory=dict)
    """Planner-specific extras (e.g. the exact solver's lower bound)."""

    @property
    def success(self) -> bool:
        return self.outcome == "planned"


def length_to_goal_disc(
    path: Sequence[tuple[float, float]], goal: tuple[float, float], goal_radius: float
) -> float:
    """Length of a polyline up to the point where it first enters the goal disc.

    The whole length when it never enters; 0 when it starts inside.
    """
    points = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if points.shape[0] == 0:
        return math.nan
    g = np.asarray(goal, dtype=np.float64)
    if np.linalg.norm(points[0] - g) <= goal_radius:
        return 0.0
    total = 0.0
    for a, b in itertools.pairwise(points):
        d = b - a
        seg = float(np.hypot(*d))
        # Smallest t in [0, 1] with |a + t d - g| = R, if the segment reaches the disc.
        f = a - g
        qa = float(d @ d)
        qb = 2.0 * float(f @ d)
        qc = float(f @ f) - goal_radius * goal_radius
        disc = qb * qb - 4 * qa * qc
        if qa > 0 and disc >= 0:
            t = (-qb - math.sqrt(disc)) / (2 * qa)
            if 0.0 <= t <= 1.0:
                return total + t * seg
        total += seg
    return total


class PlanCourse:
    """A plan as the path trackers follow it: its waypoints through to the goal point (a plan
    may end on the rim of the goal disc; aimed through it at the goal point, a robot does not
    circle the rim a hair outside), and the progress made along it, which never goes back (so
    loops in a plan are followed in order)."""

    def __init__(self, path: Sequence[tuple[float, float]], goal: tuple[float, float]) -> None:
        points = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if points.shape[0] == 0:
            raise ValueError("a plan to follow needs at least one waypoint")
        self.points = np.vstack([points, np.asarray(goal, dtype=np.float64)])
        seg = np.diff(self.points, axis=0)
        self.seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self.cum = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.progress = 0.0

    def advance(self, p: np.ndarray, reach: float) -> None:
        """Move the progress to the plan's point closest to ``p`` at or after it, and no more
        than ``reach`` beyond it."""
        a = self.points[:-1]
        d = np.diff(self.points, axis=0)
        length2 = np.maximum(self.seg_len**2, 1e-12)
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / length2, 0.0, 1.0)
        dist = np.hypot(*(a + t[:, None] * d - p).T)
        along = self.cum[:-1] + t * self.seg_len
        window = (along >= self.progress - 1e-9) & (along <= self.progress + reach)
        if window.any():
            i = np.flatnonzero(window)[np.argmin(dist[window])]
            self.progress = max(self.progress, along[i])
