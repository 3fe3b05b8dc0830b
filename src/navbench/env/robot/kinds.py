"""The robot's kinds: what a robot takes as actions, and what follows from that.

A kind owns its action space and how an action reaches the compiled step (checked, then
written into the batch's action array), its observation's leading features, its units, its
greatest speed, and the step kernel that moves it and scores it. The two built-in kinds are the
thesis's three ``primitives`` and the ``unicycle``'s velocity command (its kernel:
:mod:`navbench.env.robot.unicycle`); the named robots (:mod:`navbench.env.robot.robots`: the
TurtleBot3
Burger, BARN's Jackal) are presets of the unicycle's limits. ``EnvConfig.action`` names the
kind, and ``EnvConfig.kind`` is its object.

A third kind is a subclass of :class:`RobotKind` in a module of its own, with a step kernel of
the same arguments as the built-in ones, registered by :func:`register_kind` before an
``EnvConfig`` names it. The built-in kernels are bound by :mod:`navbench.env.robot.dynamics`
(:func:`bind_step`), which sits above this module: this one imports nothing of the environment
but its observation layout, so that the configuration can ask a kind for its speed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from navbench.env.layout import LEFT, OBSERVATION_FEATURES, RIGHT, UNICYCLE_FEATURES
from navbench.errors import InputError


class RobotKind:
    """One kind of robot: its actions, features, units and step. Subclasses set the class
    attributes and override the methods whose default does not fit."""

    name: ClassVar[str]
    """What ``EnvConfig.action`` says to choose it (and what the rows' ``action`` column says)."""
    continuous: ClassVar[bool]
    """Whether an action is a vector of numbers (a learner of continuous actions trains it)
    rather than one of a few choices."""
    features: ClassVar[tuple[tuple[str, float], ...]]
    """The observation's leading features (name, least value), before the rays: one of the two
    layouts the compiled observation writes (:mod:`navbench.env.layout`), the thesis's (the
    pose and the goal in the arena's frame) or the unicycle's."""
    length_unit: ClassVar[str] = "px"
    """The unit the rows give lengths in: ``px``, or ``m`` through ``metres_per_px``."""

    def __init__(self) -> None:
        self.step: Callable[..., Any] | None = None
        """The compiled step of a batch of such robots (see :func:`bind_step`)."""

    def action_space(self) -> Any:
        """The Gymnasium space of one action."""
        raise NotImplementedError

    def action_buffer(self, n: int) -> np.ndarray:
        """The array of ``n`` robots' actions that the step reads."""
        raise NotImplementedError

    def command(self, action: Any) -> Any:
        """One action as the step takes it.

        Raises:
            InputError: naming the action and what an action of this kind is.
        """
        raise NotImplementedError

    def check_batch(self, actions: np.ndarray) -> None:
        """Refuse a batch of actions (already of the buffer's shape) the step cannot take."""
        raise NotImplementedError

    def from_method(self, action: Any) -> Any:
        """A method's action (an array, as a policy's ``predict`` gives it) as a plain action
        of this kind, which :meth:`command` then checks."""
        raise NotImplementedError

    def random_action(self, rng: np.random.Generator) -> Any:
        """An action drawn uniformly from the space (a demonstration's injected noise)."""
        raise NotImplementedError

    def speed_px(self, config: Any) -> float:
        """The greatest speed in px per second under ``config``."""
        raise NotImplementedError

    def step_reach(self, config: Any) -> float:
        """The farthest the robot's centre moves in one step under ``config``, px."""
        return self.speed_px(config) * config.dt

    def turn_step(self, config: Any) -> float | None:
        """The heading change of one turning action, if a turn is one fixed step (``None``
        for a continuous turn rate)."""
        return None

    def turn_action(self, config: Any, side: float = 1.0) -> Any:
        """The action that turns toward ``side`` (+1: increasing heading) as fast as it can,
        moving as little as it can (a replanner's way out when it has no path)."""
        raise NotImplementedError

    @property
    def robot_frame(self) -> bool:
        """Whether the features are the unicycle's layout (the goal in the robot's frame, and
        its velocity), which the compiled observation then writes."""
        return self.features == UNICYCLE_FEATURES

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class Primitives(RobotKind):
    """The thesis's three primitives: ``Discrete(3)``, forward ``forward_step`` px or a turn of
    ``turn_angle`` either way (:func:`navbench.env.robot.dynamics.step_batch`)."""

    name = "primitives"
    continuous = False
    features = OBSERVATION_FEATURES

    def action_space(self) -> Any:
        from gymnasium import spaces

        return spaces.Discrete(3)

    def action_buffer(self, n: int) -> np.ndarray:
        return np.zeros(n, dtype=np.int64)

    def command(self, action: Any) -> int:
        try:
            index = int(action)
        except (TypeError, ValueError):
            index = -1
        if index != action or not 0 <= index <= 2:
            raise InputError(f"action must be 0 (forward), 1 (left) or 2 (right), got {action!r}")
        return index

    def check_batch(self, actions: np.ndarray) -> None:
        # Read as unsigned, a negative action is larger than any valid one: one pass, not two
        # (each a tenth of a batch step of 64 from a pool).
        if actions.dtype.kind not in "iu" or actions.view(f"u{actions.dtype.itemsize}").max() > 2:
            raise InputError("actions must be integers 0 (forward), 1 (left) or 2 (right)")

    def from_method(self, action: Any) -> int:
        return int(np.asarray(action))

    def random_action(self, rng: np.random.Generator) -> int:
        return int(rng.integers(3))

    def speed_px(self, config: Any) -> float:
        return config.forward_step / config.dt

    def step_reach(self, config: Any) -> float:
        return config.forward_step

    def turn_step(self, config: Any) -> float | None:
        return config.turn_angle

    def turn_action(self, config: Any, side: float = 1.0) -> int:
        return LEFT if side > 0 else RIGHT


class Unicycle(RobotKind):
    """A velocity command ``Box(-1, 1, (2,))``, scaled to ``(v, omega)`` within the limits and
    reached through the acceleration limits over each period ``dt``; lengths in metres
    (:func:`navbench.env.robot.unicycle.step_unicycle_batch`)."""

    name = "unicycle"
    continuous = True
    features = UNICYCLE_FEATURES
    length_unit = "m"

    def action_space(self) -> Any:
        from gymnasium import spaces

        return spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

    def action_buffer(self, n: int) -> np.ndarray:
        return np.zeros((n, 2))

    def command(self, action: Any) -> np.ndarray:
        try:
            command = np.asarray(action, dtype=np.float64).reshape(2)
        except (TypeError, ValueError):
            raise InputError(
                f"a unicycle action must be two numbers (a, b), got {action!r}"
            ) from None
        if np.isnan(command).any():
            raise InputError(f"a unicycle action must not be NaN, got {action!r}")
        return command

    def check_batch(self, actions: np.ndarray) -> None:
        # Out of [-1, 1] is clipped by the step (Gymnasium's convention).
        if actions.dtype.kind not in "iuf" or np.isnan(actions).any():
            raise InputError("unicycle actions must be numbers (a, b), none of them NaN")

    def from_method(self, action: Any) -> np.ndarray:
        return np.asarray(action, dtype=np.float64).reshape(2)

    def random_action(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, 2)

    def speed_px(self, config: Any) -> float:
        return max(config.v_max, -config.v_min) / config.metres_per_px

    def turn_action(self, config: Any, side: float = 1.0) -> np.ndarray:
        # Stopped as far as v_min lets it (the command's first entry scales [v_min, v_max]).
        span = config.v_max - config.v_min
        return np.array([2.0 * (max(config.v_min, 0.0) - config.v_min) / span - 1.0, side])


_KINDS: dict[str, RobotKind] = {}


def register_kind(kind: RobotKind, step: Callable[..., Any] | None = None) -> RobotKind:
    """Make ``kind`` one that ``EnvConfig.action`` may name (with its step kernel, if given).

    Raises:
        InputError: for a name already taken by another kind, or one that is not an
            identifier.
    """
    name = getattr(kind, "name", None)
    if not isinstance(name, str) or not name.isidentifier():
        raise InputError(f"a robot kind's name must be an identifier, got {name!r}")
    if name in _KINDS and type(_KINDS[name]) is not type(kind):
        raise InputError(f"the robot kind {name!r} is registered already")
    _KINDS.setdefault(name, kind)
    if step is not None:
        bind_step(name, step)
    return _KINDS[name]


def unregister_kind(name: str) -> None:
    """Forget a registered kind (a test's toy); the built-in kinds stay."""
    if name in BUILTIN_KINDS:
        raise InputError(f"the built-in robot kind {name!r} cannot be removed")
    _KINDS.pop(name, None)


def bind_step(name: str, step: Callable[..., Any]) -> None:
    """Give the kind ``name`` its compiled step."""
    robot_kind(name).step = step


def robot_kind(name: str) -> RobotKind:
    """The registered kind called ``name``.

    Raises:
        InputError: for an unknown name, listing the known ones.
    """
    kind = _KINDS.get(name)
    if kind is None:
        raise InputError(f"action must be one of {', '.join(kind_names())}, got {name!r}")
    return kind


def kind_names() -> tuple[str, ...]:
    """The names of the registered kinds, the built-in ones first."""
    return tuple(_KINDS)


BUILTIN_KINDS = ("primitives", "unicycle")
register_kind(Primitives())
register_kind(Unicycle())
