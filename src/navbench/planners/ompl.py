"""What the OMPL planners share: the problem set-up, the validity checker, reproducible queries.

The state space is the plane of the robot's centre, bounded a radius inside the walls; a state
is valid when the robot's disc there has non-negative clearance (the environment's own
:func:`navbench.geometry.clearance`). A motion is checked once, exactly: the disc swept along the
segment (:func:`navbench.geometry.disc_motion_free`), as the environment checks the robot's own
steps. OMPL's default checks states a pixel apart along it, one call into Python each, which
made most of RRT*'s time, and it passes a disc that grazes a corner between two of them (by up
to 0.01 px). The goal is the goal disc.

Budgets are iteration counts: the query ends when the planner has evaluated its termination
condition ``budget`` times (once per iteration of its main loop), never on wall-clock time.

OMPL seeds its random numbers once per process: ``RNG.setSeed`` is refused after any sampling.
So each query runs in a child process forked for it, which sets the seed, plans with a fresh
``SimpleSetup`` and planner, and sends the result back. The same scenario and seed give the same
path in any process and in any order, and a planner that crashes takes only its child down.
"""

from __future__ import annotations

import ctypes
import functools
import importlib
import math
import os
import pickle
import signal
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from navbench import interrupt
from navbench.errors import WorkerCrashedError
from navbench.geometry import clearance, disc_motion_free
from navbench.methods import PlannerMethod
from navbench.plans import PlanResult, length_to_goal_disc
from navbench.scenarios import Scenario

#: Default iteration budget of the sampling planners.
DEFAULT_BUDGET = 3000


@dataclass(frozen=True)
class OmplSettings:
    """An OMPL planner's settings (``--option rrtstar.simplify=true``, and so on); its budget
    is the run's ``--budget`` and its step the map's (:func:`navbench.registry.fit_to_suite`)."""

    simplify: bool = False
    """Shortcut and smooth the path after planning (OMPL's path simplifier)."""


class OmplPlanner(PlannerMethod):
    """An OMPL geometric planner behind the planner protocol; the registry's OMPL table names
    the OMPL class of each (``rrt`` is ``ompl.geometric.RRT``, and so on).

    ``nodes_expanded`` is the number of vertices in the planner's graph (tree or roadmap) at the
    end of the query; ``collision_checks`` the number of validity tests, each of a state or of a
    motion (a motion's is one exact test of the swept disc).
    """

    settings_type = OmplSettings

    def __init__(
        self,
        name: str,
        ompl_class: str,
        simplify: bool = False,
        default_budget: int | None = None,
        roadmap: bool = False,
        extension: float | None = None,
    ) -> None:
        self.name = name
        self.ompl_class = ompl_class
        """Attribute of ``ompl.geometric`` that builds the planner."""
        self.simplify = bool(simplify)
        self.default_budget = DEFAULT_BUDGET if default_budget is None else default_budget
        self.roadmap = roadmap
        """Grow a roadmap and answer the query on this thread (PRM*: see its module)."""
        self.extension = extension
        """The tree planners' longest step (OMPL's ``range``) in px; ``None``: OMPL's default,
        a fifth of the arena's diagonal."""
        # Compile the validity checkers and import OMPL here, once, rather than in every forked
        # query: the import alone is about 40 ms, where RRT-Connect plans in 2. (Importing
        # samples nothing, so each query can still set OMPL's seed.)
        clearance(1.0, 1.0, 0.5, np.zeros((0, 4)), 0, 2.0, 2.0)
        disc_motion_free(1.0, 1.0, 1.5, 1.0, 0.5, np.zeros((0, 4)), 0, 3.0, 2.0)
        for module in ("ompl.base", "ompl.geometric", "ompl.util"):
            importlib.import_module(module)

    def options(self) -> dict[str, Any]:
        return {
            "planner": self.ompl_class,
            "simplify": self.simplify,
            "default_budget": self.default_budget,
            "motion_check": "the swept disc, exactly",
            # Only when set: the rows of a run on OMPL's default keep their configuration hash.
            **({"extension": self.extension} if self.extension is not None else {}),
        }

    def plan(self, scenario: Scenario, seed: int, budget: int | None = None) -> PlanResult:
        iterations = self.default_budget if budget is None else budget
        return run_forked(_solve, self, scenario, seed, iterations)

    def solve(
        self, setup: Any, ompl_planner: Any, ptc: Any, scenario: Scenario
    ) -> tuple[list[tuple[float, float]] | None, str]:
        """Run the query: the path's points (``None`` when none reached the goal disc) and
        OMPL's status."""
        if self.roadmap:
            from navbench.planners.prmstar import solve_on_roadmap

            return solve_on_roadmap(setup, ompl_planner, ptc, scenario)
        status = setup.solve(ptc)
        if not setup.haveExactSolutionPath():
            return None, str(status)
        if self.simplify:
            setup.simplifySolution()
        path = setup.getSolutionPath()
        points = [
            (float(path.getState(i)[0]), float(path.getState(i)[1]))
            for i in range(path.getStateCount())
        ]
        return points, str(status)


