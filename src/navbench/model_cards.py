"""Model files and their cards: where the shipped models lie, how rows name a model file, and
what a model's card (the ``.json`` beside it) says its training had.

Pure file and text functions, with no learning library, so that the report and the figures can
read them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from navbench.io import read_json_object

#: The suffix of a weights-only policy file (``navbench.policy/1``).
WEIGHTS_SUFFIX = ".pt"

_PREFIX = "navbench/models/"


def models_folder() -> Path:
    """The folder the shipped models lie in."""
    return Path(str(resources.files("navbench") / "models"))


#: The primitives' models are named for the thesis's hard maps they were first trained on;
#: every other robot kind's by the kind's name.
MODEL_SUFFIX = {"primitives": "hard"}


def shipped_model(algo: str = "ppo", action: str = "primitives") -> Path:
    """The model navbench ships for ``algo`` on the robot of ``action`` (trained by ``navbench
    train``; see its ``.json`` beside it for the command, configuration and training curve):
    ``<algo>_hard`` for the primitives, ``<algo>_unicycle`` for the unicycle."""
    return models_folder() / f"{algo}_{MODEL_SUFFIX.get(action, action)}{WEIGHTS_SUFFIX}"


def training_seed(card: Mapping[str, Any] | None) -> int | None:
    """The training seed a model's card names (``None`` for a model without one)."""
    seed = card.get("training_seed") if isinstance(card, Mapping) else None
    return seed if isinstance(seed, int) and not isinstance(seed, bool) else None


def recipe_models(algo: str = "ppo", action: str = "primitives") -> list[tuple[int | None, Path]]:
    """Every training seed's model of the recipe navbench ships for ``algo`` on the robot of
    ``action``, in the order of the seeds: ``(seed, model file)``, the shipped model among them.
    The shipped card's ``recipe_seeds`` names them (seed to file, beside it); a card without
    the list gives the shipped model alone.

    Raises:
        FileNotFoundError: when the card names a seed's file that is not there.
    """
    shipped = shipped_model(algo, action)
    card = card_of(shipped)
    seeds = card.get("recipe_seeds") if isinstance(card, Mapping) else None
    if not isinstance(seeds, Mapping) or not seeds:
        return [(training_seed(card), shipped)]
    out = []
    for seed, name in sorted(seeds.items(), key=lambda item: int(item[0])):
        path = shipped.with_name(str(name))
        if not path.is_file():
            raise FileNotFoundError(
                f"{shipped.with_suffix('.json')} names {path}, which is missing"
            )
        out.append((int(seed), path))
    return out


def model_name(path: Path) -> str:
    """How rows and configuration hashes name a model file: a shipped one by its place in the
    package, the same wherever navbench is installed (so that two checkouts give the same
    rows), any other by its path."""
    try:
        return f"{_PREFIX}{Path(path).resolve().relative_to(models_folder().resolve()).as_posix()}"
    except ValueError:
        return str(path)


def model_file(name: str) -> Path:
    """The file a model's name in the rows stands for (see :func:`model_name`)."""
    if name.startswith(_PREFIX):
        return models_folder() / name[len(_PREFIX) :]
    return Path(name)


def card_of(model: Path) -> dict[str, Any] | None:
    """The card beside the model file ``model``, if it has a readable one."""
    return read_json_object(model.with_suffix(".json"))


def run_record(model: Path) -> dict[str, Any] | None:
    """The record of the training run whose folder holds ``model`` (its ``config.json``: the
    resolved configuration and the run's state), if it has a readable one."""
    return read_json_object(model.with_name("config.json"))


def training_privileges(card: Mapping[str, Any] | None) -> str:
    """What the card says training had that testing does not, in words."""
    if card is None:
        return "undeclared (no model card)"
    config = card.get("config") if isinstance(card.get("config"), Mapping) else {}
    reward = config.get("env", {}).get("reward", {}) if isinstance(config, Mapping) else {}
    found = []
    if isinstance(reward, Mapping) and reward.get("progress_distance") == "geodesic":
        found.append("geodesic reward (the map)")
    if isinstance(config, Mapping) and (config.get("demonstrations") or 0) > 0:
        found.append("demonstrations from the exact solver")
    if isinstance(reward, Mapping) and (reward.get("clearance_margin") or 0) > 0:
        found.append("exact clearance in the reward")
    return ", ".join(found) if found else "nothing beyond its observation"


#: Fields a policy's training domain is not matched on: the reward shapes training only, it
#: runs with the pedestrians' slots it was trained with, and the evaluation's keys that cards
#: of navbench 0.2 hold among the environment's do not reach it (a policy never sees the map,
#: and the social metrics' personal space only measures it).
DOMAIN_IGNORED = ("reward", "observed_pedestrians", "map_knowledge", "personal_space")


def training_domain(
    card: Mapping[str, Any] | None,
    env: Mapping[str, Any],
    defaults: Mapping[str, Any] | None = None,
    as_run: Callable[[dict[str, Any]], dict[str, Any]] = dict,
) -> str:
    """Whether the environment ``env`` (an ``EnvConfig`` as a mapping) is one of the training
    domains on the card: ``NAME (trained in this environment)``, ``none (nearest:
    NAME, which differs in FIELDS)``, or ``undeclared``. ``defaults`` are the configuration's
    defaults, which a field the card does not name had (it came after the model); ``as_run``
    makes a mapping's choices as the environment makes them (``auto``'s engine), for both."""
    config = card.get("config") if isinstance(card, Mapping) else None
    if not isinstance(config, Mapping) or not isinstance(config.get("env"), Mapping):
        return "undeclared (no model card)"
    domains = config.get("domains") or [{"name": "its environment", "env": {}}]
    seen = as_run({k: v for k, v in env.items() if k not in DOMAIN_IGNORED})
    # A field the card does not name came after the model: it was trained at its default
    # (every field was added with the default that keeps what came before).
    differences = []
    for domain in domains:
        trained = as_run({**(defaults or {}), **config["env"], **(domain.get("env") or {})})
        differ = sorted(k for k, v in seen.items() if trained.get(k, v) != v)
        differences.append((len(differ), str(domain.get("name")), differ))
    count, name, fields = min(differences)
    names = [n for c, n, _ in differences if c == 0]
    if count == 0:
        return f"{', '.join(names)} (trained in this environment)"
    return f"none (nearest: {name}, which differs in {', '.join(fields)})"


def observed_pedestrians(card: Mapping[str, Any] | None) -> int:
    """The slots of pedestrians' states the card's policy was trained with (0 if none)."""
    config = card.get("config") if isinstance(card, Mapping) else None
    env = config.get("env") if isinstance(config, Mapping) else None
    slots = env.get("observed_pedestrians", 0) if isinstance(env, Mapping) else 0
    return slots if isinstance(slots, int) else 0
