"""The contract of a method, one protocol per kind, and the check that a class keeps it.

Every method answers "which action now?" through the one episode loop
(:func:`navbench.evaluation.episode.run_episode`), in one of three ways:

| kind | protocol | the loop calls |
|---|---|---|
| ``planner`` | :class:`PlannerMethod` | ``plan`` once; the path tracker drives the plan |
| ``online`` | :class:`OnlineMethod` | ``begin`` at the start, then ``act`` every step |
| ``learned`` | :class:`LearnedMethod` | ``predict`` every step, as Stable-Baselines3's models do |

Each also reports its settings (``options``), which name its configuration in the rows. The
registry checks a plug-in's class against its kind's protocol when the plug-in is loaded, and
a class that keeps no protocol whole is refused with the methods it lacks.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np

    from navbench.env.config import EnvConfig
    from navbench.planners.base import PlanResult
    from navbench.scenarios import Scenario


@runtime_checkable
class PlannerMethod(Protocol):
    """Plans once on the map it is given; the tracker then drives the plan."""

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        """The plan for ``scenario``: ``seed`` feeds every random choice, ``budget`` is the
        planner's own count (iterations, say; ``None`` for its default)."""
        ...

    def options(self) -> dict[str, Any]:
        """The method's settings, recorded with every row it produces."""
        ...


@runtime_checkable
class OnlineMethod(Protocol):
    """Senses and decides as it goes, from the pose it is told and the observation.

    It may also report its effort over the episode, ``statistics() -> dict`` with any of
    ``nodes_expanded``, ``replans`` and ``planning_time_s`` (the built-in planners do); a
    method without it leaves those columns of its rows empty.
    """

    def begin(self, scenario: Scenario, config: EnvConfig) -> None:
        """Start an episode on ``scenario`` (what it may read of it is its own declaration)."""
        ...

    def act(self, pose: tuple[float, float, float], observation: np.ndarray) -> int:
        """The action now."""
        ...

    def options(self) -> dict[str, Any]:
        """The method's settings, recorded with every row it produces."""
        ...


@runtime_checkable
class LearnedMethod(Protocol):
    """A policy of the observation alone, called as Stable-Baselines3's models are."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[Any, Any]:
        """``(action, state)`` for ``observation``."""
        ...

    def options(self) -> dict[str, Any]:
        """The method's settings, recorded with every row it produces."""
        ...


#: Each kind's protocol, in the order a class is matched against them.
PROTOCOLS: dict[str, type] = {
    "planner": PlannerMethod,
    "online": OnlineMethod,
    "learned": LearnedMethod,
}


def required(kind: str) -> tuple[str, ...]:
    """The methods the protocol of ``kind`` asks for, in the order it declares them."""
    protocol = PROTOCOLS[kind]
    return tuple(n for n, v in vars(protocol).items() if callable(v) and not n.startswith("_"))


def missing(cls: type, kind: str) -> tuple[str, ...]:
    """The methods of ``kind``'s protocol that ``cls`` does not have."""
    return tuple(name for name in required(kind) if not callable(getattr(cls, name, None)))


def kind_of(cls: type) -> tuple[str | None, str]:
    """The kind whose protocol ``cls`` keeps whole, and ``""``; or ``None`` and a sentence
    naming, for each kind, the methods it lacks."""
    for kind in PROTOCOLS:
        if not missing(cls, kind):
            return kind, ""
    lacks = "; ".join(f"as {kind} it lacks {', '.join(missing(cls, kind))}" for kind in PROTOCOLS)
    return None, lacks
