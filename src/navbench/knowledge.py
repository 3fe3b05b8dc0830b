"""What each method is given: the map, the pose, a collision shield, training privileges.

A comparison is only fair when it says what each side knew. Every episode row carries the
method's declaration in its ``knowledge`` column, and the summary, the report and the figures
show it beside the method:

- ``map``: ``full`` (the static map's rectangles; never the moving obstacles), ``sensed``
  (only what the method's own rays have revealed), ``navigation function`` (the static map,
  as distances to the goal) or ``none``;
- ``pose``: ``exact`` or ``noisy`` (``pose_noise`` px, the same draws for every method: a
  policy's observation holds the noisy pose its rivals' trackers are given);
- ``shield``: what a tracker refuses to drive into (the map, the sensed points, the current
  rays), or ``none``;
- for learned methods, ``trained with``: what training used that testing does not, read from
  the model's card (geodesic reward, demonstrations from the exact solver, exact clearance),
  and ``training domain``: whether this environment is one the policy was trained in.

A plug-in declares its own with a ``knowledge`` attribute (a string, or a callable of the
environment configuration); without one it is ``undeclared``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from navbench.env.config import EnvConfig
from navbench.model_cards import (
    card_of,
    observed_pedestrians,
    shipped_model,
    training_domain,
    training_privileges,
)
from navbench.registry import MethodOptions, get_method, make_method


def knowledge_of(algorithm: str, config: EnvConfig, options: MethodOptions) -> str:
    """The declaration of method ``algorithm`` under ``config``, as the rows carry it."""
    spec = get_method(algorithm)
    pose = f"noisy ({config.pose_noise:g} px)" if config.pose_noise > 0 else "exact"
    if spec.kind == "learned":
        card = model_card(algorithm, options.model, config.action)
        seen = (
            "exact"
            if config.pose_noise == 0
            else f"noisy ({config.pose_noise:g} px, the trackers' draws)"
        )
        parts = {
            "map": "none",
            "pose": f"{seen}, in its observation",
            "shield": "none",
            "trained with": training_privileges(card),
            "training domain": training_domain(
                card, dataclasses.asdict(config), dataclasses.asdict(EnvConfig())
            ),
        }
        if config.pedestrians > 0:
            parts["pedestrians"] = _pedestrians_seen(observed_pedestrians(card))
    elif spec.source != "navbench":
        declared = getattr(make_method(algorithm, options), "knowledge", None)
        return str(declared(config) if callable(declared) else declared or "undeclared")
    elif spec.kind == "planner":
        parts = {"map": "full", "pose": pose, "shield": "the map"}
        if config.kind.continuous:
            parts["tracker"] = "regulated pure pursuit"
    elif algorithm == "lattice":
        parts = {"map": "full", "pose": "exact", "shield": "none (it searched exact motion)"}
    elif algorithm == "dwa":
        known = config.map_knowledge in ("auto", "full")
        parts = {
            "map": "navigation function" if known else "none",
            "pose": pose,
            "shield": "the map and the current rays" if known else "the current rays",
        }
    elif algorithm in ("orca_robot", "social_force_robot"):
        parts = {
            "map": "full, and as a navigation function",
            "pose": pose,
            "shield": "none (the crowd model's own avoidance)"
            if algorithm == "orca_robot"
            else "the map (its model has no obstacles)",
            "pedestrians": "every pedestrian's exact position and velocity, through walls",
        }
        model = "orca" if algorithm == "orca_robot" else "social_force"
        parts["crowd model"] = _shared_model(model, config)
    elif algorithm == "mppi":
        known = config.map_knowledge in ("auto", "full")
        parts = {
            "map": "navigation function and distance field" if known else "sensed",
            "pose": pose,
            "shield": "the map and the current rays" if known else "the current rays",
            "movers": "predicted at constant velocity from the rays",
        }
    else:
        known = config.map_knowledge == "full"
        shield = f"sensed points, kept {options.shield_margin:g} px off"
        parts = {"map": "full" if known else "sensed", "pose": pose, "shield": shield}
        if config.kind.continuous:
            parts["tracker"] = "regulated pure pursuit"
    return "; ".join(f"{key}: {value}" for key, value in parts.items())


def _pedestrians_seen(slots: int) -> str:
    """What a policy's observation holds of the pedestrians."""
    if slots == 0:
        return "through its rays only"
    return (
        f"its rays, and the exact positions and velocities of the nearest {slots} within "
        "their range, through walls (not occluded)"
    )


def _shared_model(model: str, config: EnvConfig) -> str:
    """What a crowd baseline shares with the pedestrians: CrowdNav makes the robot invisible
    to them because a robot that runs the crowd's own model among agents that reciprocate it
    is playing the crowd's game."""
    if config.pedestrian_model != model:
        return f"its own ({model}); the pedestrians walk by {config.pedestrian_model}"
    shared = f"the pedestrians' own ({model}, their parameters)"
    if config.pedestrians_see_robot:
        return f"{shared}, and they answer it in kind (they see the robot)"
    return f"{shared}; they do not see the robot"


def model_card(
    algorithm: str, model: str | None, action: str = "primitives"
) -> dict[str, Any] | None:
    """The card (``.json`` beside the model file) of a learned method's model, if any."""
    return card_of(Path(model) if model is not None else shipped_model(algorithm, action))
