"""What an episode row derives from the episode: BARN's score, the time ratio, and the
unicycle's lengths in metres."""

from __future__ import annotations

import math
from typing import Any

from navbench.env.config import EnvConfig
from navbench.evaluation.episode import EpisodeResult
from navbench.schema import LENGTH_COLUMNS


def barn_score(result: EpisodeResult, optimal: float | None, top_speed: float) -> float | None:
    """BARN's score (Perille et al. 2020): success x OT / clip(AT, 2 OT, 8 OT), with OT the
    exact optimum's length over the robot's top speed (px per step) and AT the steps taken;
    ``None`` without an optimum or when nothing was driven."""
    if optimal is None or not math.isfinite(optimal) or optimal <= 0 or result.steps is None:
        return None
    if not result.success:
        return 0.0
    best = optimal / top_speed
    return best / min(max(result.steps, 2 * best), 8 * best)


def time_ratio(result: EpisodeResult, optimal: float | None, config: EnvConfig) -> float | None:
    """Time to the goal over BARN's optimal time, the exact optimum's length at the robot's
    top speed (``None`` unless the goal was reached and the optimum is known)."""
    if not result.success or optimal is None or not math.isfinite(optimal) or optimal <= 0:
        return None
    return result.steps * config.dt / (optimal / config.speed_px)


def in_metres(row: dict[str, Any], metres_per_px: float) -> dict[str, Any]:
    """An episode row with its lengths in metres (and its turning per metre)."""
    out = dict(row)
    for column in LENGTH_COLUMNS:
        if out[column] is not None:
            out[column] = out[column] * metres_per_px
    if out["angle_over_length"] is not None:
        out["angle_over_length"] = out["angle_over_length"] / metres_per_px
    return out
