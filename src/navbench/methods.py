"""The contract of a method: one base class per kind, with the defaults every kind shares.

Every method answers "which action now?" through the one episode loop
(:func:`navbench.evaluation.episode.run_episode`), in one of three ways:

| kind | base class | the loop calls |
|---|---|---|
| ``planner`` | :class:`PlannerMethod` | ``plan`` once; the path tracker drives the plan |
| ``online`` | :class:`OnlineMethod` | ``begin`` at the start, then ``act`` every step |
| ``learned`` | :class:`LearnedMethod` | ``predict`` every step, as Stable-Baselines3's models do |

Every kind also has, from :class:`Method`:

- ``settings_type``: its typed settings, a frozen dataclass that checks itself; a method is
  built from one (``--option NAME.FIELD=VALUE`` sets a field), and ``options()`` reports them;
- ``knowledge(config)``: what it is given under the environment ``config`` (the map, the pose,
  a shield...), as a mapping of short phrases, which the rows carry in ``knowledge``;
- ``refuses(config)``: why it cannot run under ``config``, or ``None``;
- ``statistics()``: its effort over the episode (any of ``nodes_expanded``, ``replans``,
  ``planning_time_s``), ``{}`` by default.
- ``map_knowledge``: what the evaluation gives it of the map (:data:`MAP_KNOWLEDGE`), set by
  the registry on every method it builds; a method that can be given the map or not reads it.

A plug-in subclasses its kind's base and overrides what it needs; the registry checks that it
defines its kind's own methods. A class that subclasses none of them is still accepted when it
has its kind's methods and ``options`` (the contract of navbench 0.2), and its knowledge is
its ``knowledge`` attribute, or ``undeclared``.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any, ClassVar

from navbench.env.sensing.pose import pose_declaration

if TYPE_CHECKING:
    import numpy as np

    from navbench.env.config import EnvConfig
    from navbench.plans import PlanResult
    from navbench.scenarios import Scenario

#: Why a method that plans on the whole map refuses a sensed one.
WHOLE_MAP = (
    "plans on the whole map, so it cannot run with map_knowledge='sensed'; "
    "the methods of sensed maps are astar_replan, dstar_lite, dwa and mppi"
)

#: What ``knowledge`` returns: ``{"map": "full", "pose": "exact", ...}``, or one sentence.
Knowledge = dict[str, str] | str


@dataclasses.dataclass(frozen=True)
class NoSettings:
    """The settings of a method that has none."""


class Method:
    """What every kind of method has; a subclass overrides what differs."""

    settings_type: ClassVar[type] = NoSettings
    """The method's settings, a frozen dataclass whose ``__post_init__`` refuses bad values."""
    map_knowledge: str = "auto"
    """What the evaluation gives it of the map (:data:`MAP_KNOWLEDGE`); the registry sets it
    on every method it builds, from the run's ``MethodOptions``."""

    def __init__(self, settings: Any = None) -> None:
        self.settings = self.settings_type() if settings is None else settings

    def options(self) -> dict[str, Any]:
        """The method's settings, recorded with every row it produces."""
        settings = getattr(self, "settings", None)
        return dataclasses.asdict(settings) if dataclasses.is_dataclass(settings) else {}

    def knowledge(self, config: EnvConfig) -> Knowledge:
        """What the method is given under ``config``; a plug-in should say."""
        return "undeclared"

    def refuses(self, config: EnvConfig) -> str | None:
        """Why the method cannot run under ``config`` (a sentence), or ``None`` if it can."""
        return None

    def statistics(self) -> dict[str, Any]:
        """The episode's effort: any of ``nodes_expanded``, ``replans``, ``planning_time_s``."""
        return {}


class PlannerMethod(Method):
    """Plans once on the map it is given; the tracker then drives the plan."""

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        """The plan for ``scenario``: ``seed`` feeds every random choice, ``budget`` is the
        planner's own count (iterations, say; ``None`` for its default)."""
        raise NotImplementedError

    def knowledge(self, config: EnvConfig) -> Knowledge:
        """A planner is handed the static map, and navbench's tracker drives its plan."""
        given = {"map": "full", "pose": pose_declaration(config), "shield": "the map"}
        if config.kind.continuous:
            given["tracker"] = "regulated pure pursuit"
        return given

    def refuses(self, config: EnvConfig) -> str | None:
        return WHOLE_MAP if self.map_knowledge == "sensed" else None


class OnlineMethod(Method):
    """Senses and decides as it goes, from the pose it is told and the observation."""

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        """Start an episode on ``scenario`` (what it may read of it is its own declaration)."""
        raise NotImplementedError

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> Any:
        """The action now."""
        raise NotImplementedError


class LearnedMethod(Method):
    """A policy of the observation alone, called as Stable-Baselines3's models are."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[Any, Any]:
        """``(action, state)`` for ``observation``."""
        raise NotImplementedError


#: Each kind's base class, in the order a class is matched against them.
BASES: dict[str, type[Method]] = {
    "planner": PlannerMethod,
    "online": OnlineMethod,
    "learned": LearnedMethod,
}

#: The methods each kind must define itself.
KIND_METHODS: dict[str, tuple[str, ...]] = {
    "planner": ("plan",),
    "online": ("begin", "act"),
    "learned": ("predict",),
}


def required(kind: str) -> tuple[str, ...]:
    """The methods a class of ``kind`` must have: its kind's own, and ``options``."""
    return (*KIND_METHODS[kind], "options")


def missing(cls: type, kind: str) -> tuple[str, ...]:
    """The methods of ``kind`` that ``cls`` lacks; a subclass of a base must override its
    kind's own (the base's raise ``NotImplementedError``)."""
    base = BASES[kind]
    lacking = []
    for name in required(kind):
        found = getattr(cls, name, None)
        if not callable(found) or (name in KIND_METHODS[kind] and found is getattr(base, name)):
            lacking.append(name)
    return tuple(lacking)


def kind_of(cls: type) -> tuple[str | None, str]:
    """The kind ``cls`` keeps whole, and ``""``; or ``None`` and a sentence naming, for each
    kind it might be, the methods it lacks."""
    declared = [
        kind for kind, base in BASES.items() if isinstance(cls, type) and issubclass(cls, base)
    ]
    for kind in declared or BASES:
        if not missing(cls, kind):
            return kind, ""
    lacks = "; ".join(
        f"as {kind} it lacks {', '.join(missing(cls, kind))}" for kind in declared or BASES
    )
    return None, lacks


def declared_knowledge(method: Any, config: EnvConfig) -> str:
    """What ``method`` declares it is given under ``config``, as the rows carry it: its
    ``knowledge`` (a method of the config, or a string attribute), joined as
    ``key: value; ...``; ``undeclared`` without one."""
    declared = getattr(method, "knowledge", None)
    value = declared(config) if callable(declared) else declared
    if isinstance(value, dict):
        return "; ".join(f"{key}: {text}" for key, text in value.items())
    return str(value or "undeclared")


def refusal(method: Any, config: EnvConfig) -> str | None:
    """Why ``method`` refuses ``config`` (``None`` if it runs, or declares no refusals)."""
    refuses = getattr(method, "refuses", None)
    return refuses(config) if callable(refuses) else None
