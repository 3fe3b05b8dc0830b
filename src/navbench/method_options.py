"""The options a run gives its methods, and what the map chooses of them.

:class:`MethodOptions` holds what a run sets for every method (the grid planners' cell, the
sampling planners' budget scale and step, a learned method's model) and each method's own
settings from ``--option`` (:func:`with_settings`); :func:`fit_to_suite` resolves what is left
to the map. :class:`MethodSpec` is one row of the registry (:mod:`navbench.registry`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from navbench.env.settings import MAP_KNOWLEDGE
from navbench.errors import InputError
from navbench.methods import NoSettings

if TYPE_CHECKING:
    from navbench.scenarios import Suite

MethodKind = Literal["planner", "online", "learned"]

#: The iteration budget that RRT* and RRT-Connect's tuning cards chose (the other OMPL
#: planners keep :data:`navbench.planners.ompl.DEFAULT_BUDGET`).
TUNED_BUDGET = 1500


@dataclass(frozen=True)
class MethodOptions:
    """Settings of the methods; each method reads the ones that concern it."""

    resolution: float | None = None
    """The grid planners' (A*, ``astar_replan``, ``dstar_lite``) cell side in px; ``None``
    fits the map (:func:`fit_to_suite`)."""
    settings: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()
    """Each method's own settings that differ from its defaults, ``((name, ((field, value),
    ...)), ...)``, as ``--option NAME.FIELD=VALUE`` gives them; its class checks them
    (:func:`method_settings`)."""
    model: str | None = None
    """Learned policies: the model file (default: the model navbench ships for ``action``)."""
    action: str = "primitives"
    """The robot's action mode (``EnvConfig.action``), which picks a learned method's shipped
    model; an evaluation sets it from its environment."""
    extension: float | None = None
    """The tree-growing sampling planners' longest step in px (OMPL's ``range``); ``None``:
    OMPL's default, or what :func:`fit_to_suite` chooses for the map."""
    budget_scale: float = 1.0
    """The sampling planners' default budgets are multiplied by this (:func:`fit_to_suite`
    sets it from the map's area); an explicit ``--budget`` is taken as it is."""
    trust_model: bool = False
    """Learned policies: also load Stable-Baselines3 archives, which are unpickled and so can
    run code (the user's ``--trust-model``; a benchmark file cannot set it)."""
    map_knowledge: str = "auto"
    """What the evaluation gives the methods of the map
    (:data:`navbench.env.settings.MAP_KNOWLEDGE`): the whole static map (``full``), only what
    their rays reveal (``sensed``), or each one's own (``auto``); the registry hands it to
    every method it builds (``Method.map_knowledge``).
    It is the run's, not the environment's, which a policy never sees the map of."""

    def __post_init__(self) -> None:
        if self.map_knowledge not in MAP_KNOWLEDGE:
            raise InputError(
                f"map_knowledge must be one of {', '.join(MAP_KNOWLEDGE)}, "
                f"got {self.map_knowledge!r}"
            )


@dataclass(frozen=True)
class MethodSpec:
    """One registered method."""

    name: str
    """The name ``--algo`` takes and the results' ``algorithm`` column holds."""
    kind: MethodKind
    """``planner`` (plans once on the map it is given, then the tracker drives), ``online``
    (senses and replans as it goes: ``begin`` and ``act``) or ``learned``. Learned methods run
    in clean (forkserver) workers, since a forked copy of a process that loaded PyTorch can
    deadlock on its thread pool."""
    summary: str
    """One line for ``--algo``'s help and the documentation."""
    build: Callable[[MethodOptions], Any]
    """A fresh method from the run's options."""
    sb3_class: str | None = None
    """Learned methods: the Stable-Baselines3 class that trains and loads the model."""
    source: str = "navbench"
    """``navbench``, or the entry point a plug-in registered it with."""
    stochastic: bool = False
    """Its answer depends on the episode's seed (a sampling planner): ``--planner-seeds K``
    runs it K times per scenario."""
    settings_type: type | str = NoSettings
    """Its typed settings (a frozen dataclass that checks itself), which ``--option`` sets;
    a built-in names it as ``"module:Class"``, imported when it is first needed."""


