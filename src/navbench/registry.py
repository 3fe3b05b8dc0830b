"""The method registry: every method navbench can run, by name, and the only place names live.

A method is either a *planner* (it answers ``plan(scenario, seed, budget)`` and the path tracker
drives its plan) or a *learned* policy (it answers ``predict(observation)``); both run through
the one episode loop into the same rows. The built-in methods are the rows of
:data:`BUILTIN_METHODS`; the OMPL planners among them differ only in the OMPL class they build.

Other packages add methods through the entry-point group ``navbench.methods``: the entry
point's name is the method's name, and its object is a :class:`MethodSpec`, or a subclass of
one of :mod:`navbench.methods`' bases, built as ``cls(settings)`` with its settings class
filled from ``--option``. ``examples/plugin`` is a complete plug-in package.

Listing names (:func:`method_names`) reads the installed packages' metadata only; a plug-in's
code is imported the first time one of its methods is looked up.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
from importlib.metadata import EntryPoint, entry_points
from typing import Any

from navbench.errors import InputError
from navbench.method_options import (
    DEFAULT_RESOLUTION,
    TUNED_BUDGET,
    MethodKind,
    MethodOptions,
    MethodSpec,
    fit_to_suite,
    grid_resolution,
    settings_of,
    with_settings,
)
from navbench.methods import Method, kind_of, missing, refusal
from navbench.validation import from_mapping

ENTRY_POINT_GROUP = "navbench.methods"

# The options and the spec are the registry's vocabulary: callers import them from here.
__all__ = [
    "DEFAULT_RESOLUTION",
    "MethodOptions",
    "MethodSpec",
    "fit_to_suite",
    "settings_of",
    "with_settings",
]


def settings_class(spec: MethodSpec) -> type:
    """The settings dataclass of ``spec`` (importing a built-in's module)."""
    if isinstance(spec.settings_type, str):
        module, _, name = spec.settings_type.partition(":")
        return getattr(importlib.import_module(module), name)
    return spec.settings_type


def method_settings(name: str, options: MethodOptions) -> Any:
    """The typed settings of method ``name`` under ``options``: its defaults, with the fields
    ``--option`` set.

    Raises:
        InputError: naming the option, for a field the method lacks or a value it refuses.
    """
    given = dict(dict(options.settings).get(name, ()))
    try:
        return from_mapping(settings_class(get_method(name)), given, f"--option {name}")
    except InputError:
        raise
    except (ValueError, TypeError) as exc:  # a plug-in's own check, named as the option
        raise InputError(f"--option {name}: {exc}") from None


def _astar(options: MethodOptions) -> Any:
    from navbench.planners.astar import GridAStar

    settings = method_settings("astar", options)
    return GridAStar(grid_resolution(options), settings.inflation, settings.corner_cutting)


def _optimal(options: MethodOptions) -> Any:
    from navbench.planners.optimal import OptimalPlanner

    return OptimalPlanner(method_settings("optimal", options).segments)


def _ompl(
    name: str, ompl_class: str, summary: str, budget: int | None = None, roadmap: bool = False
) -> MethodSpec:
    """A row of the OMPL table: ``ompl.geometric.<ompl_class>`` as a planner."""

    def build(options: MethodOptions) -> Any:
        from navbench.planners.ompl import DEFAULT_BUDGET, OmplPlanner

        base = DEFAULT_BUDGET if budget is None else budget
        scaled = base if options.budget_scale == 1.0 else round(base * options.budget_scale)
        simplify = method_settings(name, options).simplify
        return OmplPlanner(name, ompl_class, simplify, scaled, roadmap, options.extension)

    settings = "navbench.planners.ompl:OmplSettings"
    return MethodSpec(name, "planner", summary, build, stochastic=True, settings_type=settings)


def _sensed(name: str, incremental: bool, summary: str) -> MethodSpec:
    def build(options: MethodOptions) -> Any:
        from navbench.replanners.sensed import SensedPlanner

        margin = method_settings(name, options).shield_margin
        return SensedPlanner(name, incremental, grid_resolution(options), margin)

    settings = "navbench.replanners.sensed:SensedSettings"
    return MethodSpec(name, "online", summary, build, settings_type=settings)


def _lattice(options: MethodOptions) -> Any:
    from navbench.planners.lattice import LatticePlanner

    return LatticePlanner()


def _orca_robot(options: MethodOptions) -> Any:
    from navbench.controllers.orca_robot import OrcaRobot

    return OrcaRobot()


def _social_force_robot(options: MethodOptions) -> Any:
    from navbench.controllers.social_force_robot import SocialForceRobot

    return SocialForceRobot()


def _dwa(options: MethodOptions) -> Any:
    from navbench.controllers.dwa import DynamicWindow

    return DynamicWindow()


def _mppi(options: MethodOptions) -> Any:
    from navbench.controllers.mppi import Mppi

    return Mppi(settings=method_settings("mppi", options))


def _learned(name: str, sb3_class: str, summary: str) -> MethodSpec:
    def build(options: MethodOptions) -> Any:
        return _load_policy(name, options.model, options.trust_model, options.action)

    return MethodSpec(name, "learned", summary, build, sb3_class=sb3_class)


@functools.lru_cache(maxsize=8)
def _load_policy(name: str, model: str | None, trust: bool, action: str) -> Any:
    """Load each model once per process (a worker runs many scenarios with it)."""
    return load_learned(name, model, trust=trust, action=action)


def load_learned(
    name: str, path: Any = None, config: Any = None, trust: bool = False, action: str = "primitives"
) -> Any:
    """The learned method ``name`` with the model at ``path`` (default: the one shipped for
    ``action``), its spaces checked against the environment of ``config``; a Stable-Baselines3
    archive only with ``trust`` (:func:`navbench.agents.policies.load_policy`)."""
    from navbench.agents.policies import load_policy

    return load_policy(name, sb3_class(name), path, config, trust, action)


#: The built-in methods, in the order summaries list them.
BUILTIN_METHODS: tuple[MethodSpec, ...] = (
    MethodSpec(
        "astar",
        "planner",
        "8-connected grid A* (the thesis baseline)",
        _astar,
        settings_type="navbench.planners.astar:AStarSettings",
    ),
    MethodSpec(
        "optimal",
        "planner",
        "the exact shortest path (a visibility graph)",
        _optimal,
        settings_type="navbench.planners.optimal:OptimalSettings",
    ),
    MethodSpec(
        "lattice",
        "online",
        "the fewest steps a lattice search finds with the three primitives",
        _lattice,
    ),
    _ompl("rrt", "RRT", "RRT (LaValle 1998), the first path found"),
    # The main job's two sampling planners run the budget their tuning cards chose.
    _ompl(
        "rrtconnect",
        "RRTConnect",
        "RRT-Connect (Kuffner and LaValle 2000), two trees",
        budget=TUNED_BUDGET,
    ),
    _ompl(
        "rrtstar",
        "RRTstar",
        "RRT* (Karaman and Frazzoli 2011), rewired until the budget",
        budget=TUNED_BUDGET,
    ),
    _ompl(
        "informed_rrtstar",
        "InformedRRTstar",
        "Informed RRT* (Gammell et al. 2014), samples the improving ellipse",
    ),
    _ompl("bitstar", "BITstar", "BIT* (Gammell et al. 2015), batches of informed samples"),
    # Each roadmap milestone connects to many neighbours, so an iteration costs several of an
    # RRT's; 1000 iterations give paths within about 2 % of the optimum.
    _ompl("prmstar", "PRMstar", "PRM* (Karaman and Frazzoli 2011), a roadmap", 1000, True),
    _sensed("astar_replan", False, "A* on the grid its rays have sensed, replanned from scratch"),
    _sensed("dstar_lite", True, "D* Lite (Koenig and Likhachev 2002) on the grid its rays sensed"),
    MethodSpec("dwa", "online", "the dynamic window approach (Fox et al. 1997), local", _dwa),
    MethodSpec(
        "orca_robot",
        "online",
        "the robot as one more ORCA agent (van den Berg et al. 2011), CrowdNav's baseline",
        _orca_robot,
    ),
    MethodSpec(
        "social_force_robot",
        "online",
        "the robot driven by the social force model (Helbing and Molnar 1995)",
        _social_force_robot,
    ),
    MethodSpec(
        "mppi",
        "online",
        "Model Predictive Path Integral control (pytorch-mppi), unicycle",
        _mppi,
        settings_type="navbench.controllers.mppi:MppiSettings",
    ),
    _learned("ppo", "PPO", "a Stable-Baselines3 PPO model (default: the shipped one)"),
    _learned(
        "recurrent_ppo",
        "RecurrentPPO",
        "an sb3-contrib RecurrentPPO model (an LSTM policy: memory instead of stacked frames)",
    ),
    # Trained among pedestrians (their recipes: training/hyperparams/ppo_crowd*.yaml): the
    # one sees them through its rays only, the other is also given their states.
    _learned("ppo_crowd", "PPO", "PPO trained among pedestrians, which sees them by its rays"),
    _learned(
        "ppo_crowd_states",
        "PPO",
        "PPO trained among pedestrians, also given their states within its rays' range",
    ),
    _learned(
        "ppo_crowd_attention",
        "PPO",
        "PPO with attention over the pedestrians it sees (a set of their states, occluded)",
    ),
    # Trained on BARN's training worlds, the Jackal's scan (training/hyperparams/ppo_barn.yaml).
    _learned("ppo_barn", "PPO", "PPO trained on BARN's training worlds, the Jackal's 720 beams"),
    _learned("a2c", "A2C", "a Stable-Baselines3 A2C model"),
    _learned("dqn", "DQN", "a Stable-Baselines3 DQN model"),
    _learned("sac", "SAC", "a Stable-Baselines3 SAC model (the unicycle's continuous commands)"),
    _learned("td3", "TD3", "a Stable-Baselines3 TD3 model (the unicycle's continuous commands)"),
)


def _plugin_entry_points() -> dict[str, EntryPoint]:
    builtin = {m.name for m in BUILTIN_METHODS}
    # A plug-in cannot replace a built-in method: rows named "astar" always mean navbench's A*.
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name not in builtin}


