"""A navbench plug-in planner: the straight segment to the goal, when the robot's disc can
sweep it with room to spare. A floor for any real planner to beat."""

from __future__ import annotations

import math
from dataclasses import dataclass

from navbench.geometry import disc_travel
from navbench.methods import PlannerMethod
from navbench.plans import PlanResult
from navbench.scenarios import Scenario


@dataclass(frozen=True)
class StraightSettings:
    """``--option straight.margin=2`` sets a field."""

    margin: float = 0.0
    """px the swept disc must keep from every rectangle, beyond the robot's radius."""

    def __post_init__(self) -> None:
        if not self.margin >= 0:
            raise ValueError(f"straight.margin must be at least 0, got {self.margin}")


class StraightLine(PlannerMethod):
    """Straight at the goal if the line is free (else no path)."""

    name = "straight"
    settings_type = StraightSettings
    # PlannerMethod's knowledge is already true of it: the map, the pose, the tracker's shield.

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        (sx, sy), (gx, gy) = scenario.start, scenario.goal
        distance = math.hypot(gx - sx, gy - sy)
        needed = max(distance - scenario.goal_radius, 0.0)  # to the edge of the goal disc
        boxes = scenario.boxes
        dx, dy = (gx - sx) / distance, (gy - sy) / distance
        radius = scenario.robot_radius + self.settings.margin
        free = disc_travel(sx, sy, dx, dy, radius, boxes, len(boxes), *scenario.arena)
        if free < needed:
            return PlanResult("no_path", nodes_expanded=1, reason="the straight line is blocked")
        return PlanResult(
            "planned", path=(scenario.start, scenario.goal), planned_length=needed, nodes_expanded=1
        )