#: The grid planners' cell on generated maps, the thesis's (its tuning held it there).
DEFAULT_RESOLUTION = 12.0
#: The arena the sampling planners' budgets were tuned on (the thesis's, px).
TUNED_AREA = 768.0 * 576.0
#: On a grid-born map the sampling planners' budgets are this many times their area's share:
#: a street or game map's passages are a few px wider than the robot, where the thesis's 8
#: rectangles leave tens, so the same density of samples finds them less often. Measured
#: (``benchmarks/real_maps.py``, 20 problems with 1 px to spare): RRT* planned 17 of 20 on
#: den520d and 18 of 20 on brc202d at the area's share, all 40 at twice it.
GRID_MAP_BUDGET_FACTOR = 2.0


def grid_resolution(options: MethodOptions) -> float:
    """The grid planners' cell: the options' own, or :data:`DEFAULT_RESOLUTION`."""
    return DEFAULT_RESOLUTION if options.resolution is None else options.resolution


def fit_to_suite(options: MethodOptions, suite: Suite) -> MethodOptions:
    """The options with the settings left to the map resolved for ``suite``.

    - The grid planners' cell, unless set: 12 px on generated maps; on a map converted from a
      grid (MovingAI, ROS: the suite carries its ``cell_px``), the smaller of its cell and a
      third of the robot's radius, so that a passage one cell wider than the robot still has
      grid cells whose centres the robot fits on.
    - The sampling planners' budgets scale with the arena's area over the thesis arena's
      (never below 1), so that their samples stay as dense as where they were tuned; on a
      grid-born map twice that (:data:`GRID_MAP_BUDGET_FACTOR`), and the tree planners step
      at most the robot's diameter (OMPL's default, a fifth of the arena's diagonal, is almost
      always blocked in a street or a corridor).
    """
    changes: dict[str, Any] = {}
    source = suite.extras.get("source") if isinstance(suite.extras, dict) else None
    cell = source.get("cell_px") if isinstance(source, dict) else None
    grid_born = isinstance(cell, int | float) and cell > 0
    if grid_born:
        radius = min(s.robot_radius for s in suite)
        if options.resolution is None:
            changes["resolution"] = float(min(cell, radius / 3))
        if options.extension is None:
            changes["extension"] = 2.0 * radius
    scale = max(max(s.arena_width * s.arena_height for s in suite) / TUNED_AREA, 1.0)
    if grid_born:
        scale *= GRID_MAP_BUDGET_FACTOR
    if options.budget_scale == 1.0 and scale > 1.0:
        changes["budget_scale"] = scale
    return dataclasses.replace(options, **changes) if changes else options


def settings_of(method: Any, budget: int | None) -> str:
    """The settings a map may choose, as the rows and the summary say them: the grid
    planners' cell and the sampling planners' budget (empty for other methods)."""
    options = method.options() if hasattr(method, "options") else {}
    parts = []
    if isinstance(options.get("resolution"), int | float):
        parts.append(f"grid {options['resolution']:g} px")
    if isinstance(options.get("default_budget"), int):
        parts.append(f"budget {budget if budget is not None else options['default_budget']}")
    if isinstance(options.get("extension"), int | float):
        parts.append(f"step {options['extension']:g} px")
    return "; ".join(parts)


def with_settings(options: MethodOptions, name: str, **fields: Any) -> MethodOptions:
    """``options`` with method ``name``'s ``fields`` set (over any it already sets)."""
    merged = dict(options.settings)
    merged[name] = tuple(sorted({**dict(merged.get(name, ())), **fields}.items()))
    return dataclasses.replace(options, settings=tuple(sorted(merged.items())))
