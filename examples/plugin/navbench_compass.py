"""A navbench plug-in online method: turn toward the goal, then drive at it, blind to
everything else. Written to docs/plugins.md's online contract: a floor for any online method
to beat."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from navbench.env.config import EnvConfig
from navbench.methods import OnlineMethod
from navbench.scenarios import Scenario


@dataclass(frozen=True)
class CompassSettings:
    """``--option compass.tolerance=0.25`` sets a field."""

    tolerance: float = 0.5
    """Within this many turns of the goal's bearing it drives forward; beyond, it turns."""

    def __post_init__(self) -> None:
        if not 0 < self.tolerance <= 1:
            raise ValueError(f"compass.tolerance must be in (0, 1], got {self.tolerance}")


def toward(bearing_error: float, turn_angle: float, tolerance: float = 0.5) -> int:
    """The primitive that closes a bearing error (rad): 0 forward when within ``tolerance``
    turns of it, else 1 (left, heading up) or 2 (right)."""
    if abs(bearing_error) <= turn_angle * tolerance:
        return 0
    return 1 if bearing_error > 0 else 2


class Compass(OnlineMethod):
    """Turns toward the goal and drives straight at it (no sensing: it collides with what
    lies between)."""

    name = "compass"
    settings_type = CompassSettings

    def knowledge(self, config: EnvConfig) -> dict[str, str]:
        return {"map": "none", "pose": "told", "goal": "its position"}

    def refuses(self, config: EnvConfig) -> str | None:
        if config.kind.continuous:
            return "drives the three primitives; it has no velocity commands"
        return None

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        self.goal = scenario.goal
        self.turn_angle = config.turn_angle

    def act(self, pose: tuple[float, float, float], observation: Any) -> int:
        x, y, heading = pose
        wanted = math.atan2(self.goal[1] - y, self.goal[0] - x)
        error = (wanted - heading + math.pi) % (2 * math.pi) - math.pi
        return toward(error, self.turn_angle, self.settings.tolerance)
