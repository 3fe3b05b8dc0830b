"""What an episode row derives from the episode: BARN's score (on BARN's worlds), the time
ratio, and the unicycle's lengths in metres."""

from __future__ import annotations

import math
from typing import Any

from navbench.converters.barn import BARN_REFERENCE_KEY
from navbench.env.config import EnvConfig
from navbench.evaluation.episode import EpisodeResult
from navbench.schema import LENGTH_COLUMNS

#: BARN's optimal speed, m/s: ``run.py`` divides the reference path by the Jackal's top speed.
BARN_OPTIMAL_SPEED_M_S = 2.0


def barn_score(result: EpisodeResult, scenario: Any, config: EnvConfig) -> float | None:
    """BARN's score exactly as the challenge's ``run.py`` computes it: ``success x OT /
    clip(AT, 2 OT, 8 OT)``, with OT the reference path's length over 2 m/s and AT the
    episode's time in seconds. Defined on BARN's worlds only (a scenario that carries the
    reference length, :data:`BARN_REFERENCE_KEY`): elsewhere, with OT from our robots' own
    top speeds, the clip saturates and every solved episode scores the same, so the column
    stays empty (``None``), as it does when nothing was driven."""
    reference = getattr(scenario, "extras", {}).get(BARN_REFERENCE_KEY)
    if not isinstance(reference, int | float) or not math.isfinite(reference) or reference <= 0:
        return None
    if result.steps is None:
        return None
    return barn_formula(bool(result.success), float(reference), result.steps * config.dt)


def barn_formula(success: bool, reference_length_m: float, time_s: float) -> float:
    """``run.py``'s score of one run: OT = the reference length / 2 m/s, AT = ``time_s``."""
    if not success:
        return 0.0
    optimal_time = reference_length_m / BARN_OPTIMAL_SPEED_M_S
    return optimal_time / min(max(time_s, 2 * optimal_time), 8 * optimal_time)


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