def knowledge_conflict(name: str, config: Any, options: MethodOptions | None = None) -> str | None:
    """Why method ``name`` cannot run with the environment ``config`` (``None`` if it can),
    as its own ``refuses`` says, after its name. A learned policy's fit to the environment is
    checked when its model loads (:meth:`navbench.agents.policies.LearnedPolicy.check_environment`),
    so no model is loaded to ask."""
    if get_method(name).kind == "learned":
        return None
    return refusal_of(name, make_method(name, options or MethodOptions()), config)


def refusal_of(name: str, method: Any, config: Any) -> str | None:
    """Why the built ``method`` (registered as ``name``) refuses ``config``, after its name,
    or ``None``."""
    reason = refusal(method, config)
    return None if reason is None else f"{name} {reason}"


def method_names(kind: MethodKind | None = None) -> tuple[str, ...]:
    """Names of the registered methods (built-in first), optionally of one ``kind``. Plug-ins
    are listed without importing them, except when ``kind`` asks for theirs."""
    builtin = tuple(m.name for m in BUILTIN_METHODS if kind in (None, m.kind))
    plugins = tuple(_plugin_entry_points())
    if kind is not None:
        plugins = tuple(n for n in plugins if get_method(n).kind == kind)
    return builtin + plugins


@functools.cache
def get_method(name: str) -> MethodSpec:
    """The method registered as ``name``.

    Raises:
        InputError: for an unknown name (listing the known ones), or a plug-in that cannot be
            imported or is not a method.
    """
    for spec in BUILTIN_METHODS:
        if spec.name == name:
            return spec
    entry = _plugin_entry_points().get(name)
    if entry is None:
        raise InputError(
            f"unknown algorithm {name!r}; known algorithms are {', '.join(method_names())}"
        )
    try:
        target = entry.load()
    except Exception as exc:  # a broken plug-in is the plug-in's fault, named as such
        raise InputError(
            f"the plug-in method {name!r} ({entry.value}) cannot be imported: "
            f"{type(exc).__name__}: {exc}"
        ) from None
    return _plugin_spec(name, entry, target)


