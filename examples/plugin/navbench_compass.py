"""A navbench plug-in online method: turn toward the goal, then drive at it, blind to
everything else. Written to docs/plugins.md's online contract (begin, act, options) and no
more: a floor for any online method to beat."""

from __future__ import annotations

import math
from typing import Any

from navbench.env.config import EnvConfig
from navbench.registry import MethodOptions
from navbench.scenarios import Scenario


def toward(bearing_error: float, turn_angle: float) -> int:
    """The primitive that closes a bearing error (rad): 0 forward when within half a turn of
    it, else 1 (left, heading up) or 2 (right)."""
    if abs(bearing_error) <= turn_angle / 2:
        return 0
    return 1 if bearing_error > 0 else 2


class Compass:
    """Turns toward the goal and drives straight at it (no sensing: it collides with what
    lies between)."""

    name = "compass"
    knowledge = "map: none; pose: told; the goal's position"

    def __init__(self, options: MethodOptions) -> None:
        self.goal = (0.0, 0.0)
        self.turn_angle = EnvConfig().turn_angle

    def options(self) -> dict[str, Any]:
        return {"controller": "compass"}

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        self.goal = scenario.goal
        self.turn_angle = config.turn_angle

    def act(self, pose: tuple[float, float, float], observation: Any) -> int:
        x, y, heading = pose
        wanted = math.atan2(self.goal[1] - y, self.goal[0] - x)
        error = (wanted - heading + math.pi) % (2 * math.pi) - math.pi
        return toward(error, self.turn_angle)