def run_forked(fn: Any, *args: Any) -> Any:
    """Run ``fn(*args)`` in a forked child and return its result (or raise its error)."""
    read_end, write_end = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: it must leave by os._exit whatever happens
        # Otherwise an error (say, a broken pipe because the parent was killed) would unwind
        # into the parent's stack, and a copy of a pool worker would go on taking its tasks.
        try:
            _child(fn, args, parent, read_end, write_end)
        finally:
            os._exit(0)
    os.close(write_end)
    if interrupt.REQUESTED.is_set():
        # A Ctrl-C that lands during the fork raises inside an at-fork hook (logging's), where
        # it is printed as "ignored" and lost: stop here rather than wait on the query.
        os.close(read_end)
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise KeyboardInterrupt
    with os.fdopen(read_end, "rb") as incoming:
        data = incoming.read()
    _, status = os.waitpid(pid, 0)
    if not data:
        if os.WIFSIGNALED(status) and os.WTERMSIG(status) in _KILLED_FROM_OUTSIDE:
            # The OOM killer or a user, not the planner: recording an error row would make the
            # run's rows depend on what else happened on the machine.
            raise WorkerCrashedError(
                f"the OMPL planner's process was killed ({_describe(status)}); every scenario "
                "finished before it is kept: run the same command with --resume"
            )
        raise RuntimeError(f"the OMPL planner's process died ({_describe(status)})")
    kind, value = pickle.loads(data)
    if kind == "error":
        raise RuntimeError(value)
    return value


#: Signals that end a query from outside; a planner's own crash (SIGSEGV, SIGABRT, ...) is an
#: ``error`` row instead, since it happens again on the same scenario and seed.
_KILLED_FROM_OUTSIDE = (signal.SIGKILL, signal.SIGTERM, signal.SIGHUP)


def _child(fn: Any, args: tuple[Any, ...], parent: int, read_end: int, write_end: int) -> None:
    # Ctrl-C is the parent's to handle; the child finishes its (bounded) query either way.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    if os.getppid() != parent:
        return  # the parent died before the request above took effect
    os.close(read_end)
    try:
        payload = pickle.dumps(("ok", fn(*args)))
    except BaseException as exc:  # everything goes back to the parent
        payload = pickle.dumps(("error", f"{type(exc).__name__}: {exc}"))
    with os.fdopen(write_end, "wb") as out:
        out.write(payload)


