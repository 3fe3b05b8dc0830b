"""What each method is given: the map, the pose, a collision shield, training privileges.

A comparison is only fair when it says what each side knew. Every episode row carries the
method's declaration in its ``knowledge`` column, and the summary, the report and the figures
show it beside the method. Each method declares its own (``knowledge(config)``,
:class:`navbench.methods.Method`), in these terms:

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

A plug-in that declares nothing is ``undeclared``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from navbench.env.config import EnvConfig
from navbench.methods import declared_knowledge
from navbench.model_cards import card_of, shipped_model
from navbench.registry import MethodOptions, make_method


def knowledge_of(algorithm: str, config: EnvConfig, options: MethodOptions) -> str:
    """The declaration of method ``algorithm`` under ``config``, as the rows carry it."""
    return declared_knowledge(make_method(algorithm, options), config)


def model_card(
    algorithm: str, model: str | None, action: str = "primitives"
) -> dict[str, Any] | None:
    """The card (``.json`` beside the model file) of a learned method's model, if any."""
    return card_of(Path(model) if model is not None else shipped_model(algorithm, action))
