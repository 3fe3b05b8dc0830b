"""The method registry: every method navbench can run, by name, and the only place names live.

A method is either a *planner* (it answers ``plan(scenario, seed, budget)`` and the path tracker
drives its plan) or a *learned* policy (it answers ``predict(observation)``); both run through
the one episode loop into the same rows. The built-in methods are the rows of
:data:`BUILTIN_METHODS`; the OMPL planners among them differ only in the OMPL class they build.

Other packages add methods through the entry-point group ``navbench.methods``: the entry
point's name is the method's name, and its object is a :class:`MethodSpec`, or a class whose
instances have ``plan`` (a planner) or ``predict`` (a policy), built as ``cls(options)`` with
the run's :class:`MethodOptions`. ``examples/plugin`` is a complete plug-in package.

Listing names (:func:`method_names`) reads the installed packages' metadata only; a plug-in's
code is imported the first time one of its methods is looked up.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import TYPE_CHECKING, Any, Literal

from navbench.errors import InputError
from navbench.methods import kind_of, missing

ENTRY_POINT_GROUP = "navbench.methods"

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
    inflation: Literal["round", "square"] = "round"
    """A*: exact rounded inflation of the rectangles, or the thesis's square one."""
    corner_cutting: bool = False
    """A*: allow a diagonal move past a blocked cell."""
    segments: int = 8
    """Exact solver: polygon segments per quarter circle of a rounded corner."""
    simplify: bool = False
    """OMPL planners: shortcut and smooth the path after planning."""
    shield_margin: float = 2.0
    """``astar_replan``, ``dstar_lite``: px kept between the robot's surface and every sensed
    point, in the grid and the shield (chosen on development maps: its tuning card)."""
    model: str | None = None
    """Learned policies: the model file (default: the model navbench ships for ``action``)."""
    mppi_samples: int = 256
    """``mppi``: command sequences sampled each control period."""
    mppi_horizon: int = 12
    """``mppi``: control periods each sequence looks ahead."""
    mppi_temperature: float = 1.0
    """``mppi``: the path integral's temperature."""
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


def _astar(options: MethodOptions) -> Any:
    from navbench.planners.astar import GridAStar

    return GridAStar(grid_resolution(options), options.inflation, options.corner_cutting)


def _optimal(options: MethodOptions) -> Any:
    from navbench.planners.optimal import OptimalPlanner

    return OptimalPlanner(options.segments)


def _ompl(
    name: str, ompl_class: str, summary: str, budget: int | None = None, roadmap: bool = False
) -> MethodSpec:
    """A row of the OMPL table: ``ompl.geometric.<ompl_class>`` behind the planner protocol."""

    def build(options: MethodOptions) -> Any:
        from navbench.planners.ompl import DEFAULT_BUDGET, OmplPlanner

        base = DEFAULT_BUDGET if budget is None else budget
        scaled = base if options.budget_scale == 1.0 else round(base * options.budget_scale)
        return OmplPlanner(name, ompl_class, options.simplify, scaled, roadmap, options.extension)

    return MethodSpec(name, "planner", summary, build, stochastic=True)


def _sensed(name: str, incremental: bool, summary: str) -> MethodSpec:
    def build(options: MethodOptions) -> Any:
        from navbench.replanners.sensed import SensedPlanner

        resolution = grid_resolution(options)
        return SensedPlanner(name, incremental, resolution, options.shield_margin)

    return MethodSpec(name, "online", summary, build)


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
    from navbench.controllers.mppi import Mppi, MppiSettings

    settings = MppiSettings(
        samples=options.mppi_samples,
        horizon=options.mppi_horizon,
        temperature=options.mppi_temperature,
    )
    return Mppi(settings=settings)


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
    MethodSpec("astar", "planner", "8-connected grid A* (the thesis baseline)", _astar),
    MethodSpec("optimal", "planner", "the exact shortest path (a visibility graph)", _optimal),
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
        "mppi", "online", "Model Predictive Path Integral control (pytorch-mppi), unicycle", _mppi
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


def knowledge_conflict(name: str, config: Any) -> str | None:
    """Why method ``name`` cannot run with the environment ``config`` (``None`` if it can): a
    planner handed the whole map has no sensed-map variant, and the lattice's replayed actions
    need exact motion among static obstacles."""
    whole_map = get_method(name).kind == "planner" or name == "lattice"
    if getattr(config, "map_knowledge", "auto") == "sensed" and whole_map:
        return (
            f"{name} plans on the whole map, so it cannot run with map_knowledge='sensed'; "
            "the methods of sensed maps are astar_replan, dstar_lite, dwa and mppi"
        )
    continuous = config is not None and config.kind.continuous
    if name == "mppi" and config is not None and not continuous:
        return "mppi commands the unicycle's velocities; run it with --env action=unicycle"
    if name == "lattice" and continuous:
        return (
            "lattice searches and replays the three primitives; it has no unicycle variant "
            "(the unicycle's planners are driven by Regulated Pure Pursuit)"
        )
    if name == "lattice" and config is not None:
        from navbench.planners.lattice import exact_motion

        if not exact_motion(config):
            return (
                "lattice replays the actions it searched, so it needs motion_noise_step = 0, "
                "motion_noise_turn = 0, moving_obstacles = 0 and a turn_angle that divides "
                f"the circle; got motion_noise_step={config.motion_noise_step}, "
                f"motion_noise_turn={config.motion_noise_turn}, "
                f"moving_obstacles={config.moving_obstacles}, turn_angle={config.turn_angle}"
            )
    return None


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
    return MethodSpec(name, kind, summary[0], target, source=entry.value)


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