def _die_with_parent() -> None:
    """Ask Linux to kill this process when its parent dies (prctl PR_SET_PDEATHSIG): a query
    whose worker was killed has nobody to answer to. Elsewhere it runs to its bounded end."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # 1 is PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _describe(status: int) -> str:
    if os.WIFSIGNALED(status):
        return f"signal {os.WTERMSIG(status)}"
    return f"exit code {os.WEXITSTATUS(status)}"


def problem(scenario: Scenario) -> tuple[Any, list[int]]:
    """The query's ``SimpleSetup`` on ``scenario``: the state space, the validity checker, the
    motion validator, the start and the goal disc, and the path-length objective; with the
    one-element list that counts the validity tests made."""
    from ompl import base as ob
    from ompl import geometric as og

    r = scenario.robot_radius
    width, height = scenario.arena
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, r)
    bounds.setHigh(0, width - r)
    bounds.setLow(1, r)
    bounds.setHigh(1, height - r)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    # A writable copy, whether the scenario's boxes are read-only or not (they are until pickled
    # to a worker): Numba compiles apart for read-only arrays, and the checkers are compiled
    # for writable ones above, once.
    boxes = np.array(scenario.boxes, dtype=np.float64, order="C")
    n_boxes = boxes.shape[0]
    checks = [0]

    def valid(state: Any) -> bool:
        checks[0] += 1
        return clearance(state[0], state[1], r, boxes, n_boxes, width, height) >= 0.0

    setup.setStateValidityChecker(valid)
    info = setup.getSpaceInformation()
    # The motion validator does not read it; OMPL's path interpolation and simplification
    # count segments by it.
    info.setStateValidityCheckingResolution(1.0 / space.getMaximumExtent())

    def motion_free(a: Any, b: Any) -> bool:
        checks[0] += 1
        return disc_motion_free(a[0], a[1], b[0], b[1], r, boxes, n_boxes, width, height)

    info.setMotionValidator(_motion_validator_class()(info, motion_free))
    start, goal = space.allocState(), space.allocState()
    start[0], start[1] = scenario.start
    (goal[0], goal[1]), threshold = goal_state(scenario, boxes)
    setup.setStartAndGoalStates(start, goal, threshold)
    setup.getProblemDefinition().setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    return setup, checks


def goal_state(scenario: Scenario, boxes: np.ndarray) -> tuple[tuple[float, float], float]:
    """The goal state and its threshold: the goal point and the goal radius; or, where the disc
    does not fit on the goal point (a real map's narrow goal cell), the point of the goal disc
    nearest to it where the disc does fit, with the radius of the disc around that point that
    stays inside the goal disc. A tree-growing planner (RRT-Connect) grows from this state, so
    an invalid one would make every query fail."""
    r = scenario.robot_radius
    width, height = scenario.arena
    gx, gy = scenario.goal
    n_boxes = boxes.shape[0]
    if clearance(gx, gy, r, boxes, n_boxes, width, height) >= 0.0:
        return (gx, gy), scenario.goal_radius
    reach = scenario.goal_radius
    offsets = np.arange(-math.floor(reach), math.floor(reach) + 1, dtype=np.float64)
    dx, dy = np.meshgrid(offsets, offsets)
    distance = np.hypot(dx, dy).ravel()
    for k in np.argsort(distance, kind="stable"):
        if distance[k] >= reach:
            break
        x, y = gx + dx.flat[k], gy + dy.flat[k]
        if clearance(x, y, r, boxes, n_boxes, width, height) >= 0.0:
            return (float(x), float(y)), reach - float(distance[k])
    return (gx, gy), scenario.goal_radius


def _solve(planner: OmplPlanner, scenario: Scenario, seed: int, iterations: int) -> PlanResult:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
    started = time.perf_counter()
    setup, checks = problem(scenario)
    info = setup.getSpaceInformation()
    ompl_planner = getattr(og, planner.ompl_class)(info)
    if planner.extension is not None and hasattr(ompl_planner, "setRange"):
        ompl_planner.setRange(planner.extension)
    setup.setPlanner(ompl_planner)
    setup.setup()
    calls = [0]

    def out_of_budget() -> bool:
        calls[0] += 1
        return calls[0] > iterations

    points, status = planner.solve(
        setup, ompl_planner, ob.PlannerTerminationCondition(out_of_budget), scenario
    )
    data = ob.PlannerData(info)
    ompl_planner.getPlannerData(data)
    nodes = int(data.numVertices())
    if points is None:
        return PlanResult(
            "budget",
            nodes_expanded=nodes,
            collision_checks=checks[0],
            planning_time_s=time.perf_counter() - started,
            reason=f"no path into the goal disc within {iterations} iterations ({status})",
        )
    points = tuple(points)
    return PlanResult(
        "planned",
        path=points,
        planned_length=length_to_goal_disc(points, scenario.goal, scenario.goal_radius),
        nodes_expanded=nodes,
        collision_checks=checks[0],
        planning_time_s=time.perf_counter() - started,
    )


@functools.cache
def _motion_validator_class() -> type:
    """OMPL's motion validator as a plain Python callable, as its validity checker is; the
    class is made on first use so that importing this module does not import OMPL."""
    from ompl import base as ob

    class CallableMotions(ob.MotionValidator):
        """Asks ``free(a, b)`` whether the motion from state ``a`` (one of the planner's graph,
        already valid, as OMPL assumes) to ``b`` is free."""

        def __init__(self, info: Any, free: Any) -> None:
            super().__init__(info)
            self.free = free

        def checkMotion(self, a: Any, b: Any) -> bool:  # noqa: N802 (OMPL's name)
            return self.free(a, b)

    return CallableMotions