def _plugin_spec(name: str, entry: EntryPoint, target: Any) -> MethodSpec:
    where = f"the plug-in method {name!r} ({entry.value})"
    if isinstance(target, MethodSpec):
        if target.name != name:
            raise InputError(f"{where} is registered as {name!r} but names itself {target.name!r}")
        # Its source is where it came from, whatever it says: rows and knowledge tell a
        # plug-in from navbench's own methods by it.
        return dataclasses.replace(target, source=entry.value)
    if not isinstance(target, type):
        raise InputError(f"{where} is neither a MethodSpec nor a class")
    kind, lacks = kind_of(target)
    if kind is None:
        raise InputError(f"{where} keeps no method protocol (navbench.methods): {lacks}")
    summary = (target.__doc__ or "").strip().splitlines()[0:1] or [f"plug-in {kind}"]
    if not issubclass(target, Method):
        # navbench 0.2's contract: a class of its own, built with the run's options.
        return MethodSpec(name, kind, summary[0], target, source=entry.value)

    def build(options: MethodOptions) -> Any:
        return target(method_settings(name, options))

    return MethodSpec(
        name, kind, summary[0], build, source=entry.value, settings_type=target.settings_type
    )


def make_method(name: str, options: MethodOptions) -> Any:
    """A fresh method ``name`` configured by ``options``.

    Raises:
        InputError: when what a plug-in's ``MethodSpec`` builds does not keep the protocol
            of its kind (a class of its own was checked when it was loaded).
    """
    spec = get_method(name)
    method = spec.build(options)
    if spec.source != "navbench":
        lacking = missing(type(method), spec.kind)
        if lacking:
            raise InputError(
                f"the plug-in method {name!r} ({spec.source}) builds a {type(method).__name__},"
                f" which lacks {', '.join(lacking)} for a {spec.kind} method (navbench.methods)"
            )
    # What the run gives it of the map: the evaluation's, handed to every method alike.
    method.map_knowledge = options.map_knowledge
    return method


def parse_algorithms(text: str) -> tuple[str, ...]:
    """``"astar,rrtstar"`` -> ``("astar", "rrtstar")``; an unknown name is an error listing
    the known ones."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise InputError(f"--algo needs at least one algorithm; known: {', '.join(method_names())}")
    for name in names:
        get_method(name)
    if len(set(names)) != len(names):
        raise InputError(f"--algo names an algorithm twice: {text!r}")
    return names


def is_learned(name: str) -> bool:
    return get_method(name).kind == "learned"


def is_stochastic(name: str) -> bool:
    return get_method(name).stochastic


def sb3_class(name: str) -> Any:
    """The Stable-Baselines3 class of the learned method ``name`` (imports SB3)."""
    spec = get_method(name)
    if spec.sb3_class is None:
        known = ", ".join(m.name for m in BUILTIN_METHODS if m.sb3_class)
        raise InputError(f"{name!r} is not a Stable-Baselines3 method; those are {known}")
    import stable_baselines3

    if hasattr(stable_baselines3, spec.sb3_class):
        return getattr(stable_baselines3, spec.sb3_class)
    import sb3_contrib  # the algorithms SB3 keeps apart (RecurrentPPO)

    return getattr(sb3_contrib, spec.sb3_class)
