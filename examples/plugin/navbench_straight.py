"""A navbench plug-in planner: the straight segment to the goal, when the robot's disc can
sweep it without touching anything. A floor for any real planner to beat."""

from __future__ import annotations

import math
from typing import Any

from navbench.geometry import disc_travel
from navbench.planners.base import PlanResult
from navbench.registry import MethodOptions
from navbench.scenarios import Scenario


class StraightLine:
    """Straight at the goal if the line is free (else no path)."""

    name = "straight"

    def __init__(self, options: MethodOptions) -> None:
        self.method_options = options  # the run's options; this planner needs none of them

    def options(self) -> dict[str, Any]:
        return {"planner": "straight line"}

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        (sx, sy), (gx, gy) = scenario.start, scenario.goal
        distance = math.hypot(gx - sx, gy - sy)
        needed = max(distance - scenario.goal_radius, 0.0)  # to the edge of the goal disc
        boxes = scenario.boxes
        dx, dy = (gx - sx) / distance, (gy - sy) / distance
        free = disc_travel(
            sx, sy, dx, dy, scenario.robot_radius, boxes, len(boxes), *scenario.arena
        )
        if free < needed:
            return PlanResult("no_path", nodes_expanded=1, reason="the straight line is blocked")
        return PlanResult(
            "planned", path=(scenario.start, scenario.goal), planned_length=needed, nodes_expanded=1
        )
