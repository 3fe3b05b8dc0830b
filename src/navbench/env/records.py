"""What a condition's settings and the environment's records hold beside the environment.

A condition (``--env``, a benchmark file's ``env`` table) and the records navbench 0.2 wrote
(manifests, model and tuning cards) hold two keys among the environment's fields that are the
evaluation's (:data:`~navbench.env.settings.EVALUATION_KEYS`): what the methods are given of the
map, and the social metrics' personal space. :func:`condition_settings` parts them from the
environment; :func:`condition_record` and :func:`condition_identity` put them back where the
records and configuration hashes have always had them, so that no hash moves.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from navbench.env.config import EnvConfig, env_config
from navbench.env.settings import EVALUATION_KEYS, MAP_KNOWLEDGE
from navbench.errors import InputError
from navbench.validation import check_positive


def condition_settings(settings: Mapping[str, Any], where: str) -> tuple[EnvConfig, dict[str, Any]]:
    """The environment that ``settings`` describe (:func:`env_config`), and the evaluation's
    keys among them (:data:`EVALUATION_KEYS`, each at its default where not given), checked
    here for every reader: a map knowledge of :data:`MAP_KNOWLEDGE`, a positive personal
    space."""
    extras = {key: settings.get(key, default) for key, default in EVALUATION_KEYS.items()}
    if extras["map_knowledge"] not in MAP_KNOWLEDGE:
        raise InputError(
            f"{where}.map_knowledge must be one of {', '.join(MAP_KNOWLEDGE)}, "
            f"got {extras['map_knowledge']!r}"
        )
    check_positive(f"{where}.personal_space", extras["personal_space"])
    rest = {key: value for key, value in settings.items() if key not in EVALUATION_KEYS}
    return env_config(rest, where), extras


def condition_record(config: EnvConfig, extras: Mapping[str, Any]) -> dict[str, Any]:
    """The environment's record as manifests keep it: its flat fields with the evaluation's
    keys (``extras``, by their :data:`EVALUATION_KEYS` names) where navbench 0.2 had them,
    among the environment's, so that every record written since reads the same."""
    record: dict[str, Any] = {}
    for name, value in config.flat().items():
        if name == "observed_pedestrians":
            record["personal_space"] = extras["personal_space"]
        if name == "reward":
            record["map_knowledge"] = extras["map_knowledge"]
        record[name] = value
    return record


def condition_identity(config: EnvConfig, extras: Mapping[str, Any]) -> dict[str, Any]:
    """:meth:`EnvConfig.identity` with the evaluation's keys as it had them: the map knowledge
    always, the personal space only where it left its default (it came later)."""
    fields = {**config.identity(), "map_knowledge": extras["map_knowledge"]}
    if extras["personal_space"] != EVALUATION_KEYS["personal_space"]:
        fields["personal_space"] = extras["personal_space"]
    return fields
